"""Child Python processes of a run (SUMO's stepping, the figures): started, fed and ended alike.

A child is ``python -c`` with this package importable (``PYTHONPATH``), not a
``multiprocessing`` worker: spawning one of those imports the caller's main module again, which
breaks a user's script without an ``if __name__ == "__main__"`` guard. A child ignores SIGINT (a
terminal's Ctrl-C reaches the whole process group: the run decides what a stop means) and gets
SIGTERM when its parent dies. Its job and its result travel as pickle files, each written whole
(renamed into place), so a child that dies leaves no result rather than half of one.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import signal
import subprocess
import sys
from pathlib import Path

#: What every child runs first: SIGINT ignored before anything is imported.
IGNORE_SIGINT = "import signal; signal.signal(signal.SIGINT, signal.SIG_IGN); "


def start_child(code: str, *args: str, **popen) -> subprocess.Popen:
    """``python -c IGNORE_SIGINT + code args…`` with this package on the child's path (*popen*:
    more ``subprocess.Popen`` arguments)."""
    package_root = str(Path(__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        p for p in (package_root, os.environ.get("PYTHONPATH")) if p)}
    return subprocess.Popen([sys.executable, "-c", IGNORE_SIGINT + code, *args], env=env,
                            **popen)


def die_with_parent() -> None:
    """(In a child.) Ask Linux for SIGTERM when the parent dies."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    with contextlib.suppress(Exception):
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def write_pickle(path: Path, value) -> None:
    """Pickle *value* to *path* whole: written beside it, then renamed."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(pickle.dumps(value))
    os.replace(tmp, path)
