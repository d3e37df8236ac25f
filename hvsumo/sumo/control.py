"""The per-step controller: binds the dynamics model to a running SUMO, for the plugin trucks only.

Every step :meth:`TruckController.step` reads the speed and chord slope of each plugin truck in
the network (and of nothing else: cars and SUMO-driven trucks are never read from Python step by
step), commands its next speed from the full-throttle equation of motion (on a downgrade, at
most the descent speed, braking as needed), and records per truck the facts SUMO cannot know:
whether the truck was at full throttle, whether it stalled, and its braking powers.
Everything else about every vehicle (position, speed, slope, acceleration, lane) SUMO writes
itself, into its native Parquet FCD output; :mod:`hvsumo.run.passes` joins the two afterwards.

SUMO facts this relies on (shared reference, checked by experiment, SUMO 1.28):
speedMode stays 31 so the safe-speed (car-following) constraint keeps a truck behind a slower
leader; the vehicle's own accel is raised once so the commanded speed is not capped by the vType
accel; ``setSpeed`` holds until changed and the actual speed is read back every step;
``vehicle.getSlope`` [deg] is the chord from back to front over the vehicle's length.
libsumo's ``simulation.getTime()`` after a step is one step after the FCD ``timestep_time`` of
the state it shows, so the controller records SUMO's step index ``round(getTime / Δt) − 1``.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from hvsumo.braking import SERVICE_DECELERATION, DriveCoefficients
from hvsumo.dynamics import STALL_SPEED, TruckSpec, crawl_speed, stack_trucks
from hvsumo.sumo.control_kernel import control_step, truck_columns
from hvsumo.sumo.control_log import CONTROL_LOG_RECORD, ControlLogWriter
from hvsumo.sumo.reference_record import ReferenceRecorder

#: Acceleration given to controlled trucks in SUMO so their vType never caps a command [m/s²].
UNCAPPED_ACCEL = 10.0
#: A truck whose speed fell this far below its command was held back by car-following [m/s]:
#: SUMO applies a command exactly on a free road (to 1e-9 m/s), so any cut counts.
HELD_BACK_TOLERANCE = 1e-6

#: Grades of the desired-speed table [-] (linear interpolation between them, clipped outside):
#: 0.05 % steps over ±30 %, the range of a grade profile.
DESIRED_GRADE_STEP = 0.0005
DESIRED_GRADES = np.arange(-0.30, 0.30 + DESIRED_GRADE_STEP / 2, DESIRED_GRADE_STEP)
#: A truck's desired speed (its SUMO maxSpeed) is told again when it moved by more [m/s]: the
#: lane-change model needs the gain over a slower leader, not the last 0.1 km/h.
DESIRED_SPEED_STEP = 0.1
#: Log rows gathered before they go to the log file (one append per batch, not per step).
LOG_BATCH_ROWS = 10_000
#: What a driven vehicle of a user's vType gets at its departure, besides the uncapped accel
#: every driven truck gets (hvsumo's own truck vTypes carry these in their vType): speed factor
#: 1 (as speedDev 0, speedFactor 1: the lane limit is its limit) and imperfection (sigma) 0.
ADOPTED_SETTINGS = {"setSpeedFactor": 1.0, "setImperfection": 0.0}


class TruckController:
    """Drives the plugin trucks of a running SUMO and logs their full-throttle and stall flags.

    Parameters
    ----------
    sim : module
        ``libsumo`` (or ``traci`` for the GUI), already started.
    trucks : dict
        vType id → TruckSpec of the plugin heavy-vehicle types.
    step_s : float
        SUMO step length [s].
    ballistic : bool
        Whether SUMO uses the ballistic position update.
    log : ControlLogWriter or None
        Receives one record per truck and step (:mod:`hvsumo.sumo.control_log`), in batches of
        :data:`LOG_BATCH_ROWS`; call :meth:`flush_log` after the last step.
    descent_speed : float
        Heavy vehicles' speed on a downgrade [m/s]: there a truck holds at most this (and its
        limiter), braking with its engine brake and its service brakes as
        :func:`~hvsumo.braking.drive_step` finds; uphill and on the flat it drives at full
        throttle up to its limiter, as :func:`~hvsumo.dynamics.full_throttle_step`.
    adopted : collection of str
        The driven vTypes of the user's own files, which hvsumo did not write: each of their
        vehicles gets at its departure what hvsumo's own truck vTypes carry
        (:data:`ADOPTED_SETTINGS`); everything else of the vType stays as the user wrote it.
    recorder : ReferenceRecorder, optional
        Records the first truck of each type (:mod:`hvsumo.sumo.reference_record`), each
        written once it has arrived and this log holds its last step.

    Notes
    -----
    A truck enters the controller when SUMO reports it departed and leaves when SUMO reports
    it arrived; per step the Python cost is three libsumo calls per plugin truck (getSpeed,
    getSlope and, where its command changed, setSpeed) and one call of the compiled
    :func:`~hvsumo.sumo.control_kernel.control_step` over the trucks; with a *recorder*, six
    more per recorded truck (one per truck type, while it is in the network).
    """

    def __init__(self, sim, trucks: dict[str, TruckSpec], step_s: float,
                 ballistic: bool = False, log: ControlLogWriter | None = None,
                 descent_speed: float = np.inf, adopted=frozenset(),
                 recorder: ReferenceRecorder | None = None):
        self.sim, self.step_s, self.ballistic, self.log = sim, step_s, ballistic, log
        self.recorder = recorder
        self.descent_speed = descent_speed
        self._adopted = frozenset(adopted)
        self._type_index = {type_id: i for i, type_id in enumerate(trucks)}
        self._type_names = list(trucks)
        specs = list(trucks.values())
        self._coefficients = DriveCoefficients.of(stack_trucks(specs)) if specs else None
        self._max_speed = np.array([s.max_speed for s in specs])
        # crawl speed capped at the limiter, per truck type and grade of DESIRED_GRADES, read
        # flat; each type's row ends with its last value once more (the upper neighbour of the
        # last grade, so that no index is clipped)
        table = np.array([np.minimum(crawl_speed(s, DESIRED_GRADES), s.max_speed)
                          for s in specs]).reshape(len(specs), len(DESIRED_GRADES))
        self._crawl_table = np.concatenate([table, table[:, -1:]], axis=1).ravel()
        self.ids: list[str] = []
        self._index = np.zeros(0, np.intp)        # truck type of each controlled vehicle
        self._slot = np.zeros(0, np.int32)        # its place in self._log_ids
        self._log_ids: list[str] = []             # every truck controlled so far
        self._ids_logged = 0                      # of them, in the log's ids already
        self._command = np.zeros(0)               # last commanded speed [m/s]
        self._desired = np.zeros(0)               # last desired speed told to SUMO [m/s]
        self._taken = None                        # the trucks' constants (truck_columns)
        self._pending: list[tuple] = []           # log rows not yet handed to the writer
        self._pending_rows = 0

    def _update_membership(self) -> tuple[list[tuple[str, str]], tuple]:
        """Take SUMO's departed trucks of the plugin types, drop its arrived ones; returns the
        departed (vehicle id, truck type) pairs and every arrived vehicle."""
        sim = self.sim
        arrived = sim.simulation.getArrivedIDList()
        new_ids, new_index = [], []
        if arrived and self.ids and not set(arrived).isdisjoint(self.ids):  # (mostly cars)
            gone = set(arrived)
            keep = np.fromiter((vid not in gone for vid in self.ids), bool, len(self.ids))
            if not keep.all():
                self.ids = [vid for vid, k in zip(self.ids, keep, strict=True) if k]
                self._index, self._command = self._index[keep], self._command[keep]
                self._slot = self._slot[keep]
                self._desired = self._desired[keep]
                self._taken = None
        for vid in sim.simulation.getDepartedIDList():
            type_id = sim.vehicle.getTypeID(vid)
            index = self._type_index.get(type_id, -1)
            if index >= 0:
                sim.vehicle.setAccel(vid, UNCAPPED_ACCEL)
                if type_id in self._adopted:
                    for setter, value in ADOPTED_SETTINGS.items():
                        getattr(sim.vehicle, setter)(vid, value)
                new_ids.append(vid)
                new_index.append(index)
        if new_ids:
            self.ids.extend(new_ids)
            self._slot = np.concatenate([self._slot, np.arange(
                len(self._log_ids), len(self._log_ids) + len(new_ids))]).astype(np.int32)
            self._log_ids.extend(new_ids)
            self._index = np.concatenate([self._index, new_index]).astype(np.intp)
            self._command = np.concatenate([self._command, np.full(len(new_ids), np.inf)])
            self._desired = np.concatenate([self._desired, np.full(len(new_ids), -np.inf)])
            self._taken = None
        return [(vid, self._type_names[i]) for vid, i in zip(new_ids, new_index, strict=True)], \
            arrived

    def _record(self, departed: list[tuple[str, str]], arrived: tuple) -> None:
        """The recorder's step: the trucks it records that arrived written (after their last
        steps' log records), then this step of those still in the network."""
        done = self.recorder.update(departed, arrived)
        if done:
            self.flush_log()  # their last steps' records first
            for vid in done:
                self.recorder.write(vid)
        self.recorder.record()

    def step(self) -> int:
        """After ``simulationStep``: command the plugin trucks' next speeds; return how many."""
        departed, arrived = self._update_membership()
        if self.recorder is not None:
            self._record(departed, arrived)
        ids = self.ids
        n = len(ids)
        if n == 0:
            return 0
        v_api = self.sim.vehicle
        speed = np.fromiter(map(v_api.getSpeed, ids), float, n)
        slope = np.fromiter(map(v_api.getSlope, ids), float, n)
        if self._taken is None:  # the trucks' constants, taken again when they change
            index = self._index
            self._taken = truck_columns(self._coefficients.take(index), self._max_speed[index],
                                        index * (len(DESIRED_GRADES) + 1))
        # drive_step on each truck's grade (on a downgrade at most the descent speed, braking
        # as needed; uphill and on the flat full throttle up to the limiter), and its desired
        # speed: SUMO's lane-change model judges the speed gain of another lane against it (its
        # maxSpeed), so it is the speed this truck would settle at on this grade at full
        # throttle (its crawl speed, at least its next command, at most its limiter); told
        # again when it moved by more than DESIRED_SPEED_STEP or the command would pass the
        # value SUMO has (its maxSpeed caps the speed)
        v_next, needs_throttle, held_back, retell, changed, engine_kw, service_kw = control_step(
            speed, slope, self._taken, self._command, self._desired, self.descent_speed,
            self.step_s, self.ballistic, SERVICE_DECELERATION, HELD_BACK_TOLERANCE,
            self._crawl_table, DESIRED_GRADES[0], DESIRED_GRADE_STEP, len(DESIRED_GRADES),
            DESIRED_SPEED_STEP)
        desired = self._desired
        for i in np.flatnonzero(retell).tolist():  # before the command, as a truck's cap
            v_api.setMaxSpeed(ids[i], float(desired[i]))
        # setSpeed where the command changed (SUMO holds a command until it is changed: a
        # truck at its limiter or at the descent speed keeps its own)
        if changed.all():
            deque(map(v_api.setSpeed, ids, v_next.tolist()), maxlen=0)
        else:
            for i in np.flatnonzero(changed).tolist():
                v_api.setSpeed(ids[i], float(v_next[i]))
        self._command = v_next
        if self.log is not None:
            step = round(self.sim.simulation.getTime() / self.step_s) - 1
            # the flags are derived in flush_log, over the batch: fewer numpy calls per step
            self._pending.append((step, self._slot, speed, v_next, needs_throttle, held_back,
                                  engine_kw, service_kw))
            self._pending_rows += n
            if self._pending_rows >= LOG_BATCH_ROWS:
                self.flush_log()
        return n

    def flush_log(self) -> None:
        """Hand the log rows gathered since the last call to the log writer (call at the end)."""
        if not self._pending:
            return
        step, slot, speed, v_next, needs_throttle, held_back, engine_kw, service_kw = zip(
            *self._pending, strict=True)
        counts = [len(s) for s in slot]
        speed, v_next = np.concatenate(speed), np.concatenate(v_next)
        records = np.empty(self._pending_rows, CONTROL_LOG_RECORD)
        records["step"] = np.repeat(step, counts)
        records["slot"] = np.concatenate(slot)
        records["full_throttle"] = np.concatenate(needs_throttle) & ~np.concatenate(held_back)
        # stalled: standing, and the engine cannot pull it away on this grade
        records["stalled"] = (speed < STALL_SPEED) & (v_next <= speed)
        records["engine_brake_kw"] = np.concatenate(engine_kw)
        records["service_brake_kw"] = np.concatenate(service_kw)
        self._pending, self._pending_rows = [], 0
        self.log.append(records, self._log_ids[self._ids_logged:])
        self._ids_logged = len(self._log_ids)

