"""Sec. II: analytic wavenumbers of the box model (Eqs. 5-14).

The BM (Eq. 10) and the fluid coupling impedance (Eq. 6 in 1D, Eq. 8 in its 4th-order
3D approximation) give the dispersion equation ``Z_FC(k) + Z_BM = 0`` (Eq. 5). In 1D it
has one pair of roots (Eq. 7); with Eq. (8) it is the biquadratic Eq. (9), two pairs.

The two roots of Eq. (9) in ``K = k^2`` are followed *continuously* along x (an
assignment between neighbouring positions on a fine grid), not taken from a fixed branch
of the quadratic formula, which swaps them part-way along. A forward wave travels as
``exp(i w t - i k x)`` with ``Im k <= 0``.
"""

from __future__ import annotations

import math

import numpy as np

from ..base.validation import (
    check_array,
    check_frequency,
    check_instance,
    check_integer,
    check_positions,
)
from ..model.parameters import BoxModel

__all__ = [
    "fluid_impedance_1d",
    "fluid_impedance_3d",
    "wavenumber_1d",
    "wavenumber_high_frequency",
    "quartic_roots",
    "wavenumbers_3d",
    "eq9_residual",
]


def _model(model) -> BoxModel:
    return check_instance("model", model, BoxModel)


def _wavenumbers(k) -> np.ndarray:
    """``k`` (rad/m) as a finite, non-zero complex array (Eqs. 6, 8 divide by ``k^2``)."""
    k = check_array("k", k, dtype=complex)
    if np.any(k == 0):
        raise ValueError("k must be non-zero (the fluid coupling ~ 1/k^2 is infinite at k = 0)")
    return k


def _forward(k2: np.ndarray) -> np.ndarray:
    """The root ``k`` of ``k^2`` with ``Im k <= 0`` (forward wave), ``Re k >= 0`` on ties."""
    k = np.sqrt(np.asarray(k2, dtype=complex))
    k = np.where(k.imag > 0, -k, k)
    return np.where((k.imag == 0) & (k.real < 0), -k, k)


def _continuous(k2: np.ndarray) -> np.ndarray:
    """Roots ``k`` of ``k^2`` (rows along x, from the base) continuous along x.

    At the base, wave 1 (column 0) is the root with ``Re k >= 0`` (it propagates towards the
    apex; it grows there if the BM resistance is negative) and wave 2 (column 1) the root
    with ``Im k <= 0`` (evanescent); each next root is the sign of ``sqrt(k^2)`` nearest the
    previous one. For an active partition, in place of ``Im k <= 0`` everywhere.
    """
    k = np.sqrt(np.asarray(k2, dtype=complex))
    k[0] = _forward(k2[0])
    if k[0, 0].real < 0:
        k[0, 0] = -k[0, 0]
    for i in range(1, len(k)):
        k[i] = np.where(np.abs(k[i] - k[i - 1]) <= np.abs(k[i] + k[i - 1]), k[i], -k[i])
    return k


def _is_active(model) -> bool:
    return model.partition is not None and model.partition.active


def fluid_impedance_1d(model: BoxModel, k, frequency: float) -> np.ndarray:
    """1D fluid-coupling impedance ``Z_FC = 2 i w rho / (k^2 h)``, Pa s/m (Eq. 6).

    ``k`` in rad/m, ``frequency`` in Hz. The 2 is ``model.chambers`` (two chambers load the
    BM with the pressure difference); with one chamber ``Z_FC = i w rho / (k^2 h)``.
    ``k`` must be finite and non-zero.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> z = fluid_impedance_1d(BoxModel(), [1e3, 2e3], 1000.0)
    >>> bool(np.allclose(z[0] / z[1], 4))          # ~ 1 / k^2, purely reactive
    True
    """
    _model(model)
    omega = 2 * math.pi * check_frequency(frequency)
    k = _wavenumbers(k)
    return model.chambers * 1j * omega * model.rho / (k**2 * model.effective_height)


