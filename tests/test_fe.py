"""Tests of cochlea.solvers.fe: the full 3D finite element model of Sec. III a (Eqs. 15-25)."""

import math

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from models import FE_READING, PAPER, RIGID, SMALL

from cochlea import fe, segments
from cochlea.model.mesh import Mesh
from cochlea.model.parameters import BoxModel

# Meshes coarser than the paper's (nx < 512) on purpose, for cheap or convergence checks:
# there Delta > B / ny_bm, so segment_stiffness warns of the ACM plate's spurious mode
# (segments.PlateWarning, an error under pyproject's filterwarnings); expected in these tests.
COARSE = pytest.mark.filterwarnings("ignore::cochlea.discretisation.segments.PlateWarning")


def _at(x, xs, v):
    return np.interp(xs, x, v.real) + 1j * np.interp(xs, x, v.imag)


# ---- algebra ------------------------------------------------------------------------------
@COARSE
def test_system_matrix_complex_symmetric():
    seg = segments.segment_stiffness(PAPER, 1000.0, Mesh(nx=64))
    a = fe.system_matrix(seg)
    assert a.shape == (64 * 45, 64 * 45)
    # Reciprocity: A = A^T (not Hermitian: damping is a complex stiffness). Round-off.
    assert spla.norm(a - a.T) / spla.norm(a) < 1e-12


@COARSE
def test_block_tridiagonal_solve_equals_sparse_lu():
    seg = segments.segment_stiffness(PAPER, 1000.0, Mesh(nx=64))
    a = fe.system_matrix(seg)
    nf = seg.mesh.n_face
    rhs = np.zeros(a.shape[0], dtype=complex)
    rhs[:nf] = segments.stapes_flux(PAPER, 1000.0, seg.mesh)
    ref = spla.spsolve(a.tocsc(), rhs)
    res = fe.solve(seg)
    # Two backward-stable solvers of one well-conditioned system: agree to round-off
    # times the condition number (observed 1.4e-13).
    p = res.pressure[:-1].ravel()
    assert np.linalg.norm(p - ref) / np.linalg.norm(ref) < 1e-10
    assert np.all(res.pressure[-1] == 0)  # helicotrema: p = 0 exactly
    diag, upper = fe.system_blocks(seg)
    direct = fe.block_tridiagonal_solve(diag, upper, rhs.reshape(64, nf)).ravel()
    assert np.linalg.norm(direct - ref) / np.linalg.norm(ref) < 1e-10


