"""Child Python processes of a run (SUMO's stepping, the figures): started, fed and ended alike.

A child is ``python -c`` with this package importable (``PYTHONPATH``), not a
``multiprocessing`` worker: spawning one of those imports the caller's main module again, which
breaks a user's script without an ``if __name__ == "__main__"`` guard. A child ignores SIGINT (a
terminal's Ctrl-C reaches the whole process group: the run decides what a stop means) and gets
SIGTERM when its parent dies. Its job comes through its stdin (pickled), and its result goes to
a pickle file written whole (renamed into place), so a child that dies leaves no result rather
than half of one.

SUMO's stepping is what a run waits for; the figures' processes and the run's imports thread
work beside it, and with more of them than cores (two figures' processes and the imports at
the start of a run on two cores) the scheduler would share SUMO's core among them. They lower
their own priority (:func:`yield_to_sumo`), so they take what SUMO leaves.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import signal
import subprocess
import sys
import threading
from pathlib import Path

from hvsumo.errors import InputError, SimulationError, describe

#: How much nicer than the rest of the run the work beside SUMO's stepping runs (Unix nice
#: levels: 10 gives it about a tenth of a contended core against SUMO's stepping).
HELPER_NICENESS = 10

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


def yield_to_sumo() -> None:
    """Lower the calling thread's priority by :data:`HELPER_NICENESS` (Linux, where nice is per
    thread; elsewhere the process's, from its main thread only). A no-op where the system
    refuses."""
    if sys.platform.startswith("linux"):
        who = threading.get_native_id()
    elif threading.current_thread() is threading.main_thread():
        who = 0  # the process
    else:
        return
    with contextlib.suppress(OSError, AttributeError):
        niceness = os.getpriority(os.PRIO_PROCESS, who)
        os.setpriority(os.PRIO_PROCESS, who, min(niceness + HELPER_NICENESS, 19))


def die_with_parent() -> None:
    """(In a child.) Ask Linux for SIGTERM when the parent dies."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    with contextlib.suppress(Exception):
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def end_child(child: subprocess.Popen, timeout_s: float = 30.0) -> None:
    """Close *child*'s stdin (a child still waiting for its job then ends after its imports),
    wait for it, and kill it after *timeout_s* [s]."""
    if child.stdin is not None and not child.stdin.closed:
        with contextlib.suppress(BrokenPipeError):
            child.stdin.close()
    try:
        child.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        child.kill()
        child.wait()


def write_result(path: Path, run) -> None:
    """(In a child.) ``run()`` and its outcome to *path*, whole (written beside it, renamed):
    ("ok", value), or ("error", (type name, args)) of an InputError (its detail and source),
    a SimulationError, or anything else as one line."""
    try:
        result = ("ok", run())
    except InputError as err:
        result = ("error", ("InputError", (err.detail, err.source)))
    except SimulationError as err:
        result = ("error", ("SimulationError", err.args))
    except Exception as err:
        result = ("error", ("RuntimeError", (describe(err),)))
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(pickle.dumps(result))
    os.replace(tmp, path)


def exit_at_once(status: int = 0) -> None:
    """End this process now, without Python's teardown of its modules (pandas, matplotlib,
    GDAL, libsumo: 0.1–0.2 s a process, which the run would wait for). Only once every file
    it wrote is closed (a child after :func:`write_result`, the command after its outputs)."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


def read_result(path: Path, child: subprocess.Popen, what: str):
    """What an ended *child* wrote with :func:`write_result` to *path*: the value, or its
    error raised here (an InputError or SimulationError as itself, anything else as a
    SimulationError naming *what*: one line at the command line).

    Raises
    ------
    SimulationError
        If the child wrote no result (killed, out of memory, crashed).
    """
    if not path.exists():
        raise SimulationError(f"{what} ended with exit status {child.returncode} and no "
                              "result (killed, or out of memory?)")
    kind, value = pickle.loads(path.read_bytes())
    path.unlink()
    if kind == "ok":
        return value
    error_type, args = value
    if error_type == "InputError":
        raise InputError(*args)
    raise SimulationError(*args) if error_type == "SimulationError" else \
        SimulationError(f"{what} failed: {args[0]}")
