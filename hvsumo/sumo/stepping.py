"""Stepping SUMO for a run: in a child process of its own (libsumo), or here (the GUI, traci).

SUMO steps with its native Parquet FCD output on while :class:`~hvsumo.sumo.control.TruckController`
commands the plugin trucks and logs their flags. With libsumo, SUMO runs inside the process that
imports it, and its Parquet FCD writer holds up to two of its row groups of 2^20 rows (about
300 MB on a busy road); :class:`StepChild` therefore steps in a child process (``python -c``,
which imports numpy and libsumo, not pyarrow or pandas), so that all of SUMO's memory goes back to
the operating system when the child exits, before the passes read the FCD back. The GUI runs
sumo-gui in its own process already (traci): :func:`step_sumo` steps it from this process.

Stops: the parent forwards its first SIGINT or SIGTERM to the child as SIGTERM, and the child
ends at the next step boundary (a second one interrupts its stepping at once); the child ignores
SIGINT (a terminal's Ctrl-C reaches the whole process group) and gets SIGTERM when its parent
dies. Both files, the FCD and the controller's log, are closed (readable) when the child ends,
also after a stop.
"""

from __future__ import annotations

import contextlib
import pickle
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from hvsumo.errors import InputError
from hvsumo.processes import (
    die_with_parent,
    end_child,
    exit_at_once,
    read_result,
    start_child,
    write_result,
)

#: How often the parent looks at its stop flag while the child steps [s].
POLL_S = 0.05
#: The child's code (:func:`hvsumo.processes.start_child`).
CHILD_CODE = "from hvsumo.sumo.stepping import main; main()"


@dataclass(frozen=True)
class StepJob:
    """What stepping SUMO needs (plain values and paths: pickled for the child).

    ``trucks`` holds the plugin trucks (vType id → TruckSpec), None when SUMO drives them.
    """

    command: list[str]  # SUMO's command line, FCD options included
    route_edges: tuple[str, ...]
    heavy_vehicle_lanes: tuple[int, ...] | None
    source: str  # the scenario file, for error messages
    trucks: dict | None
    step_s: float
    ballistic: bool
    descent_speed: float  # [m/s], inf without a descent speed
    duration_s: float
    log_path: Path
    progress: bool | None
    gui: bool = False
    begin_s: float = 0.0  # the SUMO time the run begins at (a .sumocfg's begin) [s]
    user_files: tuple[str, ...] = ()  # the user's own SUMO files, named when SUMO refuses one
    adopted: frozenset = frozenset()  # driven vTypes of the user's files (TruckController)
    # where the first truck of each type is recorded (hvsumo.sumo.reference_record), or None
    reference_dir: Path | None = None


@dataclass(frozen=True)
class Stepped:
    """What stepping SUMO gave: steps run, SUMO's collision and teleport counts, a stop."""

    steps: int
    collisions: int
    teleports: int
    partial: bool
    control_s: float
    left_in_network: int  # vehicles still running or waiting to depart at the end


def _progress(total_s: float, enabled: bool | None):
    from tqdm import tqdm

    return tqdm(total=round(total_s), unit="sim s", delay=2.0, leave=False,
                disable=None if enabled is None else not enabled)


def step_sumo(job: StepJob, stop: threading.Event) -> Stepped:
    """Step SUMO in this process to the end of the run (or a stop), commanding the plugin trucks.

    SUMO writes every vehicle's FCD itself (the options in ``job.command``); the controller logs
    its trucks' flags to ``job.log_path``. Both files are closed (readable) on return, also
    after a stop.
    """
    from hvsumo.sumo.control import TruckController
    from hvsumo.sumo.control_log import ControlLogWriter
    from hvsumo.sumo.reference_record import ReferenceRecorder
    from hvsumo.sumo.simulation import refusal, restrict_heavy_vehicle_lanes, start

    sim = start(job.command, job.gui, job.user_files)
    try:
        restrict_heavy_vehicle_lanes(sim, job.route_edges, job.heavy_vehicle_lanes, job.source)
    except InputError:
        sim.close()
        raise
    collisions = teleports = steps = left = 0
    control_s = 0.0
    partial = False
    clock = time.perf_counter
    try:
        with (_progress(job.duration_s, job.progress) as bar,
              ControlLogWriter(job.log_path) as log):
            recorder = None if job.reference_dir is None or not job.trucks else \
                ReferenceRecorder(sim, job.reference_dir, job.trucks, job.step_s)
            controller = TruckController(
                sim, job.trucks, job.step_s, ballistic=job.ballistic, log=log,
                descent_speed=job.descent_speed, adopted=job.adopted, recorder=recorder) \
                if job.trucks is not None else None
            simulation = sim.simulation
            end = job.begin_s + job.duration_s
            try:
                while simulation.getTime() < end - 1e-9:
                    if stop.is_set():
                        partial = True
                        break
                    try:
                        sim.simulationStep()
                    except (sim.TraCIException, sim.FatalTraCIError) as err:
                        # SUMO refused a route file it reads while stepping
                        raise refusal(None, err, job.user_files) from None
                    steps += 1
                    collisions += simulation.getCollidingVehiclesNumber()
                    teleports += simulation.getStartingTeleportNumber()
                    if controller is not None:
                        begin = clock()
                        controller.step()
                        control_s += clock() - begin
                    if steps % 200 == 0:
                        bar.update(round(simulation.getTime() - job.begin_s) - bar.n)
                    if simulation.getMinExpectedNumber() == 0:
                        break
            finally:  # the log holds every step SUMO made, also after a second stop
                if controller is not None:
                    controller.flush_log()
                with contextlib.suppress(Exception):  # (SUMO may have refused a file)
                    left = simulation.getMinExpectedNumber()
    except KeyboardInterrupt:  # a second stop: end the stepping, keep what SUMO wrote
        partial = True
    finally:
        with contextlib.suppress(Exception):
            sim.close()
    return Stepped(steps, collisions, teleports, partial, control_s, left)