def test_block_tridiagonal_solve_random_system():
    rng = np.random.default_rng(1)
    n, m = 6, 5
    diag = rng.standard_normal((n, m, m)) + 1j * rng.standard_normal((n, m, m))
    diag = diag + np.swapaxes(diag, 1, 2) + 8 * np.eye(m)  # complex symmetric, dominant
    upper = rng.standard_normal((n - 1, m, m)) + 1j * rng.standard_normal((n - 1, m, m))
    rhs = rng.standard_normal((n, m)) + 1j * rng.standard_normal((n, m))
    dense = np.zeros((n * m, n * m), dtype=complex)
    for i in range(n):
        dense[i * m:(i + 1) * m, i * m:(i + 1) * m] = diag[i]
    for i in range(n - 1):
        dense[i * m:(i + 1) * m, (i + 1) * m:(i + 2) * m] = upper[i]
        dense[(i + 1) * m:(i + 2) * m, i * m:(i + 1) * m] = upper[i].T
    x = fe.block_tridiagonal_solve(diag, upper, rhs)
    ref = np.linalg.solve(dense, rhs.ravel())
    np.testing.assert_allclose(x.ravel(), ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


# ---- rigid BM: a plane wave in a duct -----------------------------------------------------
@COARSE
def test_rigid_bm_plane_wave_second_order():
    """p(x) = i w rho / (k0 cos k0 L) sin(k0 (L - x)), p(L) = 0, p'(0) = -i w rho V_s."""
    f = 20e3  # k0 L = 2.93: away from the duct resonances (k0 L = pi/2: 10.7 kHz; 3pi/2: 32 kHz)
    w = 2 * math.pi * f
    k0 = w / RIGID.sound_speed
    errors = []
    for nx in (64, 128, 256):
        mesh = Mesh(nx=nx)
        res = fe.solve(RIGID, f, mesh)
        x = mesh.x_nodes(RIGID)
        amp = 1j * w * RIGID.rho / (k0 * math.cos(k0 * RIGID.length))
        exact = amp * np.sin(k0 * (RIGID.length - x))
        errors.append(np.abs(res.pressure - exact[:, None]).max() / np.abs(exact).max())
    errors = np.array(errors)
    # Linear elements: phase error O((k0 Delta)^2) -> (k0 Delta)^2 / 12 * k0 L ~ 1e-4 at nx=64,
    # far above round-off and the rigid BM's residual coupling (~3e-10).
    assert errors[0] < 1e-3
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all((orders > 1.8) & (orders < 2.2)), orders  # observed 2.00, 2.01


# ---- energy -------------------------------------------------------------------------------
def test_passivity_and_power_balance(paper_result):
    """Power from the stapes = power dissipated in the BM (the fluid is lossless).

    Plate: A w = -2 S p with A = D K (1 + i eta) - w^2 m M (segments), so the time-averaged
    power into slice n is (1/2) Re[-i w w^H A w] = (w eta / 2) D(n) w^H K w >= 0: every
    slice is passive. fe.power_balance sums these and compares them with the power the
    stapes puts into both chambers (the modelled one and its mirror image).
    """
    res = paper_result
    seg = res.segments
    sl, _, _ = segments.plate_modes(PAPER, seg.mesh)
    k_n = seg.bending_stiffness[:, None, None] * sl.stiffness[None]          # K(n), N/m
    energy = np.einsum("ni,nij,nj->n", res.w.conj(), k_n, res.w).real
    assert np.all(energy >= 0)  # passivity of every slice (exact sign, no tolerance)
    p_in, p_diss = fe.power_balance(res)
    assert p_in > 0
    # the dissipation is the slices' sum, (w eta / 2) sum D(n) w^H K w; round-off
    eta = 2 * PAPER.damping_ratio
    assert p_diss == pytest.approx(0.5 * seg.omega * eta * energy.sum(), rel=1e-12)
    # Discrete identity of the solved system: round-off (observed 2e-12).
    assert p_in == pytest.approx(p_diss, rel=1e-6)


def test_results_finite(paper_result):
    res = paper_result
    assert res.v_bm.shape == (512,) and res.pressure.shape == (513, 45)
    for a in (res.v_bm, res.pressure, res.w):
        assert np.all(np.isfinite(a))


# ---- mesh convergence ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def nx_study():
    out = {}
    for nx in (128, 256, 512, 1024, 2048):
        out[nx] = fe.solve(PAPER, 1000.0, Mesh(nx=nx))
    return out


@COARSE
def test_convergence_in_nx_basal(nx_study):
    # Positions on faces of the coarsest mesh (multiples of L/128), so that every mesh's
    # linear interpolation between element centres is a midpoint rule with a smooth O(Delta^2)
    # error (off-face positions give erratic ratios).
    xs = np.array([18, 37, 55, 64]) * PAPER.length / 128     # 4.9, 10.1, 15.0, 17.5 mm
    v = {nx: _at(r.x, xs, r.v_bm) for nx, r in nx_study.items()}
    d = [np.abs(v[a] - v[b]) / np.abs(v[b]) for a, b in ((128, 256), (256, 512), (512, 1024))]
    # Second-order FE: differences shrink by ~4 per doubling; >= 3 allows pre-asymptotic
    # mixing with the BM slice's faster O(Delta^4) error. Observed 3.8-14.6.
    assert np.all(d[0] / d[1] >= 3), d[0] / d[1]
    assert np.all(d[1] / d[2] >= 3), d[1] / d[2]


@COARSE
def test_convergence_in_nx_apical_of_peak(nx_study):
    # At 20 mm (3.5 mm apical of the peak) the slow wave has Im k ~ -13 mm^-1: a decay length
    # of 0.08 mm, below the element length for nx <= 256 (0.14 mm). Asymptotic convergence
    # starts once the decay is resolved, so this point is tested from nx = 256 up.
    xs = np.array([73]) * PAPER.length / 128                 # 19.96 mm
    v = {nx: _at(r.x, xs, r.v_bm) for nx, r in nx_study.items()}
    d = [np.abs(v[a] - v[b]) / np.abs(v[b]) for a, b in ((256, 512), (512, 1024), (1024, 2048))]
    assert np.all(d[0] / d[1] >= 3) and np.all(d[1] / d[2] >= 3), (d[0] / d[1], d[1] / d[2])


@COARSE
def test_peak_256_vs_512(nx_study):
    x256, db256 = fe.peak(nx_study[256].x, nx_study[256].v_bm)
    x512, db512 = fe.peak(nx_study[512].x, nx_study[512].v_bm)
    # Paper: 256 elements give results "very similar" to 512. 0.2 mm ~ 1.5 elements of the
    # 256 mesh; 0.5 dB. Observed 0.001 mm and 0.02 dB.
    assert abs(x256 - x512) < 0.2e-3
    assert abs(db256 - db512) < 0.5


# ---- bad input ----------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, error, pattern", [
    ({"nx": 0}, ValueError, r"nx must be an integer >= 1, got 0"),
    ({"nx": 2.5}, TypeError, r"nx must be an integer, got float 2\.5"),
    ({"nz": -1}, ValueError, r"nz must be an integer >= 1, got -1"),
    ({"ny_bm": 0}, ValueError, r"ny_bm must be an integer >= 1, got 0"),
    ({"ny_rest": -1}, ValueError, r"ny_rest must be an integer >= 0, got -1"),
    ({"nx": True}, TypeError, r"nx must be an integer, got bool True"),
])
def test_bad_mesh(kwargs, error, pattern):
    with pytest.raises(error, match=pattern):
        fe.solve(PAPER, 1000.0, Mesh(**kwargs))


