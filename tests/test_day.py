"""A day of traffic (issue 9): hourly rates, the clock of the day, the bundled 24 h scenario."""

import numpy as np
import pandas as pd
import pytest

from hvsumo.run import run_scenario
from hvsumo.scenario import SCENARIO_DIR, load_scenario

DAY = SCENARIO_DIR / "mount_ousley_day.toml"

HOURLY = """
[scenario]
profile = "flat.csv"
lanes = 1
duration_s = 10800
step_s = 1
seed = 3
start_time = "22:00"
[cars.car]
[[flows]]
vehicle = "car"
vehs_per_hour = [120, 0, 60]
depart_speed_kmh = 100
[[receivers]]
name = "house"
chainage_m = 250
offset_m = 30
"""


def test_the_day_scenario_holds_the_published_figures():
    # the file's documented assumptions: 26,000 northbound a day, 15 % heavy, a peak hour of
    # 3,380 vehicles with over 500 heavy (published: 3,400 and "over 500", Business Illawarra)
    scenario = load_scenario(DAY)
    assert scenario.start_clock_s == 0 and scenario.duration_s == 86400
    rates = np.array([f.vehs_per_hour for f in scenario.flows])  # flows × 24 hours
    assert rates.shape == (6, 24)
    heavy = np.array([f.vehicle in scenario.trucks for f in scenario.flows])
    assert rates.sum() == pytest.approx(26_000, rel=0.01)
    assert rates[heavy].sum() / rates.sum() == pytest.approx(0.15, abs=0.005)
    peak = rates.sum(axis=0).argmax()
    assert peak == 6 and rates[:, peak].sum() == pytest.approx(3400, rel=0.01)
    assert rates[heavy, peak].sum() > 500


@pytest.mark.sumo
def test_hourly_rates_depart_hour_by_hour(tmp_path):
    # vehs_per_hour = [120, 0, 60] (regular headways): 120 cars in the first hour, none in the
    # second, 60 in the third; start_time sets the clock (22:00) and the summary keeps it
    (tmp_path / "flat.csv").write_text("start_m,end_m,grade_pct\n0,500,0\n")
    (tmp_path / "s.toml").write_text(HOURLY)
    scenario = load_scenario(tmp_path / "s.toml")
    assert scenario.start_clock_s == 22 * 3600
    assert [f.vehs_per_hour for f in scenario.flows] == [(120.0, 0.0, 60.0)]
    result = run_scenario(scenario, tmp_path / "out", progress=False,
                          cache_dir=tmp_path / "cache")
    first = pd.read_csv(tmp_path / "out" / "vehicles.csv", comment="#").first_seen_s
    counts = np.bincount((first // 3600).astype(int), minlength=3)
    assert counts.tolist() == [120, 0, 60]
    assert result.summary["start_time"] == "22:00"
    # a receiver beside the road, hour by hour on the clock (receiver_hours.csv): 22:00, 23:00,
    # 00:00 (the run ends when its last car has left, within the last hour); the hours'
    # LAeq(1h), weighted by the steps each holds, average in energy to the run's LAeq; the empty
    # hour is the quietest; a run of 22:00-01:00 covers no whole NSW night or day period
    houses = pd.read_csv(tmp_path / "out" / "receivers.csv", comment="#")
    hours = pd.read_csv(tmp_path / "out" / "receiver_hours.csv", comment="#")
    assert hours.clock.tolist() == ["22:00", "23:00", "00:00"]
    assert hours.steps.tolist()[:2] == [3600, 3600] and 3000 < hours.steps.iloc[2] <= 3600
    mean = 10 * np.log10(np.average(10 ** (hours.LAeq_1h_dBA / 10), weights=hours.steps))
    assert mean == pytest.approx(houses.LAeq_dBA.iloc[0], abs=1e-6)
    assert hours.LAeq_1h_dBA.idxmin() == 1
    assert houses.max_LAeq_1h_dBA.iloc[0] == pytest.approx(hours.LAeq_1h_dBA.max(), abs=1e-9)
    assert np.isnan(houses.LAeq_9h_night_dBA.iloc[0]) and np.isnan(houses.LAeq_15h_day_dBA.iloc[0])
