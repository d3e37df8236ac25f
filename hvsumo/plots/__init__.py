"""The paper's figures, the maps of a traffic stream and the comparisons, written as PNG files.

Every figure function takes tables whose column names carry their unit (``chainage_m``,
``speed_kmh``, ``rolling_dBA``) and a path, draws with matplotlib's object API (no pyplot, so it
works headless and in worker processes), writes the PNG atomically (the figure appears whole or
not at all) and returns the path. Every one takes a keyword-only ``metadata`` dict (the run's
seed, scenario, versions), written into the PNG's text chunks.

* :mod:`~hvsumo.plots.paper`: :func:`figure_levels_vs_speed` (Figure 1, by the emission
  interface), :func:`figure_grade_speed` (Figure 2), :func:`figure_contributions` (Figure 3);
* :mod:`~hvsumo.plots.maps`: :func:`figure_point_source_map` (a traffic stream along the road),
  :func:`figure_network_map` (the emission map on a network's plan),
  :func:`figure_descent` (one heavy vehicle down the descent);
* :mod:`~hvsumo.plots.noise_maps`: :func:`figure_noise_map` (a receiver grid's levels in the
  NF S31-130 classes on the road plan);
* :mod:`~hvsumo.plots.comparisons`: :func:`figure_comparison` (plugin against speed-limit
  trucks), :func:`figure_models` (the emission models), their views by grade on a network that
  is not one road (:func:`figure_comparison_by_grade`, :func:`figure_models_by_grade`),
  :func:`figure_receiver_comparison`;
* :mod:`~hvsumo.plots.receivers`: :func:`figure_receiver_history`,
  :func:`figure_level_against_distance`;
* :mod:`~hvsumo.plots.fleet`: :func:`figure_fleet` (a batch study's fleet);
* :mod:`~hvsumo.plots.layout` and :mod:`~hvsumo.plots.panels`: the frame and the drawing pieces
  the figures share (canvas, titles that fit, legends, saving; shaded stretches, gaps, the
  grade panel, the propagation footnote).

Levels are A-weighted sound power levels L_WA [dB(A) re 1 pW] (in the receiver figures: sound
pressure levels at the receivers [dB(A)]); speeds are km/h on the axes only (the model functions
of :mod:`hvsumo.emission` take m/s). The figure functions are re-exported here.
"""

from hvsumo.plots.comparisons import (
    figure_comparison,
    figure_comparison_by_grade,
    figure_models,
    figure_models_by_grade,
    figure_receiver_comparison,
)
from hvsumo.plots.fleet import figure_fleet
from hvsumo.plots.layout import COLORS, DPI, RUN_COLORS
from hvsumo.plots.maps import figure_descent, figure_network_map, figure_point_source_map
from hvsumo.plots.noise_maps import figure_noise_map
from hvsumo.plots.panels import PROPAGATION_NOTE
from hvsumo.plots.paper import figure_contributions, figure_grade_speed, figure_levels_vs_speed
from hvsumo.plots.receivers import figure_level_against_distance, figure_receiver_history

__all__ = [
    "COLORS",
    "DPI",
    "PROPAGATION_NOTE",
    "RUN_COLORS",
    "figure_comparison",
    "figure_comparison_by_grade",
    "figure_contributions",
    "figure_descent",
    "figure_fleet",
    "figure_grade_speed",
    "figure_level_against_distance",
    "figure_levels_vs_speed",
    "figure_models",
    "figure_models_by_grade",
    "figure_network_map",
    "figure_noise_map",
    "figure_point_source_map",
    "figure_receiver_comparison",
    "figure_receiver_history",
]