def test_mesh_without_rest_of_width():
    # ny_rest = 0 needs the BM to span the chamber (B = W); here B < W.
    with pytest.raises(ValueError, match=r"ny_rest must be >= 1 when the BM is narrower"):
        fe.solve(PAPER, 1000.0, Mesh(nx=16, ny_rest=0))


@pytest.mark.parametrize("frequency", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_frequency(frequency):
    with pytest.raises(ValueError, match=r"frequency must be finite and > 0 Hz"):
        fe.solve(PAPER, frequency, SMALL)


@COARSE
def test_segments_take_no_other_frequency():
    # solve(seg, frequency) must not silently solve at another frequency than the segments'
    seg = segments.segment_stiffness(PAPER, 1000.0, Mesh(nx=16))
    with pytest.raises(TypeError, match=r"fe\.solve\(segments\) takes no frequency"):
        fe.solve(seg, 2000.0)
    with pytest.raises(TypeError, match=r"takes no mesh"):
        fe.solve(seg, mesh=Mesh(nx=16))


@pytest.mark.parametrize("bad", [None, "model", 1.0])
def test_first_argument_must_be_a_model_or_segments(bad):
    with pytest.raises(TypeError, match="model must be a BoxModel or the Segments"):
        fe.solve(bad, 1000.0)


def test_model_needs_a_frequency():
    with pytest.raises(TypeError, match="frequency \\(Hz\\) is required"):
        fe.solve(PAPER)


def test_peak_place_follows_the_exponential_map():
    """An exponential map in a uniform chamber: changing the frequency only translates the
    response, so the FE peak stays a fixed distance basal of l ln(w_B / w)."""
    from cochlea import sweeps

    model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)
    freqs = [700.0, 1000.0, 2000.0, 4000.0]
    peaks = sweeps.peak_places(model, freqs, Mesh())
    offsets = np.array([model.characteristic_place(f) for f in freqs]) - peaks[:, 0]
    assert np.all(np.diff(peaks[:, 0]) < 0)          # higher frequency, more basal
    # same offset to 0.05 mm (a fraction of an element, 0.068 mm; the compressible fluid and
    # the ends break the translation symmetry only slightly)
    assert np.ptp(offsets) < 0.05e-3
    assert 0 < offsets.mean() < 1e-3


