"""Tests of cochlea.solvers.wfe: the wave finite element method of Sec. III b (Eqs. 26-32)."""

import functools
import math

import numpy as np
import pytest
import scipy.linalg
from models import FE_READING, PAPER, RIGID, SMALL, UNIFORM
from scipy.optimize import linear_sum_assignment

from cochlea import BoxModel, fe, section, segments, semi_analytic, wfe
from cochlea.model.mesh import Mesh
from cochlea.solvers import wfe_eigen

# Meshes coarser than the paper's (nx < 512) on purpose, for cheap or convergence checks:
# there Delta > B / ny_bm, so segment_stiffness warns of the ACM plate's spurious mode
# (segments.PlateWarning, an error under pyproject's filterwarnings); expected in these tests.
COARSE = pytest.mark.filterwarnings("ignore::cochlea.discretisation.segments.PlateWarning")
ALIASING = pytest.mark.filterwarnings("ignore::cochlea.solvers.wfe.AliasingWarning")


def _dense(seg, n):
    """D~(n) from the documented attributes: fluid everywhere, + bm on the BM nodes (Eq. 25)."""
    d = seg.fluid.astype(complex)
    d[np.ix_(seg.bm_index, seg.bm_index)] += seg.bm[n]
    return d


SEGS = [0, 150, 300, 511]


# ---- counts and signs ---------------------------------------------------------------------
def test_paper_mesh_counts_and_signs(paper_waves):
    w = paper_waves
    assert w.n_waves == 90  # 2 x 45 face DOFs (paper: "90 eigenvalues")
    assert w.k.shape == (512, 45)
    assert w.lam.shape == (512, 45) and w.phi.shape == (512, 45, 45)
    assert np.all(w.k.imag < 0)  # passive: every forward wave decays (strictly, with damping)
    assert np.all(np.abs(w.lam) <= 1)
    # k and lambda agree: lambda = exp(-i k Delta) (Eq. 32); round-off of log/exp
    np.testing.assert_allclose(np.exp(-1j * w.k * w.delta), w.lam, rtol=1e-12)
    np.testing.assert_array_equal(w.k_backward, -w.k)


def test_segments_dense(paper_waves):
    seg = paper_waves.segments
    for n in SEGS:
        d = seg.dense(n)
        np.testing.assert_array_equal(d, _dense(seg, n))
        # Eq. 25 is complex symmetric (reciprocity); round-off
        assert np.abs(d - d.T).max() <= 1e-12 * np.abs(d).max()
    assert seg.dense().shape == (512, 90, 90)


# ---- against the explicit transfer matrix -------------------------------------------------
@pytest.mark.parametrize("n", SEGS)
def test_eigen_residuals_explicit_transfer_matrix(paper_waves, n):
    w = paper_waves
    t = wfe.transfer_matrix(w.segments, n)
    for q, lam in ((w.q_forward[n], w.lam[n]), (w.q_backward[n], 1 / w.lam[n])):
        psi = np.vstack([w.phi[n], q])
        res = (np.linalg.norm(t @ psi - psi * lam, axis=0)
               / (np.abs(lam) * np.linalg.norm(psi, axis=0)))
        # Relative to |lambda| |psi|. Forming T needs D~_LR^-1 and mixes pressure and flux
        # scales (|T| ~ 1e6, cond T ~ 1.6e12), so round-off can reach eps |T| / min|lambda|
        # ~ 6e-8 in the worst case; observed <= 1e-11. Bound 1e-8.
        assert res.max() < 1e-8, res.max()


@pytest.mark.parametrize("n", SEGS)
def test_eigenvalues_pair_lambda_and_inverse(paper_waves, n):
    w = paper_waves
    t = wfe.transfer_matrix(w.segments, n)
    theirs = np.linalg.eigvals(t)
    ours = np.concatenate([w.lam[n], 1 / w.lam[n]])
    # One-to-one matching (assignment on relative distance), then compare.
    cost = np.abs(theirs[:, None] - ours[None, :]) / np.abs(ours[None, :])
    r, c = linear_sum_assignment(cost)
    # eigvals on the ill-conditioned T (cond ~1e12) vs the half-size problem: the eigenvalues
    # are well separated, observed agreement 3e-12; bound 1e-6.
    assert cost[r, c].max() < 1e-6


