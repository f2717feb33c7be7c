"""Tests of cochlea.solvers.wkb: the WKB response of one wave (1D law and the WFE flux law)."""


import numpy as np
import pytest
from models import UNIFORM
from scipy.special import hankel2

from cochlea import fe, wfe, wkb
from cochlea.discretisation.segments import stapes_flux
from cochlea.model.mesh import Mesh


def test_constant_k_is_a_plane_wave():
    x = np.linspace(2e-3, 12e-3, 101)
    k = np.full(x.shape, 2e3 - 300j)  # rad/m
    v0 = 2.0 + 1.0j
    v = wkb.bm_velocity(x, k, v0=v0)
    # Exactly exp(-i k (x - x0)): the trapezoidal rule integrates a constant exactly, and the
    # k^{3/2} factor is 1. Round-off only.
    np.testing.assert_allclose(np.abs(v), abs(v0) * np.exp(k.imag * (x - x[0])), rtol=1e-12)
    phase = np.unwrap(np.angle(v / v0))
    np.testing.assert_allclose(phase, -k.real * (x - x[0]), atol=1e-11)
    np.testing.assert_allclose(wkb.phase_integral(x, k), k * (x - x[0]), rtol=1e-12)


def _exact_1d(x, k0, ell):
    """v of the exact forward solution of p'' + k^2 p = 0 with k = k0 exp(x / (2 ell)).

    With t = 2 ell k(x) the equation is Bessel's of order 0; H0^(2)(t) ~ exp(-i t) is the
    wave travelling to +x. v = p h k^2 / (2 i w rho) ~ p k^2 (the constant cancels).
    """
    k = k0 * np.exp(x / (2 * ell))
    v = hankel2(0, 2 * ell * k) * k**2
    return k, v / v[0]


@pytest.mark.parametrize("ell, k0", [(20e-3, 1000 * (1 - 0.05j)), (50e-3, 500 * (1 - 0.1j)),
                                     (20e-3, 1000 * (1 - 0.2j))])
def test_1d_law_matches_exact_solution(ell, k0):
    x = np.linspace(0, 20e-3, 2001)
    k, v_exact = _exact_1d(x, k0, ell)
    v = wkb.bm_velocity(x, k, v0=1.0)
    err = np.abs(v / v_exact - 1)
    # The WKB expansion parameter is |k'| / |k|^2 = 1 / (2 ell |k|) (<= 2.5 % here); the
    # leading-order WKB solution is accurate to that order (observed 0.05-0.12 %).
    # Trapezoidal phase error with 2001 points: ~1e-8, negligible.
    assert err.max() < (1 / (2 * ell * np.abs(k))).max()
    assert err.max() < 0.03   # "within a few %"


def test_1d_law_error_falls_with_slower_variation():
    x = np.linspace(0, 20e-3, 2001)
    errors = []
    for ell in (7e-3, 20e-3, 60e-3):
        k, v_exact = _exact_1d(x, 1000 * (1 - 0.05j), ell)
        errors.append(np.abs(wkb.bm_velocity(x, k) / v_exact - 1).max())
    # the WKB error vanishes as the medium varies more slowly (observed 0.67 %, 0.12 %, ...)
    assert errors[0] > errors[1] > errors[2]


X5 = np.linspace(0, 1e-3, 5)
K5 = np.ones(5) * (1e3 - 1j)


