"""Tests of cochlea.elements: hexahedral fluid element, ACM plate and the BM slice (Eqs. 15-22)."""

import math

import numpy as np
import pytest
import scipy.linalg

from cochlea import elements, segments
from cochlea.model.mesh import Mesh
from cochlea.model.parameters import BoxModel

SIZES = [(1.0, 1.0, 1.0), (0.068e-3, 0.075e-3, 0.25e-3), (2e-3, 0.1e-3, 0.3e-3)]


# ---- trilinear hexahedron -----------------------------------------------------------------
@pytest.mark.parametrize("size", SIZES)
def test_hexahedron_kronecker_equals_quadrature(size):
    h, q = elements.hexahedron(*size)
    hq, qq = elements.hexahedron_quadrature(*size)
    # 2x2x2 Gauss is exact for these polynomial integrands: the two differ by round-off.
    np.testing.assert_allclose(h, hq, rtol=1e-12, atol=1e-12 * np.abs(h).max())
    np.testing.assert_allclose(q, qq, rtol=1e-12, atol=1e-12 * np.abs(q).max())


@pytest.mark.parametrize("size", SIZES)
def test_hexahedron_properties(size):
    h, q = elements.hexahedron(*size)
    assert np.abs(h - h.T).max() <= 1e-14 * np.abs(h).max()  # symmetric, round-off
    # A uniform pressure has no gradient: rows of H sum to zero (round-off).
    assert np.abs(h.sum(axis=1)).max() <= 1e-13 * np.abs(h).max()
    eq = np.linalg.eigvalsh(q)
    assert eq.min() > 0  # Q (inertia) is positive definite
    # exact: Q c^2 is the Kronecker cube of [[2,1],[1,2]] V/6^3, so eigenvalues are
    # V/216 * {1, 3}^{x3}: the smallest/largest ratio is 1/27.
    assert eq.min() / eq.max() == pytest.approx(1 / 27, rel=1e-12)
    assert q.sum() == pytest.approx(math.prod(size), rel=1e-12)  # int 1 dV = volume
    eh = np.linalg.eigvalsh(h)
    # H is positive semi-definite with exactly one zero eigenvalue (the constant); "zero"
    # means round-off relative to the largest, the next one is O(1) of it (>= 2.5e-3 here).
    tiny = np.abs(eh) <= 1e-12 * eh.max()
    assert tiny.sum() == 1
    assert eh[~tiny].min() > 1e-4 * eh.max()


# ---- ACM plate ----------------------------------------------------------------------------
PLATES = [(1.0, 1.0, 0.0), (0.068e-3, 0.075e-3, 0.3), (2.0, 0.5, 0.25)]


def _nodal(ax, by, f):
    """ACM DOF vector (w, w_x, w_y at the 4 nodes) of a function f(x, y) -> (w, w_x, w_y)."""
    nodes = [(0.0, 0.0), (ax, 0.0), (ax, by), (0.0, by)]
    return np.concatenate([f(x, y) for x, y in nodes]).astype(float)


@pytest.mark.parametrize("ax, by, nu", PLATES)
def test_acm_symmetric(ax, by, nu):
    k, m = elements.acm_plate(ax, by, poisson=nu)
    assert np.abs(k - k.T).max() <= 1e-13 * np.abs(k).max()  # round-off
    assert np.abs(m - m.T).max() <= 1e-13 * np.abs(m).max()
    assert np.linalg.eigvalsh(m).min() > 0


@pytest.mark.parametrize("ax, by, nu", PLATES)
def test_acm_mass_of_rigid_translation(ax, by, nu):
    _, m = elements.acm_plate(ax, by, poisson=nu)
    u = _nodal(ax, by, lambda x, y: [1, 0, 0])
    # int 1 dA = area, exactly (the constant is in the ACM space); round-off.
    assert u @ m @ u == pytest.approx(ax * by, rel=1e-12)


@pytest.mark.parametrize("ax, by, nu", PLATES)
def test_acm_rigid_modes_have_no_energy(ax, by, nu):
    k, _ = elements.acm_plate(ax, by, poisson=nu)
    norm = np.linalg.norm(k, 2)
    for f in (lambda x, y: [1, 0, 0], lambda x, y: [x, 1, 0], lambda x, y: [y, 0, 1]):
        u = _nodal(ax, by, f)
        # K u = 0 for w = 1, x, y: round-off relative to |K| |u|.
        assert np.linalg.norm(k @ u) <= 1e-12 * norm * np.linalg.norm(u)


