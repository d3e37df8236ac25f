"""Processes of their own that draw a run's figures while the run does its other work.

Drawing the paper's figures, the maps and the receivers' figures takes seconds of matplotlib,
which the run's own process would otherwise spend after its passes. :class:`FigureProcess`
starts a child (:func:`hvsumo.processes.start_child`) as the run starts, which imports
matplotlib and pandas while SUMO steps, and forks the other workers (up to
:data:`FIGURE_WORKERS`) once it has drawn its first job: a fork shares the imported modules and
the fonts and caches that job warmed, so a second worker costs no second import (about a second
of CPU beside SUMO's stepping, whose core it would share), no cold first figure and little
memory. Each job goes to the first worker that is free (it asks for one by a byte on its pipe),
so after the passes the figures are drawn on both cores while the run writes its tables and
GeoPackage; :meth:`FigureProcess.submit` never waits for a worker (a thread per worker feeds
it). Figure 1 (it needs nothing of the run) is drawn while SUMO steps. A run that draws no
figures (a stop) closes the pipes and the workers end.
"""

from __future__ import annotations

import contextlib
import functools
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
#: Workers drawing at once: the machine's cores, at most 2 (a run's figures after its passes
#: are a handful of jobs); one where the system cannot fork (Windows).
FIGURE_WORKERS = max(1, min(2, os.cpu_count() or 1)) if hasattr(os, "fork") else 1
#: What a child writes to its stdout when it is ready for the next job.
READY = b"r"


class _Forked:
    """A worker forked by the first child (:func:`main`): its pipes, and the first child's
    process for its end (the first child waits for it before it exits)."""

    def __init__(self, first: subprocess.Popen, stdin, stdout):
        self.first, self.stdin, self.stdout = first, stdin, stdout

    @property
    def returncode(self) -> int | None:
        return self.first.returncode

    def poll(self) -> int | None:
        return self.first.poll()

    def wait(self, timeout: float | None = None) -> int:
        return self.first.wait(timeout)


