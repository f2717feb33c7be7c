"""Tests of cochlea.convergence: the results against the mesh, along x and across the section."""

import numpy as np
import pytest
from models import FE_READING

from cochlea import Mesh, convergence, plotting, segments, wfe
from cochlea.solvers import wfe_eigen


@pytest.fixture(scope="module")
def across():
    return convergence.across_sections(FE_READING, 1000.0,
                                       sections=((2, 2, 2), (4, 4, 4), (8, 8, 8)))


@pytest.fixture(scope="module")
def along():
    return convergence.along_x(FE_READING, 1000.0, nxs=(512, 1024, 2048))


def test_across_sections_structure(across):
    assert across.refined == "section" and across.n_face.tolist() == [15, 45, 153]
    assert across.labels() == ["4 × 2", "8 × 4", "16 × 8"]
    for name in convergence.Convergence.QUANTITIES:
        values = getattr(across, name)
        assert values.shape == (3,) and not values.flags.writeable
        assert across.orders[name].shape == (1,)
        assert np.isfinite(across.richardson[name])


def test_across_sections_values(across):
    # the added mass from below and monotone, the extrapolation closer than the finest
    assert np.all(across.added_mass < across.added_mass_exact)
    assert np.all(np.diff(across.added_mass) > 0)
    assert abs(across.richardson["added_mass"] - across.added_mass_exact) < \
        abs(across.added_mass[-1] - across.added_mass_exact)
    # the paper grid's values (the FE chapter's and the WFE chapter's, pinned)
    assert across.peak_place[1] * 1e3 == pytest.approx(20.569, abs=2e-3)
    assert across.damping_threshold[1] == pytest.approx(0.1771, abs=2e-4)
    assert across.damping_threshold[2] == pytest.approx(0.1720, abs=2e-4)   # 16 x 8
    # each halving changes them less, at orders between 1 and 2 (observed 1.30 for the
    # threshold, 1.42 for the peak place, 1.33 for the added mass: the BM's edge at y = B is
    # a corner of the pressure)
    for name in ("damping_threshold", "peak_place", "added_mass"):
        assert 1.0 < across.orders[name][0] < 2.0


def test_along_x_converges_at_second_order(along):
    assert along.refined == "x" and along.nx.tolist() == [512, 1024, 2048]
    assert along.labels() == ["nx = 512", "nx = 1024", "nx = 2048"]
    # the threshold's order is the linear elements' 2 along x (observed 1.98)
    assert along.orders["damping_threshold"][0] == pytest.approx(2.0, abs=0.2)
    # the added mass does not depend on the segments
    assert np.ptp(along.added_mass) == 0 and np.isnan(along.orders["added_mass"][0])
    # the paper grid's 512 segments agree with 2048 to 0.01 mm and 0.001 in zeta
    assert abs(along.peak_place[-1] - along.peak_place[0]) < 1e-5
    assert abs(along.damping_threshold[-1] - along.damping_threshold[0]) < 1e-3


def test_convergence_figure_has_a_panel_per_study(across, along):
    fig = plotting.convergence([along, across])
    assert len(fig.axes) == 2
    # along x the added mass does not change and is left out: 3 quantities + slope 2
    assert len(fig.axes[0].lines) == 4 and len(fig.axes[1].lines) == 5


