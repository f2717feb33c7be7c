"""The 1D box model solved exactly, to test the WKB method where its premise fails.

With 1D fluid coupling (Eqs. 4, 6) the modal pressure difference ``P(x)`` obeys

    P'' + k(x)^2 P = 0,    k^2 = -c i w rho / (h Z_BM(x))                      (Eq. 7)

(``c = model.chambers``), driven at the stapes by a uniform fluid velocity ``V_s`` in each
chamber (``P'(0) = -c i w rho V_s``) and released at the helicotrema (``P(L) = 0``). The BM
velocity is ``v = -P / Z_BM`` (Eq. 4). :func:`solve` integrates this boundary-value problem
to round-off accuracy; :func:`wkb` gives the WKB solution ``P ~ k^(-1/2) exp(-i int k dx)``
launched at the stapes in one of two ways; :func:`hankel` is the closed form of the
stiffness-controlled limit with the exponential map (Eq. 12): with ``Z_BM = s(x) / (i w)`` and
``s = s_0 exp(-2x/l)``, ``k = k_0 exp(x/l)`` and the forward solution of the semi-infinite
cochlea is ``P = A H_0^(2)(k(x) l)`` (``H^(2) ~ exp(-i z)``: a forward wave for
``exp(i w t)``).

Examples
--------
>>> import numpy as np
>>> from cochlea import BoxModel, onedim
>>> model = BoxModel(bm_mass=0.3)
>>> x = np.linspace(0.0, model.length, 8)
>>> sol = onedim.solve(model, 1000.0, x)
>>> bool(abs(sol.pressure[-1]) < 1e-6 * abs(sol.pressure).max())   # P(L) = 0
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.special import hankel2

from ..base.blas import limit_threads
from ..base.validation import check_frequency, check_positions
from ..model.parameters import BoxModel
from .dispersion import wavenumber_1d
from .wkb import phase_integral

__all__ = ["Solution1D", "solve", "wkb", "hankel"]


@dataclass(frozen=True)
class Solution1D:
    """A 1D response per unit stapes velocity.

    Attributes
    ----------
    x : ndarray
        Positions, m.
    pressure : ndarray
        Modal pressure difference ``P``, Pa per m/s.
    v_bm : ndarray
        BM velocity ``-P / Z_BM``, m/s per m/s.
    """

    x: np.ndarray
    pressure: np.ndarray
    v_bm: np.ndarray


def _k2(model: BoxModel, x, frequency: float) -> np.ndarray:
    omega = 2 * math.pi * frequency
    z = model.bm_impedance(frequency, x)
    return -model.chambers * 1j * omega * model.rho / (model.effective_height * z)


@limit_threads
def solve(model: BoxModel, frequency: float, x, *, rtol: float = 1e-10) -> Solution1D:
    """The exact 1D response (Eq. 7 as an ODE), by integration from the helicotrema.

    ``P(L) = 0, P'(L) = 1`` is integrated towards the stapes (the direction in which the
    physical, apically decaying solution grows, so the integration is stable) with an
    8th-order Runge-Kutta method (DOP853) to the relative tolerance ``rtol``, then scaled
    to the stapes condition ``P'(0) = -c i w rho V_s`` with ``V_s = 1`` m/s.

    Parameters
    ----------
    model : BoxModel
        ``bm_mass`` is the 1D mass (the paper's 1D model: 0.3 kg/m²).
    frequency : float
        Hz.
    x : array_like
        Increasing positions in ``[0, L]``, m.
    rtol : float
        Relative tolerance of the integration.
    """
    if not isinstance(model, BoxModel):
        raise TypeError(f"model must be a BoxModel, got {type(model).__name__}")
    f = check_frequency(frequency)
    x = check_positions(x, model.length)
    if np.any(np.diff(x) <= 0):
        raise ValueError("x must be strictly increasing")
    if not (isinstance(rtol, float) and 0 < rtol < 1):
        raise ValueError(f"rtol must be a float in (0, 1), got {rtol!r}")

    def rhs(s, y):
        p = y[0] + 1j * y[1]
        dp = y[2] + 1j * y[3]
        ddp = -_k2(model, np.array([s]), f)[0] * p
        return [dp.real, dp.imag, ddp.real, ddp.imag]

    length = model.length
    grid = np.union1d(x, [0.0, length])[::-1]
    sol = solve_ivp(rhs, (length, 0.0), [0.0, 0.0, 1.0, 0.0], method="DOP853",
                    t_eval=grid, rtol=rtol, atol=1e-30)
    if not sol.success:
        raise RuntimeError(f"the 1D integration failed: {sol.message}")
    p = (sol.y[0] + 1j * sol.y[1])[::-1]
    dp = (sol.y[2] + 1j * sol.y[3])[::-1]
    xs = grid[::-1]
    omega = 2 * math.pi * f
    scale = -model.chambers * 1j * omega * model.rho / dp[0]
    pick = np.searchsorted(xs, x)
    pressure = scale * p[pick]
    return Solution1D(x, pressure, -pressure / model.bm_impedance(f, x))


def wkb(model: BoxModel, frequency: float, x, *, launch: str = "uniform") -> Solution1D:
    """The WKB forward wave ``P = A (k0/k)^(1/2) exp(-i int k dx)`` of the 1D model.

    Parameters
    ----------
    launch : {"uniform", "wkb"}
        How the stapes sets ``A``: ``"uniform"``, as in a uniform guide (``P' = -i k P`` at
        the stapes; what :func:`cochlea.solvers.wkb.stapes_amplitudes` does for the WFE waves);
        ``"wkb"``, with the WKB wave's own derivative, ``P' = (-i k - k'/(2k)) P``.
    """
    f = check_frequency(frequency)
    x = check_positions(x, model.length)
    if launch not in ("uniform", "wkb"):
        raise ValueError(f"launch must be 'uniform' or 'wkb', got {launch!r}")
    k = wavenumber_1d(model, f, x)
    omega = 2 * math.pi * f
    bc = -model.chambers * 1j * omega * model.rho
    dk0 = (k[1] - k[0]) / (x[1] - x[0])
    if launch == "wkb":
        dlog = -1j * k[0] - dk0 / (2 * k[0])
    else:
        dlog = -1j * k[0]
    amp = bc / dlog
    pressure = amp * np.sqrt(k[0] / k) * np.exp(-1j * phase_integral(x, k))
    return Solution1D(x, pressure, -pressure / model.bm_impedance(f, x))


def hankel(model: BoxModel, frequency: float, x) -> Solution1D:
    """The closed-form 1D response of the stiffness-controlled exponential cochlea.

    ``Z_BM = s(x) / (i w)`` only (mass and damping left out), semi-infinite:
    ``P = A H_0^(2)(k(x) l)`` with ``k = w sqrt(c rho / (h s))``, ``A`` from the stapes
    condition (``dH_0/dz = -H_1``).
    """
    f = check_frequency(frequency)
    x = check_positions(x)
    if model.partition is not None and model.partition.active:
        raise ValueError(f"hankel is the closed form of the passive stiffness-controlled BM; "
                         f"model.partition must be None or passive, got {model.partition!r}")
    omega = 2 * math.pi * f
    ell = model.length_scale
    k = omega * np.sqrt(model.chambers * model.rho / (model.effective_height
                                                       * model.stiffness(x)))
    z = k * ell
    k0 = omega * math.sqrt(model.chambers * model.rho / (model.effective_height
                                                         * float(model.stiffness(0.0))))
    # P'(0) = A dH0/dz dz/dx = -A H1(z0) k0
    amp = -model.chambers * 1j * omega * model.rho / (-hankel2(1, k0 * ell) * k0)
    pressure = amp * hankel2(0, z)
    v = -pressure / (model.stiffness(x) / (1j * omega))
    return Solution1D(x, pressure, v)
