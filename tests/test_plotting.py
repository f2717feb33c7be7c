"""Tests of cochlea.paper.plotting: each drawing function draws, and rejects bad input."""

import numpy as np
import pytest

from cochlea import BoxModel, plotting, predictions

X = np.linspace(0.0, 35e-3, 8)
V = np.exp(-1j * 1e3 * X)


def test_table1_rows_follow_the_model():
    rows = plotting.table1_rows(BoxModel(length=30e-3))
    assert rows[0] == ("Total length", "$L$", "30 mm")
    assert len(plotting.table1_markdown(BoxModel()).splitlines()) == 14   # header, rule, 12 rows


def test_zero_response_is_drawn_as_minus_infinity():
    # p = 0 exactly at the apex gives -inf dB: drawn (a gap), not an error
    v = V.copy()
    v[-1] = 0
    assert len(plotting.fig3_response(X, v).axes) == 2


@pytest.mark.parametrize("call, error, pattern", [
    (lambda: plotting.table1_rows("model"), TypeError, r"model must be a BoxModel, got str"),
    (lambda: plotting.table1_markdown(BoxModel(), mass_1d=0.0), ValueError,
     r"mass_1d must be > 0\.0"),
    (lambda: plotting.fig2_wavenumbers(X, np.ones((8, 3))), ValueError,
     r"k3 must have shape \(8, 2\), got shape \(8, 3\)"),
    (lambda: plotting.fig2_wavenumbers(X, np.ones((8, 2)), k1d=np.ones(7)), ValueError,
     r"k1d must have shape \(8,\), got shape \(7,\)"),
    (lambda: plotting.fig2_wavenumbers(X, np.ones((8, 2)), title=3), TypeError,
     r"title must be a string or None"),
    (lambda: plotting.fig2_wavenumbers([np.nan], np.ones((1, 2))), ValueError,
     r"x must be finite"),
    (lambda: plotting.fig3_response(X, V[:-1]), ValueError, r"v_fe must have shape \(8,\)"),
    (lambda: plotting.fig3_response(X, V, labels="FE"), TypeError,
     r"labels must be a list or tuple of strings"),
    (lambda: plotting.fig3_response(X, V, floor_db=None), TypeError,
     r"floor_db must be a finite real number"),
    (lambda: plotting.fig3_response(X, V, extra=[(V[:3], "x")]), ValueError,
     r"extra\[0\] values must have shape \(8,\)"),
    (lambda: plotting.readings_response(X, [], []), TypeError,
     r"responses must be a non-empty list of curves"),
    (lambda: plotting.readings_response(X, [V], ["a", "b"]), ValueError,
     r"labels must hold 1 labels, got 2"),
    (lambda: plotting.readings_response(X, [V], ["a"], x_marks=[(0.02,)]), TypeError,
     r"x_marks\[0\] must be a pair \(values, label\)"),
    (lambda: plotting.fig5_waves(X, np.ones((8, 2)), X[:3], np.ones((3, 1)), ["a", "b"]),
     ValueError, r"radial_shapes must have shape \(3, 2\)"),
    (lambda: plotting.fig6_pressures(X[:2], X[:2], np.ones((5, 1)), ["a"], 0.3e-3), ValueError,
     r"pressures must have shape \(4, 1\)"),
    (lambda: plotting.fig6_pressures(X[:2], X[:2], np.ones((4, 1)), ["a"], -1.0), ValueError,
     r"bm_width must be > 0\.0"),
    (lambda: plotting.fig7_decomposition(X, np.ones((8, 2)), ["a"], V, V), ValueError,
     r"contributions must have shape \(8, 1\)"),
    (lambda: plotting.fig7_decomposition(X, np.ones((8, 1)), ["a"], V, V[:2]), ValueError,
     r"v_fe must have shape \(8,\)"),
    (lambda: plotting.backward_waves(X, V, V, ["a"]), TypeError,
     r"backward_sets must be a list of curves"),
    (lambda: plotting.place_map([0.0, 1e3], [0.02, 0.01], [0.02, 0.01]), ValueError,
     r"frequencies must be > 0 Hz"),
    (lambda: plotting.place_map([5e2, 1e3], [0.02], [0.02, 0.01]), ValueError,
     r"peaks must have shape \(2,\)"),
    (lambda: plotting.cost_growth([64, 128], [[0.1, 0.2]], ["a", "b"], "nx"), ValueError,
     r"labels must hold 1 labels, got 2"),
    (lambda: plotting.cost_growth([64, 128], [[0.1, 0.0]], ["a"], "nx"), ValueError,
     r"sizes and times must be > 0"),
    (lambda: plotting.cost_growth([64, 128], [[0.1, 0.2]], ["a"], None), TypeError,
     r"xlabel must be a string"),
])
def test_bad_input_names_the_argument(call, error, pattern):
    with pytest.raises(error, match=pattern):
        call()


