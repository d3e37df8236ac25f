"""Processes of their own that draw a run's figures while the run does its other work.

Drawing the paper's figures, the maps and the receivers' figures takes seconds of matplotlib,
which the run's own process would otherwise spend after its passes. :class:`FigureProcess`
starts a child (:func:`hvsumo.processes.start_child`) as the run starts, which imports
matplotlib and pandas while SUMO steps, and more (up to :data:`FIGURE_WORKERS`) once the first
has drawn what it was given (:meth:`FigureProcess.add_workers`: while SUMO steps, the core that
SUMO leaves is then free). Each job goes to the first child
that is free (it asks for one by a byte on its stdout), so after the passes the figures are
drawn on both cores while the run writes its tables and GeoPackage; :meth:`FigureProcess.submit`
never waits for a child (a thread per child feeds it). Figure 1 (it needs nothing of the run)
is drawn while SUMO steps. A run that draws no figures (a stop) closes the pipes and the
children end.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import queue
import subprocess
import sys
import threading
from pathlib import Path

from hvsumo.errors import SimulationError
from hvsumo.processes import (
    die_with_parent,
    end_child,
    exit_at_once,
    read_result,
    start_child,
    write_result,
    yield_to_sumo,
)

#: The children's code.
CHILD_CODE = "from hvsumo.run.figure_process import main; main()"
#: Children drawing at once: the machine's cores, at most 2 (a run's figures after its passes
#: are a handful of jobs; each child holds matplotlib, about 100 MB).
FIGURE_WORKERS = max(1, min(2, os.cpu_count() or 1))
#: What a child writes to its stdout when it is ready for the next job.
READY = b"r"


class FigureProcess:
    """The figure children of a run; *work_dir* holds their result files. A context manager
    (its exit ends the children, dropping what was not drawn).

    It starts with one child, which imports matplotlib and draws Figure 1 while SUMO steps;
    :meth:`add_workers` starts the others once the first child is idle and a given thread has
    ended (their imports would otherwise compete for the cores), so that they are ready when
    the passes end; they take jobs from :meth:`draw_on_all` on.
    """

    def __init__(self, work_dir: Path):
        work_dir.mkdir(parents=True, exist_ok=True)
        self._dir = work_dir
        self._jobs: queue.Queue = queue.Queue()
        self._submitted = 0
        self._results, self._children, self._feeders = [], [], []
        self._lock = threading.Lock()     # the children's lists, between add_workers and result
        self._closing = False
        self._idle = threading.Event()    # the first child waits for a job
        self._all_draw = threading.Event()  # every child takes jobs, not only the first
        self._start_child()

    def _start_child(self) -> None:
        path = self._dir / f"figures_result_{len(self._children)}.pickle"
        path.unlink(missing_ok=True)
        child = start_child(CHILD_CODE, str(path), stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        feeder = threading.Thread(target=self._feed, args=(child, not self._children),
                                  daemon=True)
        self._results.append(path)
        self._children.append(child)
        self._feeders.append(feeder)
        feeder.start()

    def add_workers(self, workers: int = FIGURE_WORKERS,
                    after: threading.Thread | None = None) -> None:
        """Start children up to *workers* in all (:data:`FIGURE_WORKERS`), from a thread, once
        *after* (if given) has ended and the first child has drawn every job submitted so far
        (none once :meth:`result` or :meth:`close` has been called). They take jobs from
        :meth:`draw_on_all` on."""
        def when_idle() -> None:
            if after is not None:
                after.join()
            self._idle.wait()
            with self._lock:
                while len(self._children) < workers and not self._closing:
                    self._start_child()

        threading.Thread(target=when_idle, name="hvsumo figures", daemon=True).start()

    def draw_on_all(self) -> None:
        """From now on every child takes jobs. Until then only the first does; the others,
        started by :meth:`add_workers`, wait ready while the run's own work (its passes)
        takes the other core."""
        self._all_draw.set()

    def _stop_adding(self) -> None:
        """No more children (a waiting :meth:`add_workers` thread gives up), and every child
        takes jobs."""
        with self._lock:
            self._closing = True
        self._idle.set()
        self._all_draw.set()

    def _feed(self, child: subprocess.Popen, first: bool) -> None:
        """(A thread per child.) Each time *child* asks, hand it the next job; at the end of
        the jobs (None), close its stdin. A child that died leaves its jobs to the others.
        The *first* child's feeder tells when it waits with no job left; the others wait for
        :meth:`draw_on_all`."""
        if not first:
            self._all_draw.wait()
        with contextlib.suppress(BrokenPipeError, OSError, ValueError):
            while child.stdout.read(1) == READY:
                if first and self._jobs.empty():
                    self._idle.set()
                job = self._jobs.get()
                if job is None:
                    self._jobs.put(None)  # for the other children
                    break
                child.stdin.write(job)
                child.stdin.flush()
        with contextlib.suppress(BrokenPipeError, OSError):
            child.stdin.close()

    def submit(self, draw, *args) -> None:
        """Have a child run ``draw(*args)`` (a module-level function, picklable arguments);
        jobs start in the order submitted. Returns at once."""
        self._jobs.put(pickle.dumps((self._submitted, draw, args)))
        self._submitted += 1

    def result(self) -> list:
        """What each ``draw`` returned, in the order submitted, once the children have drawn
        them all (no more jobs after this).

        Raises
        ------
        InputError
            As ``draw`` raised it (a table without the columns a figure needs).
        SimulationError
            If drawing failed otherwise, or a child ended without a result.
        """
        self._stop_adding()
        self._jobs.put(None)
        for child, feeder in zip(self._children, self._feeders, strict=True):
            feeder.join()
            child.wait()
        drawn = {}
        for child, path in zip(self._children, self._results, strict=True):
            drawn.update(read_result(path, child, "the figures' process"))
        missing = [k for k in range(self._submitted) if k not in drawn]
        if missing:
            raise SimulationError(f"the figures' processes ended without drawing job "
                                  f"{missing[0]} (killed, or out of memory?)")
        return [drawn[k] for k in range(self._submitted)]

    @property
    def workers(self) -> int:
        """The children started so far."""
        return len(self._children)

    @property
    def returncode(self) -> int | None:
        """The children's largest exit status, None while one runs."""
        codes = [child.poll() for child in self._children]
        return None if None in codes else max(codes)

    def close(self) -> None:
        self._stop_adding()
        self._jobs.put(None)
        for child in self._children:
            end_child(child)  # no figures: a child ends after its imports
        for path in self._results:
            path.unlink(missing_ok=True)

    def __enter__(self) -> FigureProcess:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def main() -> None:
    """A child: import the figures' modules, then ask for jobs (:data:`READY` on stdout) and
    run each ``(index, draw, args)`` read from stdin; at the end of its input write what each
    returned by index, or the first error, to the result file argv[1]
    (:func:`~hvsumo.processes.write_result`)."""
    die_with_parent()
    yield_to_sumo()  # SUMO's stepping first (hvsumo.processes)
    import hvsumo.plots  # noqa: F401  (matplotlib, pandas: while SUMO steps)

    ask = os.fdopen(os.dup(1), "wb", buffering=0)
    os.dup2(2, 1)  # what a figure prints goes to stderr, not into the requests for jobs

    def draw_all() -> dict:
        drawn = {}
        while True:
            with contextlib.suppress(BrokenPipeError):
                ask.write(READY)
            try:
                index, draw, args = pickle.load(sys.stdin.buffer)
            except EOFError:
                return drawn
            drawn[index] = draw(*args)

    write_result(Path(sys.argv[1]), draw_all)
    exit_at_once()  # every figure is written: the run need not wait for matplotlib's teardown
