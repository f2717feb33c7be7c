"""One function per figure of the paper (and Table 1), shared by the book and the CLI.

Each function draws into a new :class:`matplotlib.figure.Figure` and returns it; the data
come in as arguments (computed by the other modules), so nothing here computes physics.
Positions are drawn in mm, wavenumbers in 1/mm, velocities in dB re 1 (per unit stapes
velocity) and phases in cycles. Colours: the Okabe-Ito palette (colour-blind safe).

The functions live in one module per chapter of the book, each here under its name
(``cochlea.plotting.fig7_decomposition`` is
:func:`cochlea.paper.plotting.decomposition.fig7_decomposition`)::

    style          what the figures share: colours, units, dB, the arguments' checks
    box_model      Table 1, Fig. 1
    wavenumbers    Fig. 2 (Sec. II)
    full_fe        Fig. 3, the readings' responses, the place map (Sec. III a)
    wfe            Figs. 4-6 (Sec. III b)
    decomposition  Fig. 7, the backward slow wave (Sec. IV)
    emission       the echo of an irregular BM: the wave pairs' response, its origin, the
                   routes, an ensemble
    chambers       both chambers
    frequency      tuning curves, the best-frequency map, the click
    beyond         the active BM, the plate strip, the coupled plate, the joined BM
    refinement     the convergence chapter: results under mesh refinement
    performance    wall times, a sweep's scaling
    fields         the travelling wave and the click as animations, the box's field in 3D
    report         the report's summary: the verdicts counted by status
"""

from .beyond import (
    active_responses,
    active_wavenumbers,
    coupled_waves,
    growth_rates,
    joined_response,
    propagation_counts,
    strip_dispersion,
)
from .box_model import fig1_box_model, table1_markdown, table1_rows
from .chambers import chamber_pressures, chamber_response, chamber_wavenumbers, round_window_effect
from .decomposition import backward_waves, fig7_decomposition
from .emission import echo_origin, emission_ensemble, emission_routes, wave_pairs_response
from .fields import Movie, box_field_3d, click_movie, to_html, travelling_wave
from .frequency import best_frequency_map, click_image, click_waveforms, tuning_along, tuning_curves
from .full_fe import fig3_response, place_map, readings_response
from .performance import cost_growth, section_growth, sweep_scaling
from .refinement import CONVERGENCE_LABELS as CONVERGENCE_LABELS
from .refinement import convergence, slow_wave_sections
from .report import verdict_counts
from .style import MM as MM
from .style import PALETTE
from .wavenumbers import fig2_wavenumbers
from .wfe import fig4_segment, fig5_waves, fig6_pressures

__all__ = ["PALETTE", "table1_rows", "table1_markdown", "fig1_box_model", "fig2_wavenumbers",
           "fig3_response", "fig4_segment", "fig5_waves", "fig6_pressures",
           "fig7_decomposition", "backward_waves", "readings_response", "cost_growth",
           "section_growth", "convergence", "slow_wave_sections",
           "place_map", "tuning_curves", "best_frequency_map", "tuning_along",
           "click_waveforms", "click_image", "chamber_wavenumbers", "chamber_response",
           "chamber_pressures", "round_window_effect", "active_wavenumbers",
           "active_responses", "growth_rates", "strip_dispersion", "coupled_waves",
           "joined_response", "propagation_counts", "sweep_scaling", "echo_origin",
           "emission_routes", "emission_ensemble", "wave_pairs_response", "Movie",
           "travelling_wave", "click_movie", "to_html",
           "box_field_3d", "verdict_counts"]
