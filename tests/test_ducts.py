"""Tests of cochlea.solvers.duct_modes: the FE model solved in the grid's rigid-duct modes (Sec. III
a).

The duct-mode elimination must give today's block elimination (fe.solve(method="blocks"))
to round-off, on the paper's 8 x 4 cross-section and on 16 x 8, for one and two chambers.
"""

import dataclasses

import numpy as np
import pytest
from models import PAPER, PAPER_MESH, SMALL

from cochlea import Mesh, duct_modes, fe, quantities, section, segments

SECTIONS = {"8x4": PAPER_MESH, "16x8": Mesh(nx=512, ny_bm=8, ny_rest=8, nz=8)}


@pytest.fixture(scope="module", params=[(s, c) for s in SECTIONS for c in (2, 1)],
                ids=lambda p: f"{p[0]}-chambers{p[1]}")
def both_solvers(request):
    section, chambers = request.param
    model = dataclasses.replace(PAPER, chambers=chambers)
    seg = segments.segment_stiffness(model, 1000.0, SECTIONS[section])
    return fe.solve(seg, method="blocks"), fe.solve(seg, method="modes")


def _rel(a, b):
    return float(np.abs(a - b).max() / np.abs(b).max())


def test_modes_equal_blocks_to_round_off(both_solvers):
    """Two solutions of one system to round-off (the duct-mode one a compressed elimination,
    refined against the exact operator until its correction is round-off): they agree to
    round-off times the condition of the system, about 1e4 here (the BM-node capacitance
    matrix of the paper's grid has condition 1.7e4). Observed 6e-13 ... 1.9e-12 in the
    pressure on 8 x 4 and 16 x 8, one and two chambers."""
    blocks, modes = both_solvers
    assert _rel(modes.pressure, blocks.pressure) < 3e-11
    assert _rel(modes.v_bm, blocks.v_bm) < 3e-11
    assert _rel(modes.w, blocks.w) < 3e-11
    assert np.all(modes.pressure[-1] == 0)            # helicotrema face: p = 0 exactly


def test_modes_result_has_the_same_structure(both_solvers):
    blocks, modes = both_solvers
    for name in ("x", "v_bm", "pressure", "w"):
        assert getattr(modes, name).shape == getattr(blocks, name).shape
        assert not getattr(modes, name).flags.writeable
    assert modes.segments is blocks.segments
    # the fluid is lossless: stapes power = BM dissipation, to round-off (observed 1e-14 ... 5e-14)
    p_in, p_diss = fe.power_balance(modes)
    assert p_in == pytest.approx(p_diss, rel=1e-10)
    q_l, q_r = modes.face_flux()
    assert _rel(q_r[:-1], -q_l[1:]) < 1e-9           # inner faces: flux balance


def test_basis_diagonalises_the_face():
    model, mesh = PAPER, SECTIONS["16x8"]
    b = section.duct_basis(model, mesh)
    cs = section.cross_section(model, mesh)
    phi = np.kron(b.y_modes, b.z_modes)
    # Phi^T Myz Phi = I and Phi^T Kyz Phi = diag(kappa^2): exact up to the eigensolver's
    # round-off (relative to the largest eigenvalue, 1e-13 allows the 153-size products)
    np.testing.assert_allclose(phi.T @ cs.mass @ phi, np.eye(mesh.n_face), atol=1e-12)
    k = phi.T @ cs.stiffness @ phi
    np.testing.assert_allclose(k, np.diag(b.eigenvalues), atol=1e-13 * b.eigenvalues.max())
    np.testing.assert_allclose(b.bm_rows, phi[mesh.bm_face_nodes], rtol=0, atol=1e-15)
    a = np.random.default_rng(0).standard_normal(mesh.n_face)
    np.testing.assert_allclose(b.to_face(a), phi @ a, rtol=1e-12)
    np.testing.assert_allclose(b.from_face(a), phi.T @ a, rtol=1e-12)


def test_duct_segments_are_the_segments_in_duct_modes(small_segments):
    ds = duct_modes.duct_segments(small_segments)
    phi = np.kron(np.eye(2), np.kron(ds.basis.y_modes, ds.basis.z_modes))
    for n in (0, 100, 255):
        ref = phi.T @ small_segments.dense(n) @ phi
        np.testing.assert_allclose(ds.dense(n), ref, atol=1e-12 * np.abs(ref).max())


def test_zero_tolerance_keeps_every_direction(small_segments, small_result):
    ds = duct_modes.duct_segments(small_segments)
    full = duct_modes.solve_pressure(ds, tolerance=0.0)
    assert full.rank <= SMALL.n_face
    assert _rel(full.pressure, small_result.pressure) < 1e-11
    # nothing dropped: the elimination is exact, its first correction already round-off
    assert full.corrections[0] < 1e-11 and full.steps <= 3
    default = duct_modes.solve_pressure(ds)
    assert default.rank <= full.rank
    assert _rel(default.pressure, small_result.pressure) < 1e-11


