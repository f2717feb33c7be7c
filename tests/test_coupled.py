"""The cross-section with a BM joined along x: limits and convergence."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from models import PAPER, UNIFORM

from cochlea import (
    BoxModel,
    Mesh,
    coupled_plate,
    decomposition,
    fe,
    plate_strip,
    semi_analytic,
    wfe,
)
from cochlea import segments as sg

MODEL = BoxModel(bm_mass=0.2, stiffness_mass=0.644)        # the FE figures' reading


@pytest.mark.parametrize("x", [5e-3, 10e-3, 20e-3])
def test_ratio_zero_is_the_locally_reacting_safe(x):
    k0 = coupled_plate.wavenumbers(MODEL, 1000.0, x, 0.0)[:5]
    # the same equations, solved by another route (balanced pencil): observed 1e-9-1e-7
    np.testing.assert_allclose(k0, semi_analytic.wavenumbers(MODEL, 1000.0, x)[:5], rtol=1e-6)
    # and continuous as the ratio -> 0 (the coupling enters as sqrt(e): 1e-5 at 1e-10)
    np.testing.assert_allclose(coupled_plate.wavenumbers(MODEL, 1000.0, x, 1e-10)[:5], k0,
                               rtol=1e-4)


def test_in_vacuo_plate_wave_converges_to_the_strip():
    """No fluid (rho -> 0), no damping: the plate wave is the orthotropic strip's."""
    model = BoxModel(bm_mass=0.2, damping_ratio=0.0, rho=1e-9)
    x, ratio = 25e-3, 0.1
    bending = float(model.stiffness(x)) / (math.pi / model.bm_width) ** 4
    strip = plate_strip.PlateStrip(ratio, model.bm_width, model.bm_mass, bending)
    exact = plate_strip.closed_form(strip, 1000.0)[0]
    errors = [np.abs(coupled_plate.wavenumbers(model, 1000.0, x, ratio,
                                               mesh=Mesh(ny_bm=ny, ny_rest=4))
                     / exact - 1).min() for ny in (4, 8, 16)]
    # observed 2.0e-4, 1.3e-5, 8.0e-7: the cubic beam across y, fourth order
    assert errors[-1] < 2e-6 and all(a > 10 * b for a, b in zip(errors, errors[1:],
                                                                   strict=False)), errors


def test_a_second_wave_propagates_apically_only_with_coupling():
    x = 30e-3                              # apical of the 1 kHz place (21 mm)
    assert not coupled_plate.propagating(coupled_plate.wavenumbers(MODEL, 1000.0, x, 0.0)).any()
    k = coupled_plate.wavenumbers(MODEL, 1000.0, x, 0.1)
    assert coupled_plate.propagating(k).sum() == 1
    assert k[coupled_plate.propagating(k)][0].real > 10e3      # a short BM flexural wave (1/m)


@pytest.mark.parametrize("ratio, err", [(-1.0, ValueError), (math.nan, ValueError),
                                        (math.inf, ValueError), (None, TypeError)])
def test_bad_ratio(ratio, err):
    with pytest.raises(err, match="ratio"):
        coupled_plate.wavenumbers(MODEL, 1000.0, 10e-3, ratio)


@pytest.mark.parametrize("ratio", [0.0, 0.1, 1.0])
@pytest.mark.parametrize("mesh", [Mesh(), Mesh(ny_bm=8, ny_rest=8)], ids=["8x4", "16x8"])
def test_the_section_has_every_finite_root(ratio, mesh):
    """det(Q0 + K Q1 + K^2 Q2) has degree n_face + 2 n_beam in K = k^2 when ratio > 0 (the
    plate's unknowns quadratic, the fluid's linear) and n_face at ratio 0 (Q1's rank): the
    linearisation in (b, f, K b) keeps them all and adds no spurious root."""
    k = coupled_plate.wavenumbers(MODEL, 1000.0, 20e-3, ratio, mesh=mesh)
    n_beam = len(coupled_plate.beam_matrices(MODEL.bm_width, mesh.ny_bm)[0])
    assert len(k) == mesh.n_face + (2 * n_beam if ratio > 0 else 0)
    assert np.all(np.isfinite(k)) and np.all(k.imag <= 0)


