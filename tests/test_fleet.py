"""Fleet presets: the documented dict and overrides."""

import pytest

from hvsumo import PRESETS, InputError, preset
from hvsumo.dynamics import crawl_speed

REQUIRED = ["rigid-3", "semi-6", "b-double-9", "b-double-9-hml", "a-double-11", "b-triple-12",
            "ab-triple-14"]


def test_required_presets_exist():
    assert set(REQUIRED) <= set(PRESETS)


def test_masses_are_australian_general_mass_limits():
    # shared/reference/truck_dynamics.md: GML = sum of axle-group limits
    gml_t = {"rigid-3": 22.5, "semi-6": 42.5, "b-double-9": 62.5, "a-double-11": 79.0,
             "b-triple-12": 82.5, "ab-triple-14": 99.0, "b-double-9-hml": 68.0}
    for name, t in gml_t.items():
        assert PRESETS[name].mass_kg == pytest.approx(1000 * t)


def test_paper_truck_is_6_4_kw_per_t():
    assert PRESETS["b-double-9"].power_to_mass_kw_per_t == pytest.approx(6.4)
    assert PRESETS["b-double-9"].axles == 9


def test_heavier_combinations_crawl_slower_on_8pct():
    # lower kW/t → lower crawl speed (power dominates at crawl speed)
    names = sorted(PRESETS, key=lambda n: PRESETS[n].power_to_mass_kw_per_t)
    speeds = [float(crawl_speed(PRESETS[n], 0.08)) for n in names]
    assert speeds == sorted(speeds)


def test_override_and_unknown_names():
    assert preset("b-double-9", mass_kg=68000).mass_kg == 68000
    with pytest.raises(InputError, match="did you mean 'b-double-9'"):
        preset("b-dubble-9")
    with pytest.raises(InputError, match="did you mean 'mass_kg'"):
        preset("b-double-9", mas_kg=1)