@pytest.mark.parametrize("call, error, match", [
    (lambda: plotting.tuning_curves([1.0, 2.0], [], ["a"]), TypeError,
     "responses must be a non-empty list"),
    (lambda: plotting.tuning_curves([2.0, 1.0], [[1, 2]], ["a"]), ValueError,
     "frequencies must be > 0 Hz and increasing"),
    (lambda: plotting.tuning_curves([1.0, 2.0], [[1, 2, 3]], ["a"]), ValueError,
     r"responses\[0\] must have shape"),
    (lambda: plotting.tuning_curves([1.0, 2.0], [[1, 2]], ["a", "b"]), ValueError,
     "labels must hold 1 labels"),
    (lambda: plotting.best_frequency_map([0.01, 0.02], [1.0], [1.0, 2.0]), ValueError,
     "best must have shape"),
    (lambda: plotting.tuning_along([0.01, 0.02], [1.0], [2, 2], [1, 1], [1, 1]), ValueError,
     r"q10 must have shape \(2,\)"),
    (lambda: plotting.click_waveforms([0.0, 1.0], [[1, 2]], "a"), TypeError,
     "labels must be a list or tuple of strings"),
    (lambda: plotting.click_waveforms([0.0, 1.0], [[1, 2, 3]], ["a"]), ValueError,
     r"v must have shape \(1, 2\)"),
    (lambda: plotting.click_waveforms([0.0, 1.0], [[1, 2]], ["a"], envelopes=[[1]]), ValueError,
     r"envelopes must have shape \(1, 2\)"),
    (lambda: plotting.click_image([0.0, 1.0], [0.01], [[1, 2]], arrival=[0.01]), TypeError,
     r"arrival must be a pair \(x, t\)"),
    (lambda: plotting.click_image([0.0, 1.0], [0.01, 0.02], [[1, 2]]), ValueError,
     r"v must have shape \(2, 2\)"),
])
def test_bad_tuning_plots(call, error, match):
    with pytest.raises(error, match=match):
        call()


@pytest.mark.parametrize("call, error, match", [
    (lambda: plotting.chamber_wavenumbers(X, V, V[:3], V, V), ValueError,
     r"fast must have shape \(8,\)"),
    (lambda: plotting.chamber_wavenumbers(X, V, V, V, V, labels=["a"]), ValueError,
     "labels must hold 4 labels"),
    (lambda: plotting.chamber_response(X, V, V[:2]), ValueError,
     r"v_mirrored must have shape \(8,\)"),
    (lambda: plotting.chamber_pressures(X, V, V, V, X, [], []), TypeError,
     "amplitudes must be a non-empty list"),
    (lambda: plotting.chamber_pressures(X, V, V[:1], V, X, [V], ["a"]), ValueError,
     r"p_st must have shape \(8,\)"),
    (lambda: plotting.round_window_effect([0.0, 1.0], [0.0, 1.0], [0.0, 0.0]), ValueError,
     "ratios must be > 0"),
    (lambda: plotting.round_window_effect([0.1, 1.0], [0.0], [0.0, 0.0]), ValueError,
     r"level_db must have shape \(2,\)"),
])
def test_bad_chamber_plots(call, error, match):
    with pytest.raises(error, match=match):
        call()