@pytest.mark.parametrize("n", [0, 300])
def test_transfer_matrix_symplectic(paper_waves, n):
    # T^T J T = J: why the eigenvalues come in pairs lambda, 1/lambda (reciprocity).
    nf = paper_waves.segments.mesh.n_face
    t = wfe.transfer_matrix(paper_waves.segments, n)
    j = np.block([[np.zeros((nf, nf)), np.eye(nf)], [-np.eye(nf), np.zeros((nf, nf))]])
    # round-off relative to |T|^2 (~1.6e12): observed 1e-8 absolute
    assert np.abs(t.T @ j @ t - j).max() < 1e-12 * np.linalg.norm(t, 2) ** 2


def test_left_eigenvectors_give_unit_amplitudes(paper_waves):
    w = paper_waves
    m = w.k.shape[1]
    eye = np.eye(m)
    worst = 0.0
    for j in range(m):
        af, ab = w.amplitudes(w.phi[:, :, j], w.q_forward[:, :, j])
        worst = max(worst, np.abs(af - eye[j]).max(), np.abs(ab).max())
        af, ab = w.amplitudes(w.phi[:, :, j], w.q_backward[:, :, j])
        worst = max(worst, np.abs(ab - eye[j]).max(), np.abs(af).max())
    # Q^-1 Q = I from the closed-form left eigenvectors; round-off times the conditioning of
    # the symplectic normalisation N_j (observed 7e-12). Bound 1e-8.
    assert worst < 1e-8


