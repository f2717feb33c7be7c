"""Tests of cochlea.solvers.dispersion: the analytic wavenumbers of Sec. II (Eqs. 5-14)."""

import math

import numpy as np
import pytest

from cochlea import dispersion
from cochlea.model.parameters import BoxModel

MODELS = [BoxModel(), BoxModel(stiffness_mass=0.3)]
MODEL_IDS = ["literal", "stiffness_mass=0.3"]


@pytest.mark.parametrize("model", MODELS, ids=MODEL_IDS)
@pytest.mark.parametrize("frequency", [1e3, 4e3])
def test_eq9_residual(model, frequency):
    x = np.linspace(0, model.length, 200)
    k = dispersion.wavenumbers_3d(model, frequency, x)
    assert k.shape == (200, 2)
    res = dispersion.eq9_residual(model, frequency, x, k)
    # Residual normalised by the sum of the terms' magnitudes: round-off of the stable
    # quadratic formula (observed ~3e-16).
    assert res.max() < 1e-10


@pytest.mark.parametrize("model", MODELS + [BoxModel(bm_mass=0.3)],
                         ids=MODEL_IDS + ["1D bm_mass=0.3"])
@pytest.mark.parametrize("frequency", [100.0, 1e3, 4e3, 20e3])
def test_forward_roots_decay(model, frequency):
    x = np.linspace(0, model.length, 301)
    # Passive model: a forward wave exp(-ikx) cannot grow, Im k <= 0 (exactly, by the branch
    # choice of _forward; no tolerance).
    assert np.all(dispersion.wavenumbers_3d(model, frequency, x).imag <= 0)
    assert np.all(dispersion.wavenumber_1d(model, frequency, x).imag <= 0)


@pytest.mark.parametrize("frequency", [1e3, 4e3])
def test_small_a_b_limit_is_1d(frequency):
    # a = b -> 0: Eq. 8 -> Eq. 6, the slow root of Eq. 9 -> Eq. 7.
    m = BoxModel(a=1e-16, b=1e-16)
    x = np.linspace(0, m.length, 200)
    k3 = dispersion.wavenumbers_3d(m, frequency, x)[:, 0]
    k1 = dispersion.wavenumber_1d(m, frequency, x)
    # The correction to the slow root is O((a - b) k^2) = 0 here, and O(b k^2) <= 1e-16 *
    # (3e4)^2 ~ 1e-7 otherwise: 1e-6 bounds it.
    np.testing.assert_allclose(k3, k1, rtol=1e-6)


def test_b_zero_rejected_by_3d():
    with pytest.raises(ValueError, match=r"b must be > 0 for the 3D dispersion"):
        dispersion.wavenumbers_3d(BoxModel(b=0.0), 1e3, [0.0])


@pytest.mark.parametrize("model", MODELS, ids=MODEL_IDS)
@pytest.mark.parametrize("frequency", [1e3, 4e3])
def test_tracking_is_continuous(model, frequency):
    x = np.linspace(0, model.length, 20001)  # step 1.75 um
    k = dispersion.wavenumbers_3d(model, frequency, x)
    dk = np.abs(np.diff(k, axis=0))
    # A smooth root changes by |dk/dx| * 1.75 um per step; a swap between the two roots
    # would jump by |k1 - k2|, comparable to max |k|. Observed max |dk| / max |k| ~ 1.3e-3
    # and max |dk| / |k_local| ~ 2e-3; the bound 1e-2 separates the two cases.
    assert np.all(dk.max(axis=0) / np.abs(k).max(axis=0) < 1e-2)
    assert np.all((dk / np.abs(k[1:])).max(axis=0) < 1e-2)


@pytest.mark.parametrize("model", MODELS, ids=MODEL_IDS)
@pytest.mark.parametrize("frequency", [1e3, 4e3])
def test_tracking_independent_of_grid(model, frequency):
    coarse = dispersion.wavenumbers_3d(model, frequency, [30e-3], n_track=401)
    fine = dispersion.wavenumbers_3d(model, frequency, [30e-3], n_track=40001)
    # Same roots at the same x; only the ordering could differ: equal to round-off.
    np.testing.assert_allclose(coarse, fine, rtol=1e-12)


def test_wave2_at_base_is_fluid_mode():
    m = BoxModel()
    k2 = dispersion.wavenumbers_3d(m, 1e3, [0.0])[0, 1]
    rigid = -1j / math.sqrt(m.b)  # Eq. 14 with V = 0: k = -i / sqrt(b)
    # Paper: decay length ~ 0.1 mm. The deviation comes from the BM coupling (observed 1.1 %
    # at 1 kHz); bound 2 %.
    assert abs(k2 / rigid - 1) < 0.02
    assert 1 / abs(k2.imag) == pytest.approx(0.1e-3, rel=0.02)
    # evanescent: the real part is negligible
    assert abs(k2.real) < 1e-3 * abs(k2.imag)


def test_high_frequency_limit_value():
    m = BoxModel(bm_mass=0.3)
    k = dispersion.wavenumber_high_frequency(m)
    expected = -1j * math.sqrt(2 * m.rho / (m.effective_height * m.bm_mass))
    assert k == pytest.approx(expected, rel=1e-12)  # round-off
    # Paper: "of order -1 mm^-1"; the value is -1.273 mm^-1.
    assert k.imag * 1e-3 == pytest.approx(-1.2732, rel=1e-4)
    assert abs(k.real) == 0