def test_kronecker_rows_equal_the_dense_bm_rows():
    mesh = Mesh(nx=8, ny_bm=4, ny_rest=3, nz=5)
    b = section.duct_basis(PAPER, mesh)
    rows, e = duct_modes._Rows(b), b.bm_rows
    rng = np.random.default_rng(1)
    a = rng.standard_normal((mesh.n_face, 3)) + 1j * rng.standard_normal((mesh.n_face, 3))
    g = rng.standard_normal((b.n_bm, 3)) + 1j * rng.standard_normal((b.n_bm, 3))
    f = rng.standard_normal(mesh.n_face) + 1j * rng.standard_normal(mesh.n_face)
    np.testing.assert_allclose(rows.rows(a), e @ a, rtol=1e-13)
    np.testing.assert_allclose(rows.cols(g), e.T @ g, rtol=1e-13)
    np.testing.assert_allclose(rows.gram(f), e @ np.diag(f) @ e.T, rtol=1e-13)
    np.testing.assert_allclose(rows.faces(a.T), a.T @ e.T, rtol=1e-13)
    np.testing.assert_allclose(rows.from_faces(g.T), g.T @ e, rtol=1e-13)


def test_refinement_operator_is_the_system_matrix_in_duct_modes(small_segments):
    """The exact operator the refinement's residuals use is ``Phi^T A Phi`` face by face."""
    ds = duct_modes.duct_segments(small_segments)
    mesh = small_segments.mesh
    phi = np.kron(ds.basis.y_modes, ds.basis.z_modes)
    rng = np.random.default_rng(2)
    a = rng.standard_normal((mesh.nx, mesh.n_face)) + 1j * rng.standard_normal(
        (mesh.nx, mesh.n_face))
    ref = (fe.system_matrix(small_segments) @ (a @ phi.T).ravel()).reshape(a.shape) @ phi
    got = duct_modes._operator(ds, duct_modes._Rows(ds.basis), a)
    assert _rel(got, ref) < 1e-12


@pytest.mark.parametrize("section", list(SECTIONS))
def test_default_tolerance_reaches_round_off_in_two_steps(section):
    """The compressed elimination is a preconditioner: its first correction is about 1e-6
    of the solution at 1 kHz (observed 7e-7 on 8 x 4, 1.3e-6 on 16 x 8) and one more step
    reaches round-off."""
    seg = segments.segment_stiffness(PAPER, 1000.0, SECTIONS[section])
    sol = duct_modes.solve_pressure(duct_modes.duct_segments(seg))
    assert sol.corrections[0] < 1e-5 and sol.steps == 2
    assert sol.corrections[-1] < 1e-11


def test_refinement_that_does_not_converge_says_so(small_segments, monkeypatch):
    monkeypatch.setattr(duct_modes, "MAX_STEPS", 2)
    with pytest.raises(ValueError, match=r"the duct-mode refinement did not converge in 2 "
                                         r"steps at frequency=1000\.0 Hz \(last correction "
                                         r"[0-9.e+-]+ of the solution\)"):
        duct_modes.solve_pressure(duct_modes.duct_segments(small_segments), tolerance=1e-4)


@pytest.mark.parametrize("corrections, done", [
    ([], False), ([1e-6], False), ([1e-13], True),        # round-off at once
    ([1e-5, 2e-10], True),                                # remaining error 4e-15 (geometric)
    ([1e-3, 1e-6], False),                                # remaining error 1e-9
    ([1e-12, 8e-13], True),                               # no longer halving at round-off
    ([1e-6, 9e-7], False),                                # not halving, far from round-off
])
def test_refinement_stops_at_round_off(corrections, done):
    assert duct_modes._converged(corrections) is done


def test_auto_solves_small_faces_by_blocks(small_segments, small_result):
    # the default on a face of fewer than fe.MODES_FROM nodes is the block elimination
    assert SMALL.n_face <= fe.MODES_FROM < SECTIONS["16x8"].n_face
    np.testing.assert_array_equal(fe.solve(small_segments).pressure, small_result.pressure)


def test_auto_solves_fine_faces_in_duct_modes(both_solvers):
    blocks, modes = both_solvers
    if blocks.segments.mesh.n_face > fe.MODES_FROM:
        np.testing.assert_array_equal(fe.solve(blocks.segments).pressure, modes.pressure)


# ---- memory guard -------------------------------------------------------------------------
HUGE = Mesh(nx=512, ny_bm=200, ny_rest=200, nz=200)     # 80 601 nodes per face


@pytest.mark.parametrize("method", ["blocks", "modes", "auto"])
def test_a_mesh_too_fine_is_refused_before_allocating(method):
    # the estimate alone refuses it: far more than any machine (1.6e14 bytes by blocks)
    with pytest.raises(MemoryError, match=r"Mesh\(nx=512, ny_bm=200, ny_rest=200, nz=200\) "
                                          r"needs about [0-9.]+ GiB, but [0-9.]+ GiB are"):
        fe.solve(PAPER, 1000.0, HUGE, method=method)


