"""synth/render/turns.py: generator jobs on one machine take turns at rendering."""

import subprocess
import sys

from garmentnet.synth.render.turns import LOCK_NAME, render_turn

# another process tries the lock without waiting: exit 0 if it got it, 1 if it is held
TRY = """
import fcntl, sys
with open(sys.argv[1], "a") as f:
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        sys.exit(1)
"""


def _other_process_gets_it(path) -> bool:
    return subprocess.run([sys.executable, "-c", TRY, str(path)]).returncode == 0


def test_a_turn_holds_the_lock_against_other_processes_until_it_ends(tmp_path):
    path = tmp_path / LOCK_NAME
    with render_turn(lock_dir=tmp_path) as waited:
        assert waited >= 0.0
        assert not _other_process_gets_it(path)
    assert _other_process_gets_it(path)


def test_disabled_turns_take_no_lock(tmp_path):
    with render_turn(enabled=False, lock_dir=tmp_path) as waited:
        assert waited == 0.0
    assert not (tmp_path / LOCK_NAME).exists()