@pytest.mark.parametrize("ratio, x", [(0.0, 10e-3), (0.1, 30e-3)])
def test_wfe_with_plate_unknowns_on_the_face_converges_to_the_section(ratio, x):
    """The WFE segment (plate edge DOFs beside the pressures) against its Delta -> 0 limit.

    The slow wave and the first fluid mode converge at second order in Delta (observed at
    B/4, B/8, B/16: from 7e-3 / 1.8e-3 / 4.6e-4, the slow wave at e = 0, 10 mm, to
    2.1e-4 / 5.3e-5 / 1.3e-5, at e = 0.1, 30 mm); bound 1e-3 at B/16 and 3x per halving.
    The plate's flexural wave (ratio > 0) keeps the ACM plate's own error across the width:
    1.3 % with 4 elements, 0.34 % with 8 (bound: 2 %, 0.6 %).
    """
    section = coupled_plate.wavenumbers(MODEL, 1000.0, x, ratio)
    section = section[section.real < 10e3][:2]           # the slow wave, the fluid mode
    errors = []
    for delta in (MODEL.bm_width / 4, MODEL.bm_width / 8, MODEL.bm_width / 16):
        k = coupled_plate.wfe_wavenumbers(MODEL, 1000.0, x, ratio, length=delta)
        errors.append([np.abs(k / ks - 1).min() for ks in section])
    errors = np.array(errors)
    assert np.all(errors[-1] < 1e-3), errors
    assert np.all(errors[:-1] > 3 * errors[1:]), errors
    if ratio > 0:
        for mesh, bound in ((Mesh(), 2e-2), (Mesh(ny_bm=8, ny_rest=8), 6e-3)):
            ks = coupled_plate.wavenumbers(MODEL, 1000.0, x, ratio, mesh=mesh)
            plate = ks[coupled_plate.propagating(ks)][0]                    # the flexural wave
            k = coupled_plate.wfe_wavenumbers(MODEL, 1000.0, x, ratio, mesh=mesh,
                                        length=MODEL.bm_width / (4 * mesh.ny_bm))
            assert np.abs(k / plate - 1).min() < bound


# ---- the joined plate along the whole cochlea: FE, WFE, decomposition ----------------------


#: The paper's cross-section at 1 kHz, the FE figures' reading (the joined plate at ratio 1
#: is resolved there: flexural |k| Delta <= 1.3, tests below).
GRID = Mesh()


@pytest.fixture(scope="module")
def today():
    seg = sg.segment_stiffness(MODEL, 1000.0, GRID)
    res = fe.solve(seg, method="blocks")
    waves = wfe.analyse(seg, method="dense")        # zgeev on every segment, as coupled's
    return seg, res, waves, decomposition.decompose(res, waves)


@pytest.fixture(scope="module")
def joined():
    faces = coupled_plate.faces(MODEL, 1000.0, 1.0, GRID)
    res = coupled_plate.solve(faces)
    with warnings.catch_warnings():
        warnings.simplefilter("error", wfe.AliasingWarning)      # resolved on this grid
        waves = coupled_plate.analyse(faces)
    return faces, res, waves, coupled_plate.decompose(res, waves)