def test_memory_estimate_grows_as_described():
    fine = Mesh(nx=512, ny_bm=16, ny_rest=16, nz=16)
    blocks, modes = (duct_modes.memory_estimate(fine, m) for m in ("blocks", "modes"))
    # 32 x 16 by blocks: about 7.4 GiB measured; the estimate within a factor 2
    assert 3.7 * 2**30 < blocks < 14.8 * 2**30
    assert modes < 2**30 < blocks
    with pytest.raises(MemoryError, match=r"method='modes' needs less"):
        duct_modes._check_memory(fine, "blocks", available=2**30)
    assert duct_modes._check_memory(fine, "modes", available=2**30) == modes


# ---- cost growth --------------------------------------------------------------------------
@pytest.mark.filterwarnings("ignore::cochlea.discretisation.segments.PlateWarning")
def test_cost_growth_returns_data():
    g = quantities.cost_growth(PAPER, 1000.0, sections=((1, 1, 1), (2, 2, 2)), nx=32)
    assert g.n_face.tolist() == [6, 15] and g.seconds.shape == (2,)
    assert np.all(g.seconds > 0) and np.isfinite(g.exponent)
    assert g.method == "modes" and g.nx == 32


# ---- bad input ----------------------------------------------------------------------------
def _bad_calls(seg):
    ds = duct_modes.duct_segments(seg)
    return [
        (lambda: fe.solve(seg, method="gauss"), ValueError,
         r"method must be 'auto', 'modes' or 'blocks', got 'gauss'"),
        (lambda: duct_modes.memory_estimate("mesh", "modes"), TypeError, r"mesh must be a Mesh"),
        (lambda: duct_modes.memory_estimate(SMALL, "dense"), ValueError,
         r"method must be 'modes' or 'blocks', got 'dense'"),
        (lambda: duct_modes._check_memory(SMALL, "modes", available=-1), ValueError,
         r"available must be an integer >= 0, got -1"),
        (lambda: duct_modes._check_memory(SMALL, "modes", available=1.5), TypeError,
         r"available must be an integer"),
        (lambda: section.duct_basis(None, SMALL), TypeError, r"model must be a BoxModel"),
        (lambda: section.duct_basis(PAPER, "mesh"), TypeError, r"mesh must be a Mesh"),
        (lambda: duct_modes.duct_segments(PAPER), TypeError, r"seg must be the Segments of"),
        (lambda: duct_modes.solve_pressure(seg), TypeError, r"ds must be the DuctSegments of"),
        (lambda: duct_modes.solve_pressure(ds, tolerance=1e-3), ValueError,
         r"tolerance must be <= 0\.0001, got 0\.001"),
        (lambda: duct_modes.solve_pressure(ds, tolerance=-1.0), ValueError,
         r"tolerance must be >= 0"),
        (lambda: ds.dense(256), ValueError, r"n must be an integer in \[0, 255\], got 256"),
        (lambda: quantities.cost_growth(PAPER, 1000.0, sections=((1, 1, 1),)), ValueError,
         r"sections must hold at least two different cross-sections"),
        (lambda: quantities.cost_growth(PAPER, 1000.0, sections=((1, 1),)), ValueError,
         r"sections must be \(ny_bm, ny_rest, nz\) triples"),
        (lambda: quantities.cost_growth(PAPER, 1000.0, method="lu"), ValueError,
         r"method must be 'modes' or 'blocks', got 'lu'"),
        (lambda: quantities.cost_growth(PAPER, 1000.0, repeat=0), ValueError,
         r"repeat must be an integer >= 1, got 0"),
    ]


@pytest.mark.parametrize("case", range(16))
def test_bad_input_names_the_argument(small_segments, case):
    call, error, pattern = _bad_calls(small_segments)[case]
    with pytest.raises(error, match=pattern):
        call()


# ---- cost growth fit -----------------------------------------------------------------------
def test_growth_exponent_of_a_power_law():
    assert quantities.growth_exponent([45, 153, 561], [2.0 * n**1.5 for n in (45, 153, 561)]) \
        == pytest.approx(1.5, rel=1e-12)                            # exact data: round-off


@pytest.mark.parametrize("call, pattern", [
    (lambda: quantities.growth_exponent([1, 1], [1, 2]), r"at least two distinct n"),
    (lambda: quantities.growth_exponent([1, 2], [1, -2]), r"positive"),
])
def test_growth_exponent_bad_input(call, pattern):
    with pytest.raises(ValueError, match=pattern):
        call()


@pytest.mark.parametrize("frequency", [100.0, 20000.0])
def test_modes_equal_blocks_far_from_1_khz(frequency):
    """Also at 100 Hz and above the duct's first longitudinal resonance (k0 L = pi/2 at
    10.7 kHz), where the plane mode's chain is indefinite: the chains' pivots stay clear of
    zero on this grid and the two eliminations agree to round-off (observed 7e-13, 2e-14)."""
    seg = segments.segment_stiffness(PAPER, frequency, PAPER_MESH)
    blocks, modes = fe.solve(seg, method="blocks"), fe.solve(seg, method="modes")
    assert _rel(modes.pressure, blocks.pressure) < 3e-11
