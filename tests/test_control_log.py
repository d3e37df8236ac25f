"""The controller's log (hvsumo.sumo.control_log): records in, the same records out, by step."""

import numpy as np

from hvsumo.sumo.control_log import (
    CONTROL_LOG_RECORD,
    READ_RECORDS,
    ControlLogReader,
    ControlLogWriter,
    ids_path,
)


def _records(steps, slots, seed=0):
    rng = np.random.default_rng(seed)
    r = np.empty(len(steps), CONTROL_LOG_RECORD)
    r["step"], r["slot"] = steps, slots
    r["full_throttle"] = rng.random(len(steps)) < 0.5
    r["stalled"] = rng.random(len(steps)) < 0.1
    r["engine_brake_kw"] = rng.uniform(0, 300, len(steps))
    r["service_brake_kw"] = rng.uniform(0, 100, len(steps))
    return r


def test_records_come_back_whole_in_step_order(tmp_path):
    # three appends (trucks 0-1, then 2 joining), read back up to each chunk's last step: every
    # record once, none of a later step, the ids by slot
    path = tmp_path / "control.log"
    batches = [_records([0, 0, 1, 1], [0, 1, 0, 1], 1),
               _records([2, 2, 2, 3], [0, 1, 2, 2], 2),
               _records([5, 5], [1, 2], 3)]
    with ControlLogWriter(path) as log:
        log.append(batches[0], ["semi.0", "bdouble.0"])
        log.append(batches[1], ["rigid.0"])
        log.append(batches[2])
    assert log.rows_written == 10
    reader = ControlLogReader(path)
    assert reader.ids == ["semi.0", "bdouble.0", "rigid.0"]
    parts = [reader.until(last) for last in (1, 2, 4, 9)]
    assert [p["step"].tolist() for p in parts] == [[0, 0, 1, 1], [2, 2, 2], [3], [5, 5]]
    np.testing.assert_array_equal(np.concatenate(parts), np.concatenate(batches))


def test_a_log_cut_mid_record_reads_back_its_whole_records(tmp_path):
    # a stepping process killed during a write: the partial last record is dropped
    path = tmp_path / "control.log"
    steps = READ_RECORDS // 2  # more records than one read: the cut is in the second block
    records = _records(np.repeat(np.arange(steps), 3), np.tile([0, 1, 2], steps))
    with ControlLogWriter(path) as log:
        log.append(records, ["a", "b", "c"])
    data = path.read_bytes()
    path.write_bytes(data[:-CONTROL_LOG_RECORD.itemsize // 2])
    back = ControlLogReader(path).until(10**9)
    np.testing.assert_array_equal(back, records[:-1])


def test_no_log_reads_as_empty(tmp_path):
    # SUMO drove the trucks: no log file, no ids
    reader = ControlLogReader(tmp_path / "control.log")
    assert reader.ids == [] and len(reader.until(100)) == 0
    assert ids_path(tmp_path / "control.log").name == "control.log.ids"


def test_one_truck_s_records_up_to_a_step_read_block_by_block(tmp_path):
    """What the figures drawn while SUMO steps need of the log (hvsumo.run.early_references):
    one truck's records up to its last step, from a log SUMO's stepping still appends to (more
    than one block of READ_RECORDS records), and none for a truck not in the log."""
    path = tmp_path / "control.log"
    steps = np.repeat(np.arange(READ_RECORDS), 2)  # two trucks a step: two blocks and more
    records = _records(steps, np.tile([0, 1], READ_RECORDS))
    with ControlLogWriter(path) as log:
        log.append(records, ["semi.0", "rigid.0"])
    last = READ_RECORDS - 10  # beyond the first block
    mine = ControlLogReader(path).records_of("rigid.0", last)
    expected = records[(records["slot"] == 1) & (records["step"] <= last)]
    np.testing.assert_array_equal(mine, expected)
    assert len(ControlLogReader(path).records_of("car.0", last)) == 0
