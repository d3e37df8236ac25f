"""A run's emission handed to NoiseModelling: the point-source tables ``SOURCES_GEOM`` and
``SOURCES_EMISSION``.

NoiseModelling (Université Gustave Eiffel; followed: version 6.0.1, and its ``main`` of
2026-07-30, commit 35d2da1, whose documents and sources read here say the same) computes noise
maps from sound sources given as two tables, read by its ``Noise_level_from_source`` block
(``Docs/Input_source.rst``, ``Docs/functions/NoiseModelling/Noise_level_from_source.rst``):

* ``SOURCES_GEOM``: ``PK`` (integer primary key) and ``THE_GEOM``, a point (or line) that
  **must have a Z**. Z is the source's height above the ground: NoiseModelling adds the ground
  of its DEM there (``Zobject = Zdem + Zsource``; ``DefaultTableLoader`` makes the Z absolute
  with the DEM unless ``confSourcesZIsAltitude``, false by default and not offered by 6.0.1's
  script); without a DEM the ground is z = 0 and Z is the source's altitude.
* ``SOURCES_EMISSION``: ``IDSOURCE`` (the ``PK`` of ``SOURCES_GEOM``), ``PERIOD`` (any text,
  the period's name in the results, ``RECEIVERS_LEVEL.PERIOD``; the three values ``D``, ``E``,
  ``N`` together make NoiseModelling also compute L_den) and the sound power per octave band
  ``HZ63`` … ``HZ8000`` [dB re 1 pW] (a point source's L_W; NoiseModelling A-weights them).

Its ``Import_File`` block reads these from files by extension: ``.geojson`` (the SRID from the
GeoJSON's ``crs`` member), ``.csv`` (no geometry), ``.shp``, ``.dbf``, ``.fgb``, ``.tsv``, ``.gpx``,
``.osm`` (``Import_and_Export/Import_File.groovy``): not GeoPackage. Its point-source tutorial
(``Docs/Tutorial_Noise_Map_From_Point_Source.rst``) imports a point source from a GeoJSON with a
``crs`` member and X, Y, Z coordinates, and a table without geometry from a CSV. So
:func:`write_noisemodelling` writes

* ``SOURCES_GEOM.geojson``: one 3-D point per road element and part (and source height):
  ``PK`` (1 … n), the element's key columns of ``element_emission.parquet`` upper-cased (on any
  network ``EDGE``, ``LANE_ID``, ``POS_M``, ``LENGTH_M``; on a corridor its own, e.g.
  ``DIRECTION``, ``SOURCE_M``), ``PART`` (``rolling`` or ``engine``), ``HEIGHT_M`` (the source's
  height above the road surface [m]) and ``Z_ROAD_M`` (the road surface's altitude there, network
  z [m]); the point at the element's middle, Z = ``HEIGHT_M``. X, Y are in the network's
  projection where its ``<location>`` has one (projected = network − netOffset,
  :func:`hvsumo.run.gis.network_crs`), written as the GeoJSON ``crs`` member
  ``urn:ogc:def:crs:EPSG::<code>`` when pyproj identifies an EPSG code; otherwise they are
  network coordinates without ``crs`` (give ``Import_File`` an ``inputSRID``: NoiseModelling
  computes in metres and needs one).
* ``SOURCES_EMISSION.csv``: ``IDSOURCE``, ``PERIOD``, ``HZ63`` … ``HZ8000``: per source and period
  the part's period-averaged sound power per octave band, as ``element_emission.parquet`` has it
  (``LW_<f>Hz_dB``; a band without energy, −inf there, as :data:`SILENT_BAND_DB`).
  ``PERIOD`` is the period's start in SUMO's simulation time [s] as text (``"0"``, ``"3600"``,
  …: the periods of ``[output] period_s``), as NoiseModelling's own SUMO chain names its
  periods by SUMO's time step (``Dynamic/Ind_Vehicles_2_Noisy_Vehicles.groovy``).
  Plain CSV (a header line, no comment lines: ``Import_File`` reads every line).
* ``noisemodelling.json``: what the two files are (the version followed, the SRID or WKT, the
  Z convention, each ``PERIOD``'s start and length) and the run's metadata.

The energy is kept: per element and period, 10·lg Σ over its parts and bands of
10^((HZ_f + A_f)/10), with NoiseModelling's octave A-weighting (the same as
:func:`hvsumo.octaves.octave_a_weighting`), is the element's ``LWeq_dBA`` in
``point_source_map.csv``: CNOSSOS-EU is defined per octave band, and the paper's third-octave
model reaches the octaves through :func:`hvsumo.octaves.third_octaves_to_octaves`, which keeps
the A-weighted energy.
"""

