"""A run's figure jobs, each handed to the figures' processes as soon as what it draws is known.

:class:`RunFigures` submits a run's jobs to its :class:`~hvsumo.run.figure_process.FigureProcess`
and, at the end, moves what was drawn into ``sumo/`` (the paper's figures, kept there until the
run is whole) beside the rest. Figure 1 needs nothing of the run and is drawn while SUMO steps.
:class:`ReferenceFigureFeed` submits Figures 2-3 of the reference trucks during the passes, as
soon as the trucks they show have left the network: the controller's log says when (a driven
truck is in it every step from its departure to its arrival, also while it teleports or stands
at a stop). On a network that is not one road they are mostly drawn earlier, while SUMO steps,
from SUMO's stepping process's record of each (:mod:`hvsumo.sumo.reference_record`), and the
passes confirm them. The receivers' figures and the maps need the whole run and are submitted
after the passes.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from hvsumo.run.figure_process import FigureProcess
from hvsumo.run.figures import draw_figure_1, write_paper_figures, write_route_figures
from hvsumo.scenario import Scenario

if TYPE_CHECKING:  # (pandas: imported while SUMO steps, not before it starts)
    import numpy as np

    from hvsumo.profile import GradeProfile
    from hvsumo.run.routes import RouteReferences
    from hvsumo.run.sinks import ReferenceSink


#: Where the reference trucks' figures drawn while SUMO steps wait for the passes' word, in
#: ``sumo/``.
EARLY_DIR = "early"


class RunFigures:
    """The figure jobs of one run in *process*: Figure 1 at once, the others by :meth:`draw`;
    *sumo_dir* is the run's ``sumo/``, *out* its output folder.

    Attributes
    ----------
    references : ReferenceFigureFeed
        The reference trucks' figures (Figures 2-3), fed during the passes.
    """

    def __init__(self, process: FigureProcess, sumo_dir: Path, out: Path, scenario: Scenario,
                 metadata: dict[str, str], profile: GradeProfile | None = None):
        self.process, self.sumo_dir, self.out = process, sumo_dir, out
        self.early_dir = sumo_dir / EARLY_DIR
        self._drawn_in: list[Path | None] = []  # per job: the folder it draws into, or None
        self._discarded: set[int] = set()
        self.draw(True, draw_figure_1, sumo_dir, scenario, metadata)
        self.references = ReferenceFigureFeed(scenario, metadata, self, profile)

    def draw(self, into_sumo_dir: bool, job, *args) -> int:
        """Submit ``job(*args)`` (a function of :mod:`hvsumo.run.figures`, returning the names
        of the files it drew); *into_sumo_dir*: it draws into ``sumo/``. Returns its index."""
        return self._submit(self.sumo_dir if into_sumo_dir else None, job, args)

    def draw_early(self, job, *args) -> int:
        """:meth:`draw` for a job that draws into ``sumo/early/`` (its first argument) what may
        still be :meth:`discard`-ed: the reference trucks' figures drawn while SUMO steps."""
        self.early_dir.mkdir(parents=True, exist_ok=True)
        return self._submit(self.early_dir, job, args)

    def _submit(self, directory: Path | None, job, args: tuple) -> int:
        self.process.submit(job, *args)
        self._drawn_in.append(directory)
        return len(self._drawn_in) - 1

    def discard(self, index: int) -> None:
        """What job *index* (of :meth:`draw_early`) draws is not the run's: left in
        ``sumo/early/``, which the run removes."""
        self._discarded.add(index)

    def collect(self) -> list[str]:
        """Wait for every job, move what was drawn into ``sumo/`` (or ``sumo/early/``) beside
        the rest and return the names of all the figures, in the order submitted (without the
        discarded jobs')."""
        names = []
        for k, (directory, drawn) in enumerate(zip(self._drawn_in, self.process.result(),
                                                   strict=True)):
            if k in self._discarded:
                continue
            for name in drawn if directory is not None else ():
                os.replace(directory / name, self.out / name)
            names.extend(drawn)
        return names


