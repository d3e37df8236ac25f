"""Figures of hvsumo.plots: each is written whole from small analytic data, readable as a PNG."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure
from PIL import Image

from hvsumo import PRESETS, GradeProfile, InputError, crawl_speed, plots, preset, speed_profile
from hvsumo.decibel import energetic_sum
from hvsumo.emission import engine_noise_level, rolling_noise_level
from hvsumo.plots import comparisons, fleet, layout, maps, panels, paper, receivers

PROFILE_CSV = Path(__file__).resolve().parents[1] / "networks" / "mount_ousley" / "profile.csv"


# ------------------------------------------------------------------------------------ fixtures


@pytest.fixture(scope="module")
def ousley() -> GradeProfile:
    return GradeProfile.from_csv(PROFILE_CSV)


@pytest.fixture(scope="module")
def analytic(ousley) -> pd.DataFrame:
    """The paper's truck up Mount Ousley from 100 km/h, every 10 m."""
    return speed_profile(preset("b-double-9"), ousley, 100 / 3.6, step_m=10.0)


def contributions(run: pd.DataFrame, axles: int = 9, distance: str = "chainage_m") -> pd.DataFrame:
    rolling = rolling_noise_level(run["speed_kmh"].to_numpy() / 3.6, axles)
    engine = np.full_like(rolling, engine_noise_level())
    return pd.DataFrame({
        distance: run["chainage_m"].to_numpy(),
        "rolling_dBA": rolling, "engine_dBA": engine,
        "total_dBA": energetic_sum(np.stack([rolling, engine]), axis=0),
    })


def point_sources(run: pd.DataFrame, periods: int = 2, every: int = 10) -> pd.DataFrame:
    """A synthetic stream: the truck's levels plus 100-102 dB(A) of cars, per period."""
    src = run.iloc[::every]
    heavy_rolling = rolling_noise_level(src["speed_kmh"].to_numpy() / 3.6, 9)
    heavy = energetic_sum(np.stack([heavy_rolling, np.full_like(heavy_rolling,
                                                                engine_noise_level())]), axis=0)
    rows = []
    for p in range(periods):
        cars = np.full_like(heavy, 100.0 + p)
        total = energetic_sum(np.stack([heavy - 3, cars]), axis=0)
        rows.append(pd.DataFrame({
            "period": p, "source_m": src["chainage_m"].to_numpy(),
            "LWeq_per_m_dBA": total - 40, "period_covered_s": 3600.0,
            "mean_passby_LWA_dBA": total, "max_passby_LWA_dBA": heavy + 1,
            "heavy_energy_share": 10 ** ((heavy - 3 - total) / 10),
            "engine_energy_share": 10 ** ((engine_noise_level() - 3 - total) / 10),
            "passbys": 10 + 5 * p,
        }))
    return pd.concat(rows, ignore_index=True)


def comparison(run: pd.DataFrame, every: int = 10) -> pd.DataFrame:
    src = run.iloc[::every]
    v_plugin = src["speed_kmh"].to_numpy()
    v_sumo = np.full_like(v_plugin, 100.0)
    df = pd.DataFrame({
        "source_m": src["chainage_m"].to_numpy(),
        "rolling_dBA_plugin": rolling_noise_level(v_plugin / 3.6, 9),
        "engine_dBA_plugin": engine_noise_level(),
        "rolling_dBA_sumo": rolling_noise_level(v_sumo / 3.6, 9),
        "engine_dBA_sumo": engine_noise_level() - 3.0,
    })
    for model in ("plugin", "sumo"):
        df[f"dominant_{model}"] = np.where(df[f"engine_dBA_{model}"] > df[f"rolling_dBA_{model}"],
                                           "engine", "rolling")
    return df


def fleet_results(ousley: GradeProfile) -> pd.DataFrame:
    rows = []
    for name, truck in PRESETS.items():
        run = speed_profile(truck, ousley, 100 / 3.6, step_m=20.0)
        c = contributions(run, truck.axles)
        length, _ = panels.length_fraction(c["chainage_m"].to_numpy(),
                                           (c["engine_dBA"] > c["rolling_dBA"]).to_numpy())
        rows.append({"truck": name, "kw_per_t": truck.power_to_mass_kw_per_t,
                     "axles": truck.axles, "engine_dominated_m": length,
                     "crawl_kmh_max_grade": 3.6 * float(crawl_speed(truck, 0.086))})
    return pd.DataFrame(rows)


def assert_png(path: Path, returned: Path, min_width: int = 900, min_height: int = 500) -> None:
    """*path* is a whole, sensible PNG, returned as is, and nothing else is in its folder."""
    assert returned == path
    assert path.is_file() and path.stat().st_size > 10_000
    image = mpimg.imread(path)
    height, width = image.shape[:2]
    assert width >= min_width and height >= min_height
    assert width <= 3000 and height <= 3000
    assert image.std() > 0.01  # something was drawn
    assert sorted(p.name for p in path.parent.iterdir()) == [path.name]  # no temp files


# ------------------------------------------------------------------------------------- figures


def test_levels_vs_speed(tmp_path):
    path = tmp_path / "fig1.png"
    assert_png(path, plots.figure_levels_vs_speed(path))


def test_levels_vs_speed_other_axles_and_speeds(tmp_path):
    path = tmp_path / "sub" / "fig1_4axles.png"  # the folder is created
    assert_png(path, plots.figure_levels_vs_speed(path, axles=4, speeds_kmh=[20, 50, 80, 110]))
    with pytest.raises(InputError, match="speeds_kmh"):
        plots.figure_levels_vs_speed(tmp_path / "bad.png", speeds_kmh=[0, 50])


