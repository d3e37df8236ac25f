"""One interface for every emission model: the rows a model is given, what it returns, the
registry that selects it by name.

An emission model is a function ``model(rows, spec, octaves=False, bands=False)`` of

* ``rows`` (:class:`VehicleRows`): per vehicle-step its speed [m/s], heavy flag, axles [-],
  engine load [0..1], grade in the direction of travel [-] and the ΔL of a loud engine brake
  where one works [dB];
* ``spec`` (:class:`EmissionSpec`): the model's settings, one documented spec for every model
  (a scenario's or a study's ``[emission]`` table);

returning a :class:`VehicleEmission`: the rolling (tyre/road) and engine (propulsion) A-weighted
sound power levels and their total, with *octaves* the two parts' sound power per octave band
63 Hz – 8 kHz (what propagation needs), with *bands* the total per band of the model's own
bands (:attr:`EmissionModel.band_hz`).

The built-in models are registered by :mod:`hvsumo.emission`: ``"nord2000"`` (the paper's:
Nord2000 rolling with the axle term, TNM full-throttle engine by the engine load,
:func:`hvsumo.emission.paper.paper_emission`) and ``"cnossos"`` (CNOSSOS-EU,
:func:`hvsumo.emission.cnossos.cnossos_emission`). A user's model is registered with
:func:`register_emission_model` before the scenario that names it is loaded, or given to
:class:`EmissionSpec` as an :class:`EmissionModel` from Python.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from hvsumo.decibel import energetic_sum, to_energy, to_level
from hvsumo.emission.heights import source_heights
from hvsumo.octaves import OCTAVE_BANDS_HZ, octave_a_weighting

#: The emission model of a run or study that names none: the paper's.
DEFAULT_EMISSION_MODEL = "nord2000"


@dataclass(frozen=True)
class VehicleRows:
    """What an emission model is told of each vehicle-step, shape (n,) each, SI units.

    Attributes
    ----------
    speed : numpy.ndarray
        Speed [m/s].
    heavy : numpy.ndarray
        bool: a heavy vehicle (the model's heavy category), else a light one.
    axles : numpy.ndarray
        Number of axles [-] (heavy vehicles; 4 for light ones).
    engine_load : numpy.ndarray
        Tractive force used / full-throttle tractive force [0..1]
        (:func:`hvsumo.dynamics.engine_load`; 1 at full throttle, 0 for light vehicles and
        SUMO-driven trucks).
    grade : numpy.ndarray
        Grade in the direction of travel [-], positive uphill.
    engine_brake_db : numpy.ndarray
        ΔL of a loud engine brake where one works [dB], else 0.
    """

    speed: np.ndarray
    heavy: np.ndarray
    axles: np.ndarray
    engine_load: np.ndarray
    grade: np.ndarray
    engine_brake_db: np.ndarray

    @classmethod
    def of(cls, speed: ArrayLike, heavy: ArrayLike = True, axles: ArrayLike = 4.0,
           engine_load: ArrayLike = 0.0, grade: ArrayLike = 0.0,
           engine_brake_db: ArrayLike = 0.0) -> VehicleRows:
        """Rows from arrays or scalars, broadcast to the shape of *speed* (1-D)."""
        v = np.atleast_1d(np.asarray(speed, float))
        return cls(v, *(np.broadcast_to(np.asarray(x, dtype), v.shape) for x, dtype in (
            (heavy, bool), (axles, float), (engine_load, float), (grade, float),
            (engine_brake_db, float))))

    def __len__(self) -> int:
        return len(self.speed)


@dataclass(frozen=True)
class VehicleEmission:
    """What an emission model gives for :class:`VehicleRows`.

    Attributes
    ----------
    rolling_dBA, engine_dBA, total_dBA : numpy.ndarray
        A-weighted sound power level L_WA of the rolling part, the engine (propulsion) part and
        their energetic sum [dB(A) re 1 pW], shape (n,).
    rolling_w, engine_w : numpy.ndarray or None
        With ``octaves``: the two parts' unweighted sound power per octave band 63 Hz – 8 kHz
        W_k = 10^(L_W,k/10) [pW], shape (n, 8), bands
        :data:`~hvsumo.octaves.OCTAVE_BANDS_HZ`.
    bands : numpy.ndarray or None
        With ``bands``: the total unweighted L_W per band of the model [dB re 1 pW], shape
        (n, len(band_hz)).
    """

    rolling_dBA: np.ndarray
    engine_dBA: np.ndarray
    total_dBA: np.ndarray
    rolling_w: np.ndarray | None = None
    engine_w: np.ndarray | None = None
    bands: np.ndarray | None = None


ModelFunction = Callable[..., VehicleEmission]


@dataclass(frozen=True)
class EmissionModel:
    """A registered emission model: its *name*, its *function* (the module notes) and the centre
    frequencies [Hz] of the bands its ``bands`` output holds."""

    name: str
    function: ModelFunction = field(repr=False)
    band_hz: tuple[float, ...] = OCTAVE_BANDS_HZ

    def __call__(self, rows: VehicleRows, spec: EmissionSpec, octaves: bool = False,
                 bands: bool = False) -> VehicleEmission:
        return self.function(rows, spec, octaves=octaves, bands=bands)


@dataclass(frozen=True)
class EmissionSpec:
    """The emission model of a run or a study (the ``[emission]`` table) and its settings.

    Attributes
    ----------
    model : str or EmissionModel
        A registered model's name (:func:`emission_models`): ``"nord2000"``, the paper's
        (Nord2000 rolling with the axle term, TNM full-throttle engine by the engine load), or
        ``"cnossos"`` (CNOSSOS-EU); or, from Python, an :class:`EmissionModel`.
    coefficients : {"2021", "2015"}
        CNOSSOS-EU: Table F-1 of Directive (EU) 2015/996 ("2015") or as amended by Delegated
        Directive (EU) 2021/1226 ("2021").
    temperature_c : float
        CNOSSOS-EU: air temperature of the rolling-noise correction [°C] (Eq. 2.2.10).
    gradient_correction : bool
        CNOSSOS-EU: the road-gradient correction on propulsion (Eqs. 2.2.13–2.2.16).
    source_heights : tuple of (str, float, float)
        (vClass, rolling_m, engine_m): the heights above the road of the rolling and engine
        sources [m] of SUMO's vehicles of that vClass, over the defaults of
        :mod:`hvsumo.emission.heights` (``[emission.source_heights]``; every model).
    """

    model: str | EmissionModel = DEFAULT_EMISSION_MODEL
    coefficients: str = "2021"
    temperature_c: float = 20.0
    gradient_correction: bool = True
    source_heights: tuple[tuple[str, float, float], ...] = ()

    @property
    def emission_model(self) -> EmissionModel:
        """The model itself (:func:`emission_model`)."""
        return emission_model(self.model)

    def heights(self, vclass: str) -> tuple[float, float]:
        """(rolling_m, engine_m) [m] of a vehicle of *vclass* (:func:`~hvsumo.emission.heights
        .source_heights` with this spec's overrides)."""
        return source_heights(vclass, {v: (r, e) for v, r, e in self.source_heights})


_MODELS: dict[str, EmissionModel] = {}


def register_emission_model(name: str, function: ModelFunction,
                            band_hz: tuple[float, ...] = OCTAVE_BANDS_HZ) -> EmissionModel:
    """Register *function* as the emission model *name* (replacing one of that name).

    Parameters
    ----------
    name : str
        What a scenario's ``[emission] model`` calls it.
    function : callable
        ``function(rows, spec, octaves=False, bands=False) -> VehicleEmission`` (module notes).
    band_hz : tuple of float
        Centre frequencies [Hz] of its ``bands`` output (default: the octaves 63 Hz – 8 kHz).

    Returns
    -------
    EmissionModel
    """
    model = EmissionModel(name, function, tuple(band_hz))
    _MODELS[name] = model
    return model


def emission_models() -> tuple[str, ...]:
    """The names of the registered models, the default (:data:`DEFAULT_EMISSION_MODEL`) first."""
    return tuple(sorted(_MODELS, key=lambda name: name != DEFAULT_EMISSION_MODEL))


def emission_model(model: str | EmissionModel) -> EmissionModel:
    """The registered model *model* (a name), or *model* itself if it is one.

    Raises
    ------
    KeyError
        For a name that is not registered.
    """
    if isinstance(model, EmissionModel):
        return model
    if model not in _MODELS:
        raise KeyError(f"emission model {model!r} is not registered; expected one of "
                       f"{', '.join(_MODELS)}")
    return _MODELS[model]


def vehicle_emission(rows: VehicleRows, spec: EmissionSpec | None = None, octaves: bool = False,
                     bands: bool = False) -> VehicleEmission:
    """The emission of *rows* under *spec*'s model (default: the paper's, ``"nord2000"``)."""
    spec = spec or EmissionSpec()
    return emission_model(spec.model)(rows, spec, octaves=octaves, bands=bands)


def octave_power_emission(rolling_w: np.ndarray, engine_w: np.ndarray,
                          bands: bool = False) -> VehicleEmission:
    """The :class:`VehicleEmission` of octave-band sound powers: for models defined per octave.

    Parameters
    ----------
    rolling_w, engine_w : numpy.ndarray
        Sound power per octave band 63 Hz – 8 kHz [pW], shape (n, 8).
    bands : bool
        Also the total L_W per octave band [dB re 1 pW], shape (n, 8).

    Returns
    -------
    VehicleEmission
        L_WA = 10·lg Σ_k W_k·10^(A_k/10) [dB(A) re 1 pW] of each part with the octave
        A-weighting A_k (IEC 61672-1), their energetic sum, and the powers themselves.
    """
    weights = to_energy(octave_a_weighting())
    rolling, engine = to_level(rolling_w @ weights), to_level(engine_w @ weights)
    total = energetic_sum(np.stack([rolling, engine]), axis=0)
    return VehicleEmission(rolling, engine, total, rolling_w, engine_w,
                           to_level(rolling_w + engine_w) if bands else None)