class ReferenceFigureFeed:
    """The paper's Figures 2-3 of the reference trucks (:class:`~hvsumo.run.sinks.ReferenceSink`),
    submitted to *figures* as soon as the vehicles they show have left the network.

    On a corridor (*profile*: its grade profile) one job, :func:`~hvsumo.run.figures.
    write_paper_figures`, once the first truck of every type has been seen and has left. On a
    network that is not one road (*profile* None) a job per truck type,
    :func:`~hvsumo.run.figures.write_route_figures` (its first vehicle along its own route),
    once that vehicle has left and the types seen before it are decided (the first type drawn
    gets the plain names, :func:`~hvsumo.run.figures.route_figure_names`); a type whose first
    vehicle crossed fewer than two point sources gets none. What is not decided during the
    passes is at their end (:meth:`finish`)."""

    def __init__(self, scenario: Scenario, metadata: dict[str, str], figures: RunFigures,
                 profile: GradeProfile | None = None):
        self.scenario, self.metadata, self.figures = scenario, metadata, figures
        self.profile = profile
        self._decided: dict[str, str] = {}  # truck type → its first vehicle, in order
        self._drawn = 0
        self._early: dict[str, str] = {}    # of them, those decided while SUMO stepped
        self._early_jobs: list[int] = []

    def early(self, routes: RouteReferences) -> None:
        """While SUMO steps: the reference truck of the next type in order, from its record
        (:mod:`hvsumo.sumo.reference_record`, decoded as the passes decode the FCD), drawn
        into ``sumo/early/``. The passes confirm it (the same vehicle of the same type, in
        the same order), or its figures are discarded and drawn from the passes."""
        self._routes(routes, None, early=True)

    def update(self, references: ReferenceSink, records: np.ndarray, slot_ids: list[str],
               last_step: int) -> None:
        """After the passes have read every step up to *last_step*: the controller's log
        *records* of those steps (:mod:`hvsumo.sumo.control_log`) and its trucks' ids by slot
        tell which reference vehicles are still in the network (a record at *last_step*)."""
        present = {slot_ids[s] for s in records["slot"][records["step"] == last_step]}
        self._submit(references, lambda vid: vid not in present)

    def finish(self, references: ReferenceSink) -> None:
        """After the passes: what is not decided yet."""
        self._submit(references, None)

    def _submit(self, references: ReferenceSink, gone) -> None:
        if references.corridor:
            self._paper_figures(references, gone)
            return
        routes = references.along_routes
        seen, early = list(routes.reference.items()), list(self._early.items())
        common = min(len(seen), len(early))
        if seen[:common] != early[:common]:  # not what SUMO's stepping recorded: drawn anew
            for index in self._early_jobs:
                self.figures.discard(index)
            self._decided, self._drawn, self._early, self._early_jobs = {}, 0, {}, []
        self._routes(routes, gone)

    def _routes(self, routes: RouteReferences, gone, early: bool = False) -> None:
        for type_id, vid in routes.reference.items():  # in the order they appeared
            if type_id in self._decided:
                continue
            if gone is not None and not gone(vid):
                return  # the types after it wait: the first drawn gets the plain names
            self._decided[type_id] = vid
            if early:
                self._early[type_id] = vid
            trace = routes.trace(type_id)
            crossed = None if trace is None else routes.crossed(type_id, trace)
            if crossed is None or len(crossed) < 2:
                continue
            rest = (self.scenario, type_id, trace, crossed, self.metadata, self._drawn == 0)
            if early:
                self._early_jobs.append(self.figures.draw_early(
                    write_route_figures, self.figures.early_dir, *rest))
            else:
                self.figures.draw(True, write_route_figures, self.figures.sumo_dir, *rest)
            self._drawn += 1

    def _paper_figures(self, references: ReferenceSink, gone) -> None:
        if self._drawn:
            return
        if gone is not None and (len(references.reference) < references.n_trucks or not all(
                gone(vid) for vid in references.reference.values())):
            return
        trucks = references.trucks()
        self.figures.draw(True, write_paper_figures, self.figures.sumo_dir, self.scenario,
                          self.profile if trucks else None, trucks, self.metadata)
        self._drawn = 1
