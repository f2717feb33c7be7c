"""Tests of cochlea.fe: the full 3D finite element model of Sec. III a (Eqs. 15-25)."""

import math

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from cochlea import fe, segments
from cochlea.mesh import Mesh
from cochlea.parameters import BoxModel

PAPER = BoxModel(bm_mass=0.2)  # the paper's FE plate mass (Sec. III a)
# An effectively rigid BM: natural frequency 1 GHz everywhere (length_scale >> L). Its
# compliance 2/s adds ~1e-7 of the fluid's compressibility H / (rho c^2): negligible.
RIGID = BoxModel(bm_mass=0.2, omega_base=2 * math.pi * 1e9, length_scale=1e6)


# Meshes coarser than the paper's (nx < 512) on purpose, for cheap or convergence checks:
# there Delta > B / ny_bm, so segment_stiffness warns of the ACM plate's spurious mode
# (segments.PlateWarning, an error under pyproject's filterwarnings); expected in these tests.
COARSE = pytest.mark.filterwarnings("ignore::cochlea.segments.PlateWarning")


@pytest.fixture(scope="module")
def paper_result():
    return fe.solve(PAPER, 1000.0, Mesh())


def _peak(x, v):
    """Position (m) and level (dB) of the maximum of |v|, by a parabola through 3 points in dB."""
    y = 20 * np.log10(np.abs(v))
    i = int(np.argmax(y))
    y0, y1, y2 = y[i - 1], y[i], y[i + 1]
    shift = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    return x[i] + shift * (x[1] - x[0]), y1 - 0.25 * (y0 - y2) * shift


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
    res = fe.solve(PAPER, 1000.0, segments=seg)
    # Two backward-stable solvers of one well-conditioned system: agree to round-off
    # times the condition number (observed 1.4e-13).
    p = res.pressure[:-1].ravel()
    assert np.linalg.norm(p - ref) / np.linalg.norm(ref) < 1e-10
    assert np.all(res.pressure[-1] == 0)  # helicotrema: p = 0 exactly
    diag, upper = fe.face_blocks(seg)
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

    Plate: A w = -2 S p with A = D K (1 + i eta) - w^2 m M (segments). The force on the
    plate is -2 S p, the pressures of both chambers (p and its mirror -p) acting together,
    so the time-averaged power into slice n is (1/2) Re[(i w w)^H (-2 S p)] =
    (1/2) Re[-i w w^H A w] = (w eta / 2) D(n) w^H K w >= 0.
    Stapes: the modelled chamber receives (1/2) Re(sum_i conj(V_s) p_i int N_i dS); the
    mirror chamber, with pressure -p and velocity -V_s at its window, receives the same.
    The plate is fed by both chambers, so: 2 * (one chamber's input) = sum_n P_n.
    (Discretely: Im(p^H D~ p) = Im(p^H q_s) with the BM part of Im(p^H D~ p) equal to
    (rho w^2 / 2) eta sum D w^H K w, and Im(p^H q_s) = rho w Re(area . p_0).)
    """
    res = paper_result
    seg = res.segments
    sl, _, _ = segments.plate_modes(PAPER, seg.mesh)
    omega, eta = seg.omega, 2 * PAPER.damping_ratio
    k_n = seg.bending_stiffness[:, None, None] * sl.stiffness[None]          # K(n), N/m
    a_w = np.einsum("nij,nj->ni", k_n * (1 + 1j * eta), res.w)
    p_slice = 0.5 * omega * np.einsum("ni,ni->n", res.w.conj(), a_w).imag
    assert np.all(p_slice >= 0)  # passivity of every slice (exact sign, no tolerance)
    area = segments.cross_section(PAPER, seg.mesh).face_area
    p_in_one_chamber = 0.5 * np.real(np.conj(1.0) * (area @ res.pressure[0]))
    # Discrete identity of the solved system: round-off (observed 2e-12).
    assert 2 * p_in_one_chamber == pytest.approx(p_slice.sum(), rel=1e-6)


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
    x256, db256 = _peak(nx_study[256].x, nx_study[256].v_bm)
    x512, db512 = _peak(nx_study[512].x, nx_study[512].v_bm)
    # Paper: 256 elements give results "very similar" to 512. 0.2 mm ~ 1.5 elements of the
    # 256 mesh; 0.5 dB. Observed 0.001 mm and 0.02 dB.
    assert abs(x256 - x512) < 0.2e-3
    assert abs(db256 - db512) < 0.5


# ---- bad input ----------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, name", [
    ({"nx": 0}, "nx"), ({"nx": 2.5}, "nx"), ({"nz": -1}, "nz"), ({"ny_bm": 0}, "ny_bm"),
    ({"ny_rest": -1}, "ny_rest"), ({"nx": True}, "nx"),
])
def test_bad_mesh(kwargs, name):
    with pytest.raises(ValueError, match=name):
        fe.solve(PAPER, 1000.0, Mesh(**kwargs))


def test_mesh_without_rest_of_width():
    # ny_rest = 0 needs the BM to span the chamber (B = W); here B < W.
    with pytest.raises(ValueError, match="ny_rest"):
        fe.solve(PAPER, 1000.0, Mesh(nx=16, ny_rest=0))


@pytest.mark.parametrize("frequency", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_frequency(frequency):
    with pytest.raises(ValueError, match="frequency"):
        fe.solve(PAPER, frequency, Mesh(nx=16))


@COARSE
def test_segments_from_another_frequency_rejected():
    # solve(model, frequency, segments=...) must not silently solve at another frequency
    # than the one asked for ("validate at the boundary").
    seg = segments.segment_stiffness(PAPER, 1000.0, Mesh(nx=16))
    with pytest.raises(ValueError, match="frequency"):
        fe.solve(PAPER, 2000.0, segments=seg)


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