def test_marked_speeds_are_the_papers():
    """Rolling = engine near 73 km/h and engine 10 dB above below ~37 km/h, for 9 axles."""
    v_cross = paper._rolling_equals_engine_minus(0.0, 9)
    v_10db = paper._rolling_equals_engine_minus(10.0, 9)
    assert 70 < v_cross < 76
    assert 33 < v_10db < 40
    assert rolling_noise_level(v_cross / 3.6, 9) == pytest.approx(engine_noise_level(), abs=0.01)
    # more axles, louder rolling: the crossover moves to lower speeds
    assert paper._rolling_equals_engine_minus(0.0, 14) < v_cross


def test_levels_vs_speed_draws_the_chosen_emission_model(tmp_path, figures, monkeypatch):
    """Figure 1 goes through the emission interface: a registered model's levels are drawn.

    A toy model (rolling 30·lg(v) + 40 dB(A), engine 100 dB(A)) crosses where 30·lg(v) = 60,
    v = 100 m/s = 360 km/h (off the drawn speeds), and is 10 dB above at v = 10^(50/30) m/s.
    """
    from hvsumo.emission import EmissionSpec, VehicleEmission, register_emission_model, registry

    def toy(rows, spec, octaves=False, bands=False):
        rolling = 30.0 * np.log10(rows.speed) + 40.0
        engine = np.full_like(rolling, 100.0)
        return VehicleEmission(rolling, engine, energetic_sum(np.stack([rolling, engine]), 0))

    monkeypatch.setattr(registry, "_MODELS", dict(registry._MODELS))
    register_emission_model("toy", toy)
    spec = EmissionSpec("toy")
    path = tmp_path / "fig1_toy.png"
    assert_png(path, plots.figure_levels_vs_speed(path, speeds_kmh=[20, 60, 100], emission=spec))
    (ax,) = figures[-1].axes
    lines = {line.get_label(): line.get_ydata() for line in ax.get_lines()
             if not line.get_label().startswith("_")}
    np.testing.assert_allclose(lines["rolling noise, toy, N = 9 axles"],
                               30.0 * np.log10(np.array([20, 60, 100]) / 3.6) + 40.0)
    np.testing.assert_allclose(lines["engine noise at full throttle, toy"], 100.0)
    assert np.isnan(paper._rolling_equals_engine_minus(0.0, 9, spec))  # beyond 250 km/h
    assert paper._rolling_equals_engine_minus(10.0, 9, spec) == pytest.approx(
        10 ** (50 / 30) * 3.6, abs=0.01)
    # CNOSSOS-EU through the same figure
    path = tmp_path / "cnossos" / "fig1.png"
    assert_png(path, plots.figure_levels_vs_speed(path, emission=EmissionSpec("cnossos")))


def test_grade_speed(tmp_path, analytic):
    coarse = analytic.iloc[::5][["chainage_m", "speed_kmh"]]
    limit = analytic.assign(speed_kmh=100.0)
    path = tmp_path / "fig2.png"
    runs = {"analytic": analytic, "SUMO plugin": coarse, "SUMO default": limit}
    assert_png(path, plots.figure_grade_speed(path, runs))


def test_grade_speed_needs_the_columns(tmp_path, analytic):
    with pytest.raises(InputError, match="grade_pct"):
        plots.figure_grade_speed(tmp_path / "x.png", {"a": analytic.drop(columns="grade_pct")})
    with pytest.raises(InputError, match="at least one run"):
        plots.figure_grade_speed(tmp_path / "x.png", {})
    assert list(tmp_path.iterdir()) == []


def test_contributions(tmp_path, analytic):
    path = tmp_path / "fig3.png"
    df = contributions(analytic)
    assert_png(path, plots.figure_contributions(path, df, title="B-double, Mount Ousley"))


def test_contributions_by_source_without_total(tmp_path, analytic):
    df = contributions(analytic, distance="source_m").drop(columns="total_dBA")
    path = tmp_path / "fig3b.png"
    assert_png(path, plots.figure_contributions(path, df.iloc[::-1]))  # any row order


def test_engine_dominated_share_on_mount_ousley(analytic):
    """The paper: rolling noise dominates only the first ~1200 m of the 5 km climb."""
    df = contributions(analytic)
    x = df["chainage_m"].to_numpy()
    engine = (df["engine_dBA"] > df["rolling_dBA"]).to_numpy()
    spans = panels.mask_spans(x, engine)
    assert len(spans) == 1
    start, width = spans[0]
    assert 1000 < start < 1300 and start + width == pytest.approx(5000)
    length, fraction = panels.length_fraction(x, engine)
    assert length == pytest.approx(width)
    assert fraction == pytest.approx(width / 5000)


def test_spans_use_cells_between_midpoints():
    x = np.array([0.0, 10.0, 20.0, 30.0, 40.0])
    mask = np.array([True, False, True, True, False])
    assert panels.mask_spans(x, mask) == [(0.0, 5.0), (15.0, 20.0)]
    assert panels.length_fraction(x, mask) == (25.0, 25.0 / 40.0)
    assert panels.mask_spans(x, np.zeros(5, bool)) == []


def test_point_source_map_periods_and_grade_column(tmp_path, analytic):
    df = point_sources(analytic, periods=3)
    df["grade_pct"] = np.tile(analytic["grade_pct"].to_numpy()[::10], 3)
    path = tmp_path / "map.png"
    assert_png(path, plots.figure_point_source_map(path, df))


def test_point_source_map_one_period_with_profile(tmp_path, analytic, ousley):
    df = point_sources(analytic, periods=1).drop(columns="period")
    path = tmp_path / "map1.png"
    assert_png(path, plots.figure_point_source_map(path, df, profile=ousley, title="One hour"))
    path2 = tmp_path / "map2.png"
    plots.figure_point_source_map(path2, df, profile=analytic[["chainage_m", "grade_pct"]])
    assert mpimg.imread(path2).shape[0] > 500


