"""hvsumo compare: the paper's conclusion quantified on its own case (issue 4)."""

import json

import numpy as np
import pytest

from hvsumo.cli import main
from hvsumo.studies.compare import comparison_headline, comparison_table

pytestmark = pytest.mark.sumo


def test_compare_the_paper_case(tmp_path, capsys):
    assert main(["compare", "--out", str(tmp_path), "--no-progress"]) == 0
    assert "speed-limit model" in capsys.readouterr().out
    h = json.loads((tmp_path / "comparison.json").read_text())
    # paper Sec. 4: engine noise exceeds rolling noise beyond ≈ 1200 m of the 5 km climb, while a
    # model at the speed limit (SUMO-driven truck at ≈ 100 km/h) never sees engine dominance
    assert h["engine_dominated_m_sumo"] == 0
    assert 3600 <= h["engine_dominated_m_plugin"] <= 3950
    assert h["engine_dominated_missed_stretches_m"][0][0] == pytest.approx(1170, abs=100)
    # rolling noise at 100 km/h instead of ≈ 22 km/h: 116.4 − 94.6 ≈ 22 dB on the 8 % grade
    assert 20 < h["rolling_overestimate_max_dB"] < 23.5
    assert h["rolling_overestimate_mean_dB"] > 10
    assert h["heavy_mean_speed_kmh_sumo"] > 95 > 50 > h["heavy_mean_speed_kmh_plugin"]
    # issue 10.6, both views: per pass-by the speed-limit model is louder over the route (the
    # paper's Figure 3), but in the energy emitted into the 8 % grade the slow truck, > 3 times
    # as long on each metre (mean pass-by speed 29 km/h over the segment, decelerating from
    # 1400 m to its 22.5 km/h crawl: 4.4 times), is not quieter
    assert h["passby_total_difference_route_dB"] < -2
    (on_8,) = [g for g in h["by_grade"] if g["grade_pct"] == 8.0]
    assert on_8["passby_total_difference_dB"] < -4
    assert on_8["energy_difference_dB"] > 0
    assert on_8["heavy_mean_speed_kmh_sumo"] / on_8["heavy_mean_speed_kmh_plugin"] > 3
    # issue 12: CNOSSOS-EU as it is applied in practice (posted speed + gradient correction)
    # against the paper's model at physics speeds, on the 8 % grade: per pass-by CNOSSOS is far
    # louder (100 km/h against 22-37 km/h), in emitted energy the two come close; CNOSSOS at the
    # physics speeds misses the full-throttle engine and is quieter in both views
    (m8,) = [g for g in h["models_by_grade"] if g["grade_pct"] == 8.0]
    assert m8["cnossos_posted"]["passby_minus_paper_dB"] > 5
    assert abs(m8["cnossos_posted"]["energy_minus_paper_dB"]) < 3
    assert m8["cnossos_physics"]["energy_minus_paper_dB"] < -3
    # the gradient correction adds (v/100)·8/0.8 dB to propulsion on 8 %: louder with it
    assert m8["cnossos_physics"]["passby_dBA"] > m8["cnossos_physics_no_gradient"]["passby_dBA"]
    (flat,) = [g for g in h["models_by_grade"] if g["grade_pct"] == 0.0]
    assert abs(flat["cnossos_posted"]["passby_dBA"] - flat["cnossos_physics"]["passby_dBA"]) < 0.2
    for name in ("comparison.csv", "comparison.png", "models.csv", "models.png",
                 "plugin/summary.json", "sumo/summary.json"):
        assert (tmp_path / name).stat().st_size > 0


def test_headline_of_a_synthetic_table():
    import pandas as pd

    plugin = pd.DataFrame({"source_m": [5.0, 15.0, 25.0], "heavy_passbys": [1, 1, 1],
                           "heavy_passby_rolling_dBA": [110.0, 100.0, 95.0],
                           "heavy_passby_engine_dBA": [105.0, 111.6, 111.6],
                           "mean_passby_LWA_dBA": [111.0, 112.0, 112.0],
                           "heavy_mean_speed_kmh": [90.0, 40.0, 25.0],
                           "LWeq_per_m_dBA": [80.0, 82.0, 84.0], "period_covered_s": 100.0,
                           "heavy_energy_share": [1.0, 1.0, 0.5]})
    sumo = plugin.assign(heavy_passby_rolling_dBA=116.0, heavy_passby_engine_dBA=110.0,
                         mean_passby_LWA_dBA=117.0, heavy_mean_speed_kmh=100.0,
                         LWeq_per_m_dBA=83.0, period_covered_s=50.0, heavy_energy_share=1.0)
    h = comparison_headline(comparison_table(plugin, sumo), spacing_m=10.0)
    # per pass-by: 10·lg mean of 10^(111, 112, 112 / 10) against 117 everywhere
    assert h["passby_total_difference_route_dB"] == pytest.approx(
        10 * np.log10(np.mean(10 ** (np.array([111, 112, 112]) / 10))) - 117, abs=0.01)
    # energy over each run: plugin 10^(8, 8.2, 8.4)·100 s against 10^8.3·50 s per source:
    # 10·lg((1 + 10^0.2 + 10^0.4)·100 / (3·10^0.3·50)); heavy: the last source's half
    assert h["energy_difference_route_dB"] == pytest.approx(
        10 * np.log10((1 + 10 ** 0.2 + 10 ** 0.4) * 100 / (3 * 10 ** 0.3 * 50)), abs=0.01)
    assert h["heavy_energy_difference_route_dB"] == pytest.approx(
        10 * np.log10((1 + 10 ** 0.2 + 0.5 * 10 ** 0.4) * 100 / (3 * 10 ** 0.3 * 50)), abs=0.01)
    assert h["engine_dominated_m_plugin"] == 20 and h["engine_dominated_m_sumo"] == 0
    assert h["engine_dominated_missed_stretches_m"] == [[10.0, 30.0]]
    assert h["rolling_overestimate_max_dB"] == 21.0 and h["rolling_overestimate_max_at_m"] == 25
    assert h["rolling_overestimate_mean_dB"] == pytest.approx((6 + 16 + 21) / 3, abs=0.01)


