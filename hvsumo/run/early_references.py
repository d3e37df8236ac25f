"""The reference trucks' figures while SUMO steps, from SUMO's stepping process's records.

On a network that is not one road, SUMO's stepping process records the first driven truck of
each type and writes it once it has left (:mod:`hvsumo.sumo.reference_record`). While SUMO
steps on, :func:`watch_references` reads each record in order, runs it through the run's own
stages as one chunk of FCD (decode with the controller's log, emission, crossings: fresh
stages, the same settings as the passes'), keeps it as the passes' reference sink keeps it
(:class:`~hvsumo.run.routes.RouteReferences`) and hands it to the figure feed
(:meth:`~hvsumo.run.figure_jobs.ReferenceFigureFeed.early`): its Figures 2-3 are drawn by the
figures' processes on the core SUMO leaves idle, not after the passes beside the other figures.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable
from pathlib import Path

from hvsumo.run.figure_jobs import ReferenceFigureFeed
from hvsumo.sumo.control_log import ControlLogReader
from hvsumo.sumo.layout import NetworkLayout
from hvsumo.sumo.reference_record import read_reference, reference_path

#: How often the records are looked for while SUMO steps [s].
POLL_S = 0.05


class EarlyReferences:
    """The records in *directory* (k = 0, 1, … in order), each decoded by fresh *stages*
    (``stages()`` → decoder, emission, crossings as the passes build them) with the
    controller's log at *log_path*, and fed to *feed*."""

    def __init__(self, directory: Path, log_path: Path, layout: NetworkLayout, step_s: float,
                 stages: Callable[[], tuple], feed: ReferenceFigureFeed):
        self.directory, self.log_path, self.layout = directory, log_path, layout
        self.step_s, self.stages, self.feed = step_s, stages, feed
        self.read = 0

    def poll(self) -> None:
        """Feed every record written since the last call (in order: a record waits for the
        ones before it)."""
        from hvsumo.run.routes import RouteReferences

        while (path := reference_path(self.directory, self.read)).exists():
            self.read += 1
            chunk = read_reference(path)
            on_lanes = chunk.column("vehicle_id").drop_null()
            if not len(on_lanes):  # never on a lane: the passes decide its type
                continue
            vid = on_lanes[0].as_py()
            decoder, emission, crossings = self.stages()
            log = ControlLogReader(self.log_path)
            last = round(max(chunk.column("timestep_time").to_pylist()) / self.step_s)
            steps = crossings(emission(decoder.decode(chunk, log.records_of(vid, last),
                                                      log.ids)))
            routes = RouteReferences(self.layout)
            routes.add(steps, crossings.elements)
            self.feed.early(routes)


def watch_references(early: EarlyReferences, stepped: threading.Event) -> None:
    """Poll *early* until *stepped* is set (SUMO's stepping has ended), then once more for
    what the last steps wrote: every record written is fed, however fast SUMO stepped (the
    passes take the trucks still in the network at the end). An error ends the watch with one
    line: the passes draw what it did not."""
    try:
        while not stepped.wait(POLL_S):
            early.poll()
        early.poll()
    except Exception as err:  # the passes draw these figures (and raise a real error again)
        print(f"hvsumo: the reference trucks' figures wait for the passes ({err})",
              file=sys.stderr)