@pytest.mark.parametrize("call, error, pattern", [
    (lambda: convergence.across_sections(FE_READING, 1000.0, sections=((4, 4, 4), (8, 8, 8))),
     ValueError, r"sections must be at least three \(ny_bm, ny_rest, nz\) triples"),
    (lambda: convergence.across_sections(FE_READING, 1000.0,
                                         sections=((1, 1, 1), (2, 2, 2), (3, 3, 3))),
     ValueError, r"sections must each be twice as fine as the one before"),
    (lambda: convergence.across_sections(FE_READING, 1000.0, nx=1), ValueError,
     r"nx must be an integer >= 2"),
    (lambda: convergence.across_sections(None), TypeError, r"model must be a BoxModel"),
    (lambda: convergence.across_sections(FE_READING, -1.0), ValueError, r"frequency"),
    (lambda: convergence.along_x(FE_READING, 1000.0, nxs=(512, 1024)), ValueError,
     r"nxs must be at least three integers, each twice the one before, got \(512, 1024\)"),
    (lambda: convergence.along_x(FE_READING, 1000.0, nxs=(512, 1024, 2048), section=(4, 4)),
     ValueError, r"section must be an \(ny_bm, ny_rest, nz\) triple"),
    (lambda: plotting.convergence([]), TypeError, r"studies must be a non-empty list"),
    (lambda: plotting.convergence(["c"]), TypeError, r"studies\[0\] must be a"),
])
def test_bad_input(call, error, pattern):
    with pytest.raises(error, match=pattern):
        call()


# ---- the waves nearest a wavenumber (wfe.analyse(near=...)) --------------------------------
def test_waves_nearest_a_wavenumber_equal_the_dense_ones():
    mesh = Mesh(512, 8, 8, 8)
    centres = mesh.x_centres(FE_READING)[370:380]                  # apical of the peak
    seg = segments.segment_stiffness(FE_READING, 1000.0, mesh, centres=centres)
    dense = wfe.analyse(seg, method="dense")
    target = dense.k[0, 0] * (1 + 0.02)                            # near the slow wave there
    near = wfe.analyse(seg, n_waves=3, near=target)
    # the first column is the wave nearest the target, followed along: the dense slow wave
    j = int(np.argmin(np.abs(dense.k[0] - target)))
    np.testing.assert_allclose(near.k[:, 0], dense.k[:, j], rtol=1e-10)
    assert near.k.shape == (10, 3)


@pytest.mark.parametrize("kwargs, error, pattern", [
    ({"near": 1e4 - 1e4j}, ValueError, r"near is for n_waves"),
    ({"n_waves": 3, "near": "k"}, TypeError, r"near must be a finite complex wavenumber"),
    ({"n_waves": 3, "near": complex("nan")}, ValueError,
     r"near must be a finite complex wavenumber \(rad/m\), got \(nan\+0j\)"),
    ({"n_waves": 3, "near": True}, ValueError, r"near must be a finite complex wavenumber"),
])
def test_near_bad_input(small_segments, kwargs, error, pattern):
    with pytest.raises(error, match=pattern):
        wfe.analyse(small_segments, **kwargs)


def test_arnoldi_that_does_not_converge_says_so(monkeypatch):
    mesh = Mesh()
    seg = segments.segment_stiffness(FE_READING, 1000.0, mesh,
                                     centres=mesh.x_centres(FE_READING)[:2])
    monkeypatch.setattr(wfe_eigen, "_ARNOLDI_RESTARTS", 1)        # the paper grid needs about five
    with pytest.raises(RuntimeError, match=r"the Arnoldi iteration for the waves nearest "
                                           r"near=\(20000-10000j\) rad/m did not converge in "
                                           r"1 restarts at segment 0"):
        wfe.analyse(seg, n_waves=2, near=20e3 - 10e3j)


@pytest.mark.parametrize("near", [None, 20e3 - 10e3j])
def test_few_waves_of_a_face_that_arnoldi_solves_exactly(small_segments, small_waves, near):
    """On a face of six nodes ARPACK's subspace is the whole face: its Ritz values are exact,
    and the Rayleigh quotient iteration's first shifted solve is singular to round-off (it
    then steps 1e-13 aside). The waves are the dense path's (observed 7e-15)."""
    w = wfe.analyse(small_segments, n_waves=2, near=near)
    for col in range(2):
        j = int(np.argmin(np.abs(small_waves.k[0] - w.k[0, col])))
        np.testing.assert_allclose(w.k[:, col], small_waves.k[:, j], rtol=1e-12)
