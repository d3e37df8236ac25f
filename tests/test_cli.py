"""The fast commands: presets and the analytic profile with the paper's Figures 1 and 2."""

import pandas as pd
import pytest

from hvsumo.cli import main


def test_presets_lists_kw_per_t_and_crawl_speed(capsys):
    assert main(["presets"]) == 0
    out = capsys.readouterr().out
    line = next(row for row in out.splitlines() if row.startswith("b-double-9 "))
    assert "6.40" in line and line.split()[-1] == "22.6"  # paper: 6.4 kW/t, 22.5 km/h on 8 %


def test_profile_writes_the_table_and_figures(tmp_path, capsys):
    out = tmp_path / "ousley" / "profile.csv"
    assert main(["profile", "--out", str(out)]) == 0
    assert "engine noise above rolling noise from 1160 m" in capsys.readouterr().out
    df = pd.read_csv(out)
    assert {"chainage_m", "grade_pct", "elevation_m", "speed_kmh", "accel_ms2", "time_s",
            "full_throttle", "engine_load", "rolling_dBA", "engine_dBA",
            "total_dBA"} <= set(df.columns)
    assert df.speed_kmh.min() == pytest.approx(21.18, abs=0.05)  # paper: just over 20 km/h
    for name in ("fig1_levels_vs_speed.png", "fig2_grade_speed.png"):
        assert (out.parent / name).read_bytes()[:4] == b"\x89PNG"


def test_profile_of_a_too_steep_road_reports_the_stall(tmp_path, capsys):
    path = tmp_path / "wall.csv"
    path.write_text("start_m,end_m,grade_pct\n0,200,0\n200,800,25\n")
    assert main(["profile", "--grade-profile", str(path), "--out", str(tmp_path / "p.csv")]) == 0
    assert "the truck stalls at" in capsys.readouterr().out
    assert pd.read_csv(tmp_path / "p.csv").notna().all().all()