@pytest.mark.parametrize("call, error, pattern", [
    (lambda: wkb.bm_velocity(X5, K5[:4]), ValueError,
     r"k must have the shape of x \(5,\), got \(4,\)"),
    (lambda: wkb.bm_velocity(X5[::-1], K5), ValueError, r"x must be strictly increasing"),
    (lambda: wkb.bm_velocity(X5, np.zeros(5)), ValueError, r"k must be finite and non-zero"),
    (lambda: wkb.bm_velocity(X5, [1, 1, np.nan, 1, 1]), ValueError, r"k must be finite"),
    (lambda: wkb.bm_velocity([0.0, np.nan, 1e-3], K5[:3]), ValueError, r"x must be finite"),
    (lambda: wkb.bm_velocity(X5, K5, v0="1"), TypeError, r"v0 must be a numeric array"),
    (lambda: wkb.bm_velocity(X5, K5, v0=[1.0, 2.0]), ValueError, r"v0 must have shape \(\)"),
    (lambda: wkb.phase_integral(X5, "k"), TypeError, r"k must be a numeric array, got str"),
    (lambda: wkb.phase_integral(X5, K5[:3]), ValueError, r"k must have the shape of x"),
    (lambda: wkb.wkb_parameter(X5[:1], K5[:1]), ValueError,
     r"x must be at least 2 strictly increasing positions"),
    (lambda: wkb.wkb_parameter(X5, K5[:4]), ValueError, r"k must have the shape of x"),
    (lambda: wkb.wkb_parameter(X5, np.zeros(5)), ValueError, r"k must be finite and non-zero"),
    (lambda: wkb.stapes_amplitudes(None), TypeError, r"waves must be the Waves of"),
    (lambda: wkb.bm_velocity_flux("waves"), TypeError, r"waves must be the Waves of"),
], ids=["shape", "increasing", "zero-k", "nan-k", "nan-x", "v0-type", "v0-shape",
        "phase-k-type", "phase-k-shape", "eps-short", "eps-shape", "eps-zero", "stapes",
        "flux-waves"])
def test_bad_input(call, error, pattern):
    with pytest.raises(error, match=pattern):
        call()


@pytest.mark.parametrize("column, v0, error, pattern", [
    (-1, None, ValueError, r"column must be an integer in \[0, 5\], got -1"),
    (6, None, ValueError, r"column must be an integer in \[0, 5\], got 6"),
    (0.0, None, TypeError, r"column must be an integer, got float"),
    (0, float("nan"), ValueError, r"v0 must be finite"),
])
def test_bm_velocity_flux_bad_input(small_waves, column, v0, error, pattern):
    with pytest.raises(error, match=pattern):
        wkb.bm_velocity_flux(small_waves, column=column, v0=v0)


@pytest.fixture(scope="module")
def uniform_case():
    res = fe.solve(UNIFORM, 1000.0, Mesh(nx=512))
    waves = wfe.analyse(res.segments)
    return res, waves


def test_stapes_amplitudes_reproduce_the_drive(uniform_case):
    _, waves = uniform_case
    a = wkb.stapes_amplitudes(waves)
    seg = waves.segments
    q_s = stapes_flux(seg.model, seg.frequency, seg.mesh)
    # sum_j a_j q+_j = q_s (a 45 x 45 solve): round-off times its conditioning
    np.testing.assert_allclose(waves.q_forward[0] @ a, q_s, rtol=1e-8,
                               atol=1e-8 * np.abs(q_s).max())


def test_flux_law_equals_fe_in_uniform_guide(uniform_case):
    res, waves = uniform_case
    v = wkb.bm_velocity_flux(waves)
    sel = (res.x > 10e-3) & (res.x < 15e-3)
    # In a uniform semi-infinite guide the stapes launches each forward wave with the
    # amplitudes of stapes_amplitudes, and past the evanescent waves only the slow wave is
    # left. At 10 mm the next forward wave has decayed by exp(-2.05 mm^-1 * 10 mm) ~ 1e-9
    # relative to it; at 15 mm |v| is still 3e-8 of its base value, far above round-off.
    # Bound 1e-6 (observed 6e-10).
    np.testing.assert_allclose(v[sel], res.v_bm[sel], rtol=1e-6)
    # the flux law in a uniform guide is the plane wave exp(-i k (x - x0)), constant k
    k = waves.k[:, 0]
    assert np.ptp(k.real) < 1e-6 * abs(k[0]) and np.ptp(k.imag) < 1e-6 * abs(k[0])
