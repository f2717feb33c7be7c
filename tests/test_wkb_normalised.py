"""The WKB-normalised transfer matrix (Sec. IV after Eq. 39), solved in closed form."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from cochlea import BoxModel, Mesh, decomposition, fe, wfe, wkb

PAPER = BoxModel(bm_mass=0.2, stiffness_mass=0.644)
# The same cochlea with a map ten times less steep (the 1 kHz place kept near 25 mm): the
# slow wave's WKB parameter is ~0.015 instead of 0.16-1.6.
SLOW = PAPER.replace(length_scale=70e-3, omega_base=2 * math.pi * 1000 * math.exp(25 / 70))


@pytest.fixture(scope="module")
def slow_case():
    res = fe.solve(SLOW, 1000.0)
    return res, wfe.analyse(res.segments)


@pytest.fixture(scope="module")
def paper_case():
    res = fe.solve(PAPER, 1000.0)
    return res, wfe.analyse(res.segments)


def test_uniform_guide_normalisation_is_the_identity():
    uniform = BoxModel(bm_mass=0.2, length_scale=1e6, omega_base=2 * math.pi * 1300,
                       damping_ratio=0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = fe.solve(uniform, 1000.0, Mesh(nx=256))
    waves = wfe.analyse(res.segments)
    norm = decomposition.wkb_normalise(waves, iterate=True)
    assert norm.converged.all()
    # r = 1 up to the 1e-8 x-variation of the map: the eigenvalues are the plain ones
    assert np.max(np.abs(norm.lam - waves.lam) / np.abs(waves.lam)) < 1e-8
    plain = decomposition.decompose(res, waves)
    normalised, _ = decomposition.decompose_wkb(res, waves, norm)
    rel = np.abs(normalised.forward - plain.forward).max() / np.abs(plain.forward).max()
    assert rel < 1e-6   # the same decomposition (round-off times the tiny gradient)


def test_iteration_converges_when_the_wkb_parameter_is_small(slow_case):
    res, waves = slow_case
    eps = wkb.wkb_parameter(waves.x, waves.k[:, 0])
    assert eps[(waves.x > 5e-3) & (waves.x < 15e-3)].max() < 0.02   # the premise
    norm = decomposition.wkb_normalise(waves, iterate=True, tol=1e-12)
    assert norm.converged.all()
    assert np.nanmin(norm.history[-1]) < 1e-12
    # the wavenumbers hardly change: second order in the WKB parameter (0.015^2 ~ 2e-4)
    sel = waves.x > 2e-3
    assert np.max(np.abs(norm.k[sel, 0] / waves.k[sel, 0] - 1)) < 2e-3


def test_normalised_backward_wave_is_second_order(slow_case):
    """Plain: the backward slow wave ~ first order in eps (about 40 dB down at eps ~ 0.015);
    normalised: second order (about 80 dB and more down), the forward wave hardly changed."""
    res, waves = slow_case
    window = (5e-3, 15e-3)
    plain = decomposition.decompose(res, waves)
    normalised, _ = decomposition.decompose_wkb(
        res, waves, decomposition.wkb_normalise(waves, iterate=True))
    assert 30 < plain.backward_level(window) < 50       # 20 log10(0.015) = -36 dB
    assert normalised.backward_level(window) > 75        # 40 log10(0.015) = -73 dB
    sel = (res.x > window[0]) & (res.x < window[1])
    change = np.abs(20 * np.log10(np.abs(normalised.forward[sel, 0] / plain.forward[sel, 0])))
    assert change.max() < 0.1   # dB: 'hardly affects the forward waves'


def test_slow_wave_iteration_diverges_on_the_paper_case(paper_case):
    """Table 1's cochlea: the slow wave's WKB parameter exceeds 1 at the base, the fixed
    point runs away (flagged, not silently used); the other 44 waves converge."""
    res, waves = paper_case
    norm = decomposition.wkb_normalise(waves, iterate=True)
    assert not norm.converged[0]
    assert norm.converged[1:].all()
    # a non-converged wave keeps the one-step values
    one_step = decomposition.wkb_normalise(waves, iterate=False)
    np.testing.assert_array_equal(norm.k[:, 0], one_step.k[:, 0])


def test_decompose_wkb_rejects_foreign_normalisation(paper_case, slow_case):
    res, waves = paper_case
    _, other = slow_case
    small = decomposition.wkb_normalise(
        wfe.analyse(PAPER, 1000.0, Mesh(nx=512, ny_bm=4, ny_rest=4, nz=2)))
    with pytest.raises(ValueError, match="norm must come from"):
        decomposition.decompose_wkb(res, waves, small)
    with pytest.raises(ValueError, match="same model"):
        decomposition.decompose_wkb(res, other)


def test_a_wave_at_its_round_off_floor_counts_as_converged():
    """Table 1 read literally, its waves by zgeev on every segment (method="dense"), to
    tol = 3e-13: wave 45's iteration falls from ~3e-7 to ~6e-13 in two steps, then repeats
    that change to its last digits: round-off stops it above tol, and it has converged (no
    warning), while the slow wave's iteration runs away (not converged)."""
    from cochlea import Study

    study = Study()
    waves = wfe.analyse(study.model("fe"), study.frequency, study.mesh, method="dense")
    tol = 3e-13
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        norm = decomposition.wkb_normalise(waves, iterate=True, tol=tol)
    h = norm.history[:, 44]
    h = h[np.isfinite(h)]
    assert norm.converged[44] and not norm.converged[0]
    assert tol < h[-1] < decomposition.ROUND_OFF_FLOOR * tol
    assert h[-1] >= decomposition.FLOOR_RATIO * h[-2]
    assert h[-1] == pytest.approx(h[-2], rel=1e-6)      # the same change again: round-off
    assert np.all(h[1:-1] < 0.5 * h[:-2])  # it fell steadily until the floor


