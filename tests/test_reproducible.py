"""Reproducibility (issue 6): the same scenario and seed give identical outputs; another seed
changes the traffic; every output records the seed."""

import json

import pandas as pd
import pytest
from PIL import Image

from hvsumo.run import run_scenario
from hvsumo.scenario import SCENARIO_DIR, load_scenario
from hvsumo.trace import read_trace, read_trace_metadata

pytestmark = pytest.mark.sumo


def _short_mixed(tmp_path, seed: int, without_grid):
    text = without_grid((SCENARIO_DIR / "mount_ousley_mixed.toml").read_text())
    text = text.replace("duration_s = 3600", "duration_s = 240").replace("seed = 42",
                                                                         f"seed = {seed}")
    path = tmp_path / f"mixed_{seed}.toml"
    path.write_text(text.replace('"../networks', f'"{SCENARIO_DIR.parent.as_posix()}/networks'))
    out = tmp_path / f"out{seed}-{len(list(tmp_path.iterdir()))}"
    run_scenario(load_scenario(path), out, progress=False)
    return out


def test_same_seed_same_outputs_other_seed_other_traffic(tmp_path, without_grid):
    a, b, c = (_short_mixed(tmp_path, seed, without_grid) for seed in (1, 1, 2))
    pd.testing.assert_frame_equal(read_trace(a / "trace.parquet"), read_trace(b / "trace.parquet"))
    pd.testing.assert_frame_equal(pd.read_csv(a / "vehicles.csv", comment="#"),
                                  pd.read_csv(b / "vehicles.csv", comment="#"))
    first, other = read_trace(a / "trace.parquet"), read_trace(c / "trace.parquet")
    assert len(first) != len(other) or not first.equals(other)
    departures = [pd.read_csv(d / "vehicles.csv", comment="#").first_seen_s.tolist()
                  for d in (a, c)]
    assert departures[0] != departures[1]  # Poisson departures drawn from the seed
    for out, seed in ((a, 1), (c, 2)):
        assert json.loads((out / "summary.json").read_text())["seed"] == seed
        for stream in ("trace.parquet", "point_sources.parquet"):
            assert read_trace_metadata(out / stream)["seed"] == str(seed)
        for table in ("vehicles.csv", "point_source_map.csv"):
            assert f'# seed: "{seed}"' in (out / table).read_text().splitlines()[:10]
        for figure in ("fig1_levels_vs_speed.png", "fig3_contributions.png"):
            assert Image.open(out / figure).text["seed"] == str(seed)  # PNG text chunk