def test_the_paper_segments_through_the_face_solvers_are_today_to_round_off(today):
    """Ratio 0 (the slices not joined): coupled_plate.solve / analyse / decompose of faces_of(seg)
    are fe.solve / wfe.analyse / decomposition.decompose (observed 2e-15, 0, 2e-15)."""
    seg, res0, waves0, dec0 = today
    faces = coupled_plate.faces_of(seg)
    res = coupled_plate.solve(faces)
    scale = np.abs(res0.v_bm).max()
    assert np.abs(res.v_bm - res0.v_bm).max() < 1e-12 * scale
    np.testing.assert_allclose(res.pressure, res0.pressure, rtol=0,
                               atol=1e-12 * np.abs(res0.pressure).max())
    waves = coupled_plate.analyse(faces)
    np.testing.assert_allclose(waves.k, waves0.k, rtol=1e-12)
    dec = coupled_plate.decompose(res, waves)
    for a, b in ((dec.forward, dec0.forward), (dec.backward, dec0.backward)):
        assert np.abs(a - b).max() < 1e-12 * scale
    p_in, p_loss = coupled_plate.power_balance(res)
    np.testing.assert_allclose([p_in, p_loss], fe.power_balance(res0), rtol=1e-12)


def test_joined_power_balance_and_completeness(joined):
    """Input power = plate loss (the fluid is lossless); the waves add up to the FE response
    (round-off: observed 1e-15 and 2e-12)."""
    _, res, _, dec = joined
    p_in, p_loss = coupled_plate.power_balance(res)
    assert p_in > 0 and abs(p_loss / p_in - 1) < 1e-10
    assert dec.residual() < 1e-8


def test_joined_plate_ends_are_simply_supported(joined):
    faces, res, _, _ = joined
    assert np.all(res.u[0, faces.fixed_first] == 0)
    assert np.all(res.u[-1, faces.fixed_last] == 0)
    # w = 0 along x = 0 and x = L: the plate DOFs there are the rotations dw/dx only
    comp = faces.odd - GRID.n_face
    assert comp.size == GRID.ny_bm - 1 and np.all(res.u[0, faces.odd] != 0)


def test_per_segment_waves_are_the_transfer_matrix_eigenvalues(joined):
    """The pencil of size m + n_odd against the eigenvalues of the explicit transfer matrix
    (Eq. 30) of the same segment, and the closed-form left eigenvectors (Q^-1 Q = I)."""
    faces, _, waves, _ = joined
    m = faces.n_unknowns
    for n in (50, 300, 480):
        d = faces.dense([n])[0]
        ll, lr, rl, rr = d[:m, :m], d[:m, m:], d[m:, :m], d[m:, m:]
        lr_inv = np.linalg.inv(lr)
        t = np.block([[-lr_inv @ ll, lr_inv], [-rl + rr @ lr_inv @ ll, -rr @ lr_inv]])
        theirs = np.linalg.eigvals(t)
        ours = waves.lam[n]
        mismatch = np.min(np.abs(ours[:, None] - theirs[None, :]), axis=1) / np.abs(ours)
        resolved = np.abs(ours) > 1e-3                  # T's eigenvalues lose the tiny ones
        assert np.max(mismatch[resolved]) < 1e-6, mismatch
    for j in (0, 3):                               # the slow wave, an evanescent fluid mode
        a_f, a_b = waves.amplitudes(waves.phi[:, :, j], waves.q_forward[:, :, j])
        np.testing.assert_allclose(a_f[:, j], 1, atol=1e-8)
        assert np.abs(np.delete(a_f, j, axis=1)).max() < 1e-8 and np.abs(a_b).max() < 1e-8
        a_f, a_b = waves.amplitudes(waves.phi_backward[:, :, j], waves.q_backward[:, :, j])
        np.testing.assert_allclose(a_b[:, j], 1, atol=1e-8)
        assert np.abs(np.delete(a_b, j, axis=1)).max() < 1e-8 and np.abs(a_f).max() < 1e-8


