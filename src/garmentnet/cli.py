"""What every entry point shares: a user error is one line on stderr and exit status 1."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from pathlib import Path

from garmentnet.errors import GarmentnetError, UserError

USER_ERRORS = (GarmentnetError, FileNotFoundError)


def one_line_errors(fn: Callable) -> Callable:
    """Run ``fn``; turn a known user error into ``error: <message>`` and exit 1 (no traceback)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except USER_ERRORS as err:
            message = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
            print(f"error: {message}", file=sys.stderr)
            sys.exit(1)

    return wrapper


def check_overrides(
    config_name: str, argv: list[str] | None = None, *, conf_dir: str | Path | None = None
) -> None:
    """Compose the config once before Hydra does, so a bad override (an unknown key, a missing
    group option, a syntax error) is one line and exit 1 rather than Hydra's multi-line report.
    Sweeps are checked with their first value; hydra.* overrides are left to Hydra."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.core.override_parser.overrides_parser import OverridesParser

    argv = sys.argv[1:] if argv is None else argv
    if any(a.startswith("--") for a in argv):  # --cfg, --help, --info ... are Hydra's own
        return
    args = [a for a in argv if a not in ("-m", "--multirun")]
    try:
        parsed = OverridesParser.create().parse_overrides(args)
    except Exception as err:  # Hydra's OverrideParseException carries a multi-line message
        _die(f"command line: cannot parse overrides ({str(err).splitlines()[0]})")
    # the entry point names its config folder (as it does for @hydra.main); the fallback is the
    # checkout's conf/ beside src/
    conf_dir = Path(conf_dir) if conf_dir else Path(__file__).resolve().parents[2] / "conf"
    plain = []
    for override, text in zip(parsed, args, strict=True):
        key = override.get_key_element()
        if key.startswith("hydra") or override.key_or_group.startswith("hydra"):
            continue
        if override.is_sweep_override():
            first = _first_sweep_value(override, conf_dir)
            if first is None:
                continue
            plain.append(f"{key}={first}")
        else:
            plain.append(text)
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(conf_dir), version_base="1.3"):
            compose(config_name, overrides=plain)
    except Exception as err:
        cause = err.__cause__ or err
        detail = str(cause).strip().splitlines()[0] if str(cause).strip() else type(cause).__name__
        head = str(err).strip().splitlines()[0] if str(err).strip() else ""
        _die(f"config: {head} {detail}" if detail not in head else f"config: {head}")
    finally:
        GlobalHydra.instance().clear()


def _first_sweep_value(override, conf_dir) -> str | None:
    """The first value a sweep would take; ``glob(...)`` is expanded against the group's files
    (Hydra expands it with its config loader, which a plain compose does not have)."""
    from hydra.core.override_parser.types import Glob

    value = override.value()
    if isinstance(value, Glob):
        group = conf_dir / override.key_or_group
        options = sorted(p.stem for p in group.glob("*.yaml")) if group.is_dir() else []
        matched = value.filter(options)
        if not matched:
            _die(
                f"config: {override.input_line}: no option of group {override.key_or_group!r} matches"
            )
        return matched[0]
    return next(iter(override.sweep_string_iterator()), None)


def _die(message: str) -> None:
    print(f"error: {message}", file=sys.stderr)
    sys.exit(1)


def torch_device(name: str, threads=None) -> str:
    """``auto`` (CUDA where there is one), ``cpu`` or ``cuda[:N]`` -> the device name; a
    ``UserError`` for another name or a CUDA device this machine lacks. ``threads``: PyTorch's
    CPU thread count (None keeps its default)."""
    import torch

    if threads is not None:
        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
            raise UserError(
                f"threads={threads!r}: a positive integer, or null for PyTorch's default"
            )
        torch.set_num_threads(threads)
    if name == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if name.startswith("cuda") and not torch.cuda.is_available():
        raise UserError(f"device={name}: no CUDA device available")
    if name != "cpu" and not name.startswith("cuda"):
        raise UserError(f"device={name}: choose auto, cpu or cuda")
    return name
