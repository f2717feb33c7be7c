"""The partition as one pluggable part: passive limits, Zweig's active BM."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import pytest
from models import PAPER, PAPER_MESH, SMALL

from cochlea import (
    BoxModel,
    Mesh,
    dispersion,
    fe,
    onedim,
    partition,
    segments,
    semi_analytic,
    sweeps,
    wfe,
)
from cochlea.solvers.added_mass import added_mass


@dataclass(frozen=True)
class PlateImpedance(partition.Partition):
    """The FE plate's own impedance on its radial mode, ``i w m + kappa(x, w) / (i w)``.

    One class, no edits elsewhere: Eq. (9) then sees exactly the plate's (hysteretic)
    damping and active term, so that the WFE and Eq. (9) differ only by their fluid.
    """

    inner: partition.Partition = partition.Passive()

    @property
    def active(self):
        return self.inner.active

    def impedance(self, model, frequency, x):
        omega = 2 * math.pi * frequency
        return (1j * omega * model.bm_mass
                + self.inner.plate_stiffness(model, frequency, x) / (1j * omega))

    def plate_stiffness(self, model, frequency, x):
        return self.inner.plate_stiffness(model, frequency, x)


PASSIVE_LIMITS = [partition.Passive(), partition.Zweig(gain=0.0)]


@pytest.mark.parametrize("part", PASSIVE_LIMITS, ids=repr)
def test_passive_limits_reproduce_fe(paper_result, part):
    res = fe.solve(PAPER.replace(partition=part), 1000.0, PAPER_MESH)
    # round-off: s (1 + i eta) / kappa against s / kappa (1 + i eta), one ulp per entry
    np.testing.assert_allclose(res.v_bm, paper_result.v_bm, rtol=1e-12,
                               atol=1e-12 * np.abs(paper_result.v_bm).max())


@pytest.mark.parametrize("part", PASSIVE_LIMITS, ids=repr)
def test_passive_limits_reproduce_wfe(paper_waves, part):
    waves = wfe.analyse(PAPER.replace(partition=part), 1000.0, PAPER_MESH)
    np.testing.assert_allclose(waves.k[:, :4], paper_waves.k[:, :4], rtol=1e-9)


@pytest.mark.parametrize("part", PASSIVE_LIMITS, ids=repr)
def test_passive_limits_reproduce_dispersion_and_safe(part):
    m, x = BoxModel(), np.linspace(0.0, 35e-3, 71)
    mp = m.replace(partition=part)
    np.testing.assert_array_equal(dispersion.wavenumbers_3d(mp, 1e3, x),
                                  dispersion.wavenumbers_3d(m, 1e3, x))
    np.testing.assert_array_equal(dispersion.wavenumber_1d(mp, 1e3, x),
                                  dispersion.wavenumber_1d(m, 1e3, x))
    m1 = BoxModel(bm_mass=0.3)
    np.testing.assert_allclose(onedim.solve(m1.replace(partition=part), 1e3, x).v_bm,
                               onedim.solve(m1, 1e3, x).v_bm, rtol=1e-12)
    np.testing.assert_allclose(semi_analytic.wavenumbers(PAPER.replace(partition=part), 1e3, 10e-3),
                               semi_analytic.wavenumbers(PAPER, 1e3, 10e-3), rtol=1e-10)


def test_wfe_slow_wave_against_eq9_with_the_same_impedance():
    """The WFE slow wave of the active plate against Eq. (9) with the plate's impedance.

    The fluids differ (the FE grid against Eq. 8's fit), so the long-wave masses are
    matched: Eq. (9)'s BM mass is the plate's 0.2 kg/m² plus the FE grid's added mass less
    Eq. (8)'s. Basal of 18 mm (waves longer than the chamber is wide) the two agree to
    0.6-0.7 % observed, passive or active; bound 1 %. The active change of k agrees too, and
    at the gain 2 (beyond the plate's passive range ``2 zeta / rho``) both grow
    (``Im k > 0``) over the same stretch of the cochlea.
    """
    ma_fe = added_mass(BoxModel(), Mesh())
    fe_model = BoxModel(bm_mass=0.2, stiffness_mass=0.2 + ma_fe)
    eq9_model = fe_model.replace(bm_mass=0.2 + ma_fe - fe_model.added_mass)
    ks = {}
    for gain in (0.0, 0.12, 2.0):
        part = partition.Zweig(gain=gain)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", partition.UnstableWarning)   # gain 2
            # gain 2: near its sharper peak, apical of the stretch compared, the slow wave is
            # shorter than four segments
            warnings.simplefilter("ignore", wfe.AliasingWarning)
            waves = wfe.analyse(fe_model.replace(partition=part), 1000.0, PAPER_MESH)
            k9 = dispersion.wavenumbers_3d(eq9_model.replace(partition=PlateImpedance(part)),
                                           1000.0, waves.x)[:, 0]
        basal = waves.x <= 18e-3
        err = np.abs(waves.k[basal, 0] / k9[basal] - 1)
        assert err.max() < 1e-2, (gain, err.max())
        ks[gain] = waves.k[basal, 0], k9[basal]
    shift_wfe, shift_eq9 = ks[0.12][0] - ks[0.0][0], ks[0.12][1] - ks[0.0][1]
    # the active term's own effect on k, a few % of k itself: agree to 10 % of its size
    assert np.abs(shift_wfe - shift_eq9).max() < 0.1 * np.abs(shift_eq9).max()
    grows_wfe, grows_eq9 = ks[2.0][0].imag > 0, ks[2.0][1].imag > 0
    assert grows_eq9.sum() > 50                           # a stretch of segments grows
    assert np.sum(grows_wfe != grows_eq9) <= 2             # the same, to a segment per edge
    assert not np.any(ks[0.12][0].imag > 0)               # the plate's passive range


def test_translation_symmetry_of_the_active_impedance():
    """Z_BM / (m_s w_n(x)) depends on x and f only through f / f_n(x) (tau ~ 1 / w_n)."""
    m = BoxModel(partition=partition.Zweig(gain=0.1))
    ell = m.length_scale * math.log(2)          # the place of half the natural frequency
    x = np.array([2e-3, 6e-3])
    z1 = m.bm_impedance(2000.0, x) / np.sqrt(m.stiffness(x))
    z2 = m.bm_impedance(1000.0, x + ell) / np.sqrt(m.stiffness(x + ell))
    # the mass term scales like the others (w m / sqrt(s) ~ f / f_n); round-off
    np.testing.assert_allclose(z1, z2, rtol=1e-12)


def test_passive_range_has_no_negative_resistance():
    """Up to the bound, Re Z_BM >= 0 at every place and frequency; just above, not."""
    m = BoxModel()
    bound = partition.Zweig().low_frequency_bound(m)
    x = np.linspace(0.0, 35e-3, 36)
    f = np.geomspace(20.0, 40e3, 400)
    below = m.replace(partition=partition.Zweig(gain=bound))
    assert min(below.bm_impedance(fi, x).real.min() for fi in f) >= 0
    above = m.replace(partition=partition.Zweig(gain=1.05 * bound))
    with pytest.warns(partition.UnstableWarning):
        assert min(above.bm_impedance(fi, x).real.min() for fi in f) < 0


@pytest.mark.parametrize("gain, err", [(-1.0, ValueError), (math.nan, ValueError),
                                       (math.inf, ValueError), ("1", TypeError),
                                       (True, TypeError)])
def test_bad_gain(gain, err):
    with pytest.raises(err, match="gain"):
        partition.Zweig(gain=gain)


def test_bad_partition():
    with pytest.raises(TypeError, match="partition"):
        BoxModel(partition="zweig")


def test_unstable_gain_warns_with_the_stable_range():
    model = PAPER.replace(partition=partition.Zweig(gain=0.5))
    with pytest.warns(partition.UnstableWarning, match=r"0 <= gain <= 0\.129"):
        segments.segment_stiffness(model, 1000.0, SMALL)
    with pytest.warns(partition.UnstableWarning, match="stable range"):
        dispersion.wavenumbers_3d(model, 1000.0, [0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")               # the passive range: silent
        segments.segment_stiffness(PAPER.replace(partition=partition.Zweig(gain=0.1)),
                                   1000.0, SMALL)


def test_hankel_refuses_an_active_partition():
    with pytest.raises(ValueError, match="partition"):
        onedim.hankel(BoxModel(bm_mass=0.3, partition=partition.Zweig(0.1)), 1e3, [0.0])


def test_sweep_labels_the_partition():
    active = PAPER.replace(partition=partition.Zweig(gain=0.1))
    ds = sweeps.sweep(active, [1000.0], SMALL)
    assert ds.attrs["model_partition"] == repr(active.partition)     # a string: saves as is
    ds2 = sweeps.sweep([active, PAPER], [1000.0], SMALL)
    assert list(ds2.coords["partition"].values) == [repr(active.partition), "none"]
    np.testing.assert_allclose(ds.v_bm.values[0], fe.solve(active, 1000.0, SMALL).v_bm,
                               rtol=1e-12)


@pytest.mark.parametrize("gain", [0.1, 1.0])
def test_power_balance_holds_for_an_active_partition(gain):
    """The stapes' power equals the BM's net dissipation, which an active BM lowers (its
    plate's loss factor, Im of the complex stiffness, is negative where it feeds power in)."""
    model = PAPER.replace(partition=partition.Zweig(gain=gain))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", partition.UnstableWarning)  # gain 1: labelled unstable
        p_in, p_diss = fe.power_balance(fe.solve(model, 1000.0, SMALL))
    passive_in, _ = fe.power_balance(fe.solve(PAPER, 1000.0, SMALL))
    assert p_in == pytest.approx(p_diss, rel=1e-9)
    assert p_in != pytest.approx(passive_in, rel=1e-3)
