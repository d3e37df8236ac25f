"""Reading a SUMO network (with sumolib; its projection and offset from its ``<location>``),
with one-line errors naming the file."""

from __future__ import annotations

import gzip
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from hvsumo.errors import InputError, describe


def read_net(net_path: str | Path, with_internal: bool = False):
    """The sumolib net of *net_path* (its normal edges; the junctions' internal edges too with
    *with_internal*, which a big net's parse takes most of its time for).

    Raises
    ------
    InputError
        If the file is missing or not a SUMO network, on one line naming it.
    """
    net_path = Path(net_path)
    if not net_path.is_file():
        raise InputError("network file not found; expected a SUMO .net.xml", str(net_path))
    try:
        net = sumolib_net().readNet(str(net_path), withInternal=with_internal)
    except Exception as err:  # sumolib raises SAX, Key and Value errors on foreign XML
        raise InputError(f"not a SUMO .net.xml ({describe(err)})", str(net_path)) from None
    if not [e for e in net.getEdges(withInternal=False) if e.getFunction() == ""]:
        raise InputError("no normal edges in the network; expected a SUMO .net.xml",
                         str(net_path))
    return net


def sumolib_net():
    """sumolib's network reader (``sumolib.net``), imported without pyproj.

    sumolib imports pyproj where it is installed (0.06-0.1 s, before SUMO can start) for its
    geo-coordinate methods, which hvsumo never calls (its own transforms import pyproj where
    they need it): pyproj is hidden while sumolib is imported, and sumolib takes that as pyproj
    missing; it is importable again afterwards.
    """
    if "sumolib.net" not in sys.modules and "pyproj" not in sys.modules:
        sys.modules["pyproj"] = None  # an import of it raises ImportError
        try:
            import sumolib.net
        finally:
            del sys.modules["pyproj"]
    import sumolib.net

    return sumolib.net


def _open_xml(path: Path):
    """*path* opened for reading as bytes, gunzipped if it is gzip (by its magic bytes)."""
    with path.open("rb") as f:
        gzipped = f.read(2) == b"\x1f\x8b"
    return gzip.open(path, "rb") if gzipped else path.open("rb")


def _location(net_file: Path) -> dict[str, str] | None:
    """The attributes of the first ``<location>`` element of *net_file*, or None if it has none.

    Parses only up to that element (SUMO writes it first), clearing what it has read.
    """
    try:
        with _open_xml(net_file) as f:
            root = None
            for event, elem in ET.iterparse(f, events=("start", "end")):
                if root is None:
                    root = elem
                if elem.tag.rpartition("}")[2] == "location":
                    return dict(elem.attrib)
                if event == "end" and root is not None:
                    root.clear()  # keep memory flat on a big net without a <location>
    except FileNotFoundError:
        raise InputError("network file not found; expected a SUMO .net.xml",
                         str(net_file)) from None
    except (ET.ParseError, OSError, EOFError) as err:
        raise InputError(f"not a SUMO .net.xml ({describe(err)})", str(net_file)) from None
    return None


def network_crs(net_file: str | Path) -> tuple[str | None, tuple[float, float]]:
    """The projection and offset of a SUMO network, from its ``<location>`` element.

    Parameters
    ----------
    net_file : str or pathlib.Path
        A SUMO ``.net.xml`` (or gzipped ``.net.xml.gz``). Only the file's start is read.

    Returns
    -------
    crs : str or None
        The element's ``projParameter`` (a PROJ string such as ``+proj=utm +zone=56 +south
        +ellps=GRS80 +units=m +no_defs``, or any other input :func:`pyproj.CRS.from_user_input`
        takes); None when it is ``!``, empty or missing (the network has no projection).
    net_offset : tuple of float
        ``netOffset`` (x, y) [m]; (0, 0) when missing. SUMO's network coordinates are the
        projected coordinates plus this offset, so projected = network − net_offset.

    Raises
    ------
    InputError
        If the file is missing, is not XML, or its ``netOffset`` is not two finite numbers.
    """
    net_file = Path(net_file)
    attrs = _location(net_file) or {}
    proj = attrs.get("projParameter", "").strip()
    crs = None if proj in ("", "!") else proj
    text = attrs.get("netOffset", "0,0")
    try:
        offset = tuple(float(v) for v in text.split(","))
    except ValueError:
        offset = ()
    if len(offset) != 2 or not all(math.isfinite(v) for v in offset):
        raise InputError(f"location netOffset: expected 'x,y' in metres, got {text!r}",
                         str(net_file))
    return crs, (offset[0], offset[1])
