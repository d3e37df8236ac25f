"""Heights above the road of a vehicle's two noise sources: rolling (tyre–road) and engine
(propulsion), by SUMO vClass.

The propagation puts each part of a vehicle's sound power (:class:`VehicleEmission`'s
``rolling_w`` and ``engine_w``) at its own point source on the lane's centre line, this high
above the road surface [m]. Defaults, per vClass (:data:`DEFAULT_SOURCE_HEIGHTS_M`):

* every light vClass (passenger, taxi, motorcycle, emergency, …): rolling 0.01 m, engine
  0.30 m — the two point sources of a light vehicle in Harmonoise and Nord2000 (Jonasson, H. G.,
  *Acoustical source modelling of road vehicles*, Acta Acustica united with Acustica 93 (2007)
  173–184: 0.01 m and 0.30 m for light, 0.01 m and 0.75 m for heavy vehicles; rolling noise
  80 %/20 % and propulsion 20 %/80 % between the lower and the upper source). hvsumo puts each
  part whole at the source that holds most of it;
* ``delivery``, ``bus``, ``coach``: rolling 0.01 m, engine 0.75 m (Harmonoise/Nord2000's
  heavy-vehicle upper source: an engine under the floor or at the rear, no exhaust stack);
* ``truck``, ``trailer``: rolling 0.01 m, engine 3.66 m — FHWA TNM's upper heavy-truck
  subsource (12 ft, about half of a heavy truck's source strength: the exhaust stack; FHWA TNM
  Technical Manual, FHWA-PD-96-010, 1998, §2.1.1), taken for the vertical exhaust stack of an
  Australian prime mover or rigid truck (hvsumo's assumption, as for
  :class:`hvsumo.dynamics.TruckSpec`'s ``engine_source_height_m``, whose default it is).

A scenario changes them per vClass in ``[emission.source_heights]``; the trucks hvsumo drives
take theirs from their TruckSpec (``rolling_source_height_m``, ``engine_source_height_m``).
"""

from __future__ import annotations

from collections.abc import Mapping

#: (rolling, engine) source heights above the road [m] of a light vehicle (Harmonoise/Nord2000).
LIGHT_SOURCE_HEIGHTS_M = (0.01, 0.30)
#: ... of a heavy vehicle without an exhaust stack (Harmonoise/Nord2000's heavy vehicle).
HEAVY_SOURCE_HEIGHTS_M = (0.01, 0.75)
#: ... of a truck with a vertical exhaust stack (TNM's 3.66 m upper heavy-truck subsource).
STACK_SOURCE_HEIGHTS_M = (0.01, 3.66)
#: vClass → (rolling_m, engine_m) where it differs from :data:`LIGHT_SOURCE_HEIGHTS_M`.
DEFAULT_SOURCE_HEIGHTS_M: Mapping[str, tuple[float, float]] = {
    "delivery": HEAVY_SOURCE_HEIGHTS_M, "bus": HEAVY_SOURCE_HEIGHTS_M,
    "coach": HEAVY_SOURCE_HEIGHTS_M, "truck": STACK_SOURCE_HEIGHTS_M,
    "trailer": STACK_SOURCE_HEIGHTS_M}
#: The highest source height accepted [m] (as TruckSpec's engine_source_height_m).
MAX_SOURCE_HEIGHT_M = 6.0


def source_heights(vclass: str, overrides: Mapping[str, tuple[float, float]] | None = None
                   ) -> tuple[float, float]:
    """(rolling_m, engine_m) [m] above the road of a vehicle of SUMO vClass *vclass*.

    *overrides* (a scenario's ``[emission.source_heights]``: vClass → (rolling_m, engine_m))
    win over :data:`DEFAULT_SOURCE_HEIGHTS_M`; any other vClass is light
    (:data:`LIGHT_SOURCE_HEIGHTS_M`).
    """
    if overrides and vclass in overrides:
        return tuple(overrides[vclass])
    return DEFAULT_SOURCE_HEIGHTS_M.get(vclass, LIGHT_SOURCE_HEIGHTS_M)