# ---- pinned paper-case values -------------------------------------------------------------
@pytest.fixture(scope="module")
def reading_result():
    return fe.solve(FE_READING, 1000.0, Mesh())


def test_pinned_fe_peak_of_the_book_reading(reading_result):
    """The FE peak of the book's FE figures (plate mass 0.2, stiffness from 0.2 + the grid's
    added mass, 1 kHz, Mesh()), so that ``pytest tests/`` catches drift without the book.

    Values as of this commit (20.569 mm, 19.562 dB); 1e-6 relative: round-off across BLAS
    and LAPACK builds (the solve is backward stable; observed repeatability ~1e-12).
    """
    x_peak, level = fe.peak(reading_result.x, reading_result.v_bm)
    assert x_peak == pytest.approx(0.020569002225210284, rel=1e-6)
    assert level == pytest.approx(19.56160051344553, rel=1e-6)


# ---- peak ---------------------------------------------------------------------------------
def test_peak_exact_for_a_parabola_in_db():
    x = np.linspace(0.0, 1.0, 21)
    # 20 log10 |v| = 40 - 20 (x - 0.4321)^2 / 0.01: the parabola through 3 samples is exact
    v = 10 ** (2 - (x - 0.4321) ** 2 / 0.01)
    x_peak, level = fe.peak(x, v)
    assert x_peak == pytest.approx(0.4321, rel=1e-12)   # round-off
    assert level == pytest.approx(40.0, rel=1e-12)


def test_peak_at_an_end_is_the_sample():
    x = np.linspace(0.0, 1.0, 5)
    assert fe.peak(x, np.exp(-x)) == (0.0, 0.0)


# ---- read-only results --------------------------------------------------------------------
@pytest.mark.parametrize("name", ["x", "v_bm", "pressure", "w"])
def test_result_arrays_are_read_only(small_result, name):
    with pytest.raises(ValueError, match="read-only"):
        getattr(small_result, name)[0] = 0


def test_result_copies_writable_caller_arrays(small_result):
    # a caller's writable array is copied, not frozen in place: it stays the caller's
    v = np.array(small_result.v_bm)
    res = fe.FEResult(x=small_result.x, v_bm=v, pressure=small_result.pressure,
                      w=small_result.w, segments=small_result.segments)
    assert v.flags.writeable and not res.v_bm.flags.writeable
    v[0] = 0
    assert res.v_bm[0] == small_result.v_bm[0]
    assert res.x is small_result.x   # an already read-only array is kept, not copied


# ---- several frequencies at once -----------------------------------------------------------
@pytest.mark.parametrize("mesh", [SMALL, Mesh(nx=512, ny_bm=2, ny_rest=2, nz=2),
                                  Mesh()],
                         ids=["6 nodes", "15 nodes", "45 nodes, one at a time"])
def test_solve_many_equals_solve_at_each_frequency(mesh):
    """The stacked elimination (faces of at most BATCHED_UP_TO nodes) does the arithmetic
    of one solve for each frequency: every result equals fe.solve's to round-off."""
    freqs = [300.0, 1000.0, 4000.0, 9000.0]
    many = fe.solve_many(FE_READING, freqs, mesh)
    assert [r.segments.frequency for r in many] == freqs
    for f, got in zip(freqs, many, strict=True):
        ref = fe.solve(FE_READING, f, mesh)
        for name in ("pressure", "w", "v_bm"):
            a, b = getattr(got, name), getattr(ref, name)
            assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max(), name
        assert not got.pressure.flags.writeable


def test_solve_many_splits_the_frequencies_into_batches_that_fit(monkeypatch):
    """A batch's stacked Schur solutions stay within BATCH_BYTES: here two frequencies a
    batch, five frequencies, the same results as one batch."""
    freqs = [400.0, 800.0, 1600.0, 3200.0, 6400.0]
    whole = fe.solve_many(PAPER, freqs, SMALL)
    sizes = []
    real = fe._solve_blocks_many
    monkeypatch.setattr(fe, "_solve_blocks_many", lambda segs: sizes.append(len(segs))
                        or real(segs))
    monkeypatch.setattr(fe, "BATCH_BYTES", 2 * 16 * (SMALL.nx - 1) * SMALL.n_face ** 2)
    split = fe.solve_many(PAPER, freqs, SMALL)
    assert sizes == [2, 2, 1]
    for a, b in zip(whole, split, strict=True):
        assert np.array_equal(a.pressure, b.pressure)


