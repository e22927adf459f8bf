"""What every entry point shares: a user error is one line on stderr and exit status 1."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable


class UserError(ValueError):
    """Bad input from the user (a path, a value, a file): the message is shown as is."""


def _user_error_types() -> tuple[type[BaseException], ...]:
    from garmentnet.data.format import DatasetError

    types: list[type[BaseException]] = [UserError, DatasetError, FileNotFoundError]
    for module, name in (
        ("garmentnet.synth.motion", "MotionError"),
        ("garmentnet.synth.garment", "GarmentError"),
        ("garmentnet.checkpoint", "CheckpointError"),
    ):
        try:
            types.append(getattr(__import__(module, fromlist=[name]), name))
        except (ImportError, AttributeError):
            pass
    return tuple(types)


def one_line_errors(fn: Callable) -> Callable:
    """Run ``fn``; turn a known user error into ``error: <message>`` and exit 1 (no traceback)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except _user_error_types() as err:
            message = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
            print(f"error: {message}", file=sys.stderr)
            sys.exit(1)

    return wrapper
