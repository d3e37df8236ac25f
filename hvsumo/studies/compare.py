"""Plugin trucks against the speed-limit model: the paper's conclusion for a traffic stream.

The same scenario runs twice, once with plugin trucks (full-throttle equation of motion) and once
with trucks left to SUMO's car-following, which ignores the slope so they hold the speed limit.
Per point source the two runs are compared in two views of the same traffic:

* **per pass-by** (the paper's Figure 3): the level of each vehicle as it passes the source,
  counted once whatever its speed: the heavy vehicles' energetic-mean rolling and engine L_WA,
  how far the speed-limit model overestimates rolling noise, and which engine-dominated
  stretches it misses;
* **emitted energy per metre** (:class:`~hvsumo.pointsources.PointSourceMap`): what the traffic
  radiates into each metre of road over the run, L_W'eq per metre, which counts how long each
  vehicle stays there. A truck crawling at 22 km/h is quieter per pass-by than one at 100 km/h
  but stays 4.5 times as long on each metre.

On a network that is not one road the point sources are its lane elements (keyed by ``edge``,
``lane_id`` and ``pos_m``, :data:`NETWORK_KEY`), every road of the network is compared (there is
no climb to single out), each element carries the heavy vehicles' mean grade there
(``grade_pct``, from the plugin run's crossings: the grade in their direction of travel) and the
summaries by grade are over grade classes :data:`GRADE_CLASS_PCT` wide instead of the profile's
segments; the figures then show each element against its grade.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from hvsumo.decibel import energetic_mean, to_energy, to_level
from hvsumo.emission import EmissionSpec, VehicleRows, vehicle_emission
from hvsumo.files import write_json, write_table
from hvsumo.profile import GradeProfile
from hvsumo.run.runner import (
    resolve_network,
    run_metadata,
    run_scenario,
    scenario_profile,
    vehicle_types,
)
from hvsumo.scenario import Scenario
from hvsumo.sumo.layout import NetworkLayout

MODES = ("plugin", "sumo")
#: What keys a point source: its chainage on a corridor, its lane element on any other network.
CORRIDOR_KEY, NETWORK_KEY = ("source_m",), ("edge", "lane_id", "pos_m")
#: The place columns of a lane element kept in the comparison (from the plugin run's map).
NETWORK_PLACE = ("road", "length_m", "x_m", "y_m", "z_m")
#: The width of the grade classes of a network that is not one road [%].
GRADE_CLASS_PCT = 1.0


def source_key(df: pd.DataFrame) -> list[str]:
    """The columns that key *df*'s point sources (:data:`CORRIDOR_KEY` or
    :data:`NETWORK_KEY`)."""
    return list(CORRIDOR_KEY if "source_m" in df.columns else NETWORK_KEY)


@dataclass(frozen=True)
class Comparison:
    """The per-source table and the headline numbers of a comparison."""

    table: pd.DataFrame
    headline: dict


def comparison_table(plugin_map: pd.DataFrame, sumo_map: pd.DataFrame) -> pd.DataFrame:
    """Per point source, both runs in both views.

    Parameters
    ----------
    plugin_map, sumo_map : pandas.DataFrame
        The point-source map of each run (:meth:`hvsumo.run.sinks.PointSourceMapSink.frame`),
        one period each; only its northbound (climbing) rows are compared (on a network that
        is not one road, every lane element: :data:`NETWORK_KEY`).

    Returns
    -------
    pandas.DataFrame
        source_m; for each model m in (plugin, sumo): per pass-by, rolling_dBA_m and
        engine_dBA_m (energetic means over the heavy pass-bys), total_dBA_m (all pass-bys),
        heavy_mean_speed_kmh_m and dominant_m ("engine" or "rolling"); emitted energy,
        LWeq_per_m_dBA_m (the run's equivalent sound power per metre [dB(A) re 1 pW/m]),
        LE_per_m_dB_m (the A-weighted sound energy emitted into each metre over the run,
        LWeq_per_m + 10·lg(T / 1 s) [dB re 1 pJ/m]) and heavy_LE_per_m_dB_m (the heavy
        vehicles' part of it); only sources with heavy pass-bys in both runs. On a network
        that is not one road the sources are keyed by edge, lane_id and pos_m, with the
        plugin run's :data:`NETWORK_PLACE` columns after them.
    """
    columns = {"heavy_passby_rolling_dBA": "rolling_dBA", "heavy_passby_engine_dBA": "engine_dBA",
               "mean_passby_LWA_dBA": "total_dBA", "heavy_mean_speed_kmh": "heavy_mean_speed_kmh",
               "LWeq_per_m_dBA": "LWeq_per_m_dBA"}
    parts = []
    key = source_key(plugin_map)
    for mode, df in zip(MODES, (plugin_map, sumo_map), strict=True):
        heavy = df[(df.heavy_passbys > 0) & _northbound(df)]
        part = heavy.set_index(key)[list(columns)].rename(
            columns={k: f"{v}_{mode}" for k, v in columns.items()})
        indexed = heavy.set_index(key)
        # the sound energy per metre over the run, L_E = L_W'eq + 10·lg(T / 1 s) [dB re 1 pJ/m]:
        # runs of different lengths (a crawling truck takes longer) compare in energy
        part[f"LE_per_m_dB_{mode}"] = part[f"LWeq_per_m_dBA_{mode}"] + 10 * np.log10(
            indexed["period_covered_s"])
        part[f"heavy_LE_per_m_dB_{mode}"] = part[f"LE_per_m_dB_{mode}"] + 10 * np.log10(
            np.maximum(indexed["heavy_energy_share"], 1e-30))
        part[f"dominant_{mode}"] = np.where(part[f"engine_dBA_{mode}"]
                                            > part[f"rolling_dBA_{mode}"], "engine", "rolling")
        parts.append(part)
    table = parts[0].join(parts[1], how="inner")
    if key == list(NETWORK_KEY):  # where each element is, from the plugin run's map
        place = plugin_map.drop_duplicates(key).set_index(key)[list(NETWORK_PLACE)]
        table = place.join(table, how="inner")
    return table.reset_index()


def _northbound(df: pd.DataFrame) -> np.ndarray:
    """Rows of the climb (the comparison is of the climb; the descent has no speed-limit
    counterpart to be wrong about)."""
    return (df["direction"] == "north").to_numpy() if "direction" in df else np.ones(len(df),
                                                                                    bool)


def _energy_difference(plugin_db: np.ndarray, sumo_db: np.ndarray) -> float:
    """10·lg(Σ 10^(L_plugin/10) / Σ 10^(L_sumo/10)) [dB]: plugin − speed limit, in energy."""
    return round(float(energetic_mean(plugin_db) - energetic_mean(sumo_db)), 2) \
        if len(plugin_db) else 0.0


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


def _by_segment(table: pd.DataFrame, profile: GradeProfile):
    """(segment, the table's rows of sources on it) per constant-grade segment with sources."""
    x = table.source_m.to_numpy()
    for seg in profile.segments().itertuples():
        on = table[(x >= seg.start_m) & (x < seg.end_m)]
        if len(on):
            yield seg, on


def _grade_classes(table: pd.DataFrame):
    """(class, the table's rows in it) per grade class of :data:`GRADE_CLASS_PCT` with
    sources (a network that is not one road: its elements by their ``grade_pct``)."""
    cls = np.floor(table.grade_pct.to_numpy(float) / GRADE_CLASS_PCT)
    for c in np.unique(cls[np.isfinite(cls)]):
        on = table[cls == c]
        yield {"grade_from_pct": round(float(c * GRADE_CLASS_PCT), 3),
               "grade_to_pct": round(float((c + 1) * GRADE_CLASS_PCT), 3),
               "elements": int(len(on)), "length_m": round(float(on.length_m.sum()), 1)}, on


def _groups(table: pd.DataFrame, profile: GradeProfile | None):
    """(the entry's place, its rows): per constant-grade segment of *profile*, or, without
    one (a network that is not one road), per grade class."""
    if profile is None:
        yield from _grade_classes(table)
        return
    for seg, on in _by_segment(table, profile):
        yield {"grade_pct": round(float(seg.grade_pct), 3), "start_m": float(seg.start_m),
               "end_m": float(seg.end_m)}, on


def by_grade(table: pd.DataFrame, profile: GradeProfile | None) -> list[dict]:
    """Per constant-grade segment of *profile*, where the two views and the models disagree
    (without a profile, per grade class: :func:`_grade_classes`).

    Each entry: grade_pct, start_m, end_m (a grade class: grade_from_pct, grade_to_pct,
    elements and length_m), the heavy vehicles' mean pass-by speed under each
    model [km/h], and plugin − speed limit [dB] per pass-by (total_dBA) and in emitted energy
    per metre (all vehicles, and the heavy vehicles' part), energy means over the segment's
    sources.
    """
    out = []
    for place, on in _groups(table, profile):
        out.append({
            **place,
            "heavy_mean_speed_kmh_plugin": round(float(on.heavy_mean_speed_kmh_plugin.mean()), 1),
            "heavy_mean_speed_kmh_sumo": round(float(on.heavy_mean_speed_kmh_sumo.mean()), 1),
            "passby_total_difference_dB": _energy_difference(on.total_dBA_plugin,
                                                             on.total_dBA_sumo),
            "energy_difference_dB": _energy_difference(on.LE_per_m_dB_plugin,
                                                       on.LE_per_m_dB_sumo),
            "heavy_energy_difference_dB": _energy_difference(on.heavy_LE_per_m_dB_plugin,
                                                             on.heavy_LE_per_m_dB_sumo),
        })
    return out


def comparison_headline(table: pd.DataFrame, spacing_m: float) -> dict:
    """Headline numbers: rolling-noise overestimate [dB] and engine-dominated road missed [m]
    per pass-by, and plugin − speed limit per pass-by and in emitted energy over the route.
    On a network that is not one road the metres are the elements' lengths, the loudest
    overestimate is placed by edge, lane_id and pos_m and the missed engine-dominated metres
    are given per road (no stretches of chainage)."""
    if "source_m" not in table.columns:
        return _network_headline(table, spacing_m)
    x = table.source_m.to_numpy()
    common, (engine_plugin, engine_sumo, missed, worst) = _headline_parts(table, spacing_m)
    return {
        **common,
        "rolling_overestimate_max_at_m": float(x[worst]) if len(x) else 0.0,
        "engine_dominated_m_plugin": float(spacing_m * engine_plugin.sum()),
        "engine_dominated_m_sumo": float(spacing_m * engine_sumo.sum()),
        "engine_dominated_missed_m": float(spacing_m * missed.sum()),
        "engine_dominated_missed_stretches_m": _stretches(x, missed, spacing_m),
        **_heavy_speeds(table),
    }


def _headline_parts(table: pd.DataFrame, spacing_m: float) -> tuple[dict, tuple]:
    """The headline numbers a corridor and any other network share, and the masks (engine
    dominant with the plugin, with the speed limit, missed by it) and the row of the largest
    rolling-noise overestimate."""
    n = len(table)
    overestimate = (table.rolling_dBA_sumo - table.rolling_dBA_plugin).to_numpy()
    engine_plugin = (table.dominant_plugin == "engine").to_numpy()
    engine_sumo = (table.dominant_sumo == "engine").to_numpy()
    missed = engine_plugin & ~engine_sumo
    worst = int(np.argmax(overestimate)) if n else 0
    common = {
        "point_sources": int(n), "point_spacing_m": spacing_m,
        "rolling_overestimate_route_dB": round(float(
            energetic_mean(table.rolling_dBA_sumo) - energetic_mean(table.rolling_dBA_plugin)), 2)
        if n else 0.0,
        "rolling_overestimate_mean_dB": round(float(overestimate.mean()), 2) if n else 0.0,
        "rolling_overestimate_max_dB": round(float(overestimate[worst]), 2) if n else 0.0,
        "passby_total_difference_route_dB": _energy_difference(table.total_dBA_plugin,
                                                               table.total_dBA_sumo),
        "energy_difference_route_dB": _energy_difference(table.LE_per_m_dB_plugin,
                                                         table.LE_per_m_dB_sumo),
        "heavy_energy_difference_route_dB": _energy_difference(table.heavy_LE_per_m_dB_plugin,
                                                               table.heavy_LE_per_m_dB_sumo),
    }
    return common, (engine_plugin, engine_sumo, missed, worst)


def _heavy_speeds(table: pd.DataFrame) -> dict:
    """The heavy vehicles' mean speed per point source, averaged over the sources [km/h]."""
    return {f"heavy_mean_speed_kmh_{run}": round(float(table[f"heavy_mean_speed_kmh_{run}"]
                                                       .mean()), 2) if len(table) else 0.0
            for run in ("plugin", "sumo")}


def _network_headline(table: pd.DataFrame, spacing_m: float) -> dict:
    """:func:`comparison_headline` on a network that is not one road."""
    common, (engine_plugin, engine_sumo, missed, worst) = _headline_parts(table, spacing_m)
    metres = table.length_m.to_numpy(float)
    by_road = table[missed].groupby("road").length_m.sum() if len(table) else \
        pd.Series(dtype=float)
    return {
        **common,
        "length_m": round(float(metres.sum()), 1),
        "rolling_overestimate_max_at": {c: (table[c].iloc[worst] if c != "pos_m" else round(
            float(table[c].iloc[worst]), 3)) for c in NETWORK_KEY} if len(table) else {},
        "engine_dominated_m_plugin": round(float(metres[engine_plugin].sum()), 1),
        "engine_dominated_m_sumo": round(float(metres[engine_sumo].sum()), 1),
        "engine_dominated_missed_m": round(float(metres[missed].sum()), 1),
        "engine_dominated_missed_by_road_m": {str(k): round(float(v), 1)
                                              for k, v in by_road.items()},
        **_heavy_speeds(table),
    }


#: The emission models compared per point source (heavy vehicles): name → (run, description).
MODEL_VIEWS = {
    "paper_physics": ("plugin", "the paper's model (Nord2000 rolling + TNM engine) at hvsumo's "
                                "physics speeds"),
    "paper_posted": ("sumo", "the paper's model at the posted speed (SUMO-driven trucks)"),
    "cnossos_posted": ("sumo", "CNOSSOS-EU at the posted speed with its gradient correction "
                               "(as it is applied in practice)"),
    "cnossos_physics": ("plugin", "CNOSSOS-EU at hvsumo's physics speeds with the gradient "
                                  "correction"),
    "cnossos_physics_no_gradient": ("plugin", "CNOSSOS-EU at hvsumo's physics speeds without "
                                              "the gradient correction"),
}


def model_table(sources: dict[str, pd.DataFrame], scenario: Scenario) -> pd.DataFrame:
    """Per point source, the heavy vehicles' noise under each of :data:`MODEL_VIEWS`.

    Parameters
    ----------
    sources : dict
        Run mode ("plugin", "sumo") → its point-source crossing rows (``point_sources``).
    scenario : Scenario
        For the heavy vehicles' axles (CNOSSOS category,
        :func:`~hvsumo.emission.cnossos.category_for_axles`) and the emission settings
        (coefficient set, temperature).

    Returns
    -------
    pandas.DataFrame
        source_m (on a network that is not one road edge, lane_id, pos_m), and for each
        model m: ``passby_dBA_m``, the energetic mean of the heavy
        vehicles' L_WA as they pass, and ``LE_per_m_dB_m``, the sound energy they emit into
        each metre there over the run, 10·lg Σ 10^(L_WA/10) / v [dB re 1 pJ/m] (a vehicle
        passing at v stays 1/v seconds on a metre). Only sources passed in both runs.
    """
    axles = vehicle_types(scenario).heavy_axles  # every heavy vType (a user's too) → axles
    key = source_key(next(iter(sources.values())))
    parts = []
    for model, (mode, _) in MODEL_VIEWS.items():
        rows = sources[mode]
        rows = rows[rows.heavy & _northbound(rows)]
        v = rows.speed_kmh.to_numpy(float) / 3.6
        if model.startswith("paper"):
            level = rows.total_dBA.to_numpy(float)
        else:  # heavy vehicles at the run's speeds and grades (CNOSSOS-EU has no engine load)
            spec = _cnossos_view(scenario.emission, model.endswith("no_gradient"))
            level = vehicle_emission(VehicleRows.of(
                v, True, rows.vehicle_type.map(axles).to_numpy(float), 0.0,
                rows.grade_pct.to_numpy(float) / 100), spec).total_dBA
        work = pd.DataFrame({**{c: rows[c].to_numpy() for c in key}, "_e": to_energy(level),
                             "_ev": to_energy(level) / np.maximum(v, 0.1)})
        g = work.groupby(key)
        mean, per_m = g._e.mean(), g._ev.sum()
        parts.append(pd.DataFrame({f"passby_dBA_{model}": to_level(mean),
                                   f"LE_per_m_dB_{model}": to_level(per_m)}, index=mean.index))
    return pd.concat(parts, axis=1, join="inner").rename_axis(key).reset_index()


def _cnossos_view(emission: EmissionSpec, no_gradient: bool) -> EmissionSpec:
    """CNOSSOS-EU with the scenario's coefficient set and temperature, with or without its
    gradient correction."""
    return EmissionSpec("cnossos", emission.coefficients, emission.temperature_c,
                        gradient_correction=not no_gradient)


def models_by_grade(table: pd.DataFrame, profile: GradeProfile | None) -> list[dict]:
    """Per constant-grade segment (without a profile, per grade class: a network that is not
    one road): each model's heavy-vehicle pass-by level and emitted energy (energy means over
    the segment's sources), and their differences from the paper's model at the physics speeds
    [dB]."""
    out = []
    for place, on in _groups(table, profile):
        entry = dict(place)
        for model in MODEL_VIEWS:
            passby = float(energetic_mean(on[f"passby_dBA_{model}"]))
            energy = float(energetic_mean(on[f"LE_per_m_dB_{model}"]))
            entry[model] = {"passby_dBA": round(passby, 1), "LE_per_m_dB": round(energy, 1)}
        reference = entry["paper_physics"]
        for model in MODEL_VIEWS:
            entry[model]["passby_minus_paper_dB"] = round(
                entry[model]["passby_dBA"] - reference["passby_dBA"], 1)
            entry[model]["energy_minus_paper_dB"] = round(
                entry[model]["LE_per_m_dB"] - reference["LE_per_m_dB"], 1)
        out.append(entry)
    return out


#: Receiver metrics compared, plugin against the speed-limit model (receivers.csv columns).
RECEIVER_METRICS = ("LAeq_dBA", "LA10_dBA", "LAmax_dBA", "passbys_over_65_dBA",
                    "passbys_over_LAeq_1h_by_15_dB", "engine_energy_share")


def receiver_comparison(plugin: pd.DataFrame, speed_limit: pd.DataFrame) -> pd.DataFrame:
    """The levels at each receiver under the three methods: hvsumo's plugin trucks, the
    speed-limit model (SUMO-driven trucks) and CoRTN's estimate from the flows.

    Parameters
    ----------
    plugin, speed_limit : pandas.DataFrame
        ``receivers.csv`` of the two runs (same receivers).

    Returns
    -------
    pandas.DataFrame
        Per receiver: its place (name, line, chainage_m, offset_m, height_m), each of
        :data:`RECEIVER_METRICS` as ``<metric>_plugin`` and ``<metric>_speed_limit``, CoRTN's
        ``cortn_LA10_1h_dBA`` and ``cortn_LAeq_1h_dBA`` (the same in both runs) and the
        differences ``LAeq_plugin_minus_speed_limit_dB`` and ``LAeq_plugin_minus_cortn_dB``
        [dB]; where the scenario has barriers or buildings, their insertion loss under each
        (``insertion_loss_dB_plugin``, ``insertion_loss_dB_speed_limit`` [dB]: a wall designed
        on the speed-limit model, judged on the physics). On a network that is not one road
        (no CoRTN estimate: the receivers.csv lacks
        it) CoRTN's columns are empty (NaN) and the place also has x_m, y_m, z_m.
    """
    place = ["name", "line", "chainage_m", "offset_m", "height_m"]
    if "cortn_LAeq_1h_dBA" not in plugin.columns:  # by coordinates on any network
        place[2:2] = ["x_m", "y_m", "z_m"]
    table = plugin[place].copy()
    for metric in RECEIVER_METRICS:
        table[f"{metric}_plugin"] = plugin[metric].to_numpy()
        table[f"{metric}_speed_limit"] = speed_limit.set_index("name").loc[
            plugin.name, metric].to_numpy()
    for cortn in ("cortn_LA10_1h_dBA", "cortn_LAeq_1h_dBA"):
        table[cortn] = plugin[cortn].to_numpy() if cortn in plugin.columns else np.nan
    table["LAeq_plugin_minus_speed_limit_dB"] = table.LAeq_dBA_plugin - table.LAeq_dBA_speed_limit
    table["LAeq_plugin_minus_cortn_dB"] = table.LAeq_dBA_plugin - table.cortn_LAeq_1h_dBA
    if "insertion_loss_dB" in plugin.columns:  # the scenario's barriers and buildings
        table["insertion_loss_dB_plugin"] = plugin.insertion_loss_dB.to_numpy()
        table["insertion_loss_dB_speed_limit"] = speed_limit.set_index("name").loc[
            plugin.name, "insertion_loss_dB"].to_numpy()
    return table


def compare_scenario(scenario: Scenario, out_dir: str | Path,
                     progress: bool | None = None) -> Comparison:
    """Run *scenario* with plugin and with SUMO-driven trucks; write the comparison into *out_dir*.

    Each run goes into ``out_dir/plugin`` and ``out_dir/sumo`` with its map aggregated over the
    whole run; ``comparison.csv``, ``comparison.json`` and ``comparison.png`` go into *out_dir*,
    with receivers also ``receivers_comparison.csv`` and ``.png`` (:func:`receiver_comparison`).
    """
    from hvsumo.plots import (
        figure_comparison,
        figure_comparison_by_grade,
        figure_models,
        figure_models_by_grade,
        figure_receiver_comparison,
    )

    out = Path(out_dir)
    whole = replace(scenario, output=replace(scenario.output,
                                             period_s=scenario.duration_s + scenario.step_s))
    runs = {mode: run_scenario(whole, out / mode, trucks=mode, progress=progress)
            for mode in MODES}
    table = comparison_table(*(runs[mode].point_source_map for mode in MODES))
    layout = NetworkLayout.from_net(resolve_network(scenario))
    profile = scenario_profile(scenario, layout) if layout.corridor else None
    sources = {mode: pd.read_parquet(out / mode / scenario.output.point_sources)
               if scenario.output.point_sources.endswith(".parquet") else
               pd.read_csv(out / mode / scenario.output.point_sources, comment="#")
               for mode in MODES}
    if profile is None:  # the crossings keyed by their element (its start), as the maps are
        sources = {mode: element_keys(rows, layout, scenario.output.point_spacing_m)
                   for mode, rows in sources.items()}
    models = model_table(sources, scenario)
    if profile is None:  # each element's grade: the heavy vehicles' there (plugin run)
        table = _with_grade(table, sources["plugin"])
        models = _with_grade(models, sources["plugin"]).merge(
            table[[*NETWORK_KEY, "length_m"]], on=list(NETWORK_KEY), how="left")
    headline = {"scenario": scenario.name, "seed": scenario.seed,
                **comparison_headline(table, scenario.output.point_spacing_m),
                "by_grade": by_grade(table, profile),
                "models": {m: d for m, (_, d) in MODEL_VIEWS.items()},
                "models_by_grade": models_by_grade(models, profile)}
    metadata = run_metadata(scenario, trucks=" and ".join(MODES))
    write_table(out / "comparison.csv", table, metadata)
    write_table(out / "models.csv", models, metadata)
    write_json(out / "comparison.json", headline)
    if profile is None:  # a network that is not one road: each element against its grade
        figure_comparison_by_grade(out / "comparison.png", table,
                                   title=f"{scenario.name}: plugin trucks vs the speed-limit "
                                   "model", metadata=metadata)
        figure_models_by_grade(out / "models.png", headline["models_by_grade"],
                               title=f"{scenario.name}: heavy vehicles under each emission "
                               "model", metadata=metadata)
    else:
        figure_comparison(out / "comparison.png", table,
                          title=f"{scenario.name}: plugin trucks vs the speed-limit model",
                          metadata=metadata)
        figure_models(out / "models.png", models, profile,
                      title=f"{scenario.name}: heavy vehicles under each emission model",
                      metadata=metadata)
    if scenario.receivers:
        receivers = receiver_comparison(*(pd.read_csv(out / mode / "receivers.csv", comment="#",
                                                      keep_default_na=False, na_values=[""])
                                          for mode in MODES))
        write_table(out / "receivers_comparison.csv", receivers, metadata)
        headline["receivers"] = receivers.to_dict(orient="records")
        write_json(out / "comparison.json", headline)
        figure_receiver_comparison(out / "receivers_comparison.png", receivers,
                                   title=f"{scenario.name}: at the receivers",
                                   metadata=metadata)
    return Comparison(table, headline)


def element_keys(sources: pd.DataFrame, layout: NetworkLayout, spacing_m: float) -> pd.DataFrame:
    """Point-source crossings of a network that is not one road (``pos_m`` the source's lane
    position: its element's middle) with ``pos_m`` their element's start, as the point-source
    map keys its rows (:meth:`~hvsumo.run.sinks.PointSourceMapSink.network_frame`)."""
    from hvsumo.run.stages import network_elements

    lanes = layout.network
    elements = network_elements(layout, spacing_m)
    lane = lanes.codes(sources.lane_id.astype(str).tolist()).astype(np.int64)
    ratio = np.where(lanes.ratio > 0, lanes.ratio, 1.0)[lane]
    element = elements.element_of(elements.virtual(lane, sources.pos_m.to_numpy(float) * ratio))
    return sources.assign(pos_m=elements.start_m[element] / ratio)


def _with_grade(table: pd.DataFrame, sources: pd.DataFrame) -> pd.DataFrame:
    """*table* (keyed by :data:`NETWORK_KEY`) with ``grade_pct``: the mean grade of the heavy
    vehicles' crossings of each element in *sources* [%] (in their direction of travel)."""
    heavy = sources[sources.heavy]
    grade = heavy.groupby(list(NETWORK_KEY)).grade_pct.mean().rename("grade_pct")
    return table.merge(grade.reset_index(), on=list(NETWORK_KEY), how="left")