# ---- bad input to every public function ---------------------------------------------------
def _bad_calls(seg, res):
    diag, upper = fe.system_blocks(seg)
    rhs = np.ones((len(diag), diag.shape[1]))
    x = np.linspace(0.0, 1.0, 5)
    return [
        (lambda: fe.solve(PAPER, "1000"), TypeError, r"frequency must be a real number in Hz"),
        (lambda: fe.solve(PAPER, True), TypeError, r"frequency must be a real number in Hz"),
        (lambda: fe.solve(PAPER, 1000.0, "mesh"), TypeError, r"mesh must be a Mesh, got str"),
        (lambda: fe.system_matrix(PAPER), TypeError, r"seg must be the Segments of"),
        (lambda: fe.system_blocks(None), TypeError, r"seg must be the Segments of"),
        (lambda: fe.block_tridiagonal_solve(diag, upper, rhs[:-1]), ValueError,
         r"diag must have shape \(255, 6, 6\), got shape \(256, 6, 6\)"),
        (lambda: fe.block_tridiagonal_solve(diag, upper[:-1], rhs), ValueError,
         r"upper must have shape \(255, 6, 6\)"),
        (lambda: fe.block_tridiagonal_solve(diag, upper, "rhs"), TypeError,
         r"rhs must be a numeric array, got str"),
        (lambda: fe.peak(x, np.ones(4)), ValueError, r"v must have shape \(5,\), got shape \(4,\)"),
        (lambda: fe.peak(x[::-1], np.ones(5)), ValueError, r"x must be strictly increasing"),
        (lambda: fe.peak(x, np.zeros(5)), ValueError, r"v must hold at least one non-zero"),
        (lambda: fe.peak(x, [1, np.nan, 1, 1, 1]), ValueError, r"v must be finite"),
        (lambda: fe.peak([[0.0]], [1.0]), ValueError, r"x must be a 1D array"),
        (lambda: fe.power_balance(seg), TypeError, r"res must be the FEResult of cochlea\.fe"),
        (lambda: fe.FEResult(x=res.x, v_bm=res.v_bm[:-1], pressure=res.pressure, w=res.w,
                             segments=seg), ValueError, r"v_bm must have shape \(256,\)"),
        (lambda: fe.FEResult(x=res.x, v_bm=res.v_bm, pressure=res.pressure, w=res.w,
                             segments=None), TypeError, r"segments must be the Segments of"),
        (lambda: fe.solve_many(seg, [1000.0]), TypeError, r"model must be a BoxModel"),
        (lambda: fe.solve_many(PAPER, [], SMALL), ValueError,
         r"frequencies must be at least one frequency, each > 0 Hz, got \[\]"),
        (lambda: fe.solve_many(PAPER, [1000.0, -1.0], SMALL), ValueError,
         r"frequencies must be at least one frequency, each > 0 Hz"),
        (lambda: fe.solve_many(PAPER, [1000.0, np.nan], SMALL), ValueError,
         r"frequencies must be finite"),
        (lambda: fe.solve_many(PAPER, 1000.0, SMALL), ValueError,
         r"frequencies must be a 1D array"),
        (lambda: fe.solve_many(PAPER, [1000.0], "mesh"), TypeError, r"mesh must be a Mesh"),
        (lambda: fe.solve_many(PAPER, [1000.0], SMALL, method="lu"), ValueError,
         r"method must be 'auto', 'modes' or 'blocks', got 'lu'"),
    ]


@pytest.mark.parametrize("case", range(23))
def test_bad_input_names_the_argument(small_segments, small_result, case):
    call, error, pattern = _bad_calls(small_segments, small_result)[case]
    with pytest.raises(error, match=pattern):
        call()
