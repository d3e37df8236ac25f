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


def test_the_second_worker_is_forked_and_draws_when_told(tmp_path):
    # the run's second figures' worker: forked from the first after its first job (no second
    # import of matplotlib beside SUMO's stepping, its caches warm); it draws from draw_on_all
    # on (after the passes). Every job is drawn, its result in the order submitted.
    with FigureProcess(tmp_path, workers=2) as figures:
        assert figures.workers == 2
        figures.submit(os.getpid)  # (Figure 1 and what the passes hand over)
        for _ in range(3):
            figures.submit(os.getppid)
        time.sleep(1.0)
        figures.draw_on_all()
        for _ in range(40):
            figures.submit(time.sleep, 0.02)
            figures.submit(os.getppid)
        drawn = figures.result()
    assert len(drawn) == 84
    first_worker, parents = drawn[0], drawn[1:4] + drawn[5::2]
    assert parents[:3] == [os.getpid()] * 3  # before draw_on_all: only the first worker
    assert set(parents[3:]) == {os.getpid(), first_worker}  # after it, both; the second
    assert not list(tmp_path.glob("figures_result_*"))  # forked by the first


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
