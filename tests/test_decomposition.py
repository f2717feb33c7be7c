"""Tests of cochlea.decomposition: the FE response split into waves (Sec. IV, Eqs. 33-38)."""

import dataclasses
import warnings

import numpy as np
import pytest
from models import FE_READING, PAPER, UNIFORM

from cochlea import decomposition, fe, wfe
from cochlea.model.mesh import Mesh
from cochlea.solvers.fe import FEResult

# The same guide, exactly uniform (exp(-x / 1e300) == 1.0: all segments identical) and 8.75 mm
# long, so that a wave decaying at 1.1-3.2 mm^-1 stays far above round-off along it.
EXACT = UNIFORM.replace(length_scale=1e300, length=UNIFORM.length / 4)


# Meshes coarser than the paper's (nx < 512) on purpose, for cheap or convergence checks:
# there Delta > B / ny_bm, so segment_stiffness warns of the ACM plate's spurious mode
# (segments.PlateWarning, an error under pyproject's filterwarnings); expected in these tests.
COARSE = pytest.mark.filterwarnings("ignore::cochlea.discretisation.segments.PlateWarning")


@pytest.fixture(scope="module")
def paper_case(paper_result, paper_waves):
    return paper_result, paper_waves, decomposition.decompose(paper_result, paper_waves)


@pytest.fixture(scope="module")
def uniform_case():
    res = fe.solve(UNIFORM, 1000.0, Mesh(nx=512))
    waves = wfe.analyse(res.segments)
    return res, waves, decomposition.decompose(res, waves)


def test_completeness_paper_case(paper_case):
    res, _, dec = paper_case
    # The 90 eigenvectors are a basis of the state space: contributions add up to the FE
    # modal BM velocity to round-off (observed 4e-13).
    assert dec.residual() < 1e-10
    np.testing.assert_array_equal(dec.total, res.v_bm)
    assert dec.forward.shape == dec.backward.shape == (512, 45)


def test_uniform_guide_single_forward_wave(uniform_case):
    res, waves, dec = uniform_case
    tot = np.abs(dec.total)
    # Window: from 10 mm, where the evanescent forward waves launched at the stapes (the next
    # one has Im k more negative by 2.05 mm^-1) are down by > e^-20 relative to the slow
    # wave, to 15 mm, where |total| is still 3e-8 of its base value (far above round-off).
    sel = (dec.x > 10e-3) & (dec.x < 15e-3)
    others = np.abs(dec.forward[sel, 1:]).max(axis=1) / tot[sel]
    backward = np.abs(dec.backward[sel]).max(axis=1) / tot[sel]
    # A uniform guide reflects nothing but at the apex, exp(-2 * 1.14 mm^-1 * 20 mm) ~ 1e-20
    # away; round-off in the amplitudes (cond of Q) sits at ~1e-9. Bound 1e-8.
    assert others.max() < 1e-8
    assert backward.max() < 1e-8
    np.testing.assert_allclose(dec.forward[sel, 0], dec.total[sel], rtol=1e-8)


def test_uniform_guide_evanescent_waves_decay_at_their_rates(uniform_case):
    _, waves, dec = uniform_case
    sel = (dec.x > 0.5e-3) & (dec.x < 3e-3)
    for j in range(1, 5):
        ratio = np.log(np.abs(dec.forward[sel, j]) / np.abs(dec.total[sel]))
        slope = np.polyfit(dec.x[sel], ratio, 1)[0]
        expected = waves.k[0, j].imag - waves.k[0, 0].imag
        # |v_j / v_total| ~ exp((Im k_j - Im k_1) x); the total is the slow wave to 1e-2 in
        # this stretch, which perturbs the slope by ~1e-2 relative (observed 0.1-0.3 %).
        assert slope == pytest.approx(expected, rel=1e-2)


@COARSE
def test_two_known_waves_recovered_by_amplitudes():
    waves = wfe.analyse(EXACT, 1000.0, Mesh(nx=64))
    nx, m = waves.k.shape
    rng = np.random.default_rng(7)
    j1, j2 = 0, 3
    alpha = rng.standard_normal(nx) + 1j * rng.standard_normal(nx)
    beta = rng.standard_normal(nx) + 1j * rng.standard_normal(nx)
    p = alpha[:, None] * waves.phi[:, :, j1] + beta[:, None] * waves.phi[:, :, j2]
    q = alpha[:, None] * waves.q_forward[:, :, j1] + beta[:, None] * waves.q_backward[:, :, j2]
    af, ab = waves.amplitudes(p, q)
    want_f = np.zeros((nx, m), dtype=complex)
    want_b = np.zeros((nx, m), dtype=complex)
    want_f[:, j1] = alpha
    want_b[:, j2] = beta
    scale = np.abs(alpha).max() + np.abs(beta).max()
    # left x right eigenvectors = identity to round-off (observed ~1e-11); bound 1e-8.
    assert np.abs(af - want_f).max() < 1e-8 * scale
    assert np.abs(ab - want_b).max() < 1e-8 * scale