def test_high_frequency_limit_apex_1khz():
    m = BoxModel(bm_mass=0.3)
    k = dispersion.wavenumber_1d(m, 1e3, [34e-3])[0]
    khf = dispersion.wavenumber_high_frequency(m)
    # At 34 mm and 1 kHz, w_n / w = 20 e^{-34/7} = 0.155: Z_BM / (i w m0) = 1 - (w_n/w)^2
    # - 2 i zeta w_n / w = 1 - 0.024 - 0.031 i, so k = k_hf (Z_BM / i w m0)^{-1/2} differs by
    # ~2 % (observed 2.0 %); the 10 % bound is the paper's "good agreement".
    assert abs(k / khf - 1) < 0.10


def test_high_frequency_limit_approached():
    m = BoxModel(bm_mass=0.3)
    khf = dispersion.wavenumber_high_frequency(m)
    freqs = [20e3, 50e3, 200e3, 2e6]
    err = [abs(dispersion.wavenumber_1d(m, f, [20e-3])[0] / khf - 1) for f in freqs]
    # The mass term dominates more and more as w grows: strictly decreasing error. To first
    # order k / k_hf - 1 = (w_n/w)^2 / 2 + i zeta w_n / w; the damping part dominates
    # (w_n(20 mm) = 2 pi 1.15 kHz), and 2 zeta w_n / w bounds the error with a factor ~2.
    assert all(a > b for a, b in zip(err[:-1], err[1:], strict=True))
    wn = m.natural_frequency(20e-3)
    for f, e in zip(freqs, err, strict=True):
        assert e < 2 * m.damping_ratio * wn / (2 * math.pi * f)  # first-order bound


def test_wave1_close_to_1d_basal():
    m3 = BoxModel(stiffness_mass=0.3)
    m1 = BoxModel(bm_mass=0.3)
    x = np.linspace(0, 18e-3, 181)
    k3 = dispersion.wavenumbers_3d(m3, 1e3, x)[:, 0]
    k1 = dispersion.wavenumber_1d(m1, 1e3, x)
    # Paper (Sec. II): wave 1 "is similar to" the 1D wave for x < ~20 mm. There |k|^2 (a - b)
    # < 0.6 and the long-wave limit of Eq. 8 holds; observed max deviation 1.2 % (at 18 mm).
    np.testing.assert_array_less(np.abs(k3 / k1 - 1), 0.05)


@pytest.mark.parametrize("frequency", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_frequency(frequency):
    m = BoxModel()
    with pytest.raises(ValueError, match=r"frequency must be finite and > 0 Hz"):
        dispersion.wavenumber_1d(m, frequency, [0.0])
    with pytest.raises(ValueError, match=r"frequency must be finite and > 0 Hz"):
        dispersion.wavenumbers_3d(m, frequency, [0.0])


@pytest.mark.parametrize("x", [[-1e-3], [36e-3], [0.0, float("nan")], [float("inf")]])
def test_bad_positions(x):
    m = BoxModel()
    pattern = r"x must (lie in \[0, 0\.035\] m|be finite)"
    with pytest.raises(ValueError, match=pattern):
        dispersion.wavenumber_1d(m, 1e3, x)
    with pytest.raises(ValueError, match=pattern):
        dispersion.wavenumbers_3d(m, 1e3, x)
    with pytest.raises(ValueError, match=pattern):
        dispersion.quartic_roots(m, 1e3, x)
    with pytest.raises(ValueError, match=pattern):
        dispersion.eq9_residual(m, 1e3, x, np.ones((len(x), 2)))


M = BoxModel()


@pytest.mark.parametrize("call, error, pattern", [
    (lambda: dispersion.fluid_impedance_1d(M, [0.0, 1e3], 1e3), ValueError,
     r"k must be non-zero"),
    (lambda: dispersion.fluid_impedance_1d(M, [np.nan], 1e3), ValueError, r"k must be finite"),
    (lambda: dispersion.fluid_impedance_1d(M, "k", 1e3), TypeError,
     r"k must be a numeric array, got str"),
    (lambda: dispersion.fluid_impedance_1d(None, 1e3, 1e3), TypeError,
     r"model must be a BoxModel, got NoneType"),
    (lambda: dispersion.fluid_impedance_3d(M, 1e3, -1.0), ValueError,
     r"frequency must be finite and > 0 Hz"),
    (lambda: dispersion.fluid_impedance_3d(M, 0.0, 1e3), ValueError, r"k must be non-zero"),
    (lambda: dispersion.wavenumber_1d("model", 1e3, [0.0]), TypeError,
     r"model must be a BoxModel, got str"),
    (lambda: dispersion.wavenumber_1d(M, True, [0.0]), TypeError,
     r"frequency must be a real number in Hz, got bool"),
    (lambda: dispersion.wavenumber_high_frequency(1.0), TypeError,
     r"model must be a BoxModel, got float"),
    (lambda: dispersion.quartic_roots(M, "1e3", [0.0]), TypeError,
     r"frequency must be a real number in Hz, got str"),
    (lambda: dispersion.wavenumbers_3d(M, 1e3, [0.0], n_track=1), ValueError,
     r"n_track must be an integer >= 2, got 1"),
    (lambda: dispersion.wavenumbers_3d(M, 1e3, [0.0], n_track=400.5), TypeError,
     r"n_track must be an integer, got float"),
    (lambda: dispersion.eq9_residual(M, 1e3, [0.0, 1e-3], np.ones((3, 2))), ValueError,
     r"k must have len\(x\) = 2 rows"),
    (lambda: dispersion.eq9_residual(M, 1e3, [0.0], [np.inf]), ValueError,
     r"k must be finite"),
])
def test_bad_input_names_the_argument(call, error, pattern):
    with pytest.raises(error, match=pattern):
        call()
