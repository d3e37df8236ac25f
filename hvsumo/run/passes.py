"""A run's passes over SUMO's FCD and the controller's log: stages, then sinks.

A run's per-vehicle work happens here, after SUMO has stepped, as numpy over chunks of whole
steps (:func:`hvsumo.sumo.fcd.read_fcd`), never per step in Python. Per chunk, :class:`RunPasses`
calls

1. the decode stage (:class:`~hvsumo.run.vehicle_steps.FcdDecoder`): FCD and log → the record of
   vehicle-steps (:class:`~hvsumo.run.vehicle_steps.VehicleSteps`);
2. the emission stage (:class:`~hvsumo.run.stages.EmissionStage`): the scenario's emission model
   (:mod:`hvsumo.emission`) adds the levels, bands and, with receivers, octave powers;
3. the crossing stage (:class:`~hvsumo.run.stages.CrossingStage`): the point sources crossed;
4. every sink (:mod:`hvsumo.run.sinks`) with the record: trace, point-source stream, map,
   per-vehicle statistics, reference trucks, receivers (in a run, in a thread of their own, a
   chunk behind the stages).

Memory holds two chunks (one in the stages, one in the sinks), one sample per vehicle in the
network and per-vehicle and per-source sums, so it does not grow with the simulated duration.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np
import pyarrow as pa

from hvsumo.run.stages import CrossingStage, EmissionStage
from hvsumo.run.vehicle_steps import FcdDecoder, VehicleSteps


class RunPasses:
    """The passes of one run: *decoder*, *emission* and *crossings* stages, then *sinks*, each
    with one method ``add(steps)`` (the module notes).

    With *pipelined*, the sinks take each chunk's record in a thread of their own while the
    stages work on the next chunk (numpy releases the interpreter in its loops, so the two
    share the cores); the sinks still see the chunks one at a time, in order. A context
    manager: its exit (also :meth:`wait`) waits for the sinks' last chunk and raises what they
    raised.
    """

    def __init__(self, decoder: FcdDecoder, emission: EmissionStage, crossings: CrossingStage,
                 sinks: Sequence, pipelined: bool = False):
        self.decoder, self.emission, self.crossings = decoder, emission, crossings
        self.sinks = tuple(sinks)
        self._thread = ThreadPoolExecutor(1, "hvsumo sinks") if pipelined else None
        self._pending: Future | None = None

    def add(self, chunk: pa.Table, control: np.ndarray | None = None,
            control_ids: list[str] = (), then: Callable[[], None] | None = None
            ) -> VehicleSteps:
        """One chunk of whole steps of the FCD and the controller's log records of those steps
        (:class:`~hvsumo.sumo.control_log.ControlLogReader`) with the trucks' ids by slot; *then*
        is called once the sinks have taken it. Returns the chunk's record after the stages."""
        steps = self.crossings(self.emission(self.decoder.decode(chunk, control, control_ids)))
        if self._thread is None:
            self._feed(steps, then)
            return steps
        self.wait()  # the sinks' chunk before (and its error)
        self._pending = self._thread.submit(self._feed, steps, then)
        return steps

    def _feed(self, steps: VehicleSteps, then: Callable[[], None] | None) -> None:
        for sink in self.sinks:
            sink.add(steps)
        if then is not None:
            then()

    def wait(self) -> None:
        """Wait until the sinks have taken every chunk added; raise what they raised."""
        pending, self._pending = self._pending, None
        if pending is not None:
            pending.result()

    def __enter__(self) -> RunPasses:
        return self

    def __exit__(self, *exc) -> None:
        try:
            self.wait()
        finally:
            if self._thread is not None:
                self._thread.shutdown()