@pytest.mark.parametrize("ax, by, nu", PLATES)
def test_acm_constant_curvature_energy(ax, by, nu):
    k, _ = elements.acm_plate(ax, by, poisson=nu)
    area = ax * by
    # ACM contains the complete quadratic, so constant-curvature fields are exact:
    # u^T K u = int [w_xx^2 + w_yy^2 + 2 nu w_xx w_yy + 2 (1 - nu) w_xy^2] dA (D = 1).
    cases = [
        (lambda x, y: [x * x / 2, x, 0], 1.0),                 # w_xx = 1
        (lambda x, y: [y * y / 2, 0, y], 1.0),                 # w_yy = 1
        (lambda x, y: [x * y, y, x], 2 * (1 - nu)),            # w_xy = 1
        (lambda x, y: [(x * x + y * y) / 2, x, y], 2 + 2 * nu),  # w_xx = w_yy = 1
    ]
    for f, density in cases:
        u = _nodal(ax, by, f)
        assert u @ k @ u == pytest.approx(density * area, rel=1e-10)  # round-off (4x4 Gauss exact)


# ---- BM slice -----------------------------------------------------------------------------
def _slice_dofs(mesh, f):
    """Full (unconstrained) slice DOF vector of f(y) -> (w, w_y), uniform along x."""
    ny = mesh.ny_bm
    out = np.zeros(3 * 2 * (ny + 1))
    for ix in (0, 1):
        for iy in range(ny + 1):
            w, wy = f(iy)
            node = ix * (ny + 1) + iy
            out[3 * node] = w
            out[3 * node + 2] = wy
    return out


def _sine_mode(model, mesh, sl):
    """The x-uniform nodal interpolant of sin(pi y / B), on the slice's free DOFs."""
    b = model.bm_width
    y = np.linspace(0, b, mesh.ny_bm + 1)
    full = _slice_dofs(mesh, lambda i: (math.sin(math.pi * y[i] / b),
                                        math.pi / b * math.cos(math.pi * y[i] / b)))
    return full[sl.free_dofs]


def _radial_mode(sl):
    """First mode of the slice's x-uniform motions, on its free DOFs."""
    u = sl.uniform
    _, v = scipy.linalg.eigh(u.T @ sl.stiffness @ u, u.T @ sl.mass @ u)
    return u @ v[:, 0]


def test_slice_calibrated_on_its_compliance_under_a_uniform_pressure():
    model, mesh = BoxModel(bm_mass=0.2), Mesh()
    sl, _, _ = segments.plate_modes(model, mesh)
    kappa_r, kappa_s = segments.radial_eigenvalue(sl), segments.radial_stiffness(sl)
    seg = segments.segment_stiffness(model, 1000.0, mesh)
    # D(n) kappa_s = s(x_n): the calibration of D(n); round-off
    np.testing.assert_allclose(seg.bending_stiffness * kappa_s, model.stiffness(seg.x),
                               rtol=1e-12)
    # with D = 1, the slice under a uniform unit pressure moves as much (modal displacement)
    # as its x-uniform motions alone do with D = kappa_s / kappa_r
    load, u = sl.coupling.sum(axis=1), sl.uniform
    full = sl.modal @ np.linalg.solve(sl.stiffness, load)
    beam = sl.modal @ u @ np.linalg.solve(u.T @ sl.stiffness @ u, u.T @ load)
    assert full == pytest.approx(beam * kappa_r / kappa_s, rel=1e-12)
    # ... which the continuum's beam (pi/B)^4 (Eq. 12) approaches; the ACM slice is softer by
    # 1.7e-3 on 512 segments, about 15 times less at each doubling (O(Delta^4))
    excess = [segments.radial_eigenvalue(s) / segments.radial_stiffness(s) - 1
              for s in (segments.plate_modes(model, Mesh(nx=n))[0] for n in (512, 1024, 2048))]
    assert excess[0] == pytest.approx(1.7e-3, rel=0.02)
    assert 14 < excess[0] / excess[1] < 16 and 14 < excess[1] / excess[2] < 17
    # on 256 segments, whose slice has a spurious mode 2 % below its radial one, 2.1e-2
    coarse = segments.plate_modes(model, Mesh(nx=256))[0]
    assert segments.radial_eigenvalue(coarse) / segments.radial_stiffness(coarse) - 1 == \
        pytest.approx(2.14e-2, rel=0.01)
    # so the in-vacuo radial mode sits above w_n(x) by half that on the paper's mesh
    np.testing.assert_allclose(np.sqrt(seg.bending_stiffness * kappa_r / model.bm_mass),
                               model.natural_frequency(seg.x) * (1 + excess[0]) ** 0.5,
                               rtol=1e-12)