@COARSE
def test_two_wave_field_through_decompose():
    """A field made of one forward and one backward wave of a uniform guide, decomposed."""
    mesh = Mesh(nx=64)
    waves = wfe.analyse(EXACT, 1000.0, mesh)
    seg = waves.segments
    j1, j2 = 0, 1
    lam1, lam2 = waves.lam[0, j1], waves.lam[0, j2]
    faces = np.arange(mesh.nx + 1)
    a, b = 0.7 - 0.2j, 0.3 + 0.5j
    # forward wave: a lam1^i phi1 on face i; backward wave: b lam2^(nx - i) phi2 (from the apex)
    f1 = a * lam1 ** faces
    f2 = b * lam2 ** (mesh.nx - faces)
    p = f1[:, None] * waves.phi[0, :, j1] + f2[:, None] * waves.phi[0, :, j2]
    w = seg.bm_displacement(p[:-1], p[1:])
    res = FEResult(x=seg.x, v_bm=seg.modal_velocity(w), pressure=p, w=w, segments=seg)
    dec = decomposition.decompose(res, waves)
    level = np.abs(f1[1:]) + np.abs(f2[1:])            # amplitudes on each right face
    # Round-off relative to the local field (observed 2e-14; v_bm 6e-13); bound 1e-8.
    assert np.all(np.abs(dec.a_forward[:, j1] - f1[1:]) < 1e-8 * level)
    assert np.all(np.abs(dec.a_backward[:, j2] - f2[1:]) < 1e-8 * level)
    others_f = np.delete(dec.a_forward, j1, axis=1)
    others_b = np.delete(dec.a_backward, j2, axis=1)
    assert np.all(np.abs(others_f).max(axis=1) < 1e-8 * level)
    assert np.all(np.abs(others_b).max(axis=1) < 1e-8 * level)
    np.testing.assert_allclose(dec.forward[:, j1] + dec.backward[:, j2], res.v_bm,
                               rtol=1e-8, atol=1e-12 * np.abs(res.v_bm).max())


def test_invariant_under_eigenvector_scaling(paper_case):
    res, waves, dec = paper_case
    rng = np.random.default_rng(3)
    shape = waves.k.shape
    alpha = np.exp(rng.uniform(-2, 2, shape) + 1j * rng.uniform(-np.pi, np.pi, shape))
    scaled = dataclasses.replace(
        waves,
        phi=waves.phi * alpha[:, None, :],
        q_forward=waves.q_forward * alpha[:, None, :],
        q_backward=waves.q_backward * alpha[:, None, :],
        norm=waves.norm * alpha**2,
    )
    dec2 = decomposition.decompose(res, scaled)
    scale = np.abs(dec.total).max()
    # Each contribution u_j a_j is scale-free (u ~ alpha, a ~ 1/alpha): round-off relative to
    # each contribution, plus round-off of the whole response for the ~1e-30 ones.
    for a, b in ((dec.forward, dec2.forward), (dec.backward, dec2.backward)):
        assert np.all(np.abs(a - b) <= 1e-10 * np.abs(a) + 1e-14 * scale)
    np.testing.assert_allclose(dec2.a_forward, dec.a_forward / alpha, rtol=1e-10,
                               atol=1e-14 * np.abs(dec.a_forward).max())


@COARSE
def test_mismatched_inputs_rejected(paper_case):
    res, _, _ = paper_case
    other = wfe.analyse(PAPER, 2000.0, Mesh())
    with pytest.raises(ValueError, match=r"res and waves must come from the same model, "
                                         r"frequency and mesh.* 1000\.0 Hz.* 2000\.0 Hz"):
        decomposition.decompose(res, other)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", wfe.AliasingWarning)   # not what is tested here
        coarse = wfe.analyse(PAPER, 1000.0, Mesh(nx=256))
    with pytest.raises(ValueError, match=r"res and waves must come from the same model.*"
                                         r"Mesh\(nx=512.*Mesh\(nx=256"):
        decomposition.decompose(res, coarse)


