"""The figures' child process (hvsumo.run.figure_process): what it draws, raises, how it ends."""

import os
import threading
import time

import pandas as pd
import pytest

from hvsumo import plots
from hvsumo.errors import InputError
from hvsumo.run.figure_process import FigureProcess


def test_it_draws_in_its_own_process_and_returns_what_the_figure_returned(tmp_path):
    with FigureProcess(tmp_path / "work") as figures:
        figures.submit(plots.figure_levels_vs_speed, tmp_path / "fig1.png", 9)
        figures.submit(plots.figure_levels_vs_speed, tmp_path / "fig1_6.png", 6)
        paths = figures.result()  # each job's return value, in the order submitted
    assert paths == [tmp_path / "fig1.png", tmp_path / "fig1_6.png"]
    assert all(p.stat().st_size > 0 for p in paths)
    assert not list((tmp_path / "work").iterdir())  # its result file is gone


def test_a_figure_s_input_error_reaches_the_run_as_itself(tmp_path):
    # a table without the columns a figure needs: the same one-line InputError as in-process
    with FigureProcess(tmp_path) as figures:
        figures.submit(plots.figure_point_source_map, tmp_path / "map.png", pd.DataFrame())
        with pytest.raises(InputError, match="missing column"):
            figures.result()
    assert not (tmp_path / "map.png").exists()


def test_without_figures_it_ends_by_itself(tmp_path):
    # a stopped run draws nothing: closing the pipe ends the child after its imports
    figures = FigureProcess(tmp_path)
    begin = time.perf_counter()
    figures.close()
    assert figures.returncode == 0 and time.perf_counter() - begin < 30


def test_more_children_start_once_the_first_is_idle_and_draw_when_told(tmp_path):
    # the run's second figures' process: started while SUMO steps, once this process's
    # imports (the `after` thread) and Figure 1 are done; it draws from draw_on_all on (after
    # the passes). Every job is drawn, its result in the order submitted.
    with FigureProcess(tmp_path) as figures:
        figures.submit(os.getpid)  # (Figure 1)
        gate = threading.Event()
        imports = threading.Thread(target=gate.wait)
        imports.start()
        figures.add_workers(2, after=imports)
        time.sleep(1.0)
        assert figures.workers == 1  # waits for the imports
        gate.set()
        begin = time.perf_counter()
        while figures.workers < 2 and time.perf_counter() - begin < 30:
            time.sleep(0.05)
        assert figures.workers == 2
        figures.draw_on_all()
        for _ in range(6):
            figures.submit(os.getpid)
        pids = figures.result()
    assert len(pids) == 7 and all(isinstance(p, int) for p in pids)


@pytest.mark.skipif(not hasattr(os, "getpriority"), reason="no Unix priorities")
def test_it_draws_below_sumo_s_priority(tmp_path):
    # the figures share the cores with SUMO's stepping, which the run waits for: they run
    # HELPER_NICENESS nice levels below the run (hvsumo.processes.yield_to_sumo)
    from hvsumo.processes import HELPER_NICENESS, yield_to_sumo

    mine = os.getpriority(os.PRIO_PROCESS, 0)
    with FigureProcess(tmp_path) as figures:
        figures.submit(os.getpriority, os.PRIO_PROCESS, 0)
        assert figures.result() == [min(mine + HELPER_NICENESS, 19)]
    # in a thread (the run's imports beside SUMO) only that thread yields
    seen = []

    def helper():
        yield_to_sumo()
        seen.append(os.getpriority(os.PRIO_PROCESS, threading.get_native_id()))

    thread = threading.Thread(target=helper)
    thread.start()
    thread.join()
    if os.uname().sysname == "Linux":
        assert seen == [min(mine + HELPER_NICENESS, 19)]
    assert os.getpriority(os.PRIO_PROCESS, 0) == mine