def test_point_source_map_without_grade_and_with_a_quiet_period(tmp_path, analytic):
    df = point_sources(analytic, periods=2)
    quiet = df["period"] == 1
    df.loc[quiet, ["LWeq_per_m_dBA", "mean_passby_LWA_dBA", "max_passby_LWA_dBA",
                   "heavy_energy_share", "engine_energy_share"]] = np.nan
    df.loc[quiet, "passbys"] = 0
    path = tmp_path / "map_quiet.png"
    assert_png(path, plots.figure_point_source_map(path, df))


def test_periods_combine_energetically_weighted_by_passbys():
    # pass-by means weighted by pass-bys; emitted energy by each period's simulated time, the
    # shares by each period's energy (e1 = 10^10, e2 = 10^11)
    df = pd.DataFrame({
        "source_m": [0.0, 0.0, 50.0, 50.0], "period": [0, 1, 0, 1],
        "period_covered_s": [3600.0, 1800.0, 3600.0, 1800.0],
        "LWeq_per_m_dBA": [100.0, 110.0, 105.0, np.nan],
        "mean_passby_LWA_dBA": [100.0, 110.0, 105.0, np.nan],
        "max_passby_LWA_dBA": [104.0, 112.0, 106.0, np.nan],
        "heavy_energy_share": [0.5, 1.0, 0.2, np.nan],
        "engine_energy_share": [0.0, 0.5, 0.1, np.nan],
        "passbys": [1, 3, 2, 0],
    })
    agg = maps._aggregate_periods(df, "source_m").set_index("source_m")
    e1, e2 = 1e10, 1e11
    assert agg.loc[0.0, "mean_passby_LWA_dBA"] == pytest.approx(
        10 * np.log10((e1 + 3 * e2) / 4))
    assert agg.loc[0.0, "max_passby_LWA_dBA"] == 112.0
    w1, w2 = 3600 * e1, 1800 * e2
    assert agg.loc[0.0, "LWeq_per_m_dBA"] == pytest.approx(10 * np.log10((w1 + w2) / 5400))
    assert agg.loc[0.0, "heavy_energy_share"] == pytest.approx((0.5 * w1 + w2) / (w1 + w2))
    assert agg.loc[0.0, "engine_energy_share"] == pytest.approx(0.5 * w2 / (w1 + w2))
    assert agg.loc[0.0, "passbys"] == 4
    # the quiet period carries no weight
    assert agg.loc[50.0, "mean_passby_LWA_dBA"] == pytest.approx(105.0)
    assert agg.loc[50.0, "LWeq_per_m_dBA"] == pytest.approx(105.0)
    assert agg.loc[50.0, "heavy_energy_share"] == pytest.approx(0.2)


def test_point_source_map_needs_the_columns(tmp_path, analytic):
    df = point_sources(analytic).drop(columns="engine_energy_share")
    with pytest.raises(InputError, match="engine_energy_share"):
        plots.figure_point_source_map(tmp_path / "x.png", df)
    with pytest.raises(InputError, match="no rows"):
        plots.figure_point_source_map(tmp_path / "x.png", point_sources(analytic).iloc[:0])
    assert list(tmp_path.iterdir()) == []


def test_comparison(tmp_path, analytic):
    path = tmp_path / "compare.png"
    assert_png(path, plots.figure_comparison(path, comparison(analytic)))


def test_comparison_with_boolean_or_no_dominant_columns(tmp_path, analytic):
    df = comparison(analytic)
    boolean = df.assign(dominant_plugin=df["dominant_plugin"].eq("engine"),
                        dominant_sumo=df["dominant_sumo"].eq("engine"))
    path = tmp_path / "bool" / "compare.png"
    assert_png(path, plots.figure_comparison(path, boolean, title="Mount Ousley"))
    path = tmp_path / "none" / "compare.png"
    assert_png(path, plots.figure_comparison(path, df.drop(columns=["dominant_plugin",
                                                                     "dominant_sumo"])))
    labels = df["dominant_plugin"].str.upper()
    np.testing.assert_array_equal(comparisons._engine_dominant(labels), boolean["dominant_plugin"])


def test_fleet(tmp_path, ousley):
    results = fleet_results(ousley)
    path = tmp_path / "fleet.png"
    assert_png(path, plots.figure_fleet(path, results))
    labelled = tmp_path / "labelled" / "fleet.png"
    assert_png(labelled, plots.figure_fleet(labelled, results, title="Presets",
                                            label_column="truck"))


def test_fleet_accepts_another_crawl_column_and_rejects_a_missing_one(tmp_path, ousley):
    results = fleet_results(ousley).rename(columns={"crawl_kmh_max_grade": "crawl_kmh_8.6pct"})
    path = tmp_path / "fleet.png"
    assert_png(path, plots.figure_fleet(path, results))
    with pytest.raises(InputError, match="crawl"):
        plots.figure_fleet(tmp_path / "x.png", results.drop(columns="crawl_kmh_8.6pct"))
    with pytest.raises(InputError, match="axles"):
        plots.figure_fleet(tmp_path / "x.png", fleet_results(ousley).drop(columns="axles"))


# ------------------------------------------------------------------------- atomicity, headless


