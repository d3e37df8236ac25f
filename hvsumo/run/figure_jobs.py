"""A run's figure jobs, each handed to the figures' processes as soon as what it draws is known.

:class:`RunFigures` submits a run's jobs to its :class:`~hvsumo.run.figure_process.FigureProcess`
and, at the end, moves what was drawn into ``sumo/`` (the paper's figures, kept there until the
run is whole) beside the rest. Figure 1 needs nothing of the run and is drawn while SUMO steps.
On a network that is not one road, :class:`RouteFigureFeed` submits Figures 2-3 of each truck
type's first vehicle (along its own route) during the passes, as soon as that vehicle has left
the network: the controller's log says when (a driven truck is in it every step from its
departure to its arrival, also while it teleports or stands at a stop). The receivers' figures
and the maps need the whole run and are submitted after the passes.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from hvsumo.run.figure_process import FigureProcess
from hvsumo.run.figures import draw_figure_1, write_route_figures
from hvsumo.scenario import Scenario

if TYPE_CHECKING:  # (pandas: imported while SUMO steps, not before it starts)
    import numpy as np

    from hvsumo.run.routes import RouteReferences


class RunFigures:
    """The figure jobs of one run in *process*: Figure 1 at once, the others by :meth:`draw`;
    *sumo_dir* is the run's ``sumo/``, *out* its output folder.

    Attributes
    ----------
    routes : RouteFigureFeed or None
        On a network that is not one road (*corridor* False), the route figures' feed.
    """

    def __init__(self, process: FigureProcess, sumo_dir: Path, out: Path, scenario: Scenario,
                 metadata: dict[str, str], corridor: bool = True):
        self.process, self.sumo_dir, self.out = process, sumo_dir, out
        self._into_sumo_dir: list[bool] = []
        self.draw(True, draw_figure_1, sumo_dir, scenario, metadata)
        self.routes = None if corridor else RouteFigureFeed(scenario, metadata, self)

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


class RouteFigureFeed:
    """Figures 2-3 of each truck type's first vehicle along its own route
    (:func:`~hvsumo.run.figures.write_route_figures`; the vehicles of a
    :class:`~hvsumo.run.routes.RouteReferences`), submitted to *figures* once that vehicle
    has left the network and the types seen before it are decided (the first type drawn gets
    the plain names, :func:`~hvsumo.run.figures.route_figure_names`); a type whose first
    vehicle crossed fewer than two point sources gets none."""

    def __init__(self, scenario: Scenario, metadata: dict[str, str], figures: RunFigures):
        self.scenario, self.metadata, self.figures = scenario, metadata, figures
        self._decided: set[str] = set()
        self._drawn = 0

    def update(self, references: RouteReferences, records: np.ndarray, slot_ids: list[str],
               last_step: int) -> None:
        """After the passes have read every step up to *last_step*: the controller's log
        *records* of those steps (:mod:`hvsumo.sumo.control_log`) and its trucks' ids by slot
        tell which first vehicles are still in the network (a record at *last_step*)."""
        present = {slot_ids[s] for s in records["slot"][records["step"] == last_step]}
        self._submit(references, lambda vid: vid not in present)

    def finish(self, references: RouteReferences) -> None:
        """After the passes: the types not yet decided."""
        self._submit(references, lambda vid: True)

    def _submit(self, references: RouteReferences, gone) -> None:
        for type_id, vid in references.reference.items():  # in the order they appeared
            if type_id in self._decided:
                continue
            if not gone(vid):
                return  # the types after it wait: the first drawn gets the plain names
            self._decided.add(type_id)
            trace = references.trace(type_id)
            crossed = None if trace is None else references.crossed(type_id, trace)
            if crossed is None or len(crossed) < 2:
                continue
            self.figures.draw(True, write_route_figures, self.figures.sumo_dir, self.scenario,
                              type_id, trace, crossed, self.metadata, self._drawn == 0)
            self._drawn += 1