# ---- pinned paper-case value --------------------------------------------------------------
def test_pinned_completeness_of_the_book_reading():
    """Completeness of the book's FE reading (1 kHz, Mesh()): value as of this commit
    4.4e-13; the bound 1e-10 is round-off times the conditioning of the 90 eigenvectors
    (cond ~1e3 at most segments), with margin for other BLAS builds."""
    res = fe.solve(FE_READING, 1000.0, Mesh())
    assert decomposition.decompose(res).residual() < 1e-10


# ---- read-only results --------------------------------------------------------------------
@pytest.fixture(scope="module")
def small_case(small_result, small_waves):
    return decomposition.decompose(small_result, small_waves), \
        decomposition.wkb_normalise(small_waves)


@pytest.mark.parametrize("name", ["x", "forward", "backward", "a_forward", "a_backward",
                                  "total"])
def test_decomposition_arrays_are_read_only(small_case, name):
    with pytest.raises(ValueError, match="read-only"):
        getattr(small_case[0], name)[0] = 0


@pytest.mark.parametrize("name", ["k", "lam", "ratio", "history", "converged"])
def test_normalisation_arrays_are_read_only(small_case, name):
    with pytest.raises(ValueError, match="read-only"):
        getattr(small_case[1], name)[0] = 0


def test_wkb_normalise_warns_at_its_iteration_cap(small_waves):
    # one iteration cannot reach tol = 1e-15: the cap is hit and said
    with pytest.warns(RuntimeWarning, match=r"did not converge to tol=1e-15 in max_iter=1"):
        norm = decomposition.wkb_normalise(small_waves, iterate=True, tol=1e-15, max_iter=1)
    assert norm.history.shape[0] <= 2


# ---- bad input to every public function ---------------------------------------------------
def _bad_calls(res, waves, dec, norm):
    d = dec
    return [
        (lambda: decomposition.decompose(waves), TypeError, r"res must be the FEResult of"),
        (lambda: decomposition.decompose(res, res), TypeError, r"waves must be the Waves of"),
        (lambda: decomposition.decompose_wkb(res, waves, norm=dec), TypeError,
         r"norm must be the WKBNormalisation of"),
        (lambda: decomposition.decompose_wkb(None), TypeError, r"res must be the FEResult"),
        (lambda: decomposition.wkb_normalise(res), TypeError, r"waves must be the Waves of"),
        (lambda: decomposition.wkb_normalise(waves, iterate=1), TypeError,
         r"iterate must be True or False, got int"),
        (lambda: decomposition.wkb_normalise(waves, tol=0.0), ValueError,
         r"tol must be > 0\.0, got 0\.0"),
        (lambda: decomposition.wkb_normalise(waves, tol=float("nan")), ValueError,
         r"tol must be a finite real number, got nan"),
        (lambda: decomposition.wkb_normalise(waves, max_iter=0), ValueError,
         r"max_iter must be an integer >= 1, got 0"),
        (lambda: decomposition.wkb_normalise(waves, max_iter=None), TypeError,
         r"max_iter must be an integer, got NoneType"),
        (lambda: d.backward_level((10e-3, 5e-3)), ValueError, r"window must have low < high"),
        (lambda: d.backward_level(5e-3), TypeError, r"window must be a pair \(low, high\)"),
        (lambda: d.backward_level((40e-3, 50e-3)), ValueError,
         r"window must hold at least one segment centre"),
        (lambda: d.backward_level((5e-3, 10e-3), column=6), ValueError,
         r"column must be an integer in \[0, 5\], got 6"),
        (lambda: decomposition.Decomposition(x=d.x, forward=d.forward[:-1], backward=d.backward,
                                             a_forward=d.a_forward, a_backward=d.a_backward,
                                             total=d.total), ValueError,
         r"forward must have shape \(256, 6\) .*got \(255, 6\)"),
        (lambda: decomposition.WKBNormalisation(k=norm.k, lam=norm.lam[:-1], ratio=norm.ratio,
                                                history=norm.history,
                                                converged=norm.converged), ValueError,
         r"k, lam and ratio must have one shape"),
    ]


@pytest.mark.parametrize("case", range(16))
def test_bad_input_names_the_argument(small_result, small_waves, small_case, case):
    dec, norm = small_case
    call, error, pattern = _bad_calls(small_result, small_waves, dec, norm)[case]
    with pytest.raises(error, match=pattern):
        call()