from __future__ import annotations

import json
import os
import shutil
import uuid
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from hvsumo.errors import InputError, describe, require_columns
from hvsumo.octaves import OCTAVE_BANDS_HZ
from hvsumo.run.runner import ELEMENT_EMISSION_FILE
from hvsumo.run.sinks import ELEMENT_BAND_COLUMNS as LW_COLUMNS

#: The folder a run with ``[output] noisemodelling = true`` writes the tables into.
NOISEMODELLING_DIR = "noisemodelling"
#: The files written, and the tables they are for in NoiseModelling.
SOURCES_GEOM_FILE = "SOURCES_GEOM.geojson"
SOURCES_EMISSION_FILE = "SOURCES_EMISSION.csv"
MANIFEST_FILE = "noisemodelling.json"
#: The NoiseModelling version whose tables these are.
NOISEMODELLING_VERSION = "6.0.1"
#: NoiseModelling's band columns.
HZ_COLUMNS = tuple(f"HZ{f}" for f in OCTAVE_BANDS_HZ)
#: A band without energy (−inf in ``element_emission.parquet``), written as this level [dB]
#: (10^−9.9 pW): NoiseModelling reads numbers, and it adds nothing to any other band.
SILENT_BAND_DB = -99.0
#: ``element_emission.parquet``'s columns that are not the element's key.
VALUE_COLUMNS = ("period_start_s", "period_s", "x_m", "y_m", "z_m", "part", "source_height_m",
                 *LW_COLUMNS)


def period_names(start_s) -> np.ndarray:
    """NoiseModelling's ``PERIOD`` of each period: its start [s] as text, ``"3600"`` (``"0.5"``
    for a start that is not a whole second)."""
    start = np.asarray(start_s, float)
    return np.array([str(int(s)) if s.is_integer() else repr(float(s)) for s in start],
                    dtype=object)


