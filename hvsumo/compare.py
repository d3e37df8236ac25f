"""Plugin trucks against the speed-limit model: the paper's conclusion for a traffic stream.

The same scenario runs twice, once with plugin trucks (full-throttle equation of motion) and once
with trucks left to SUMO's car-following, which ignores the slope so they hold the speed limit.
Per point source the heavy vehicles' energetic-mean rolling and engine levels are compared:
how far the speed-limit model overestimates rolling noise, and which engine-dominated stretches
it misses.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from hvsumo.decibel import energetic_mean
from hvsumo.files import write_json, write_table
from hvsumo.run import run_metadata, run_scenario
from hvsumo.scenario import Scenario

MODES = ("plugin", "sumo")


@dataclass(frozen=True)
class Comparison:
    """The per-source table and the headline numbers of a comparison."""

    table: pd.DataFrame
    headline: dict


def comparison_table(plugin_map: pd.DataFrame, sumo_map: pd.DataFrame) -> pd.DataFrame:
    """Per point source, heavy-vehicle rolling and engine levels [dB(A)] under both models.

    Parameters
    ----------
    plugin_map, sumo_map : pandas.DataFrame
        :meth:`~hvsumo.pointsources.PointSourceMap.to_frame` of each run, one period each.

    Returns
    -------
    pandas.DataFrame
        source_m; for each model m in (plugin, sumo): rolling_dBA_m, engine_dBA_m (energetic
        means over the heavy pass-bys), total_dBA_m (all vehicles), heavy_mean_speed_kmh_m and
        dominant_m ("engine" or "rolling"); only sources with heavy pass-bys in both runs.
    """
    columns = {"heavy_rolling_dBA": "rolling_dBA", "heavy_engine_dBA": "engine_dBA",
               "mean_LWA_dBA": "total_dBA", "heavy_mean_speed_kmh": "heavy_mean_speed_kmh"}
    parts = []
    for mode, df in zip(MODES, (plugin_map, sumo_map), strict=True):
        heavy = df[df.heavy_passbys > 0]
        part = heavy.set_index("source_m")[list(columns)].rename(
            columns={k: f"{v}_{mode}" for k, v in columns.items()})
        part[f"dominant_{mode}"] = np.where(part[f"engine_dBA_{mode}"]
                                            > part[f"rolling_dBA_{mode}"], "engine", "rolling")
        parts.append(part)
    return parts[0].join(parts[1], how="inner").reset_index()


def _stretches(source_m: np.ndarray, mask: np.ndarray, spacing_m: float) -> list[list[float]]:
    """Contiguous runs of *mask* as [start_m, end_m] of the road they cover."""
    out: list[list[float]] = []
    for x in source_m[mask]:
        start, end = x - spacing_m / 2, x + spacing_m / 2
        if out and abs(out[-1][1] - start) < 1e-6:
            out[-1][1] = end
        else:
            out.append([start, end])
    return [[round(a, 3), round(b, 3)] for a, b in out]


def comparison_headline(table: pd.DataFrame, spacing_m: float) -> dict:
    """Headline numbers: rolling-noise overestimate [dB] and engine-dominated road missed [m]."""
    x = table.source_m.to_numpy()
    overestimate = (table.rolling_dBA_sumo - table.rolling_dBA_plugin).to_numpy()
    engine_plugin = (table.dominant_plugin == "engine").to_numpy()
    engine_sumo = (table.dominant_sumo == "engine").to_numpy()
    missed = engine_plugin & ~engine_sumo
    worst = int(np.argmax(overestimate)) if len(x) else 0
    return {
        "point_sources": int(len(x)), "point_spacing_m": spacing_m,
        "rolling_overestimate_route_dB": round(float(
            energetic_mean(table.rolling_dBA_sumo) - energetic_mean(table.rolling_dBA_plugin)), 2)
        if len(x) else 0.0,
        "rolling_overestimate_mean_dB": round(float(overestimate.mean()), 2) if len(x) else 0.0,
        "rolling_overestimate_max_dB": round(float(overestimate[worst]), 2) if len(x) else 0.0,
        "rolling_overestimate_max_at_m": float(x[worst]) if len(x) else 0.0,
        "total_difference_route_dB": round(float(
            energetic_mean(table.total_dBA_plugin) - energetic_mean(table.total_dBA_sumo)), 2)
        if len(x) else 0.0,
        "engine_dominated_m_plugin": float(spacing_m * engine_plugin.sum()),
        "engine_dominated_m_sumo": float(spacing_m * engine_sumo.sum()),
        "engine_dominated_missed_m": float(spacing_m * missed.sum()),
        "engine_dominated_missed_stretches_m": _stretches(x, missed, spacing_m),
        "heavy_mean_speed_kmh_plugin": round(float(table.heavy_mean_speed_kmh_plugin.mean()), 2)
        if len(x) else 0.0,
        "heavy_mean_speed_kmh_sumo": round(float(table.heavy_mean_speed_kmh_sumo.mean()), 2)
        if len(x) else 0.0,
    }


def compare_scenario(scenario: Scenario, out_dir: str | Path,
                     progress: bool | None = None) -> Comparison:
    """Run *scenario* with plugin and with SUMO-driven trucks; write the comparison into *out_dir*.

    Each run goes into ``out_dir/plugin`` and ``out_dir/sumo`` with its map aggregated over the
    whole run; ``comparison.csv``, ``comparison.json`` and ``comparison.png`` go into *out_dir*.
    """
    from hvsumo.plots import figure_comparison

    out = Path(out_dir)
    whole = replace(scenario, output=replace(scenario.output,
                                             period_s=scenario.duration_s + scenario.step_s))
    maps = [run_scenario(whole, out / mode, trucks=mode, progress=progress).point_source_map
            for mode in MODES]
    table = comparison_table(*maps)
    headline = {"scenario": scenario.name, "seed": scenario.seed,
                **comparison_headline(table, scenario.output.point_spacing_m)}
    metadata = run_metadata(scenario, trucks=" and ".join(MODES))
    write_table(out / "comparison.csv", table, metadata)
    write_json(out / "comparison.json", headline)
    figure_comparison(out / "comparison.png", table,
                      title=f"{scenario.name}: plugin trucks vs the speed-limit model",
                      metadata=metadata)
    return Comparison(table, headline)