def test_the_radial_volume_excess_converges_to_the_continuum_s():
    """The radial beam's higher modes add pi^6/960 - 1 = 1.447e-3 to the first mode's volume
    under a uniform pressure in the continuum (sum of n^-6 over odd n >= 3); the ACM beam's
    excess reaches it at fourth order in the element width (measured 1.349e-3, 1.440e-3,
    1.4466e-3 on 4, 8 and 16 elements: 14.5 times closer at each doubling)."""
    model = BoxModel()
    continuum = math.pi ** 6 / 960 - 1
    assert continuum == pytest.approx(sum(n ** -6.0 for n in range(3, 2001, 2)), rel=1e-12)
    gaps = [continuum - segments.radial_volume_excess(
        segments.plate_modes(model, Mesh(nx=512, ny_bm=n))[0]) for n in (4, 8, 16)]
    assert gaps[0] > gaps[1] > gaps[2] > 0
    orders = np.log2(np.array(gaps[:-1]) / np.array(gaps[1:]))
    assert np.all((orders > 3.5) & (orders < 4.5))


@pytest.mark.parametrize("nx", [64, 512])
def test_slice_radial_mode_shape_is_sine(nx):
    model, mesh = BoxModel(bm_mass=0.2), Mesh(nx=nx)
    sl, _, _ = segments.plate_modes(model, mesh)
    full = np.zeros(3 * 2 * (mesh.ny_bm + 1))
    full[sl.free_dofs] = _radial_mode(sl)
    w = full[0::3]  # nodal w, node ix * (ny + 1) + iy
    y = np.tile(np.linspace(0, model.bm_width, mesh.ny_bm + 1), 2)
    s = np.sin(np.pi * y / model.bm_width)
    corr = abs(w @ s) / (np.linalg.norm(w) * np.linalg.norm(s))
    assert corr > 0.999  # the radial shape of the fundamental (Eq. 1's assumption)


@pytest.mark.parametrize("nx", [64, 256, 512])
def test_slice_modal_projection_of_radial_mode_is_half(nx):
    """s^T w = (1/(B Delta)) int int sin(pi y/B) w dA = 1/2 for w = sin(pi y / B)."""
    model, mesh = BoxModel(bm_mass=0.2), Mesh(nx=nx)
    sl, _, _ = segments.plate_modes(model, mesh)
    mode = _radial_mode(sl)
    full = np.zeros(3 * 2 * (mesh.ny_bm + 1))
    full[sl.free_dofs] = mode
    v = mode / full[0::3][np.argmax(np.abs(full[0::3]))]  # nodal max of w = 1
    # Tolerance: y-discretisation with 4 cubic ACM elements across B; for the x-uniform
    # interpolant of the sine the projection is 0.49974 (error 2.6e-4). Absolute 1e-3.
    assert sl.modal @ _sine_mode(model, mesh, sl) == pytest.approx(0.5, abs=1e-3)
    assert sl.modal @ v == pytest.approx(0.5, abs=1e-3)