def fluid_impedance_3d(model: BoxModel, k, frequency: float) -> np.ndarray:
    """4th-order approximation of the 3D fluid coupling, Pa s/m (Eq. 8).

    ``Z_FC = 2 i w rho / (k^2 h) (1 + a k^2) / (1 + b k^2)``; ``k`` in rad/m.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> m = BoxModel()
    >>> z1, z3 = fluid_impedance_1d(m, 10.0, 1e3), fluid_impedance_3d(m, 10.0, 1e3)
    >>> bool(abs(z3 / z1 - 1) < 1e-4)              # long waves: Eq. 8 -> Eq. 6
    True
    """
    _model(model)
    k2 = _wavenumbers(k) ** 2
    return fluid_impedance_1d(model, k, frequency) * (1 + model.a * k2) / (1 + model.b * k2)


def wavenumber_1d(model: BoxModel, frequency: float, x) -> np.ndarray:
    """Forward root of the 1D dispersion equation, rad/m (Eq. 7).

    ``k = sqrt(-2 i w rho / (h Z_BM(x)))`` with ``Im k <= 0``. The paper's 1D curves use
    ``bm_mass = 0.3`` kg/m² (the moving mass plus the fluid's added mass).

    Parameters
    ----------
    model : BoxModel
    frequency : float
        Hz.
    x : array_like
        Positions from the stapes, m.

    Returns
    -------
    ndarray of complex, shape ``(len(x),)``

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> k = wavenumber_1d(BoxModel(bm_mass=0.3), 1000.0, [0.0, 20e-3])
    >>> k.shape, bool(np.all(k.imag <= 0))         # forward waves decay
    ((2,), True)
    """
    x = check_positions(x, _model(model).length)
    omega = 2 * math.pi * check_frequency(frequency)
    z_bm = model.bm_impedance(frequency, x)
    k2 = -model.chambers * 1j * omega * model.rho / (model.effective_height * z_bm)
    if _is_active(model):   # forward: Re k >= 0 (the passive root's Im k <= 0 implies it)
        k = np.sqrt(k2.astype(complex))
        return np.where(k.real < 0, -k, k)
    return _forward(k2)


def wavenumber_high_frequency(model: BoxModel) -> complex:
    """Eq. (7) with ``Z_BM -> i w m_0`` (mass-controlled BM): ``k = -i sqrt(2 rho / (h m_0))``.

    The apical limit of the 1D slow wave, rad/m; frequency independent.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> round(wavenumber_high_frequency(BoxModel(bm_mass=0.3)).imag * 1e-3, 3)   # 1/mm
    -1.273
    """
    _model(model)
    return complex(_forward(-model.chambers * model.rho
                            / (model.effective_height * model.bm_mass)))


def quartic_roots(model: BoxModel, frequency: float, x) -> np.ndarray:
    """The two roots ``K = k^2`` of Eq. (9) at each x, unordered, rad²/m², shape ``(n, 2)``.

    ``b h Z k^4 + (h Z + 2 a i w rho) k^2 + 2 i w rho = 0``, each 2 being ``model.chambers``.
    Uses the numerically stable form of the quadratic formula (no cancellation between
    ``-B`` and the square root).

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> quartic_roots(BoxModel(), 1000.0, [0.0, 10e-3, 20e-3]).shape
    (3, 2)
    """
    x = check_positions(x, _model(model).length)
    omega = 2 * math.pi * check_frequency(frequency)
    z = model.bm_impedance(frequency, x)
    h = model.effective_height
    qa = model.b * h * z
    c = model.chambers          # the 2 of Eq. (9): two chambers load the BM
    qb = h * z + c * 1j * model.a * omega * model.rho
    qc = c * 1j * omega * model.rho * np.ones_like(z)
    disc = np.sqrt(qb**2 - 4 * qa * qc)
    # choose the sign that avoids cancellation, then Vieta for the other root
    sign = np.where((np.conj(qb) * disc).real >= 0, 1.0, -1.0)
    t = -(qb + sign * disc) / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        r1 = np.where(qa != 0, t / qa, np.nan)
        r2 = qc / t
    if model.b == 0:  # Eq. (9) degenerates to a quadratic in k with one root pair
        r1 = np.full_like(r2, np.inf)
    return np.stack([r2, r1], axis=1)