class FigureProcess:
    """The figure workers of a run; *work_dir* holds their result files. A context manager
    (its exit ends the workers, dropping what was not drawn).

    The first worker imports matplotlib and draws Figure 1 while SUMO steps; the others
    (*workers* in all, :data:`FIGURE_WORKERS` by default), forked from it after its first job,
    take jobs from :meth:`draw_on_all` on.
    """

    def __init__(self, work_dir: Path, workers: int = FIGURE_WORKERS):
        work_dir.mkdir(parents=True, exist_ok=True)
        self._jobs: queue.Queue = queue.Queue()
        self._submitted = 0
        self._all_draw = threading.Event()  # every worker takes jobs, not only the first
        self._results = [work_dir / f"figures_result_{k}.pickle" for k in range(workers)]
        for path in self._results:
            path.unlink(missing_ok=True)
        # the forked workers' pipes: (their jobs' read end, their requests' write end) go to
        # the child; the other ends stay here
        pipes = [(os.pipe(), os.pipe()) for _ in range(workers - 1)]
        args = [str(self._results[0])]
        for path, ((jobs_r, _), (_, ready_w)) in zip(self._results[1:], pipes, strict=True):
            args += [str(path), str(jobs_r), str(ready_w)]
        first = start_child(CHILD_CODE, *args, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            pass_fds=[fd for (r, _), (_, w) in pipes for fd in (r, w)])
        self._children: list = [first]
        for (jobs_r, jobs_w), (ready_r, ready_w) in pipes:
            os.close(jobs_r)
            os.close(ready_w)
            self._children.append(_Forked(first, os.fdopen(jobs_w, "wb"),
                                          os.fdopen(ready_r, "rb", buffering=0)))
        self._feeders = [threading.Thread(target=self._feed, args=(child, k == 0), daemon=True)
                         for k, child in enumerate(self._children)]
        for feeder in self._feeders:
            feeder.start()

    def draw_on_all(self) -> None:
        """From now on every worker takes jobs. Until then only the first does; the others
        wait ready while the run's own work (its passes) takes the other core."""
        self._all_draw.set()

    def _feed(self, child: subprocess.Popen | _Forked, first: bool) -> None:
        """(A thread per worker.) Each time *child* asks, hand it the next job; at the end of
        the jobs (None), close its stdin. A worker that died leaves its jobs to the others.
        All but the *first* wait for :meth:`draw_on_all`."""
        if not first:
            self._all_draw.wait()
        with contextlib.suppress(BrokenPipeError, OSError, ValueError):
            while child.stdout.read(1) == READY:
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
        self._all_draw.set()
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
        """The workers (the first child and those it forks)."""
        return len(self._children)

    @property
    def returncode(self) -> int | None:
        """The first child's exit status (it ends after the workers it forked), None while it
        runs."""
        return self._children[0].poll()

    def close(self) -> None:
        self._all_draw.set()
        self._jobs.put(None)
        for child in self._children[1:]:  # the forked workers' job pipes: they end
            with contextlib.suppress(BrokenPipeError, OSError):
                child.stdin.close()
        end_child(self._children[0])  # no figures: a worker ends after its imports
        for path in self._results:
            path.unlink(missing_ok=True)

    def __enter__(self) -> FigureProcess:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def main() -> None:
    """A child: import the figures' modules, then ask for jobs (:data:`READY` on its requests
    pipe) and run each ``(index, draw, args)`` read from its jobs pipe; at the end of its input
    write what each returned by index, or the first error, to its result file (argv[1],
    :func:`~hvsumo.processes.write_result`). After its first job it forks the other workers
    (argv: a (result file, jobs fd, requests fd) triple each), which then start with the fonts
    and caches that job warmed; it exits after them."""
    die_with_parent()
    yield_to_sumo()  # SUMO's stepping first (hvsumo.processes)
    import hvsumo.plots  # noqa: F401  (matplotlib, pandas: while SUMO steps)

    ask = os.fdopen(os.dup(1), "wb", buffering=0)
    os.dup2(2, 1)  # what a figure prints goes to stderr, not into the requests for jobs
    others = [(Path(path), int(jobs_fd), int(ask_fd)) for path, jobs_fd, ask_fd in
              zip(sys.argv[2::3], sys.argv[3::3], sys.argv[4::3], strict=True)]
    forked: list[int] = []
    write_result(Path(sys.argv[1]), lambda: _draw_all(sys.stdin.buffer, ask, others, forked))
    for pid in forked:  # the run's wait for this process covers the others
        with contextlib.suppress(ChildProcessError):
            os.waitpid(pid, 0)
    exit_at_once()  # every figure is written: the run need not wait for matplotlib's teardown


def _draw_all(jobs, ask, others: list, forked: list[int]) -> dict:
    """A worker's jobs until the end of *jobs*: {index: what draw returned}; after the first,
    the *others* forked (their pids appended to *forked*)."""
    drawn = {}
    while True:
        with contextlib.suppress(BrokenPipeError):
            ask.write(READY)
        try:
            index, draw, args = pickle.load(jobs)
        except EOFError:
            return drawn
        drawn[index] = draw(*args)
        for k, (path, jobs_fd, ask_fd) in enumerate(others):
            pid = os.fork()
            if pid == 0:
                # a forked worker: its own pipes and result; the first's pipes, and those of
                # the workers still to be forked, closed here
                die_with_parent()
                jobs.close()
                ask.close()
                for _, later_jobs, later_ask in others[k + 1:]:
                    os.close(later_jobs)
                    os.close(later_ask)
                mine = os.fdopen(jobs_fd, "rb"), os.fdopen(ask_fd, "wb", buffering=0)
                write_result(path, functools.partial(_draw_all, *mine, [], []))
                exit_at_once()
            forked.append(pid)
            os.close(jobs_fd)
            os.close(ask_fd)
        others = []