def test_a_wave_that_contracts_by_two_a_step_is_not_at_its_floor():
    """Table 1 read literally, its waves by continuation, to tol = 1e-12: wave 1's iteration
    contracts by about 2 a step (measured 0.49 to 0.50) through the round-off floor's band;
    it is followed until its change is below tol, not stopped above it as a floor."""
    from cochlea import Study

    study = Study()
    waves = wfe.analyse(study.model("fe"), study.frequency, study.mesh)
    tol = 1e-12
    norm = decomposition.wkb_normalise(waves, iterate=True, tol=tol)
    h = norm.history[:, 1]
    h = h[np.isfinite(h)]
    assert norm.converged[1] and h[-1] < tol
    steps = h[1:] / h[:-1]
    band = h[1:] < decomposition.ROUND_OFF_FLOOR * tol
    assert np.all((steps[band] > 0.4) & (steps[band] < 0.6))   # by 2, in the floor's band


# ---- the iteration's gain: derived (wkb.iteration_gains) and checked ------------------------
_SMALL = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)


def _cochlea(ell):
    """The figures' model with the 1 kHz place kept at 21 mm and map scale ``ell`` (m)."""
    m = BoxModel(bm_mass=0.2, stiffness_mass=0.644)
    return wfe.analyse(m.replace(length_scale=ell, omega_base=2 * math.pi * 1e3
                                 * math.exp(21e-3 / ell)), 1000.0, _SMALL)


@pytest.fixture(scope="module")
def cochleae():
    return {ell: _cochlea(ell) for ell in (20e-3, 28e-3)}


def test_the_derived_gain_is_the_linearised_step(cochleae):
    """``J`` of the package's own step applied to an error exp(i q x) returns it multiplied
    by eps sin(q Delta) / (2 |k| Delta), segment by segment, where k Delta << 1 (the
    derivation's premise) and away from the base's extrapolated face."""
    w = cochleae[28e-3]
    J = decomposition.iteration_jacobian(w)
    eps = wkb.wkb_parameter(w.x, w.k[:, 0])
    inner = (np.arange(len(w.x)) >= 10) & (np.abs(w.k[:, 0]) * w.delta < 0.3)
    assert inner.sum() > len(w.x) // 2
    for q_delta in (0.2, math.pi / 2):
        eta = np.exp(1j * q_delta * np.arange(len(w.x)))
        seen = np.abs(J @ eta)[inner]
        derived = (eps * math.sin(q_delta) / (2 * np.abs(w.k[:, 0]) * w.delta))[inner]
        assert np.allclose(seen, derived, rtol=0.03), q_delta
    smooth, largest = wkb.iteration_gains(w)
    assert np.allclose(smooth, eps**2) and np.allclose(largest, eps / (2 * np.abs(w.k[:, 0])
                                                                        * w.delta))


@pytest.mark.parametrize("ell", [20e-3, 28e-3])
def test_the_iteration_grows_by_the_spectral_radius_of_its_step(cochleae, ell):
    """The change of the slow wave's iterate shrinks per step by the spectral radius of the
    linearised step once its smooth start has decayed, and that radius is the largest
    derived gain's maximum along x (the old estimate pi eps / (|k| Delta) is 2 pi larger)."""
    w = cochleae[ell]
    radius = np.abs(np.linalg.eigvals(decomposition.iteration_jacobian(w))).max()
    smooth, largest = wkb.iteration_gains(w)
    assert radius == pytest.approx(largest.max(), rel=0.15)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)       # l = 20 mm meets no tolerance
        history = decomposition.wkb_normalise(w, iterate=True).history[:, 0]
    h = history[np.isfinite(history)]
    late = h[-9:]
    rate = (late[-1] / late[0]) ** (1 / 8)
    assert rate == pytest.approx(radius, rel=0.15)
    assert smooth.max() < 0.01 < radius < 1


def test_a_radius_above_one_diverges(paper_case):
    """On the paper's cochlea the radius is far above 1 and the slow wave's iteration
    diverges."""
    waves = paper_case[1]
    radius = np.abs(np.linalg.eigvals(decomposition.iteration_jacobian(waves))).max()
    assert radius > 10
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        assert not decomposition.wkb_normalise(waves, iterate=True).converged[0]