@pytest.mark.parametrize("nx", [64, 256, 512, 1024])
@pytest.mark.filterwarnings("ignore::cochlea.discretisation.segments.PlateWarning")
def test_slice_sine_mode_has_the_model_natural_frequency(nx):
    """The x-uniform sine mode of every slice vibrates at w_n(x) of Eq. 11, within half the
    slice's excess compliance.

    This is the BM mode that the fluid drives (Eq. 1). D(n) is calibrated on the slice's
    compliance under a uniform pressure (segments.radial_stiffness), which the ACM slice's
    bending along x raises above its x-uniform motions' by an excess e: the sine mode then
    sits at sqrt(1 + e) w_n. On the paper's mesh and finer that is within 1e-3 of w_n; on
    the meshes on which segment_stiffness warns of a spurious mode (64 and 256 segments)
    it is not.
    """
    model, mesh = BoxModel(bm_mass=0.2), Mesh(nx=nx)
    sl, _, _ = segments.plate_modes(model, mesh)
    u = _sine_mode(model, mesh, sl)
    rq = (u @ sl.stiffness @ u) / (u @ sl.mass @ u)
    seg = segments.segment_stiffness(model, 1000.0, mesh)
    x = seg.x
    freq = np.sqrt(seg.bending_stiffness * rq / model.bm_mass)
    excess = segments.radial_eigenvalue(sl) / segments.radial_stiffness(sl) - 1
    # Tolerance 3e-4 relative in frequency: the y-discretisation error of the sine (2.6e-4)
    np.testing.assert_allclose(freq, model.natural_frequency(x) * np.sqrt(1 + excess),
                               rtol=3e-4)
    assert (np.abs(freq / model.natural_frequency(x) - 1).max() < 1e-3) == (nx >= 512)


def test_slice_lowest_mode_is_radial_on_the_paper_mesh():
    """The non-conforming ACM slice's lowest mode: the radial one on the paper's mesh.

    A slice longer than its plate elements are wide has a spurious mode that also bends
    along x below the radial mode (absent from the continuum, whose fundamental is the
    x-uniform sine): within 0.2% on the paper's mesh (Delta ~ B/4); at nx = 64 it is 55%
    below, and segment_stiffness warns.
    """
    model = BoxModel(bm_mass=0.2)
    sl, kappa, _ = segments.plate_modes(model, Mesh())
    assert kappa[0] == pytest.approx(segments.radial_eigenvalue(sl), rel=2e-3)
    with pytest.warns(segments.PlateWarning, match="spurious mode"):
        segments.segment_stiffness(model, 1000.0, Mesh(nx=64))


# ---- bad input ----------------------------------------------------------------------------
@pytest.mark.parametrize("call, error, pattern", [
    (lambda: elements.linear_1d(0.0), ValueError, r"length must be > 0\.0, got 0\.0"),
    (lambda: elements.linear_1d("1"), TypeError, r"length must be a finite real number"),
    (lambda: elements.assemble_1d([0.0]), ValueError,
     r"nodes must be at least 2 strictly increasing positions"),
    (lambda: elements.assemble_1d([0.0, 1.0, 1.0]), ValueError,
     r"nodes must be at least 2 strictly increasing positions"),
    (lambda: elements.assemble_1d([[0.0, 1.0]]), ValueError, r"nodes must be a 1D array"),
    (lambda: elements.hexahedron(1.0, -1.0, 1.0), ValueError, r"hy must be > 0\.0, got -1\.0"),
    (lambda: elements.hexahedron(1.0, 1.0, np.nan), ValueError,
     r"hz must be a finite real number, got nan"),
    (lambda: elements.hexahedron_quadrature(True, 1.0, 1.0), TypeError,
     r"hx must be a finite real number, got bool"),
    (lambda: elements.acm_shape(0.5, 0.5, 1.0, 1.0, ds=4), ValueError,
     r"ds must be an integer in \[0, 3\], got 4"),
    (lambda: elements.acm_shape(0.5, 0.5, 1.0, 0.0), ValueError, r"by must be > 0\.0"),
    (lambda: elements.acm_shape("s", 0.5, 1.0, 1.0), TypeError, r"s must be a real array"),
    (lambda: elements.acm_plate(1.0, 1.0, poisson=0.6), ValueError,
     r"poisson must be <= 0\.5, got 0\.6"),
    (lambda: elements.acm_plate(1.0, 1.0, poisson=-1.0), ValueError,
     r"poisson must be > -1\.0, got -1\.0"),
    (lambda: elements.bm_slice(1e-4, 3e-4, 0), ValueError,
     r"n_elements must be an integer >= 1, got 0"),
    (lambda: elements.bm_slice(1e-4, 3e-4, 4, n_radial=2.0), TypeError,
     r"n_radial must be an integer, got float"),
    (lambda: elements.bm_slice(-1e-4, 3e-4, 4), ValueError, r"length must be > 0\.0"),
])
def test_bad_input_names_the_argument(call, error, pattern):
    with pytest.raises(error, match=pattern):
        call()