class StepChild:
    """A child process for :func:`step_sumo`, started ahead of its job: it imports numpy and
    libsumo (about half a second) while the run reads its scenario and builds its network,
    demand and receivers (``hvsumo run`` starts it before it parses its arguments). A context
    manager (its exit ends a child that got no job: the run was refused before SUMO started).
    """

    def __init__(self):
        self._child = start_child(CHILD_CODE, stdin=subprocess.PIPE)

    def run(self, job: StepJob, stop: threading.Event, work_dir: Path) -> Stepped:
        """:func:`step_sumo` of *job* in the child, its result file in *work_dir*.

        The parent waits, forwarding a stop (*stop* set, or a KeyboardInterrupt while waiting)
        to the child as SIGTERM. The child's InputError and SimulationError are raised here as
        they were raised there.

        Raises
        ------
        SimulationError
            If the child ended without a result (killed, out of memory, crashed).
        """
        child = self._child
        work_dir.mkdir(parents=True, exist_ok=True)
        result = work_dir / "step_result.pickle"
        result.unlink(missing_ok=True)
        with contextlib.suppress(BrokenPipeError):  # a child that died: no result, below
            child.stdin.write(pickle.dumps((result, job)))
        with contextlib.suppress(BrokenPipeError):
            child.stdin.close()
        forwarded = 0
        try:
            while True:
                try:
                    child.wait(timeout=POLL_S)
                    break
                except subprocess.TimeoutExpired:
                    if stop.is_set() and not forwarded:
                        child.send_signal(signal.SIGTERM)
                        forwarded = 1
                except KeyboardInterrupt:  # a second stop: the child's stepping ends at once
                    if forwarded < 2:
                        child.send_signal(signal.SIGTERM)
                        forwarded = 2
        finally:
            if child.poll() is None:  # an exception of our own: do not leave SUMO running
                child.kill()
                child.wait()
        return read_result(result, child, "SUMO's stepping process")

    def close(self) -> None:
        end_child(self._child)  # no job: the child ends after its imports

    def __enter__(self) -> StepChild:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def main() -> None:
    """The child: import what stepping needs, read the pickled (result path, job) from stdin
    (nothing: the run was refused, end), step it, and write its Stepped or its error to the
    result path (:func:`~hvsumo.processes.write_result`)."""
    from hvsumo.allocator import return_large_blocks
    from hvsumo.interrupts import stop_on_signals

    return_large_blocks()  # SUMO's FCD writer frees buffers of MiBs: back to the OS
    die_with_parent()
    # libsumo imports traci, which imports sumolib's network reader, which imports pyproj
    # where it is installed (0.06-0.1 s) for coordinate transforms this process never makes:
    # not here (sumolib takes a failed import as pyproj missing)
    sys.modules.setdefault("pyproj", None)
    import libsumo  # noqa: F401  (while the run prepares its job)

    import hvsumo.sumo.control  # noqa: F401  (numpy)
    import hvsumo.sumo.simulation  # noqa: F401

    data = sys.stdin.buffer.read()
    if not data:
        return
    result_path, job = pickle.loads(data)

    def step() -> Stepped:
        with stop_on_signals(signals=(signal.SIGTERM,)) as stop:
            return step_sumo(job, stop)

    write_result(result_path, step)  # the parent sees it whole or not
    exit_at_once()  # SUMO and the log are closed: the parent need not wait for a teardown