@pytest.mark.parametrize("x", [8e-3, 30e-3])
def test_the_joined_models_segment_waves_are_the_uniform_segments(joined, x):
    """Segment n of the non-uniform model has the waves of a uniform guide with the
    section at its centre (wfe_wavenumbers with the same length), whose convergence to the
    section's SAFE limit is tested above; the slow wave and the flexural wave to 1e-9."""
    faces, _, waves, _ = joined
    n = int(np.argmin(np.abs(faces.x - x)))
    k_one = coupled_plate.wfe_wavenumbers(MODEL, 1000.0, faces.x[n], 1.0, mesh=GRID,
                                          length=faces.delta)
    for k in waves.k[n][np.abs(waves.lam[n]) > 0.1]:
        assert np.abs(k_one / k - 1).min() < 1e-9
    section = coupled_plate.wavenumbers(MODEL, 1000.0, faces.x[n], 1.0, mesh=GRID)
    prop = section[coupled_plate.propagating(section)]
    # the propagating wave (slow basally, flexural apically): within the Delta^2 error of
    # the WFE and the plate's error across its 4 elements (2 %, the bound tested above)
    assert np.abs(waves.k[n] / prop[0] - 1).min() < 2e-2


def test_the_joined_response_tends_to_the_locally_reacting_one_as_the_mesh_is_refined():
    """At a small ratio (1e-4) the joined plate's FE response approaches the paper's
    locally reacting one as nx grows (observed 48 %, 3.4 %, 0.51 % of the peak at nx = 320,
    640, 1280 on this 2 x 1 cross-section; 64 %, 9.6 %, 0.37 % at nx = 256, 512, 1024 on
    the paper's). Its flexural wave is far shorter than the segments (the resolution
    warning), yet carries almost nothing."""
    errors = []
    for mesh in (Mesh(nx=nx, ny_bm=2, ny_rest=1, nz=1) for nx in (320, 640, 1280)):
        ref = fe.solve(MODEL, 1000.0, mesh)
        with pytest.warns(wfe.AliasingWarning, match="not resolved"):
            faces = coupled_plate.faces(MODEL, 1000.0, 1e-4, mesh)
        res = coupled_plate.solve(faces)
        errors.append(np.abs(res.v_bm - ref.v_bm).max() / np.abs(ref.v_bm).max())
    assert errors[-1] < 2e-2 and errors[0] > 3 * errors[1] > 9 * errors[2], errors


def test_the_joined_plate_at_ratio_zero_is_refused_by_the_fe_solve():
    faces = coupled_plate.faces(MODEL, 1000.0, 0.0, Mesh(nx=64, ny_bm=2, ny_rest=1, nz=1),
                             centres=[10e-3])
    with pytest.raises(ValueError, match="faces_of"):
        coupled_plate.solve(faces)


@pytest.mark.parametrize("ratio, err", [(-1.0, ValueError), (math.nan, ValueError),
                                        (math.inf, ValueError), (None, TypeError),
                                        ("1", TypeError)])
def test_bad_ratio_for_the_joined_segments(ratio, err):
    with pytest.raises(err, match="ratio"):
        coupled_plate.faces(MODEL, 1000.0, ratio, Mesh(nx=64))


def test_bad_arguments_of_the_face_solvers(joined):
    faces, res, waves, _ = joined
    with pytest.raises(TypeError, match="faces"):
        coupled_plate.solve(None)
    with pytest.raises(TypeError, match="seg"):
        coupled_plate.faces_of(faces)
    with pytest.raises(TypeError, match="res"):
        coupled_plate.decompose(faces)
    other = coupled_plate.faces(MODEL, 1000.0, 1.0, GRID, centres=[10e-3])    # one segment
    with pytest.raises(ValueError, match="same Faces"):
        coupled_plate.decompose(res, coupled_plate.analyse(other))
    with pytest.raises(ValueError, match="u must have shape"):
        waves.amplitudes(waves.phi[:1, :, 0], waves.q_forward[:1, :, 0])
    with pytest.raises(ValueError, match="which"):
        waves.bm_velocity("sideways")
    with pytest.raises(ValueError, match="column"):
        waves.share(coupled_plate.decompose(res, waves), 99, (0.0, 1.0))


