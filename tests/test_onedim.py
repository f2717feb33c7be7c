"""cochlea.solvers.onedim: the exact 1D box model against closed forms, and the WKB launch."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import hankel1, hankel2

from cochlea import BoxModel, onedim

# Stiffness only: a negligible moving mass, no damping (Z_BM = s / (i w)).
STIFF = BoxModel(bm_mass=1e-9, damping_ratio=0.0, stiffness_mass=0.3)
ONE_D = BoxModel(bm_mass=0.3)        # the paper's 1D model


def test_exact_solution_equals_the_standing_hankel_solution():
    """P = H0(2)(z) + C H0(1)(z), z = k(x) l, with C from P(L) = 0: exact for Eq. (7)."""
    x = np.linspace(0.0, STIFF.length, 200)
    w = 2 * math.pi * 1000.0
    k = w * np.sqrt(2 * STIFF.rho / (STIFF.effective_height * STIFF.stiffness(x)))
    z, z_l = k * STIFF.length_scale, k[-1] * STIFF.length_scale
    c = -hankel2(0, z_l) / hankel1(0, z_l)
    p = hankel2(0, z) + c * hankel1(0, z)
    dp0 = -(hankel2(1, z[0]) + c * hankel1(1, z[0])) * k[0]
    p *= -2j * w * STIFF.rho / dp0
    sol = onedim.solve(STIFF, 1000.0, x)
    # DOP853 at rtol 1e-10 over the ~30 oscillations of the undamped wave: global error
    # ~1e-6 (observed 4e-6 relative to the largest pressure).
    assert np.abs(sol.pressure - p).max() / np.abs(p).max() < 2e-5


def test_hankel_meets_the_stapes_condition():
    x = np.array([0.0, 1e-7])
    sol = onedim.hankel(STIFF, 1000.0, x)
    dp = (sol.pressure[1] - sol.pressure[0]) / 1e-7
    w = 2 * math.pi * 1000.0
    assert dp == pytest.approx(-2j * w * STIFF.rho, rel=1e-4)   # first-order difference


@pytest.mark.parametrize("chambers", [1, 2])
def test_wkb_agrees_in_a_slowly_varying_cochlea(chambers):
    # l = 70 mm: the WKB parameter 1/(2 k l) is ~0.01 at the base; the WKB launched as a
    # WKB wave agrees with the exact solution to O(eps) basal of the peak.
    model = BoxModel(bm_mass=0.3, length_scale=70e-3, chambers=chambers,
                     omega_base=2 * math.pi * 1000 * math.exp(25 / 70))
    x = np.linspace(0.0, 15e-3, 300)
    exact = onedim.solve(model, 1000.0, x)
    approx = onedim.wkb(model, 1000.0, x, launch="wkb")
    err = np.abs(20 * np.log10(np.abs(approx.v_bm / exact.v_bm)))
    assert err.max() < 0.3          # dB


def test_uniform_launch_overshoots_where_the_wkb_parameter_is_large():
    """Table 1's 1D cochlea at 1 kHz: the wave is longer than the cochlea at the base, and a
    uniform-guide launch overshoots the exact far field by about the Hankel factor
    20 log10(|H1(z0)| sqrt(pi z0 / 2)), z0 = k(0) l (the stiffness-controlled closed form)."""
    x = np.linspace(0.0, ONE_D.length, 800)
    exact = onedim.solve(ONE_D, 1000.0, x)
    uni = onedim.wkb(ONE_D, 1000.0, x, launch="uniform")
    sel = (x > 5e-3) & (x < 15e-3)
    offset = np.median(20 * np.log10(np.abs(uni.v_bm[sel] / exact.v_bm[sel])))
    w = 2 * math.pi * 1000.0
    z0 = w * math.sqrt(2 * ONE_D.rho / (ONE_D.effective_height
                                        * float(ONE_D.stiffness(0.0)))) * ONE_D.length_scale
    hankel_db = 20 * math.log10(abs(hankel2(1, z0)) * math.sqrt(math.pi * z0 / 2))
    assert offset > 2.0 and abs(offset - hankel_db) < 0.5     # observed 2.80 and 2.73 dB


@pytest.mark.parametrize("kwargs, match", [
    (dict(frequency=-1.0), "frequency"),
    (dict(x=[0.0, 1.0]), r"x must lie in \[0"),
    (dict(x=[0.01, 0.005]), "x must be strictly increasing"),
    (dict(rtol=0.0), "rtol must be a float in"),
])
def test_bad_input(kwargs, match):
    args = dict(frequency=1000.0, x=[0.0, 0.01])
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        onedim.solve(ONE_D, **args)
    with pytest.raises(TypeError, match="model must be a BoxModel"):
        onedim.solve(None, 1000.0, [0.0])
    with pytest.raises(ValueError, match="launch must be"):
        onedim.wkb(ONE_D, 1000.0, [0.0, 0.01], launch="both")
