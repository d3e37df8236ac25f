"""TruckSpec's noise source heights: rolling near the tyre–road contact, engine at the stack."""

import pytest

from hvsumo.dynamics import TruckSpec
from hvsumo.errors import InputError
from hvsumo.fleet import PRESETS, preset


def test_presets_put_rolling_at_the_road_and_the_engine_up_the_stack():
    for spec in PRESETS.values():
        assert spec.rolling_source_height_m == pytest.approx(0.01)
        assert spec.engine_source_height_m == pytest.approx(3.66)  # TNM's 12 ft


def test_heights_can_be_set_and_are_checked():
    assert preset("b-double-9", engine_source_height_m=4.0).engine_source_height_m == 4.0
    with pytest.raises(InputError, match=r"engine_source_height_m: expected in \[0, 6\]"):
        TruckSpec("x", mass_kg=40000, power_kw=400, axles=6, length_m=19,
                  engine_source_height_m=-1)
    with pytest.raises(InputError, match=r"rolling_source_height_m: expected in \[0, 2\]"):
        preset("semi-6", rolling_source_height_m=3)


def test_sumo_vehicles_take_their_heights_by_vclass():
    # the defaults of hvsumo.emission.heights (Harmonoise/Nord2000's light 0.01/0.30 m and
    # heavy 0.01/0.75 m; TNM's 3.66 m stack for trucks), [emission.source_heights] over them;
    # driven trucks from their TruckSpec, whatever their vClass
    from hvsumo.emission import EmissionSpec
    from hvsumo.scenario import emission_spec
    from hvsumo.sumo_inputs import VType, VTypeCatalogue, resolve_vehicle_types

    assert EmissionSpec().heights("passenger") == (0.01, 0.30)
    assert EmissionSpec().heights("motorcycle") == (0.01, 0.30)
    assert EmissionSpec().heights("bus") == (0.01, 0.75)
    assert EmissionSpec().heights("trailer") == (0.01, 3.66)
    spec = emission_spec({"source_heights": {"bus": {"engine_m": 1.2},
                                             "trailer": {"rolling_m": 0.05}}}, "s.toml")
    assert spec.heights("bus") == (0.01, 1.2) and spec.heights("trailer") == (0.05, 3.66)
    catalogue = VTypeCatalogue({
        "coach": VType("coach", "coach", None, None), "hgv": VType("hgv", "trailer", 9, None),
        "moto": VType("moto", "motorcycle", None, None)}, {})
    types = resolve_vehicle_types(
        {"bd": preset("b-double-9", engine_source_height_m=4.2)}, {},
        {"car": {}, "van": {"vClass": "delivery"}}, catalogue)
    assert types.source_heights(spec) == {
        "bd": (0.01, 4.2), "car": (0.01, 0.30), "van": (0.01, 0.75),
        "coach": (0.01, 0.75), "hgv": (0.05, 3.66), "moto": (0.01, 0.30)}