def test_every_few_segments_gives_the_same_waves_and_split_there(joined):
    """analyse(every=8) solves the same per-segment problems and its tracking, stepping
    8 segments (0.55 mm) at a time, keeps the columns: the same k and contributions there
    (round-off, observed 1e-14 and 2e-15)."""
    faces, res, waves, dec = joined
    few = coupled_plate.analyse(faces, every=8)
    i = few.index
    assert np.array_equal(i, np.arange(0, len(faces.x), 8)) and np.array_equal(few.x, faces.x[i])
    np.testing.assert_allclose(few.k, waves.k[i], rtol=1e-10)
    part = coupled_plate.decompose(res, few)
    scale = np.abs(dec.total).max()
    assert np.abs(part.forward - dec.forward[i]).max() < 1e-10 * scale
    assert part.residual() < 1e-8 and np.array_equal(part.total, res.v_bm[i])
    with pytest.raises(ValueError, match="every"):
        coupled_plate.analyse(faces, every=0)


@pytest.mark.parametrize("ratio", [0.1, 1.0])
def test_in_a_uniform_guide_each_wave_of_the_fe_response_advances_by_its_lambda(ratio):
    """In a uniform guide the WFE waves are exact solutions of the joined FE chain, so the
    FE response's forward contribution of each wave grows by its lambda from one segment to
    the next (phase-free: the contributions do not depend on the eigenvectors' scaling).
    Contributions above 1e-4 of the response: observed 1e-7 to 5e-7 (round-off amplified by
    their smallness); bound 1e-5. No wave of the uniform guide is reflected back."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", wfe.AliasingWarning)
        mesh = Mesh(nx=512, ny_bm=2, ny_rest=1, nz=1)
        faces = coupled_plate.faces(UNIFORM, 1000.0, ratio, mesh)
        waves = coupled_plate.analyse(faces)
    dec = coupled_plate.decompose(coupled_plate.solve(faces), waves)
    j = np.abs(waves.lam[0]) > 1e-2                     # the waves that reach a neighbour
    f = dec.forward[:, j]
    big = np.abs(f[:-1]) > 1e-4 * np.abs(dec.total).max()
    assert big.sum() > 100
    assert np.abs(f[1:] / f[:-1] - waves.lam[1:, j])[big].max() < 1e-5
    assert np.abs(dec.backward).max() < 1e-4 * np.abs(dec.total).max()


def test_table1_literal_two_propagating_waves_and_the_second_carries_almost_nothing():
    """Table 1 read literally at 1 kHz, ratio 1, 1024 segments (resolved): the full model's
    WFE has two waves propagating together apically only (from ~32 mm, as the sections of
    cochlea.paper.predictions), and the FE response there is wave 1's; the second propagating wave's
    RMS share is observed 4e-6 there (2e-3 over the whole cochlea); bound 1e-3 there."""
    model = PAPER                                       # Table 1 read literally
    with warnings.catch_warnings():
        warnings.simplefilter("error", wfe.AliasingWarning)
        res = coupled_plate.solve(coupled_plate.faces(model, 1000.0, 1.0, Mesh(nx=1024)))
        waves = coupled_plate.analyse(res.faces, every=16)
    dec = coupled_plate.decompose(res, waves)
    prop = coupled_plate.propagating(waves.k)
    two = prop.sum(axis=1) >= 2
    cols = np.unique(np.nonzero(prop)[1])
    assert len(cols) == 2 and cols[0] == 0 and prop.sum(axis=1).max() == 2
    assert waves.x[two].min() > model.characteristic_place(1000.0) + 5e-3
    stretch = (waves.x[two].min() - 1e-6, model.length)
    assert waves.share(dec, cols[1], stretch) < 1e-3
    assert waves.share(dec, 0, stretch) > 0.9
