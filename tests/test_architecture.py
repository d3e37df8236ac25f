"""The layers of the README's Architecture section, checked against the imports.

Each module of hvsumo/ belongs to one layer; it may import (at module level or inside a
function) only from its own layer and the layers above it. The table here is the README's list.
"""

import ast
import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "hvsumo"

#: Layer → its modules (a name ending in ".*" is every module of that subpackage).
LAYERS = {
    1: ["errors", "lazy", "decibel", "octaves", "grouping", "dynamics", "braking", "fleet",
        "profile", "propagation", "cortn", "metrics", "pointsources", "element_emission",
        "noise_map", "vehicle_stats", "elevation", "terrain", "ground_areas", "screening",
        "road_attenuation", "emission.*"],
    2: ["bundled", "files", "trace", "sumo_inputs", "scenario", "studies.study", "processes",
        "interrupts", "allocator", "proj_data", "terrain_file", "site_inputs",
        "toml_table"],
    3: ["sumo.*"],
    4: ["run.*", "plots.*"],
    5: ["cli", "studies.batch", "studies.results", "studies.compare"],
}


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def _layer(module: str) -> int | None:
    for layer, names in LAYERS.items():
        for name in names:
            if module == name or (name.endswith(".*") and module.startswith(name[:-1])):
                return layer
    return None


def _imports(path: Path, modules: dict[str, Path]) -> set[str]:
    """The hvsumo modules *path* imports (``from hvsumo import plots`` is hvsumo.plots)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("hvsumo"):
            base = node.module.removeprefix("hvsumo").lstrip(".")
            for alias in node.names:
                sub = f"{base}.{alias.name}".lstrip(".")
                found.add(sub if sub in modules else base)
        elif isinstance(node, ast.Import):
            found |= {a.name.removeprefix("hvsumo").lstrip(".") for a in node.names
                      if a.name.startswith("hvsumo")}
    return found


def test_every_module_has_a_layer():
    packages = {name for name, path in _modules().items() if path.name == "__init__.py"}
    unplaced = [m for m in _modules() if _layer(m) is None and m not in packages]
    assert not unplaced, f"modules in no layer of the README: {unplaced}"


def test_each_module_imports_only_from_its_layer_and_the_layers_above():
    modules = _modules()
    wrong = []
    for name, path in modules.items():
        if path.name == "__init__.py":  # a package's re-exports are imported on first use
            continue
        own = _layer(name)
        for imported in _imports(path, modules) - {"", name}:
            layer = _layer(imported)
            if layer is not None and layer > own:
                wrong.append(f"{name} (layer {own}) imports {imported} (layer {layer})")
    assert not wrong, "\n".join(wrong)


def test_the_readme_names_each_module_in_its_layer():
    """The README's numbered layer list names every module of this table in the same layer
    (``studies.study`` as ``studies/study``, ``sumo.*`` as ``sumo/``)."""
    readme = (PACKAGE.parent / "README.md").read_text()
    section = readme[readme.index("Layers: each module"):readme.index("### One run")]
    paragraphs = dict(re.findall(r"^(\d)\. (.*?)(?=^\d\. |\Z)", section, re.M | re.S))
    missing = []
    for layer, names in LAYERS.items():
        text = " ".join(paragraphs[str(layer)].split())
        for name in names:
            spelled = name.replace(".*", "/").replace(".", "/")
            if f"`{spelled}`" not in text:
                missing.append(f"{spelled} (layer {layer})")
    assert not missing, f"the README's layers do not name: {missing}"
