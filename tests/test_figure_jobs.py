"""When a run's reference-truck figures are submitted (hvsumo.run.figure_jobs): during the
passes, as soon as the trucks they show have left the network (the controller's log says so),
in the order the trucks appeared; the rest after the passes."""

from types import SimpleNamespace

import numpy as np
import pandas as pd

from hvsumo.run.figure_jobs import ReferenceFigureFeed
from hvsumo.run.figures import write_paper_figures, write_route_figures
from hvsumo.sumo.control_log import CONTROL_LOG_RECORD


class Drawn:
    """A RunFigures that records the jobs submitted."""

    sumo_dir = "sumo"

    early_dir = "sumo/early"

    def __init__(self):
        self.jobs, self.discarded = [], []

    def draw(self, into_sumo_dir, job, *args):
        self.jobs.append((job, args))
        return len(self.jobs) - 1

    def draw_early(self, job, *args):
        return self.draw(True, job, *args)

    def discard(self, index):
        self.discarded.append(index)


def records(step, slots):
    """The controller's log records of one step: the trucks (slots) still in the network."""
    r = np.zeros(len(slots), CONTROL_LOG_RECORD)
    r["step"], r["slot"] = step, slots
    return r


class Routes:
    """The first truck of each type along its route: two crossings each (enough to draw)."""

    def __init__(self, reference):
        self.reference = reference

    def trace(self, type_id):
        return pd.DataFrame({"time_s": [0.0, 1.0], "route_m": [0.0, 10.0]})

    def crossed(self, type_id, trace):
        return pd.DataFrame({"time_s": [0.0, 1.0]})


def test_route_figures_are_submitted_as_each_first_truck_leaves_in_the_order_they_appeared():
    drawn = Drawn()
    feed = ReferenceFigureFeed(SimpleNamespace(), {}, drawn)
    sink = SimpleNamespace(corridor=False, along_routes=Routes({"semi": "s0", "rigid": "r0"}))
    ids = ["s0", "r0"]  # slot → vehicle id
    feed.update(sink, records(10, [0, 1]), ids, 10)  # both still in the network
    assert drawn.jobs == []
    feed.update(sink, records(20, [0]), ids, 20)  # the rigid left, the semi (seen first) not
    assert drawn.jobs == []  # the rigid waits: the first type drawn gets the plain names
    feed.update(sink, records(30, []), ids, 30)  # both have left
    assert [(job, args[2], args[-1]) for job, args in drawn.jobs] == [
        (write_route_figures, "semi", True), (write_route_figures, "rigid", False)]
    feed.finish(sink)  # nothing is drawn twice
    assert len(drawn.jobs) == 2


def test_a_truck_still_in_the_network_at_the_end_is_drawn_after_the_passes():
    drawn = Drawn()
    feed = ReferenceFigureFeed(SimpleNamespace(), {}, drawn)
    sink = SimpleNamespace(corridor=False, along_routes=Routes({"semi": "s0"}))
    feed.update(sink, records(10, [0]), ["s0"], 10)
    assert drawn.jobs == []
    feed.finish(sink)
    assert [job for job, _ in drawn.jobs] == [write_route_figures]


def test_the_corridor_s_paper_figures_wait_for_the_first_truck_of_every_type():
    drawn = Drawn()
    profile = object()
    feed = ReferenceFigureFeed(SimpleNamespace(), {}, drawn, profile)
    sink = SimpleNamespace(corridor=True, n_trucks=2, reference={"semi": "s0"},
                           trucks=lambda: {"semi": pd.DataFrame()})
    feed.update(sink, records(10, []), ["s0"], 10)  # the semi has left; no rigid seen yet
    assert drawn.jobs == []
    sink.reference["rigid"] = "r0"
    feed.update(sink, records(20, [1]), ["s0", "r0"], 20)  # the rigid still climbs
    assert drawn.jobs == []
    feed.update(sink, records(30, []), ["s0", "r0"], 30)
    assert [job for job, _ in drawn.jobs] == [write_paper_figures]
    assert drawn.jobs[0][1][2] is profile
    feed.finish(sink)
    assert len(drawn.jobs) == 1


def test_figures_drawn_while_sumo_steps_stand_when_the_passes_find_the_same_trucks():
    """The first truck of a type recorded by SUMO's stepping process is drawn at once (into
    sumo/early/); the passes, finding the same trucks in the same order, draw nothing again."""
    drawn = Drawn()
    feed = ReferenceFigureFeed(SimpleNamespace(), {}, drawn)
    feed.early(Routes({"semi": "s0"}))
    feed.early(Routes({"rigid": "r0"}))
    assert [(args[0], args[2], args[-1]) for _, args in drawn.jobs] == [
        ("sumo/early", "semi", True), ("sumo/early", "rigid", False)]
    sink = SimpleNamespace(corridor=False, along_routes=Routes({"semi": "s0", "rigid": "r0"}))
    feed.update(sink, records(30, []), ["s0", "r0"], 30)
    feed.finish(sink)
    assert len(drawn.jobs) == 2 and drawn.discarded == []


def test_figures_drawn_while_sumo_steps_are_discarded_when_the_passes_find_other_trucks():
    """If the passes' first truck of a type (from SUMO's FCD) is not the one recorded while
    SUMO stepped, or the types appeared in another order, what was drawn early is discarded and
    every route figure is drawn from the passes, the first type with the plain names."""
    drawn = Drawn()
    feed = ReferenceFigureFeed(SimpleNamespace(), {}, drawn)
    feed.early(Routes({"rigid": "r0"}))
    sink = SimpleNamespace(corridor=False, along_routes=Routes({"semi": "s0", "rigid": "r0"}))
    feed.update(sink, records(30, []), ["s0", "r0"], 30)
    assert drawn.discarded == [0]
    assert [(args[0], args[2], args[-1]) for _, args in drawn.jobs[1:]] == [
        ("sumo", "semi", True), ("sumo", "rigid", False)]
