"""The reference trucks as SUMO's stepping process records them (hvsumo.sumo.reference_record):
the first vehicle of each truck type chosen as SUMO's FCD shows it (the step it departed in,
then the smallest id: SUMO writes a step's vehicles in the order of their ids), and a record
read back as a table of SUMO's FCD. The recording itself is held to the passes' FCD by
tests/test_any_network.py, on a real SUMO run."""

import numpy as np

from hvsumo.sumo.fcd import FCD_COLUMNS
from hvsumo.sumo.reference_record import (
    NUMBER_COLUMNS,
    ReferenceRecorder,
    read_reference,
    reference_path,
)


def test_the_first_vehicle_of_each_type_as_the_fcd_shows_it(tmp_path):
    recorder = ReferenceRecorder(None, tmp_path, ["semi", "rigid"], 0.5)
    # one step: two semis depart, the later-inserted one with the smaller id
    assert recorder.update([("semi.9", "semi"), ("semi.10", "semi")], []) == []
    assert recorder.update([("semi.2", "semi"), ("rigid.0", "rigid")], ["car.1"]) == []
    assert {vid: (k, t) for vid, (k, t, _) in recorder._active.items()} == {
        "semi.10": (0, "semi"), "rigid.0": (1, "rigid")}  # "semi.10" < "semi.9", as SUMO's map
    assert recorder.update([], ["rigid.0", "semi.9"]) == ["rigid.0"]


def test_a_record_reads_back_as_fcd_with_a_step_off_the_lanes_as_a_time_only(tmp_path):
    recorder = ReferenceRecorder(None, tmp_path, ["semi"], 0.5)
    recorder.update([("semi.0", "semi")], [])
    _, _, rows = recorder._active["semi.0"]
    rows.append((10.0, 1.0, 2.0, 3.0, 20.0, 5.0, 2.5, 0.1, "ab_0"))
    rows.append((10.5, *[np.nan] * 7, ""))  # teleporting
    rows.append((11.0, 12.0, 2.0, 3.5, 21.0, 15.0, 2.6, 0.2, "bd_1"))
    path = recorder.write("semi.0")
    assert path == reference_path(tmp_path, 0) and not recorder._active
    table = read_reference(path)
    assert table.column_names == list(FCD_COLUMNS)
    assert table.column("timestep_time").to_pylist() == [10.0, 10.5, 11.0]
    assert table.column("vehicle_id").to_pylist() == ["semi.0", None, "semi.0"]
    assert table.column("vehicle_lane").to_pylist() == ["ab_0", None, "bd_1"]
    assert table.column("vehicle_x").to_pylist() == [1.0, None, 12.0]
    assert all(table.column(c).null_count == 1 for c in NUMBER_COLUMNS[1:])