def test_compare_at_receivers(tmp_path, capsys):
    # issue 11.7: plugin trucks, the speed-limit model and CoRTN at houses beside the 8 % grade.
    # The paper: on the grade a full-throttle B-double is engine-dominated (111.6 dB(A) engine
    # against 94.6 dB(A) rolling at its 22.5 km/h crawl) while at the speed limit it never is
    # (rolling 116.4 dB(A) at 100 km/h): the speed-limit model hears louder pass-bys (LAmax)
    # made of tyre noise; in energy the slow truck's > 3 times longer stay makes up for it
    # (issue 10.6: +0.5 dB emitted per metre on 8 %), so the LAeq stay within 3 dB
    from hvsumo.scenario import SCENARIO_DIR

    net = (SCENARIO_DIR.parent / "networks" / "mount_ousley" / "mount_ousley.net.xml").as_posix()
    path = tmp_path / "s.toml"
    path.write_text(f"""
[scenario]
network = "{net}"
duration_s = 1500
seed = 3
[trucks.bdouble]
preset = "b-double-9"
[[flows]]
vehicle = "bdouble"
number = 4
end_s = 240
depart_speed_kmh = 100
[propagation]
ground_factor = 0.0
[[receiver_lines]]
name = "grade8"
chainage_m = 2100
offsets_m = [20, 50]
""")
    assert main(["compare", str(path), "--out", str(tmp_path / "c"), "--no-progress"]) == 0
    import pandas as pd
    table = pd.read_csv(tmp_path / "c" / "receivers_comparison.csv", comment="#")
    assert list(table.name) == ["grade8_+20m", "grade8_+50m"]
    assert (table.LAmax_dBA_plugin < table.LAmax_dBA_speed_limit - 2).all()
    assert (table.engine_energy_share_plugin > 0.5).all()
    assert (table.engine_energy_share_speed_limit < 0.5).all()
    assert (table.LAeq_plugin_minus_speed_limit_dB.abs() < 3).all()
    # CoRTN from the flow: 4 vehicles in the 25-minute run → 9.6 veh/h, all heavy; nearer is
    # louder, and the estimate is there for every receiver
    assert table.cortn_LA10_1h_dBA.notna().all()
    assert table.cortn_LA10_1h_dBA.iloc[0] > table.cortn_LA10_1h_dBA.iloc[1]
    np.testing.assert_allclose(table.cortn_LAeq_1h_dBA, table.cortn_LA10_1h_dBA - 3.0)
    h = json.loads((tmp_path / "c" / "comparison.json").read_text())
    assert [r["name"] for r in h["receivers"]] == list(table.name)
    assert (tmp_path / "c" / "receivers_comparison.png").stat().st_size > 0


def test_receiver_comparison_carries_each_run_s_insertion_loss():
    # issue 21: a wall's insertion loss with the speed-limit model's trucks beside the plugin's
    import pandas as pd

    from hvsumo.studies.compare import RECEIVER_METRICS, receiver_comparison

    def frame(loss):
        base = {"name": ["a", "b"], "line": ["", ""], "chainage_m": [100.0, 200.0],
                "offset_m": [20.0, 50.0], "height_m": [1.5, 1.5],
                "cortn_LA10_1h_dBA": [70.0, 66.0], "cortn_LAeq_1h_dBA": [67.0, 63.0],
                "insertion_loss_dB": loss}
        return pd.DataFrame({**base, **dict.fromkeys(RECEIVER_METRICS, [60.0, 55.0])})

    table = receiver_comparison(frame([8.1, 6.1]), frame([10.9, 8.7]).iloc[::-1])
    assert table.insertion_loss_dB_plugin.tolist() == [8.1, 6.1]
    assert table.insertion_loss_dB_speed_limit.tolist() == [10.9, 8.7]  # matched by name
    without = receiver_comparison(*(frame([1.0, 1.0]).drop(columns="insertion_loss_dB")
                                    for _ in range(2)))
    assert "insertion_loss_dB_plugin" not in without