def noisemodelling_tables(emission: pd.DataFrame,
                          source: str = ELEMENT_EMISSION_FILE) -> tuple[pd.DataFrame,
                                                                        pd.DataFrame]:
    """``element_emission.parquet``'s table as NoiseModelling's two source tables.

    Parameters
    ----------
    emission : pandas.DataFrame
        One row per (period, element, part[, height]): :data:`VALUE_COLUMNS` (``x_m``, ``y_m``,
        ``z_m``: the element's middle at the road surface, network coordinates [m];
        ``source_height_m`` above it [m]; ``LW_<f>Hz_dB`` [dB re 1 pW], −inf in a band without
        energy, written as :data:`SILENT_BAND_DB`) and the element's key columns (every other
        column).
    source : str
        The file named in errors.

    Returns
    -------
    sources : pandas.DataFrame
        One row per (element, part, height): ``PK`` (1 … n, in the order of the keys), the
        key columns upper-cased, ``PART``, ``HEIGHT_M``, ``Z_ROAD_M``, and ``x_m``, ``y_m``
        (network coordinates [m], for the geometry).
    levels : pandas.DataFrame
        One row per source and period: ``IDSOURCE``, ``PERIOD`` (:func:`period_names`),
        ``HZ63`` … ``HZ8000`` [dB], sorted by period then ``IDSOURCE``.

    Raises
    ------
    InputError
        For a missing column, a table without key columns, a level that is NaN or +inf, or an
        element part whose position differs between periods.
    """
    require_columns(emission, VALUE_COLUMNS, source)
    keys = [c for c in emission.columns if c not in VALUE_COLUMNS]
    if not keys:
        raise InputError("no element key columns (expected e.g. edge, lane_id, pos_m or "
                         "source_m besides " + ", ".join(VALUE_COLUMNS) + ")", source)
    bands = emission[list(LW_COLUMNS)].to_numpy(float)
    bad = np.isnan(bands) | (bands == np.inf)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise InputError(f"{LW_COLUMNS[col]}: expected a level [dB] or -inf (no energy), got "
                         f"{bands[row, col]!r} (row {row})", source)
    bands = np.maximum(bands, SILENT_BAND_DB)
    by = [*keys, "part", "source_height_m"]
    pk = emission.groupby(by, sort=True, dropna=False).ngroup().to_numpy() + 1
    first = emission.assign(_pk=pk).drop_duplicates("_pk").sort_values("_pk")
    spread = emission.assign(_pk=pk).groupby("_pk")[["x_m", "y_m", "z_m"]].agg(np.ptp)
    if (spread.to_numpy() > 1e-6).any():
        raise InputError("an element part's x_m, y_m, z_m differ between periods; expected "
                         "one position per element", source)
    sources = pd.DataFrame({"PK": first["_pk"].to_numpy(np.int64)})
    for key in keys:
        sources[key.upper()] = first[key].to_numpy()
    sources["PART"] = first["part"].astype(str).to_numpy()
    sources["HEIGHT_M"] = first["source_height_m"].to_numpy(float)
    sources["Z_ROAD_M"] = first["z_m"].to_numpy(float)
    sources["x_m"] = first["x_m"].to_numpy(float)
    sources["y_m"] = first["y_m"].to_numpy(float)
    start = emission["period_start_s"].to_numpy(float)
    levels = pd.DataFrame({"IDSOURCE": pk.astype(np.int64), "PERIOD": period_names(start)})
    for name, column in zip(HZ_COLUMNS, bands.T, strict=True):
        levels[name] = column
    order = np.lexsort((pk, start))
    return sources, levels.iloc[order].reset_index(drop=True)


def _geometry_layer(sources: pd.DataFrame, net_file: str | Path | None):
    """*sources* as a GeoDataFrame of 3-D points (x, y projected where the network has a
    projection, Z = ``HEIGHT_M``), and the CRS's description for the manifest."""
    import geopandas as gpd

    from hvsumo.run.gis import network_projection

    crs, offset = network_projection(net_file) if net_file is not None else (None, (0.0, 0.0))
    x = sources["x_m"].to_numpy(float) - offset[0]
    y = sources["y_m"].to_numpy(float) - offset[1]
    layer = gpd.GeoDataFrame(sources.drop(columns=["x_m", "y_m"]),
                             geometry=gpd.points_from_xy(x, y, sources["HEIGHT_M"]), crs=crs)
    described = {
        "srid": None if crs is None else crs.to_epsg(),
        "crs_wkt": None if crs is None else crs.to_wkt(),
        "coordinates": "network coordinates (the network has no projection) [m]"
        if crs is None else "the network's projection: network − netOffset [m]",
        "net_offset_m": list(offset),
    }
    return layer, described


def _periods(emission: pd.DataFrame) -> list[dict]:
    """Each PERIOD's start and length [s], in order of start."""
    periods = emission[["period_start_s", "period_s"]].drop_duplicates().sort_values(
        "period_start_s")
    names = period_names(periods["period_start_s"])
    return [{"PERIOD": name, "start_s": float(start), "period_s": float(length)}
            for name, start, length in zip(names, periods["period_start_s"],
                                           periods["period_s"], strict=True)]


def _check_out(out: Path) -> None:
    """Raise InputError unless *out* is missing or an empty folder."""
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise InputError("expected a new or empty folder for the NoiseModelling tables",
                         str(out))


