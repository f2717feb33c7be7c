"""``BoxModel(chambers=1)``: one chamber loading the BM with ``p`` (Eqs. 15-18, R = S^T, as
written), against the default mirrored pair (``2p``), through every analysis."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cochlea import BoxModel, Mesh, Reading, decomposition, dispersion, fe, segments, wfe
from cochlea.paper.readings import READINGS
from cochlea.solvers.added_mass import added_mass

ONE = BoxModel(bm_mass=0.2, chambers=1)
TWO = BoxModel(bm_mass=0.2)
SMALL = Mesh(nx=128)
# Meshes coarser than the paper's (nx < 512) on purpose, as in the rest of this file: there
# Delta > B / ny_bm, so segment_stiffness warns of the ACM plate's spurious mode
# (segments.PlateWarning, an error under pyproject's filterwarnings); expected here.
pytestmark = pytest.mark.filterwarnings("ignore::cochlea.discretisation.segments.PlateWarning")


@pytest.mark.parametrize("bad", [0, 3, 2.0, True, "2", None])
def test_chambers_must_be_1_or_2(bad):
    with pytest.raises(ValueError, match=r"chambers must be 1 or 2.*got"):
        BoxModel(chambers=bad)


@pytest.mark.parametrize("mesh", [Mesh(nx=8), Mesh(nx=8, ny_bm=8, ny_rest=8, nz=8)])
def test_grid_added_mass_of_one_chamber_is_half(mesh):
    # Linear in the load factor: exactly half, to round-off.
    assert added_mass(ONE, mesh) == pytest.approx(added_mass(TWO, mesh) / 2, rel=1e-13)


def test_analytic_added_masses_halve():
    assert ONE.added_mass == pytest.approx(TWO.added_mass / 2, rel=1e-15)
    assert added_mass(ONE, method="series") == pytest.approx(
        added_mass(TWO, method="series") / 2, rel=1e-13)


def test_eq9_residual_of_one_chamber_roots():
    model = BoxModel(chambers=1)
    x = np.linspace(0.0, model.length, 301)
    k = dispersion.wavenumbers_3d(model, 1000.0, x)
    assert dispersion.eq9_residual(model, 1000.0, x, k).max() < 1e-12   # round-off
    # and they are not the two-chamber roots (Eq. 9's 2 i w rho became i w rho)
    k2 = dispersion.wavenumbers_3d(BoxModel(), 1000.0, x)
    assert np.abs(k - k2).max() > 0.1 * np.abs(k2).max()


def test_1d_root_scales_with_the_chamber_count():
    # Eq. (7): k^2 = -c i w rho / (h Z_BM), so k(1 chamber) = k(2 chambers) / sqrt(2)
    x = np.linspace(0.0, 35e-3, 11)
    k1 = dispersion.wavenumber_1d(BoxModel(bm_mass=0.3, chambers=1), 1000.0, x)
    k2 = dispersion.wavenumber_1d(BoxModel(bm_mass=0.3), 1000.0, x)
    np.testing.assert_allclose(k1, k2 / math.sqrt(2), rtol=1e-14)


def test_rigid_bm_plane_wave_is_unchanged():
    # With an effectively rigid BM the chamber count cannot matter: the plane wave of the
    # duct is the same to the BM's residual compliance (~1e-7 of the fluid's).
    rigid = dict(bm_mass=0.2, omega_base=2 * math.pi * 1e9, length_scale=1e6)
    p1 = fe.solve(BoxModel(**rigid, chambers=1), 20e3, Mesh(nx=64)).pressure
    p2 = fe.solve(BoxModel(**rigid, chambers=2), 20e3, Mesh(nx=64)).pressure
    assert np.abs(p1 - p2).max() / np.abs(p2).max() < 1e-6


@pytest.mark.parametrize("chambers", [1, 2])
def test_power_balance_closes(chambers):
    res = fe.solve(BoxModel(bm_mass=0.2, chambers=chambers), 1000.0, SMALL)
    p_in, p_diss = fe.power_balance(res)
    assert p_in > 0
    assert p_diss == pytest.approx(p_in, rel=1e-9)   # round-off (observed ~1e-12)


def test_power_balance_detects_an_inconsistent_factor():
    """The balance checks that plate load and fluid source carry one factor; it cannot tell
    which chamber count is right (both consistent models close it, test above)."""
    seg = segments.segment_stiffness(ONE, 1000.0, SMALL)
    # plate loaded by 2p while the fluid is driven by one chamber's S^T w: scale the
    # recovery (w from p) by 2 but not the fluid's BM block
    bad = segments.Segments(**{**seg.__dict__, "recovery": 2 * seg.recovery})
    res = fe.solve(bad)
    p_in, p_diss = fe.power_balance(res)
    assert abs(p_diss / p_in - 1) > 0.5


# SMALL (nx = 128) does not resolve the slow wave's largest Re k (AliasingWarning); this test
# checks only that the one-chamber model runs through wfe and decomposition.
@pytest.mark.filterwarnings("ignore::cochlea.solvers.wfe.AliasingWarning")
def test_wfe_and_decomposition_run_with_one_chamber():
    seg = segments.segment_stiffness(ONE, 1000.0, SMALL)
    res = fe.solve(seg)
    waves = wfe.analyse(seg)
    assert waves.n_waves == 90
    dec = decomposition.decompose(res, waves)
    assert dec.residual() < 1e-10                     # completeness: round-off


def test_readings():
    assert len(READINGS) == 6 and READINGS[0].literal
    fe_added = Reading(1, "added").model("fe", SMALL)
    assert fe_added.chambers == 1
    assert fe_added.effective_stiffness_mass == pytest.approx(
        0.2 + added_mass(ONE, SMALL), rel=1e-15)
    assert Reading(2, "1d").model("analytic").effective_stiffness_mass == 0.3
    assert Reading(1, "added").model("analytic").effective_stiffness_mass == pytest.approx(
        0.03 + BoxModel(chambers=1).added_mass)
    with pytest.raises(ValueError, match="stiffness must be one of"):
        Reading(stiffness="heavy")
    with pytest.raises(ValueError, match="kind must be one of"):
        Reading().model("2d")
