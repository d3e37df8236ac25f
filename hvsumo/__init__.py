"""hvsumo: heavy vehicles that climb grades like real trucks in Eclipse SUMO, and their noise.

The models (:mod:`hvsumo.dynamics`, :mod:`hvsumo.emission`, :mod:`hvsumo.profile`) are pure
numpy functions in SI units; :mod:`hvsumo.control` binds them to a running libsumo simulation.
"""

import os

# Arrow's system allocator (glibc's malloc) rather than its default (mimalloc), in both processes of
# a run (the child that steps SUMO inherits the variable): SUMO's Parquet FCD writer (libsumo's
# Arrow), the controller's log and the passes then allocate from glibc, whose large blocks
# hvsumo.allocator returns to the OS when freed and whose free heap pages it trims. Measured on
# the 6 h peak of the day scenario: the stepping process 358 MiB against 519 MiB with mimalloc.
# Set before pyarrow is first imported; an explicit ARROW_DEFAULT_MEMORY_POOL wins.
os.environ.setdefault("ARROW_DEFAULT_MEMORY_POOL", "system")

import importlib

#: The package's top-level names and their modules, imported on first use (PEP 562): the
#: process that steps SUMO imports hvsumo.stepping without pandas and the models.
_EXPORTS = {
    "cortn_l10": "hvsumo.cortn", "cortn_l10_18h": "hvsumo.cortn",
    "TruckSpec": "hvsumo.dynamics", "crawl_speed": "hvsumo.dynamics",
    "full_throttle_acceleration": "hvsumo.dynamics", "InputError": "hvsumo.errors",
    "PRESETS": "hvsumo.fleet", "preset": "hvsumo.fleet", "GradeProfile": "hvsumo.profile",
    "noise_profile": "hvsumo.profile", "solve_fleet": "hvsumo.profile",
    "speed_profile": "hvsumo.profile",
}

__version__ = "0.1.0"

__all__ = [
    "PRESETS",
    "GradeProfile",
    "InputError",
    "TruckSpec",
    "cortn_l10",
    "cortn_l10_18h",
    "crawl_speed",
    "full_throttle_acceleration",
    "noise_profile",
    "preset",
    "solve_fleet",
    "speed_profile",
]


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module 'hvsumo' has no attribute {name!r}")
    value = getattr(importlib.import_module(_EXPORTS[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