def write_noisemodelling(emission: pd.DataFrame, out: str | Path,
                         net_file: str | Path | None = None,
                         metadata: dict[str, str] | None = None,
                         source: str = ELEMENT_EMISSION_FILE, replace: bool = False) -> Path:
    """Write NoiseModelling's ``SOURCES_GEOM`` and ``SOURCES_EMISSION`` for a run's emission.

    Parameters
    ----------
    emission : pandas.DataFrame
        ``element_emission.parquet``'s table (:func:`noisemodelling_tables`).
    out : str or pathlib.Path
        A new or empty folder (with *replace*: any folder, replaced); it appears whole (written
        beside it, then renamed) or not at all.
    net_file : str or pathlib.Path, optional
        The run's ``.net.xml``, whose ``<location>`` gives the projection; None: network
        coordinates.
    metadata : dict, optional
        The run's metadata (seed, scenario, versions), recorded in ``noisemodelling.json``.
    source : str
        The input named in errors.
    replace : bool
        Replace an *out* that holds files (a run writing into its own folder again).

    Returns
    -------
    pathlib.Path
        *out*, holding :data:`SOURCES_GEOM_FILE`, :data:`SOURCES_EMISSION_FILE` and
        :data:`MANIFEST_FILE`.

    Raises
    ------
    InputError
        For an *out* that is a file or a folder with files in it, or a bad table or net file.
    """
    out = Path(out)
    if not replace:
        _check_out(out)
    sources, levels = noisemodelling_tables(emission, source)
    layer, crs = _geometry_layer(sources, net_file)
    manifest = {
        "noisemodelling_version": NOISEMODELLING_VERSION,
        "tables": {"SOURCES_GEOM": SOURCES_GEOM_FILE, "SOURCES_EMISSION": SOURCES_EMISSION_FILE},
        **crs,
        "z": "THE_GEOM's Z is the source's height above the road surface (HEIGHT_M) [m]; "
             "NoiseModelling adds its DEM's ground (confSourcesZIsAltitude = false); Z_ROAD_M "
             "is the road surface's altitude (network z) [m]",
        "levels": "HZ63 ... HZ8000: unweighted octave-band sound power L_W of the point source "
                  "over the period [dB re 1 pW]",
        "sources": len(sources), "rows": len(levels),
        "periods": _periods(emission),
        "run": dict(metadata or {}),
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp"
    try:
        tmp.mkdir()  # the permissions of a normally made folder (0777 less the umask)
        with warnings.catch_warnings():
            # no CRS is deliberate on a net without projection; pyogrio warns about it
            warnings.filterwarnings("ignore", message="'crs' was not provided")
            layer.to_file(tmp / SOURCES_GEOM_FILE, driver="GeoJSON", engine="pyogrio",
                          layer="SOURCES_GEOM", geometry_type="Point Z")
        levels.to_csv(tmp / SOURCES_EMISSION_FILE, index=False)
        (tmp / MANIFEST_FILE).write_text(json.dumps(manifest, indent=2) + "\n")
        old = tmp.with_suffix(".old")
        if replace and out.exists():
            os.replace(out, old)
        os.replace(tmp, out)  # onto a missing or empty folder
    except OSError as err:
        raise InputError(f"cannot write the NoiseModelling tables ({describe(err)})",
                         str(out)) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.rmtree(tmp.with_suffix(".old"), ignore_errors=True)
    return out


def export_noisemodelling(run_dir: str | Path, out: str | Path) -> Path:
    """``hvsumo export-noisemodelling``: a run folder's ``element_emission.parquet`` as
    NoiseModelling's tables in *out* (:func:`write_noisemodelling`), in the projection of the
    network its ``summary.json`` names.

    Raises
    ------
    InputError
        For a run folder without ``element_emission.parquet`` or ``summary.json`` (or without
        its ``network``), and as :func:`write_noisemodelling`.
    """
    from hvsumo.trace import read_trace_metadata

    run_dir = Path(run_dir)
    path = run_dir / ELEMENT_EMISSION_FILE
    if not path.is_file():
        raise InputError("not found; expected a run folder whose run wrote it (hvsumo run)",
                         str(path))
    _check_out(Path(out))
    summary_path = run_dir / "summary.json"
    try:
        net_file = json.loads(summary_path.read_text())["network"]
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise InputError(f"expected the run's summary with its 'network' ({describe(err)})",
                         str(summary_path)) from None
    try:
        emission = pd.read_parquet(path)
    except (OSError, ValueError) as err:
        raise InputError(f"not a readable Parquet table ({describe(err)})", str(path)) from None
    return write_noisemodelling(emission, out, net_file, read_trace_metadata(path), str(path))
