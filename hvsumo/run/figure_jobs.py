"""A run's figure jobs, each handed to the figures' processes as soon as what it draws is known.

:class:`RunFigures` submits a run's jobs to its :class:`~hvsumo.run.figure_process.FigureProcess`
and, at the end, moves what was drawn into ``sumo/`` (the paper's figures, kept there until the
run is whole) beside the rest. Figure 1 needs nothing of the run and is drawn while SUMO steps.
:class:`ReferenceFigureFeed` submits Figures 2-3 of the reference trucks during the passes, as
soon as the trucks they show have left the network: the controller's log says when (a driven
truck is in it every step from its departure to its arrival, also while it teleports or stands
at a stop). The receivers' figures and the maps need the whole run and are submitted after the
passes.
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
    from hvsumo.run.sinks import ReferenceSink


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
        self._into_sumo_dir: list[bool] = []
        self.draw(True, draw_figure_1, sumo_dir, scenario, metadata)
        self.references = ReferenceFigureFeed(scenario, metadata, self, profile)

    def draw(self, into_sumo_dir: bool, job, *args) -> None:
        """Submit ``job(*args)`` (a function of :mod:`hvsumo.run.figures`, returning the names
        of the files it drew); *into_sumo_dir*: it draws into ``sumo/``."""
        self.process.submit(job, *args)
        self._into_sumo_dir.append(into_sumo_dir)

    def collect(self) -> list[str]:
        """Wait for every job, move what was drawn into ``sumo/`` beside the rest and return
        the names of all the figures, in the order submitted."""
        names = []
        for into_sumo_dir, drawn in zip(self._into_sumo_dir, self.process.result(), strict=True):
            for name in drawn if into_sumo_dir else ():
                os.replace(self.sumo_dir / name, self.out / name)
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
        self._decided: set[str] = set()
        self._drawn = 0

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
        for type_id, vid in routes.reference.items():  # in the order they appeared
            if type_id in self._decided:
                continue
            if gone is not None and not gone(vid):
                return  # the types after it wait: the first drawn gets the plain names
            self._decided.add(type_id)
            trace = routes.trace(type_id)
            crossed = None if trace is None else routes.crossed(type_id, trace)
            if crossed is None or len(crossed) < 2:
                continue
            self.figures.draw(True, write_route_figures, self.figures.sumo_dir, self.scenario,
                              type_id, trace, crossed, self.metadata, self._drawn == 0)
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
