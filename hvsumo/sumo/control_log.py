"""The controller's log: what the plugin trucks did each step that SUMO's FCD does not say.

One fixed-size record per plugin truck and step (:data:`CONTROL_LOG_RECORD`), appended in step
order by SUMO's stepping process (:class:`~hvsumo.sumo.control.TruckController`) and read back
by the passes (:mod:`hvsumo.run.passes`) chunk by chunk. Trucks are numbered by *slot* in the
order the controller first took them; a text file beside the records, ``<log>.ids``, holds
their SUMO ids, slot k on line k, and is written before any record that names the slot.

The format is raw numpy records rather than Parquet or Arrow: it is a file between two
processes of one run, removed when the run ends; records are whole after every append, so the
file reads back whatever point the stepping stopped at (even after a kill); and writing it needs
no pyarrow, whose first array constructor imports pandas (about 0.3 s in the stepping process,
which is the run's critical path).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np

#: One record of the log (packed, little-endian): SUMO's step index, the truck's slot,
#: whether it was at full throttle and whether it stalled, and its engine-brake and
#: service-brake powers [kW].
CONTROL_LOG_RECORD = np.dtype([("step", "<i4"), ("slot", "<i4"), ("full_throttle", "?"),
                               ("stalled", "?"), ("engine_brake_kw", "<f8"),
                               ("service_brake_kw", "<f8")])
#: Records read at a time by :class:`ControlLogReader`.
READ_RECORDS = 65_536


def ids_path(path: str | Path) -> Path:
    """The file of the trucks' ids beside the log at *path*."""
    path = Path(path)
    return path.with_name(path.name + ".ids")


class ControlLogWriter:
    """Appends records to the log at *path* (made, or replaced) and the trucks' ids beside it.

    A context manager; every :meth:`append` reaches the files whole (no buffer of ours).
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._ids = open(ids_path(self.path), "w", encoding="utf-8")
        self._records = open(self.path, "wb", buffering=0)
        self.rows_written = 0

    def append(self, records: np.ndarray, new_ids: list[str] = ()) -> None:
        """Write *records* (dtype :data:`CONTROL_LOG_RECORD`, step order), after the ids of
        the slots they introduce (*new_ids*, the next slots in order)."""
        if new_ids:
            self._ids.write("".join(f"{vid}\n" for vid in new_ids))
            self._ids.flush()
        data = memoryview(np.ascontiguousarray(records, CONTROL_LOG_RECORD)).cast("B")
        while data:
            data = data[self._records.write(data):]
        self.rows_written += len(records)

    def close(self) -> None:
        self._ids.close()
        self._records.close()

    def __enter__(self) -> ControlLogWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class ControlLogReader:
    """The log at *path*, read in step order as the FCD chunks ask for it (a log that does not
    exist reads as empty: SUMO drove the trucks).

    Attributes
    ----------
    ids : list of str
        The trucks' SUMO ids by slot.
    """

    def __init__(self, path: str | Path):
        path = Path(path)
        self.ids: list[str] = []
        self._blocks: Iterator[np.ndarray] = iter(())
        if path.exists():
            self.ids = ids_path(path).read_text(encoding="utf-8").splitlines()
            self._blocks = self._read(path)
        self._held = np.empty(0, CONTROL_LOG_RECORD)

    @staticmethod
    def _read(path: Path) -> Iterator[np.ndarray]:
        with open(path, "rb") as f:
            while True:
                data = f.read(READ_RECORDS * CONTROL_LOG_RECORD.itemsize)
                whole = len(data) // CONTROL_LOG_RECORD.itemsize  # (a kill mid-write)
                if not whole:
                    return
                yield np.frombuffer(data, CONTROL_LOG_RECORD, whole)

    def records_of(self, vehicle_id: str, last_step: int) -> np.ndarray:
        """The records of one truck up to *last_step*, read block by block from the start of
        the log (a reader not read before; memory: one block and its records, however long the
        log); none for a truck not in it."""
        if vehicle_id not in self.ids:
            return np.empty(0, CONTROL_LOG_RECORD)
        slot = self.ids.index(vehicle_id)
        parts = [np.empty(0, CONTROL_LOG_RECORD)]
        for block in self._blocks:
            parts.append(block[(block["slot"] == slot) & (block["step"] <= last_step)])
            if block["step"][-1] > last_step:
                break
        return np.concatenate(parts)

    def until(self, last_step: int) -> np.ndarray:
        """The records of every step ≤ *last_step* not yet returned."""
        parts = [self._held]
        while not len(parts[-1]) or parts[-1]["step"][-1] <= last_step:
            block = next(self._blocks, None)
            if block is None:
                break
            parts.append(block)
        records = np.concatenate(parts)
        split = int(np.searchsorted(records["step"], last_step, side="right"))
        self._held = records[split:]
        return records[:split]