def test_save_into_a_folder_that_is_a_file_leaves_nothing(tmp_path):
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("I am a file")
    with pytest.raises(OSError):
        plots.figure_levels_vs_speed(blocker / "fig1.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["not_a_folder"]
    assert blocker.read_text() == "I am a file"


def test_failing_render_leaves_no_partial_file_and_keeps_the_old_one(tmp_path, monkeypatch,
                                                                      analytic):
    path = tmp_path / "fig3.png"
    path.write_bytes(b"old figure")

    def broken_savefig(self, fname, **kwargs):
        Path(fname).write_bytes(b"\x89PNG half a figure")
        raise RuntimeError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    with pytest.raises(RuntimeError, match="disk full"):
        plots.figure_contributions(path, contributions(analytic))
    with pytest.raises(RuntimeError, match="disk full"):
        plots.figure_contributions(tmp_path / "new.png", contributions(analytic))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig3.png"]
    assert path.read_bytes() == b"old figure"


def test_figure_replaces_an_old_one_with_normal_permissions(tmp_path):
    path = tmp_path / "fig1.png"
    path.write_bytes(b"old figure")
    old_umask = os.umask(0o022)
    try:
        plots.figure_levels_vs_speed(path)
    finally:
        os.umask(old_umask)
    assert path.read_bytes()[:4] == b"\x89PNG"
    assert path.stat().st_mode & 0o777 == 0o644


def test_no_pyplot_and_works_in_a_fresh_headless_process(tmp_path):
    """The module never touches pyplot's global state (safe in worker processes)."""
    out = tmp_path / "fig1.png"
    code = ("import sys; import hvsumo.plots as p; p.figure_levels_vs_speed(sys.argv[1]); "
            "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot was imported'")
    env = {k: v for k, v in os.environ.items() if k not in ("MPLBACKEND", "DISPLAY")}
    subprocess.run([sys.executable, "-c", code, str(out)], check=True, env=env, timeout=120)
    assert mpimg.imread(out).shape[1] >= 900


# ------------------------------------------------------------------------------------ receivers


def receiver_levels(hours: float = 1.0, step_s: float = 0.5,
                    names: tuple[str, ...] = ("R1", "R2")) -> pd.DataFrame:
    """Step levels at *names*: a 45-50 dB(A) background, a heavy vehicle's 75 dB(A) peak every
    5 min and the floor (0 dB(A)) for a quiet minute."""
    t = np.arange(0.0, hours * 3600.0, step_s)
    since = (t - 60.0) % 300.0
    heavy_energy = 10 ** ((75 - (np.minimum(since, 300.0 - since) / 8) ** 2) / 10)
    heavy = np.where(heavy_energy > 1, 10 * np.log10(np.maximum(heavy_energy, 1e-300)), 0.0)
    total = 10 * np.log10(10 ** ((45 + 5 * np.sin(t / 900)) / 10) + heavy_energy)
    total[(t >= 200) & (t < 260)] = 0.0
    frames = [pd.DataFrame({"time_s": t, "receiver": name, "LAeq_dBA": total - k,
                            "heavy_LAeq_dBA": heavy, "engine_LAeq_dBA": np.maximum(heavy - 3, 0),
                            "b-double_LAeq_dBA": heavy})
              for k, name in enumerate(names)]
    return pd.concat(frames, ignore_index=True)


def passby_events() -> pd.DataFrame:
    """R1: 3 rolling-dominated, 2 engine-dominated, 1 engine-brake (engine share 0.2) events;
    R2: 2 events (not drawn for R1)."""
    share = [0.1, 0.3, 0.5, 0.6, 0.9, 0.2, 0.9, 0.1]
    return pd.DataFrame({
        "receiver": ["R1"] * 6 + ["R2"] * 2,
        "vehicle_id": [f"hv{i}" for i in range(8)], "vehicle_type": "b-double",
        "time_s": [60.0, 360.0, 660.0, 960.0, 1260.0, 1560.0, 60.0, 360.0],
        "LAmax_dBA": [75.0, 74.5, 75.2, 76.0, 78.0, 80.0, 70.0, 71.0],
        "SEL_dBA": 85.0, "engine_share": share,
        "engine_brake": [False, False, False, False, False, True, False, False],
    })


@pytest.fixture
def figures(monkeypatch) -> list[Figure]:
    """The figures the plots save (each still written by the real save)."""
    saved, save = [], layout.save

    def spy(fig, path, metadata=None):
        saved.append(fig)
        return save(fig, path, metadata)

    for module in (paper, maps, comparisons, receivers, fleet):
        monkeypatch.setattr(module, "save", spy)
    return saved


def passby_markers(fig: Figure) -> dict[str, int]:
    (ax,) = fig.axes
    return {c.get_gid().removeprefix("passby_"): len(c.get_offsets()) for c in ax.collections
            if (c.get_gid() or "").startswith("passby_")}


def test_receiver_history(tmp_path, figures):
    path = tmp_path / "history.png"
    events = passby_events()
    levels = receiver_levels(hours=0.5, step_s=1.0)  # 1800 steps: drawn as they are
    returned = plots.figure_receiver_history(path, levels, events, "R1",
                                             metadata={"seed": "42", "scenario": "ousley"})
    assert_png(path, returned)
    with Image.open(path) as image:
        assert image.format == "PNG"
        assert image.text["seed"] == "42" and image.text["scenario"] == "ousley"
    (fig,) = figures
    (ax,) = fig.axes
    # every event of R1 marked once, in its category; none of R2's
    assert passby_markers(fig) == {"rolling": 3, "engine": 2, "engine_brake": 1}
    assert sum(passby_markers(fig).values()) == (events["receiver"] == "R1").sum()
    (brake,) = [c for c in ax.collections if c.get_gid() == "passby_engine_brake"]
    np.testing.assert_allclose(brake.get_offsets(), [[1560.0 / 60, 80.0]])  # minutes
    labels = ax.get_legend_handles_labels()[1] + [t.get_text() for t in fig.legends[0].texts]
    assert any("engine-dominated" in s and s.endswith(": 2") for s in labels)
    assert any("rolling-dominated" in s and s.endswith(": 3") for s in labels)
    assert any("engine brake" in s and s.endswith(": 1") for s in labels)
    # the total, heavy and engine lines; the floor drawn as a gap
    total = ax.get_lines()[0]
    assert len(ax.get_lines()) == 3
    y = np.asarray(total.get_ydata(), float)
    assert len(y) == 1800 and np.isnan(y).sum() == 60 and np.nanmin(y) > 30
    assert "[min]" in ax.get_xlabel() and "dB(A)" in ax.get_ylabel()
    assert plots.PROPAGATION_NOTE in [t.get_text() for t in ax.texts]
    assert plots.PROPAGATION_NOTE == "ISO 9613-2, flat ground, no barriers"


def test_receiver_history_of_a_day_in_hours_decimated(tmp_path, figures):
    levels = receiver_levels(hours=24.0, names=("R1",))  # 172 800 steps
    events = passby_events()
    path = tmp_path / "day.png"
    assert_png(path, plots.figure_receiver_history(path, levels, events.iloc[:0], "R1",
                                                   title="A day"))
    (ax,) = figures[0].axes
    assert "[h]" in ax.get_xlabel()
    total = ax.get_lines()[0]
    assert len(total.get_xdata()) <= 2 * receivers._HISTORY_BUCKETS
    y = np.asarray(total.get_ydata(), float)
    assert not np.isnan(y[-2:]).any()  # no bucket of padding only
    assert np.nanmax(total.get_ydata()) == pytest.approx(levels["LAeq_dBA"].max())
    assert passby_markers(figures[0]) == {"rolling": 0, "engine": 0, "engine_brake": 0}


def test_decimate_keeps_each_buckets_extremes_in_order():
    t = np.arange(10_000.0)
    y = np.sin(t / 50.0)
    y[:20] = np.nan  # a whole bucket of gaps stays a gap
    y[5_003] = 9.0
    tx, yx = receivers._decimate(t, y, buckets=500)
    assert len(tx) == len(yx) == 1000
    assert np.all(np.diff(tx) >= 0)
    assert np.isnan(yx[:2]).all()
    assert np.nanmax(yx) == 9.0 and tx[np.nanargmax(yx)] == 5_003.0
    assert np.nanmin(yx) == pytest.approx(np.nanmin(y))
    t_short, y_short = t[:1000], y[:1000]  # at most twice the buckets: as they are
    tx_short, yx_short = receivers._decimate(t_short, y_short, buckets=500)
    assert tx_short is t_short and yx_short is y_short


def test_receiver_history_names_the_receivers_available(tmp_path):
    with pytest.raises(InputError, match=r"'R3'.*R1, R2") as err:
        plots.figure_receiver_history(tmp_path / "x.png", receiver_levels(), passby_events(),
                                      "R3")
    assert isinstance(err.value, ValueError)
    with pytest.raises(InputError, match="engine_share"):
        plots.figure_receiver_history(tmp_path / "x.png", receiver_levels(),
                                      passby_events().drop(columns="engine_share"), "R1")
    with pytest.raises(InputError, match="heavy_LAeq_dBA"):
        plots.figure_receiver_history(tmp_path / "x.png",
                                      receiver_levels().drop(columns="heavy_LAeq_dBA"),
                                      passby_events(), "R1")
    assert list(tmp_path.iterdir()) == []


def receiver_lines(cortn: bool = True) -> pd.DataFrame:
    """Two receiver lines across the road (both sides), shuffled, and one receiver off a line."""
    rows = []
    for line, shift in (("A", 0.0), ("B", -3.0)):
        for offset in (-100.0, -50.0, -20.0, -10.0, 10.0, 20.0, 50.0, 100.0):
            d = np.hypot(offset, 5.0) / 10.0
            rows.append({"name": f"{line}{offset:+g}", "line": line, "offset_m": offset,
                         "LAeq_dBA": 70 - 13 * np.log10(d) + shift,
                         "LA10_dBA": 73 - 13 * np.log10(d) + shift,
                         "LAmax_dBA": 85 - 15 * np.log10(d) + shift,
                         "cortn_LA10_dBA": 74 - 10 * np.log10(d) + shift})
    rows.append({"name": "house", "line": np.nan, "offset_m": 30.0, "LAeq_dBA": 60.0,
                 "LA10_dBA": 62.0, "LAmax_dBA": 75.0, "cortn_LA10_dBA": np.nan})
    rows.append({"name": "school", "line": "", "offset_m": -40.0, "LAeq_dBA": 58.0,
                 "LA10_dBA": 61.0, "LAmax_dBA": 74.0, "cortn_LA10_dBA": np.nan})
    df = pd.DataFrame(rows).sample(frac=1.0, random_state=0).reset_index(drop=True)
    return df if cortn else df.drop(columns="cortn_LA10_dBA")


def test_level_against_distance(tmp_path, figures):
    path = tmp_path / "distance.png"
    returned = plots.figure_level_against_distance(path, receiver_lines(),
                                                   metadata={"seed": "7"})
    assert_png(path, returned)
    with Image.open(path) as image:
        assert image.format == "PNG" and image.text["seed"] == "7"
    (ax,) = figures[0].axes
    lines = {ln.get_gid(): ln for ln in ax.get_lines() if ln.get_gid()}
    assert sorted(lines) == sorted(f"{line}:{m}" for line in "AB"
                                   for m in ("LAeq_dBA", "LA10_dBA", "LAmax_dBA",
                                             "cortn_LA10_dBA"))
    a = lines["A:LAeq_dBA"]
    np.testing.assert_array_equal(a.get_xdata(), [-100, -50, -20, -10, 10, 20, 50, 100])
    assert a.get_color() != lines["B:LAeq_dBA"].get_color()  # one colour per line
    assert a.get_color() == lines["A:LAmax_dBA"].get_color()
    styles = {lines[f"A:{m}"].get_linestyle() for m in ("LAeq_dBA", "LA10_dBA", "LAmax_dBA")}
    assert len(styles) == 3 and lines["A:cortn_LA10_dBA"].get_linestyle() == "--"
    assert "offset" in ax.get_xlabel() and "dB(A)" in ax.get_ylabel()
    assert plots.PROPAGATION_NOTE in [t.get_text() for t in ax.texts]


def test_level_against_distance_without_cortn(tmp_path, figures):
    path = tmp_path / "distance.png"
    assert_png(path, plots.figure_level_against_distance(path, receiver_lines(cortn=False),
                                                         title="Mount Ousley"))
    (ax,) = figures[0].axes
    assert not any("cortn" in (ln.get_gid() or "") for ln in ax.get_lines())
    assert len([ln for ln in ax.get_lines() if ln.get_gid()]) == 6


def test_level_against_distance_draws_the_barriers_and_says_so(tmp_path, figures):
    # issue 21: a barrier where it crosses a line, in the line's colour; the footnote says
    # what the propagation modelled (the run's Site.describe())
    note = "ISO 9613-2, terrain from dem.tif, 1 barrier"
    plots.figure_level_against_distance(tmp_path / "d.png", receiver_lines(), note=note,
                                        barriers=[("A", 7.0, "wall", 4.0)])
    (ax,) = figures[0].axes
    (bar,) = [ln for ln in ax.get_lines() if ln.get_gid() == "barrier:wall"]
    assert bar.get_xdata()[0] == 7.0
    assert bar.get_color() == ax.get_lines()[
        [ln.get_gid() for ln in ax.get_lines()].index("A:LAeq_dBA")].get_color()
    texts = [t.get_text() for t in ax.texts]
    assert note in texts and "wall (4 m)" in texts


def test_level_against_distance_needs_receiver_lines(tmp_path):
    off_lines = receiver_lines().assign(line=[np.nan, ""] * 9)
    with pytest.raises(InputError, match="no receiver lines") as err:
        plots.figure_level_against_distance(tmp_path / "x.png", off_lines)
    assert isinstance(err.value, ValueError)
    with pytest.raises(InputError, match="LA10_dBA"):
        plots.figure_level_against_distance(tmp_path / "x.png",
                                            receiver_lines().drop(columns="LA10_dBA"))
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ what the figures look like


def drawn(fig: Figure) -> Figure:
    """*fig* laid out as when it was saved (its extents measurable)."""
    fig.draw_without_rendering()
    return fig


def titles(fig: Figure) -> list:
    """The non-empty titles of *fig*'s axes and its suptitle."""
    return [t for t in [*(ax.title for ax in fig.axes), *fig.texts] if t.get_text()]


def inside(inner, outer, tolerance: float = 0.5) -> bool:
    """Bbox *inner* lies within bbox *outer* [px]."""
    return (inner.x0 >= outer.x0 - tolerance and inner.x1 <= outer.x1 + tolerance
            and inner.y0 >= outer.y0 - tolerance and inner.y1 <= outer.y1 + tolerance)


def line(ax, label: str):
    """The line of *ax* labelled *label*."""
    (found,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return found


def assert_fits(ax, finite: np.ndarray, margin_db: float = 3.0) -> None:
    """The y-axis of *ax* spans the finite values of *finite*, give or take *margin_db*."""
    finite = np.asarray(finite, float)
    finite = finite[np.isfinite(finite)]
    low, high = ax.get_ylim()
    assert finite.min() - margin_db <= low <= finite.min()
    assert finite.max() <= high <= finite.max() + margin_db


def one_truck_map(analytic: pd.DataFrame) -> pd.DataFrame:
    """One truck's map as PointSourceMap.to_frame writes it: the first source passed by nobody
    and every third stretch stepped over (no energy), both with the placeholder levels 0."""
    df = point_sources(analytic, periods=1, every=5).assign(passbys=1)
    skipped = np.arange(len(df)) % 3 == 2
    df.loc[skipped, ["LWeq_per_m_dBA", "heavy_energy_share", "engine_energy_share"]] = 0.0
    df.loc[0, ["passbys", "mean_passby_LWA_dBA", "max_passby_LWA_dBA"]] = 0
    return df


def test_point_source_map_axes_fit_the_levels_not_the_placeholders(tmp_path, analytic, figures):
    df = one_truck_map(analytic)
    path = tmp_path / "map.png"
    assert_png(path, plots.figure_point_source_map(path, df))
    ax_energy, ax_lvl, ax_share = drawn(figures[0]).axes
    passed = df["passbys"].to_numpy() > 0
    emitted = df["LWeq_per_m_dBA"].to_numpy() != 0
    # the middle panel spans the pass-bys' levels (about 111-118 dB(A)), not 0-120
    assert_fits(ax_lvl, np.r_[df["mean_passby_LWA_dBA"][passed], df["max_passby_LWA_dBA"][passed]])
    assert_fits(ax_energy, df["LWeq_per_m_dBA"][emitted])
    # the placeholders are gaps
    for label in ("maximum per pass-by", "energetic mean per pass-by"):
        assert np.isnan(line(ax_lvl, label).get_ydata()[0])
    energy = np.asarray(line(ax_energy, "emitted energy").get_ydata(), float)
    np.testing.assert_array_equal(np.isnan(energy), ~emitted)
    heavy_share = np.asarray(line(ax_share, "heavy vehicles' share of the energy").get_ydata(),
                             float)
    assert np.isnan(heavy_share[~emitted]).all() and np.nanmin(heavy_share) > 0.5


def test_point_source_map_level_axes_span_a_few_decibels(tmp_path, analytic, figures):
    """A stream at a steady level: its jitter of hundredths of a dB is not blown up."""
    df = point_sources(analytic.assign(speed_kmh=100.0), periods=1)
    df["LWeq_per_m_dBA"] += 0.02 * np.sin(df["source_m"] / 50.0)
    plots.figure_point_source_map(tmp_path / "map.png", df)
    ax_energy, ax_lvl, _ = figures[0].axes
    for ax in (ax_energy, ax_lvl):
        low, high = ax.get_ylim()
        assert high - low == pytest.approx(panels.MIN_LEVEL_SPAN_DB)


def test_periods_without_energy_add_time_but_no_energy():
    df = pd.DataFrame({
        "source_m": [0.0, 0.0, 50.0], "period": [0, 1, 0],
        "period_covered_s": [3600.0, 3600.0, 3600.0],
        "LWeq_per_m_dBA": [80.0, 0.0, 0.0],  # 0: no energy added (PointSourceMap.to_frame)
        "mean_passby_LWA_dBA": [110.0, 112.0, 0.0], "max_passby_LWA_dBA": [111.0, 113.0, 0.0],
        "heavy_energy_share": [0.5, 0.0, 0.0], "engine_energy_share": [0.2, 0.0, 0.0],
        "passbys": [2, 1, 0],
    })
    agg = maps._aggregate_periods(df, "source_m").set_index("source_m")
    assert agg.loc[0.0, "LWeq_per_m_dBA"] == pytest.approx(80.0 - 10 * np.log10(2))
    assert agg.loc[0.0, "heavy_energy_share"] == pytest.approx(0.5)
    assert agg.loc[0.0, "max_passby_LWA_dBA"] == 113.0
    # nothing emitted and nobody passed: gaps, not 0 dB
    assert agg.loc[50.0, ["LWeq_per_m_dBA", "mean_passby_LWA_dBA", "max_passby_LWA_dBA",
                          "heavy_energy_share", "engine_energy_share"]].isna().all()


def test_comparison_energy_panel_leaves_out_stretches_without_energy(tmp_path, analytic,
                                                                     figures):
    df = comparison(analytic)
    skipped = np.arange(len(df)) % 3 == 1
    for model, le in (("plugin", 104.0), ("sumo", 103.0)):
        df[f"LWeq_per_m_dBA_{model}"] = np.where(skipped, 0.0, le - 27.0)
        df[f"LE_per_m_dB_{model}"] = np.where(skipped, 27.0, le)  # 0 dB + 10 lg(T)
    path = tmp_path / "compare.png"
    assert_png(path, plots.figure_comparison(path, df))
    _, ax_energy, ax_diff = drawn(figures[0]).axes
    assert_fits(ax_energy, [103.0, 104.0], margin_db=panels.MIN_LEVEL_SPAN_DB / 2)
    difference = np.asarray(line(ax_diff, "emitted energy per metre").get_ydata(), float)
    assert np.isnan(difference[skipped]).all()
    np.testing.assert_allclose(difference[~skipped], 1.0)
    # a source between gaps (or a gap and an end) is not shown by a line: a dot shows it
    kept = np.r_[False, ~skipped, False]
    alone = kept[1:-1] & ~kept[:-2] & ~kept[2:]
    assert alone[0] and alone.sum() >= 1
    (dots,) = [ln for ln in ax_diff.get_lines() if ln.get_gid() == "isolated"]
    np.testing.assert_allclose(dots.get_xdata(), df["source_m"][alone])


def receivers_comparison(n: int = 16) -> pd.DataFrame:
    offsets = np.tile([-200, -100, -50, -20, 20, 50, 100, 200], n // 8 + 1)[:n]
    level = 75 - 10 * np.log10(np.abs(offsets) / 20)
    return pd.DataFrame({
        "name": [f"{'grade8' if i < 8 else 'flat'}_{o:+d}m" for i, o in enumerate(offsets)],
        "LAeq_dBA_plugin": level, "LAeq_dBA_speed_limit": level + 0.5,
        "cortn_LAeq_1h_dBA": level + 1.0, "LAmax_dBA_plugin": level + 5,
        "LAmax_dBA_speed_limit": level + 7,
        "passbys_over_65_dBA_plugin": np.where(level > 68, 250, 0),
        "passbys_over_65_dBA_speed_limit": np.where(level > 67, 260, 0),
    })


def test_receiver_comparison_names_the_receivers_in_one_legend(tmp_path, figures):
    df = receivers_comparison()
    path = tmp_path / "receivers.png"
    assert_png(path, plots.figure_receiver_comparison(path, df, title="At the receivers"))
    fig = drawn(figures[0])
    ax, ax_events = fig.axes
    assert [t.get_text() for t in ax_events.get_xticklabels()] == df["name"].tolist()
    assert all(t.get_text() == "" or not t.get_visible() for t in ax.get_xticklabels())
    (legend,) = fig.legends  # one: two in the same place printed over each other
    labels = [t.get_text() for t in legend.texts]
    assert len(labels) == len(set(labels)) == 7
    assert any("pass-bys" in s and "plugin" in s for s in labels)
    renderer = fig.canvas.get_renderer()
    box = legend.get_window_extent(renderer)
    assert inside(box, fig.bbox)
    assert not any(box.overlaps(a.get_tightbbox(renderer)) for a in (ax, ax_events))


def model_table(analytic: pd.DataFrame, every: int = 10) -> pd.DataFrame:
    src = analytic.iloc[::every]
    out = pd.DataFrame({"source_m": src["chainage_m"].to_numpy()})
    for k, model in enumerate(comparisons._MODEL_STYLES):
        level = rolling_noise_level(src["speed_kmh"].to_numpy() / 3.6, 9) - k
        out[f"passby_dBA_{model}"] = level
        out[f"LE_per_m_dB_{model}"] = level - 10
    return out


LONG_TITLE = "Mount Ousley northbound, mixed traffic, one hour: heavy vehicles under each model"


@pytest.mark.parametrize("kind", ["comparison", "models", "contributions", "fleet",
                                  "grade_speed", "history"])
def test_long_titles_fit_inside_the_figure(tmp_path, figures, analytic, ousley, kind):
    path = tmp_path / f"{kind}.png"
    title = LONG_TITLE + ", with a few more words than fit on one line"
    draw = {
        "comparison": lambda: plots.figure_comparison(path, comparison(analytic), title=title),
        "models": lambda: plots.figure_models(path, model_table(analytic), ousley, title=title),
        "contributions": lambda: plots.figure_contributions(path, contributions(analytic),
                                                            title=title),
        "fleet": lambda: plots.figure_fleet(path, fleet_results(ousley), title=title),
        "grade_speed": lambda: plots.figure_grade_speed(path, {"a": analytic}, title=title),
        "history": lambda: plots.figure_receiver_history(path, receiver_levels(0.2),
                                                         passby_events(), "R1", title=title),
    }[kind]
    assert_png(path, draw())
    fig = drawn(figures[0])
    renderer = fig.canvas.get_renderer()
    texts = titles(fig)
    for text in texts:
        assert inside(text.get_window_extent(renderer), fig.bbox), text.get_text()
    (wrapped,) = [t for t in texts if t.get_text().startswith("Mount Ousley")]
    assert wrapped.get_text().split() == (title.split() + wrapped.get_text().split()[
        len(title.split()):])  # the words kept, in order; only line breaks added
    first_lines = wrapped.get_text().split("\n")
    assert len(first_lines) >= 2 and min(len(s) for s in first_lines[:2]) > 20  # no orphan


def test_a_long_title_breaks_after_the_scenario_name(tmp_path, figures, analytic, ousley):
    name = "Mount Ousley northbound, mixed traffic, one hour"
    plots.figure_models(tmp_path / "models.png", model_table(analytic), ousley,
                        title=f"{name}: heavy vehicles under each emission model")
    (title,) = titles(figures[0])
    assert title.get_text() == f"{name}:\nheavy vehicles under each emission model"
    plots.figure_comparison(tmp_path / "comparison.png", comparison(analytic),
                            title=f"{name}: plugin trucks vs the speed-limit model")
    first, second, summary = titles(figures[1])[0].get_text().split("\n")
    assert (first, second) == (f"{name}:", "plugin trucks vs the speed-limit model")
    assert summary.startswith("engine-dominated with the plugin only: ")  # its colon kept


def test_short_titles_are_left_alone(tmp_path, figures, analytic):
    path = tmp_path / "fig3.png"
    plots.figure_contributions(path, contributions(analytic), title="B-double")
    (title,) = titles(figures[0])
    assert title.get_text().split("\n")[0] == "B-double"
    assert title.get_text().count("\n") == 1  # the summary line only


def test_grade_labels_stay_inside_their_panel(tmp_path, figures, analytic, ousley):
    plots.figure_models(tmp_path / "models.png", model_table(analytic), ousley)
    df = point_sources(analytic, periods=1)
    plots.figure_point_source_map(tmp_path / "map.png", df, profile=ousley)
    plots.figure_grade_speed(tmp_path / "fig2.png", {"a": analytic})
    for fig, grade_ax in zip(figures, (-1, -1, 0), strict=True):
        ax = drawn(fig).axes[grade_ax]
        renderer = fig.canvas.get_renderer()
        labels = [t for t in ax.texts if t.get_text().endswith(" %")]
        assert len(labels) == 6  # 0, 3.3, 8, 1.5, 8.6, 5 %
        for label in labels:
            assert inside(label.get_window_extent(renderer), ax.get_window_extent(renderer))


def test_grade_speed_of_many_runs_counts_them_and_puts_the_legend_below(tmp_path, figures,
                                                                          analytic):
    runs = {f"type{i}: {kind}": analytic.assign(speed_kmh=analytic["speed_kmh"] - i)
            for i in range(5) for kind in ("analytic", "SUMO")}
    path = tmp_path / "fig2.png"
    assert_png(path, plots.figure_grade_speed(path, runs))
    fig = figures[0]
    ax_grade, ax_speed = fig.axes
    assert ax_grade.get_title() == "Grade and speed along the road (10 runs)"
    assert ax_speed.get_legend() is None
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.texts] == list(runs)


def test_outside_legends_of_two_panels_merge_into_one():
    fig, (top, bottom) = layout.new_figure(2, 1)
    top.plot([0, 1], [0, 1], label="a")
    top.plot([0, 1], [1, 0], label="b")
    bottom.bar([0, 1], [1, 2], label="c")
    bottom.plot([0, 1], [2, 1], label="a")  # a label already in the legend is not repeated
    layout.style_axes(top, legend_loc="outside")
    layout.style_axes(bottom, legend_loc="outside")
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.texts] == ["a", "b", "c"]


def test_a_grade_broken_by_a_few_metres_is_labelled_once():
    """A route's profile from z: 5 % for 400 m, 4.9 % over a 3 m junction, 5 % again for 400 m,
    then 1 % for 200 m. The two 5 % stretches (3 m apart, under 4 % of the route) are one label,
    over the longer of them (the second: 420 m); the 1 % stretch keeps its own."""
    x = np.array([0.0, 400.0, 403.0, 823.0, 1023.0])
    grade = np.array([5.0, 4.9, 5.0, 1.0, 1.0])
    assert panels._grade_plateaus(x, grade) == [(613.0, 5.0), (923.0, 1.0)]