def _track(roots: np.ndarray) -> np.ndarray:
    """Order the pair of roots at each point so each column varies continuously."""
    out = roots.copy()
    for i in range(1, len(out)):
        prev = out[i - 1]
        same = abs(out[i, 0] - prev[0]) + abs(out[i, 1] - prev[1])
        swap = abs(out[i, 1] - prev[0]) + abs(out[i, 0] - prev[1])
        if swap < same:
            out[i] = out[i, ::-1]
    return out


def wavenumbers_3d(model: BoxModel, frequency: float, x, *, n_track: int = 4001) -> np.ndarray:
    """The two forward roots of Eq. (9), followed continuously along x, rad/m.

    Column 0 is wave 1, the slow wave (the root with the smaller ``|k|`` at the base);
    column 1 is wave 2 (``k ~ -i / sqrt(b)`` at the base, an evanescent fluid mode).
    The roots ``K = k^2`` are tracked from the base on a fine grid of ``n_track`` points
    over ``[0, L]`` merged with ``x``, by pairing each point's roots with the previous
    point's so that the total change is least; then ``k = sqrt(K)`` with ``Im k <= 0``.

    Parameters
    ----------
    model : BoxModel
    frequency : float
        Hz.
    x : array_like
        Positions from the stapes, m, within ``[0, model.length]``.
    n_track : int
        Points of the tracking grid (a finer grid only matters near near-crossings).

    Returns
    -------
    ndarray of complex, shape ``(len(x), 2)``

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> m = BoxModel()
    >>> k = wavenumbers_3d(m, 1000.0, [0.0, 20e-3], n_track=401)
    >>> k.shape, bool(abs(k[0, 1] * m.b**0.5 + 1j) < 0.02)   # wave 2 ~ -i / sqrt(b)
    ((2, 2), True)
    """
    x = check_positions(x, _model(model).length)
    n_track = check_integer("n_track", n_track, 2)
    check_frequency(frequency)
    if model.b == 0:
        raise ValueError("b must be > 0 for the 3D dispersion (with b = 0 use wavenumber_1d)")
    grid = np.union1d(np.linspace(0.0, model.length, n_track), x)
    roots = quartic_roots(model, frequency, grid)
    # at the base the slow wave is the small root
    if abs(roots[0, 0]) > abs(roots[0, 1]):
        roots[0] = roots[0, ::-1]
    tracked = _track(roots)
    idx = np.searchsorted(grid, x)
    if _is_active(model):
        return _continuous(tracked)[idx]
    return _forward(tracked[idx])


def eq9_residual(model: BoxModel, frequency: float, x, k) -> np.ndarray:
    """Relative residual of Eq. (9) for wavenumbers ``k`` (shape ``(len(x), ...)``).

    The residual is divided by the sum of the magnitudes of the three terms. ``k`` must be
    finite, with ``len(x)`` rows.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> m, x = BoxModel(), [5e-3, 15e-3]
    >>> bool(eq9_residual(m, 1e3, x, wavenumbers_3d(m, 1e3, x, n_track=401)).max() < 1e-10)
    True
    """
    x = check_positions(x, _model(model).length)
    omega = 2 * math.pi * check_frequency(frequency)
    k = check_array("k", k, dtype=complex)
    if k.ndim == 0 or k.shape[0] != len(x):
        raise ValueError(f"k must have len(x) = {len(x)} rows (one per position), "
                         f"got shape {k.shape}")
    z = model.bm_impedance(frequency, x)
    h = model.effective_height
    k2 = k ** 2
    z = z.reshape(z.shape + (1,) * (k2.ndim - 1))
    t4 = model.b * h * z * k2**2
    c = model.chambers
    t2 = (h * z + c * 1j * model.a * omega * model.rho) * k2
    t0 = c * 1j * omega * model.rho
    return np.abs(t4 + t2 + t0) / (np.abs(t4) + np.abs(t2) + abs(t0))