@pytest.mark.parametrize("call, error, match", [
    (lambda: plotting.active_wavenumbers(X, [V], [V, V], ["a"]), ValueError,
     "wave2 must hold 1 curves"),
    (lambda: plotting.active_wavenumbers(X, [V[:3]], [V], ["a"]), ValueError,
     r"wave1\[0\] must have shape"),
    (lambda: plotting.active_wavenumbers(X, [V], [V], ["a"], xmax=-1.0), ValueError,
     "xmax must be > 0"),
    (lambda: plotting.active_responses(X, [], []), TypeError,
     "responses must be a non-empty list"),
    (lambda: plotting.growth_rates([0.0, 0.1], "fast", ["a"], 0.1), TypeError,
     r"rates\[0\] must be a real array"),
    (lambda: plotting.strip_dispersion([1e3, 2e3], [V[:2]], [], ["a"]), TypeError,
     "k_exact must be a non-empty list"),
    (lambda: plotting.coupled_waves(X, [np.ones(8)], ["a"]), ValueError,
     r"wave_sets\[0\] must have shape"),
    (lambda: plotting.joined_response(X, [V], ["a"], X, V[:3], [V], ["b"]), ValueError,
     "k must have shape"),
    (lambda: plotting.joined_response(X, [V], ["a"], X, V, [V], ["b"], marks=[(X, V)]),
     TypeError, r"marks\[0\] must be a triple"),
    (lambda: plotting.joined_response(X, [V], ["a"], X, V, [V], ["b", "c"]), ValueError,
     "contribution_labels must hold 1 labels"),
    (lambda: plotting.propagation_counts(), TypeError, "needs at least one Propagation"),
    (lambda: plotting.propagation_counts("counts"), TypeError, r"propagations\[0\] must be"),
    (lambda: plotting.propagation_counts(
        predictions.propagating_counts(BoxModel(), [1e3], [0.0], [5e-3]),
        predictions.propagating_counts(BoxModel(), [2e3], [0.0], [5e-3])), ValueError,
     r"propagations\[1\] has other frequencies"),
])
def test_bad_issue14_plots(call, error, match):
    with pytest.raises(error, match=match):
        call()


def _growth(exponent=1.5, n_face=(45, 153, 561)):
    from cochlea.paper.quantities import CostGrowth
    n = np.array(n_face)
    return CostGrowth(sections=((4, 4, 4), (8, 8, 8), (16, 16, 16)), n_face=n,
                      seconds=0.01 * (n / 45.0) ** exponent, exponent=exponent,
                      method="modes", nx=64)


def test_section_growth_draws_points_and_the_fitted_line():
    fig = plotting.section_growth([_growth(3.0), _growth(1.5)], ["blocks", "modes"])
    ax = fig.axes[0]
    assert len(ax.lines) == 4                                   # points and a line each
    # the fitted line passes through exact power-law data (round-off)
    x, y = ax.lines[1].get_data()
    np.testing.assert_allclose(y, 0.01 * (np.asarray(x) / 45.0) ** 3.0, rtol=1e-12)
    assert [t.get_text() for t in ax.get_legend().get_texts()] == \
        ["blocks: $n^{3.00}$", "modes: $n^{1.50}$"]


@pytest.mark.parametrize("call, error, pattern", [
    (lambda: plotting.section_growth([], ["a"]), TypeError, r"growths must be a non-empty"),
    (lambda: plotting.section_growth([1.0], ["a"]), TypeError,
     r"growths\[0\] must be a cochlea.quantities.CostGrowth"),
    (lambda: plotting.section_growth([_growth()], ["a", "b"]), ValueError,
     r"labels must hold 1 labels, got 2"),
])
def test_section_growth_bad_input(call, error, pattern):
    with pytest.raises(error, match=pattern):
        call()


def test_a_movie_s_blitted_frames_are_its_full_drawings():
    """to_html draws a Movie's fixed parts once and its changing artists over them: each
    frame as a full drawing of the figure would be, but for the antialiased pixels where
    the line crosses the grid (measured: 12 of 180,096 on the click's last frame), and
    the figure is left as it was (its dpi, its canvas, frame 0 drawn)."""
    import base64
    import io
    import re

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    t, x = np.linspace(0, 5e-3, 200), np.linspace(0.001, 0.035, 256)
    movie = plotting.click_movie(t, x, np.sin(6e3 * t[None, :] - 300 * x[:, None]), frames=5)
    fig = movie.figure
    canvas, dpi = fig.canvas, fig.dpi
    frames = re.findall(r"data:image/png;base64,([A-Za-z0-9+/=]+)", plotting.to_html(movie))
    assert len(frames) == 5 and fig.canvas is canvas and fig.dpi == dpi
    assert not any(a.get_animated() for a in movie.changing)
    assert movie.changing[1].get_text().startswith("$t$ = 0.00 ms")       # frame 0's title
    for k in (0, 4):
        movie.draw_frame(k)
        fig.set_dpi(96)
        full = FigureCanvasAgg(fig)
        full.draw()
        drawn = np.asarray(full.buffer_rgba())
        blitted = np.asarray(Image.open(io.BytesIO(base64.b64decode(frames[k]))))
        assert blitted.shape == drawn.shape
        assert (blitted != drawn).any(axis=2).mean() < 1e-3
    with pytest.raises(TypeError, match="Movie"):
        plotting.to_html(object())