# ---- rigid BM: the cut-off duct modes -----------------------------------------------------
@COARSE
def test_rigid_bm_duct_modes_second_order():
    f = 20e3
    omega = 2 * math.pi * f
    cs = section.cross_section(RIGID, Mesh())
    kappa2 = scipy.linalg.eigh(cs.stiffness, cs.mass, eigvals_only=True)   # transverse, 1/m^2
    k_exact = np.sqrt((omega / RIGID.sound_speed) ** 2 - kappa2 + 0j)
    k_exact = np.where(k_exact.imag > 0, -k_exact, k_exact)
    k_exact = k_exact[np.argsort(np.abs(k_exact))][:3]  # plane wave + 2 first cut-off modes
    # The three are resolved on the coarsest mesh (|k| Delta <= 0.87 at nx = 128).
    errs = []
    for nx in (128, 256, 512):
        waves = wfe.analyse(RIGID, f, Mesh(nx=nx))
        kw = waves.k[nx // 2]
        kw = kw[np.argsort(np.abs(kw))][:3]
        errs.append(np.abs(kw / k_exact - 1))
    errs = np.array(errs)
    # Discretisation error O((k Delta)^2): plane wave 2e-5, cut-off modes 3e-2 at nx = 128.
    assert np.all(errs[0] < 0.05)
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all((orders > 1.8) & (orders < 2.2)), orders


# ---- uniform guide: convergence and the FE response as an independent route --------------
def _slow_k(model, nx):
    waves = wfe.analyse(model, 1000.0, Mesh(nx=nx))
    return waves.k[nx // 2, 0], waves


def test_uniform_guide_slow_wave_second_order():
    # k does not depend on x or L in a uniform guide; a guide L/8 long with nx/8 segments has
    # the segment length of nx = 256 ... 2048 on the full length, at an eighth of the cost.
    short = UNIFORM.replace(length=UNIFORM.length / 8)
    k = np.array([_slow_k(short, n)[0] for n in (128, 256, 512, 1024)])
    d = np.abs(np.diff(k))
    orders = np.log2(d[:-1] / d[1:])
    # Observed 2.07, 1.80 (and 1.95 for 1024 -> 2048): the fluid's O(Delta^2) error with a
    # small O(Delta^4) remainder of the ACM slice's x-bending; coarser (32, 64) the
    # Delta^4 part dominates (orders ~4). Band 1.7-2.3 around second order.
    assert np.all((orders > 1.7) & (orders < 2.3)), orders
    limit = k[-1] + (k[-1] - k[-2]) / 3   # Richardson, second order
    # The finest mesh is within its O(Delta^2) error of the limit: |k - k_inf| ~ d[-1] / 3.
    assert abs(k[-1] - limit) < 2 * d[-1]
    # and the full-length guide at nx = 1024 has the same k as the short one at nx = 128
    k1024, _ = _slow_k(UNIFORM, 1024)
    assert abs(k1024 / k[0] - 1) < 1e-6  # only the 1e-8 x-variation of w_n (l = 1e6 m) differs


@COARSE
@pytest.mark.parametrize("nx", [256, 512])
def test_uniform_guide_fe_decays_at_wfe_k(nx):
    k_wfe, waves = _slow_k(UNIFORM, nx)
    res = fe.solve(waves.segments)
    sel = (res.x > 5e-3) & (res.x < 25e-3)
    # fit log v = c - i k x on the stretch away from both ends
    logv = np.log(np.abs(res.v_bm[sel])) + 1j * np.unwrap(np.angle(res.v_bm[sel]))
    slope = np.polyfit(res.x[sel], logv, 1)[0]
    k_fit = 1j * slope
    # Contamination of the stretch: the next forward wave, Im k more negative by 2.05 mm^-1,
    # is down by exp(-2.05 * 5) ~ 4e-5 at 5 mm; the apical reflection by exp(-2 * 1.14 * 10)
    # ~ 1e-10. Bound 1e-4 (paper-independent; brief asked 1e-3). Observed 4e-9.
    assert abs(k_fit / k_wfe - 1) < 1e-4
    next_im = waves.k[nx // 2, 1].imag
    assert next_im - k_wfe.imag < -2e3   # the premise of the bound above


# ---- tracking -----------------------------------------------------------------------------
def test_slow_wave_tracking_continuous(paper_waves):
    k = paper_waves.k[:, 0]
    dk = np.abs(np.diff(k))
    # A swap to another wave would jump by the distance between the waves (>= 1 mm^-1 apically,
    # up to 30 mm^-1). The smooth slow wave: max |dk| = 1.5 mm^-1 = 0.045 max |k| where its k
    # changes fastest (x ~ 21 mm). Bound: 0.1 max |k|.
    assert dk.max() < 0.1 * np.abs(k).max()
    # No isolated jump: a smooth curve has |dk_n| ~ |dk_{n+-1}| (observed ratio <= 1.012);
    # a wrong assignment gives a spike. Bound 2.
    ratio = dk[1:-1] / np.maximum(dk[:-2], dk[2:])
    assert ratio.max() < 2
    # and it is the slow wave at the base: least attenuated, |Im k| << Re k
    assert k[0].imag == paper_waves.k[0].imag.max()
    assert abs(k[0].imag) < 0.2 * k[0].real


# ---- warnings and input -------------------------------------------------------------------
@COARSE
def test_aliasing_warning_on_coarse_mesh():
    # nx = 16: Delta = 2.2 mm, so |Re k| Delta > pi/2 already for Re k > 0.7 mm^-1; the slow
    # wave's Re k exceeds 1 mm^-1 beyond ~15 mm (Fig. 5).
    with pytest.warns(wfe.AliasingWarning):
        wfe.analyse(PAPER, 1000.0, Mesh(nx=16))


@pytest.mark.parametrize("frequency", [0.0, -1.0, float("nan")])
def test_bad_frequency(frequency):
    with pytest.raises(ValueError, match=r"frequency must be finite and > 0 Hz"):
        wfe.analyse(PAPER, frequency, SMALL)


def test_bad_mesh():
    with pytest.raises(ValueError, match=r"ny_rest must be >= 1 when the BM is narrower"):
        wfe.analyse(PAPER, 1000.0, Mesh(nx=16, ny_rest=0))
    with pytest.raises(ValueError, match=r"nx must be an integer >= 1, got 0"):
        wfe.analyse(PAPER, 1000.0, Mesh(nx=0))


def test_verify_matches_the_explicit_checks(paper_waves):
    # wfe.verify packages the checks above for one segment; same bounds (round-off of the
    # ill-conditioned explicit T, see test_eigen_residuals_explicit_transfer_matrix)
    out = wfe.verify(paper_waves, 300)
    assert out["forward_residual"] < 1e-8 and out["backward_residual"] < 1e-8
    assert out["eigenvalue_mismatch"] < 1e-6 and out["left_right_identity"] < 1e-8


# ---- pinned paper-case value --------------------------------------------------------------
def test_pinned_slow_wave_largest_re_k():
    """The tracked slow wave's largest Re k for the book's FE reading (1 kHz, Mesh()).

    Value as of this commit (19.844 1/mm); 1e-6 relative: round-off across BLAS/LAPACK
    builds (zgeev on 45 x 45 blocks; observed repeatability ~1e-13).
    """
    waves = wfe.analyse(FE_READING, 1000.0, Mesh())
    assert waves.k[:, 0].real.max() == pytest.approx(19844.43927776639, rel=1e-6)


# ---- read-only results --------------------------------------------------------------------
@pytest.mark.parametrize("name", ["x", "k", "lam", "phi", "q_forward", "q_backward", "norm"])
def test_waves_arrays_are_read_only(small_waves, name):
    with pytest.raises(ValueError, match="read-only"):
        getattr(small_waves, name)[0] = 0


@pytest.mark.parametrize("name", ["x", "fluid", "bm_index", "bm", "recovery", "modal",
                                  "radial_y", "radial", "bending_stiffness"])
def test_segments_arrays_are_read_only(small_segments, name):
    with pytest.raises(ValueError, match="read-only"):
        getattr(small_segments, name)[0] = 0


# ---- bad input to every public function ---------------------------------------------------
def _bad_calls(seg, waves):
    nf = seg.mesh.n_face
    return [
        (lambda: wfe.analyse(PAPER, 1000.0, SMALL, track="yes"), TypeError,
         r"track must be True or False, got str"),
        (lambda: wfe.analyse("model", 1000.0), TypeError, r"model must be a BoxModel or the"),
        (lambda: wfe.segment_blocks(PAPER), TypeError, r"seg must be the Segments of"),
        (lambda: wfe.transfer_matrix(seg, -1), ValueError,
         r"n must be an integer in \[0, 255\], got -1"),
        (lambda: wfe.transfer_matrix(seg, 256), ValueError,
         r"n must be an integer in \[0, 255\], got 256"),
        (lambda: wfe.transfer_matrix(seg, 1.0), TypeError, r"n must be an integer, got float"),
        (lambda: wfe.transfer_matrix(waves, 0), TypeError, r"seg must be the Segments of"),
        (lambda: wfe.verify(waves, -1), ValueError, r"n must be an integer in \[0, 255\]"),
        (lambda: wfe.verify(waves, 256), ValueError, r"n must be an integer in \[0, 255\]"),
        (lambda: wfe.verify(seg, 0), TypeError, r"waves must be the Waves of cochlea\.wfe"),
        (lambda: wfe.radial_bending_fraction(waves, order=0), ValueError,
         r"order must be an integer >= 1, got 0"),
        (lambda: wfe.radial_bending_fraction(waves, order=True), TypeError,
         r"order must be an integer, got bool"),
        (lambda: wfe.select_waves(waves, n_least=0), ValueError,
         r"n_least must be an integer in \[1, 5\], got 0"),
        (lambda: wfe.select_waves(waves, threshold=1.5), ValueError,
         r"threshold must be <= 1\.0, got 1\.5"),
        (lambda: wfe.select_waves(None), TypeError, r"waves must be the Waves of"),
        (lambda: waves.bm_velocity("sideways"), ValueError,
         r"which must be 'forward' or 'backward', got 'sideways'"),
        (lambda: waves.bm_radial(None), ValueError, r"which must be 'forward' or 'backward'"),
        (lambda: waves.amplitudes(np.ones((256, nf - 1)), np.ones((256, nf))), ValueError,
         r"p must have shape \(256, 6\), got shape \(256, 5\)"),
        (lambda: waves.amplitudes(np.ones((256, nf)), None), TypeError,
         r"q must be a numeric array, got NoneType"),
        (lambda: wfe.Waves(x=waves.x, k=waves.k[:-1], lam=waves.lam, phi=waves.phi,
                           q_forward=waves.q_forward, q_backward=waves.q_backward,
                           norm=waves.norm, segments=seg), ValueError,
         r"k must have shape \(256, 6\)"),
        (lambda: wfe.Waves(x=waves.x, k=waves.k, lam=waves.lam, phi=waves.phi,
                           q_forward=waves.q_forward, q_backward=waves.q_backward,
                           norm=waves.norm, segments="seg"), TypeError,
         r"segments must be the Segments of"),
    ]


@pytest.mark.parametrize("case", range(21))
def test_bad_input_names_the_argument(small_segments, small_waves, case):
    call, error, pattern = _bad_calls(small_segments, small_waves)[case]
    with pytest.raises(error, match=pattern):
        call()


# ---- the least attenuated waves on fine sections (n_waves) --------------------------------
def _rel_cols(a, b):
    return (np.abs(a - b) / np.abs(b)).max(axis=0)


def test_n_waves_follows_the_dense_paths_waves(paper_waves):
    """Arnoldi at the base, then each wave followed by Rayleigh quotient iteration: the same
    tracked waves as the dense eigenproblem with assignment tracking. Both are eigen-pairs to
    about 1e-12 (verify); where two waves are close the wavenumbers' condition amplifies that
    (observed: 1.5e-10 for the slow wave, 4e-13 and below for the others)."""
    waves = wfe.analyse(paper_waves.segments, n_waves=10)
    assert waves.k.shape == (512, 10) and waves.phi.shape == (512, 45, 10)
    err = _rel_cols(waves.k, paper_waves.k[:, :10])
    assert err[0] < 1e-8 and err[1:].max() < 1e-10, err
    for n in (0, 200, 511):
        assert max(wfe.verify(waves, n).values()) < 1e-9
    # the same eigenvectors up to a complex factor: |phi^H phi_dense| = 1 (unit 2-norms)
    overlap = np.abs(np.einsum("nkj,nkj->nj", waves.phi.conj(), paper_waves.phi[:, :, :10]))
    np.testing.assert_allclose(overlap, 1.0, atol=1e-7)


@pytest.mark.parametrize("model, frequency, h, m", [
    (FE_READING, 4000.0, None, 3),  # the default jumps (7 segments): every run lands
    (FE_READING, 4000.0, 22, 3),    # too long beyond the peak: halved from the first miss
    # twelve waves: a step whose shift is an eigenvalue to round-off (a singular system)
    # stops that pair alone, and the twelfth wave's jump lands on another pair once
    (FE_READING, 4000.0, None, 12),
    # Table 1 read literally: waves crossing in the cut-off region (and shorter than 4
    # elements near the peak: the aliasing warning, of no matter to the tracking)
    pytest.param(BoxModel(), 4000.0, None, 3, marks=ALIASING),
    pytest.param(BoxModel(), 16000.0, 64, 3, marks=ALIASING),
])
def test_following_by_runs_is_the_neighbour_to_neighbour_tracking(monkeypatch, model,
                                                                   frequency, h, m):
    """The waves followed by jumps and side-by-side runs are those followed one segment at a
    time (h=1): also where jumps miss and are halved, and where the slow wave meets other
    evanescent pairs apical of its peak (a jump's pairs are only a check). The same pairs
    to the iteration's accuracy: 3.4e-11 at worst (Table 1 literal, 4 kHz, the cut-off slow
    wave at x = 32.5 mm), where another pair would differ by its gap, 4 % there."""
    seg = segments.segment_stiffness(model, frequency, Mesh())
    follow = wfe_eigen._follow
    found = []
    for step in (1, h):
        monkeypatch.setattr(wfe_eigen, "_follow", functools.partial(follow, h=step))
        found.append(wfe.analyse(seg, n_waves=m))
    one, runs = found
    np.testing.assert_allclose(runs.k, one.k, rtol=1e-9)
    np.testing.assert_allclose(np.abs(np.einsum("nkj,nkj->nj", one.phi.conj(), runs.phi)),
                               1.0, atol=1e-9)


def test_a_singular_system_in_a_batch_is_solved_alone():
    a = np.array([np.eye(3), np.zeros((3, 3)), 2 * np.eye(3)], dtype=complex)
    b = np.ones((3, 3, 1), dtype=complex)
    z, singular = wfe_eigen._solve_each(a, b)
    assert singular.tolist() == [False, True, False]
    np.testing.assert_allclose(z, [[1, 1, 1], [0, 0, 0], [0.5, 0.5, 0.5]])
    z, singular = wfe_eigen._solve_each(a[::2], b[::2])
    assert not singular.any() and z.shape == (2, 3)


@pytest.mark.parametrize("ny_bm, nz", [(4, 4), (8, 8)])
def test_n_waves_untracked_are_the_least_attenuated_of_all(ny_bm, nz):
    """Per segment (track=False), the Arnoldi set is the dense path's ten least attenuated,
    on 8 x 4 and 16 x 8 (six segments along the cochlea, built at their centres). Observed
    differences: up to 3e-7 relative on 8 x 4 at 1 kHz, where the slow wave lies within
    1e-4 of another eigenvalue (ill-conditioned pair; both paths' residuals are 1e-12)."""
    mesh = Mesh(nx=512, ny_bm=ny_bm, ny_rest=ny_bm, nz=nz)
    seg = segments.segment_stiffness(PAPER, 1000.0, mesh,
                                     centres=np.linspace(2e-3, 33e-3, 6))
    dense = wfe.analyse(seg, track=False)
    fast = wfe.analyse(seg, track=False, n_waves=10)
    err = _rel_cols(fast.k, dense.k[:, :10])
    assert err.max() < 1e-6, err
    for n in range(6):
        assert max(wfe.verify(fast, n).values()) < 1e-9


@pytest.mark.parametrize("x", [5e-3, 10e-3, 18e-3])
def test_n_waves_slow_wave_on_16x8_converges_to_safe(x):
    """The 16 x 8 section's slow wave by Arnoldi against the SAFE cross-section eigenproblem
    on the same section: the discretisation along x only (test_safe's bound at nx = 1024,
    1.5e-4; the section is the same in both)."""
    model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)
    mesh = Mesh(nx=1024, ny_bm=8, ny_rest=8, nz=8)
    seg = segments.segment_stiffness(model, 1000.0, mesh, centres=[x])
    k = wfe.analyse(seg, track=False, n_waves=10).k[0]
    k_safe = semi_analytic.wavenumbers(model, 1000.0, x, mesh=mesh)
    assert abs(k[0] / k_safe[0] - 1) < 1.5e-4
    # and the ten least attenuated SAFE roots are the ten WFE waves, each within its
    # O((k Delta)^2) discretisation error (|k| Delta < 0.2 here: 1e-2 bounds (k Delta)^2 / 3)
    err = np.abs(k - k_safe[:10]) / np.abs(k_safe[:10])
    assert err.max() < 1e-2, err


@pytest.mark.parametrize("n_waves, error, pattern", [
    (0, ValueError, r"n_waves must be an integer in \[1, 4\], got 0"),
    (5, ValueError, r"n_waves must be an integer in \[1, 4\], got 5"),
    (2.0, TypeError, r"n_waves must be an integer, got float"),
])
def test_n_waves_bad_input(small_segments, n_waves, error, pattern):
    with pytest.raises(error, match=pattern):
        wfe.analyse(small_segments, n_waves=n_waves)


# ---- all the waves by continuation (method="continuation", the default from 8 segments) ---
def _continuation_against_dense(seg):
    """Both paths' tracked waves: wavenumbers' relative difference per wave, eigenvectors'
    overlap |phi^H phi_dense| (unit 2-norms), and the continuation's zgeev count."""
    fast = wfe.analyse(seg, method="continuation")
    dense = wfe.analyse(seg, method="dense")
    overlap = np.abs(np.einsum("nkj,nkj->nj", fast.phi.conj(), dense.phi))
    zgeev = int(wfe_eigen._all_by_continuation(seg)[4].sum())
    return fast, _rel_cols(fast.k, dense.k), overlap, zgeev


def test_continuation_is_the_dense_path_on_the_paper_grid(paper_waves):
    """Rayleigh quotient iteration from segment to segment finds every segment's complete set
    of 45 eigen-pairs: the same tracked waves as zgeev on every segment, and zgeev needed only
    at the start of each of the 16 runs of 32 segments. The two differ most in the slow wave,
    whose small nu zgeev gets only to its backward error |2 s| eps: against a 35-digit
    eigen-solution (mpmath) of segment 5's double-precision pencil, zgeev is off by 1.4e-10
    and the continuation by 6.5e-13 (its quotient is iterated until it no longer moves)."""
    fast, err, overlap, dense = _continuation_against_dense(paper_waves.segments)
    assert err.max() < 1e-10, err
    np.testing.assert_allclose(overlap, 1.0, atol=1e-10)
    assert dense == 16
    for n in (0, 31, 32, 300, 511):                      # run starts and ends, and between
        assert max(wfe.verify(fast, n).values()) < 1e-10


@pytest.mark.parametrize("case", ["exceptional point", "active", "2 kHz"])
def test_continuation_is_the_dense_path_off_the_paper_case(case):
    """At the damping where waves 1 and 2 merge (an exceptional point between two segments,
    where zgeev takes over one segment), with Zweig's active BM, and at 2 kHz. Wave 1 is the
    ill-conditioned one there: measured 1.3e-10, 1.0e-10 and 3e-11, zgeev's error (see
    above)."""
    from cochlea import partition

    model, frequency = FE_READING, 1000.0
    if case == "exceptional point":
        model = model.replace(damping_ratio=0.1771260458878426)  # Study.exceptional_point
    elif case == "active":
        model = model.replace(partition=partition.Zweig(gain=0.1))
    else:
        frequency = 2000.0
    seg = segments.segment_stiffness(model, frequency, Mesh())
    _, err, overlap, dense = _continuation_against_dense(seg)
    assert err.max() < 5e-9, err
    np.testing.assert_allclose(overlap, 1.0, atol=1e-9)
    assert 16 <= dense <= 24


def test_continuation_is_the_dense_path_on_16x8():
    """153 pairs a segment, on 40 neighbouring segments of the 512 from 15 mm (two runs)."""
    mesh = Mesh(nx=512, ny_bm=8, ny_rest=8, nz=8)
    centres = 15e-3 + mesh.spacing(FE_READING) * np.arange(40)
    seg = segments.segment_stiffness(FE_READING, 1000.0, mesh, centres=centres)
    _, err, overlap, dense = _continuation_against_dense(seg)
    assert err.max() < 1e-9, err
    np.testing.assert_allclose(overlap, 1.0, atol=1e-9)
    assert dense == 2


def test_continuation_falls_back_to_zgeev_where_the_pairs_fail():
    """A segment whose starting pairs are another pencil's entirely (a step in the BM's
    stiffness) still gets its complete set, from zgeev when the iteration does not give it:
    forced here by starting every pair from one eigen-pair."""
    seg = segments.segment_stiffness(FE_READING, 1000.0, SMALL)
    ds, d, lr, e, et = wfe_eigen._duct_pencil(seg)
    eo = wfe_eigen._pair_rows(e)
    g, c = wfe_eigen._bm_parts(seg, 10)
    nu, x = wfe_eigen._dense_duct(d, lr, e, et, g, c)
    start_x = np.broadcast_to(x[:, 0], (1, len(nu), len(nu))).copy()
    _, _, accepted = wfe_eigen._continue_pairs(d, lr, e, eo, g[None], c[None], start_x)
    assert not accepted[0]                       # every pair on one eigen-pair: refused
    found, _, accepted = wfe_eigen._continue_pairs(d, lr, e, eo, g[None], c[None], x.T[None])
    assert accepted[0]                           # the pencil's own pairs: accepted
    np.testing.assert_allclose(found[0], nu, rtol=1e-9)


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(method="eig"), r"method must be 'auto', 'dense' or 'continuation', got 'eig'"),
    (dict(method=None), r"method must be 'auto', 'dense' or 'continuation', got None"),
    (dict(method="dense", n_waves=2), r"method='dense' is for all the waves: with n_waves"),
])
def test_method_bad_input(small_segments, kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        wfe.analyse(small_segments, **kwargs)
