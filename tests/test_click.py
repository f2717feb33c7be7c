"""cochlea.click_response against closed forms (a delayed resonator), and the FE click's physics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from models import FE_READING, SMALL

from cochlea import click_response, sweeps, tuning

F0, A, TAU = 1000.0, 2 * math.pi * 200.0, 2e-3      # Hz, 1/s, s
RECORD, F_MAX = 0.05, 8000.0


def _gammatone_velocity(f):
    """``H`` of ``h(t) = g'(t - TAU)``, ``g(s) = s^3 exp(-A s) cos(w0 s)`` (s >= 0): a cascade
    of four damped resonators (the gammatone), differentiated, with a pure delay."""
    w, w0 = 2 * math.pi * np.asarray(f), 2 * math.pi * F0
    g = 3.0 * ((A + 1j * (w - w0)) ** -4 + (A + 1j * (w + w0)) ** -4)    # 3!/2 (...)
    return 1j * w * g * np.exp(-1j * w * TAU)


def _gammatone_impulse(t):
    s = np.clip(np.asarray(t) - TAU, 0.0, None)
    w0 = 2 * math.pi * F0
    e = np.exp(-A * s)
    return (3 * s**2 - A * s**3) * e * np.cos(w0 * s) - w0 * s**3 * e * np.sin(w0 * s)


@pytest.fixture(scope="module")
def resonator():
    f = click_response.click_frequencies(RECORD, F_MAX)
    return f, click_response.click(f, _gammatone_velocity(f), oversample=8)


def test_click_of_a_delayed_resonator_is_its_impulse_response(resonator):
    f, c = resonator
    h = _gammatone_impulse(c.time)
    err = c.dt * np.sum((c.v_bm[0] - h) ** 2)
    # Parseval on the periodised h (its Fourier coefficients are df H(k df) exactly): the
    # error's energy is that of (1 - W) H in the band plus H above it (H(0) = 0). The tail
    # beyond the record, exp(-A (RECORD - TAU)) ~ 1e-26, and the Riemann sum of a smooth
    # integrand on 1/(16 f_max) steps add nothing visible: the identity holds to 1e-6.
    hi = np.arange(len(f) + 1, 200 * len(f)) * c.df
    bound = 2 * c.df * (np.sum(np.abs((1 - c.window) * _gammatone_velocity(f)) ** 2)
                        + np.sum(np.abs(_gammatone_velocity(hi)) ** 2))
    assert err == pytest.approx(bound, rel=1e-6)
    assert math.sqrt(err / (c.dt * np.sum(h**2))) < 1e-3       # and it is small


def test_click_of_a_delayed_resonator_is_causal(resonator):
    f, c = resonator
    # h = 0 before TAU: the energy before t = 0 is at most the error's energy (above)
    h = _gammatone_impulse(c.time)
    bound = 10 * math.log10(np.sum((c.v_bm[0] - h) ** 2) / np.sum(h**2))
    assert c.acausal_level()[0] < bound < -60


def test_onset_of_the_click(resonator):
    f, c = resonator
    # the zero-phase click is even in time: its onset at -60 dB is before t = 0 and the
    # energy before it is 1e-6 of the click's, to one sample's share
    t = c.onset(-60.0)
    e = c.stapes**2
    assert t < 0 and np.sum(e[c.time < t]) <= 1e-6 * np.sum(e) < np.sum(e[c.time <= t])


def test_parseval_and_spectrum(resonator):
    f, c = resonator
    # round-off of N-point FFTs: ~1e-15 relative
    np.testing.assert_allclose(c.energy(), c.spectral_energy(), rtol=1e-12)
    n = len(c.time)
    back = np.fft.rfft(np.roll(c.v_bm[0], -round(c.pre / c.dt))) / (n * c.df)
    np.testing.assert_allclose(back[1:len(f) + 1], c.spectrum[0], rtol=0,
                               atol=1e-12 * np.abs(c.spectrum).max())
    assert abs(back[0]) < 1e-12 * np.abs(c.spectrum).max()          # DC: zero
    # the click itself is the window's transform: its integral is W(0) = 1
    assert c.dt * np.sum(c.stapes) == pytest.approx(1.0, rel=1e-12)


def test_hysteretic_damping_is_not_causal():
    # A resonator with a complex stiffness K (1 + i eta), as the FE plate's, answers before
    # it is driven (a precursor); the viscous one with the same loss at resonance does not.
    f = click_response.click_frequencies(0.05, 8000.0)
    w, w0, eta, delay = 2 * math.pi * f, 2 * math.pi * 500.0, 0.2, 2e-3
    viscous = 1j * w * eta * w0 / (w0**2 - w**2 + 1j * eta * w0 * w)
    hysteretic = 1j * w * eta * w0 / (w0**2 * (1 + 1j * eta) - w**2)
    both = np.stack([viscous, hysteretic], 1)
    c = click_response.click(f, both * np.exp(-1j * w * delay)[:, None])
    visc, hyst = c.acausal_level()
    # the viscous one's energy before t = 0 is the Hann edge's side lobes 16 periods of
    # f_max before the drive (< -80 dB); the complex stiffness's sgn(f) part, a Hilbert
    # transform, has a tail falling only algebraically: 30 dB more at least
    assert visc < -80 and hyst > visc + 30


SWEEP_GRID = click_response.click_frequencies(0.01, 12.8e3)         # df = 100 Hz, 128 frequencies


@pytest.fixture(scope="module")
def fe_click():
    ds = sweeps.sweep(FE_READING, SWEEP_GRID, SMALL)
    places = [10e-3, 15e-3]
    return ds, places, click_response.click_at(ds, places, record=0.01)


def test_fe_click_parseval_and_causality(fe_click):
    ds, places, c = fe_click
    np.testing.assert_allclose(c.energy(), c.spectral_energy(), rtol=1e-12)
    # The FE plate's hysteretic damping leaves a precursor (above); at these places, whose
    # delay is many click widths, it stays below -40 dB
    assert np.all(c.acausal_level() < -40)
    np.testing.assert_array_equal(c.spectrum[1], ds.v_bm.sel(x=places[1], method="nearest")
                                  .values * c.window)


def test_fe_click_glides_up_through_the_best_frequency(fe_click):
    ds, places, c = fe_click
    for i, x in enumerate(places):
        bf = tuning.tuning_at(ds, x).best_frequency
        g = click_response.glide(c, i, floor_db=-10.0)
        # an upward glide: below BF on the rise, above it on the decay
        assert g.at(-10.0, "rise") < bf < g.at(-10.0, "decay")
        assert g.frequency[0] < g.frequency[np.argmax(g.envelope_db)] < g.frequency[-1]


def _uniform(n=8, df=100.0):
    return np.arange(1, n + 1) * df


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(frequency=np.geomspace(100, 800, 8)), ValueError, "frequency must be the uniform"),
    (dict(frequency=_uniform() + 50.0), ValueError, "frequency must be the uniform"),
    (dict(frequency=[100.0]), ValueError, "frequency must hold at least 2"),
    (dict(record=0.02), ValueError, "at least 16 frequencies"),
    (dict(record=-1.0), ValueError, "record must be > 0"),
    (dict(response=np.ones(7)), ValueError, "response must have shape"),
    (dict(response="h"), TypeError, "response must be a numeric array"),
    (dict(taper=1.5), ValueError, "taper must be <= 1.0"),
    (dict(oversample=1), ValueError, "oversample must be an integer >= 2"),
    (dict(pre=0.5), ValueError, "pre must be <= 0.005"),
])
def test_bad_click_input(kwargs, error, match):
    args = dict(frequency=_uniform(), response=np.ones(8, complex))
    args.update(kwargs)
    with pytest.raises(error, match=match):
        click_response.click(args.pop("frequency"), args.pop("response"), **args)


@pytest.mark.parametrize("x, match", [(-1e-3, r"x must lie in \[0, 0.035\]"),
                                      ([10e-3, 0.04], r"x must lie in \[0, 0.035\]")])
def test_bad_click_places(fe_click, x, match):
    with pytest.raises(ValueError, match=match):
        click_response.click_at(fe_click[0], x)


@pytest.mark.parametrize("call, error, match", [
    (lambda c: click_response.glide(c, 5), ValueError, "place must be an integer in"),
    (lambda c: click_response.glide("c", 0), TypeError, "c must be a Click"),
    (lambda c: click_response.glide(c, 0, floor_db=3.0), ValueError, "floor_db must be < 0"),
    (lambda c: click_response.glide(c, 0).at(-10.0, "late"), ValueError, "side must be"),
    (lambda c: click_response.click_frequencies(0.01, 100.0), ValueError, "f_max . record must be"),
    (lambda c: c.onset(0.0), ValueError, "level_db must be < 0"),
    (lambda c: c.acausal_level(1.0), ValueError, "before must be <="),
    (lambda c: c.acausal_level("0"), TypeError, "before must be a finite real number"),
])
def test_bad_glide_input(fe_click, call, error, match):
    with pytest.raises(error, match=match):
        call(fe_click[2])
