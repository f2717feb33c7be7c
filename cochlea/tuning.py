"""What a sweep across frequency means at one place: tuning, phase and group delay.

From the response ``H(f) = v_BM(x, f)`` of a sweep (:func:`cochlea.sweeps.sweep`) at one
place ``x``:

* the **best frequency** (BF), where ``|H|`` is largest (a parabola in ``log f`` through the
  largest sample of ``20 log10 |H|`` and its neighbours), and the **peak gain** there, dB;
* **Q10** = BF / (the bandwidth 10 dB below the peak), the band edges interpolated linearly
  in ``log f`` on the dB curve;
* **QERB** = BF / ERB, with the equivalent rectangular bandwidth
  ``ERB = int |H|^2 df / |H(BF)|^2`` (trapezoidal rule over the sweep);
* the **phase at BF** in cycles, unwrapped along frequency from the lowest one, and the
  **group delay** ``-d phi / d omega`` at BF, s.

The frequency grid must resolve the peak: Q10 and QERB need samples on both sides of the
band (``ValueError`` otherwise), and their error is that of linear interpolation on it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .parameters import check_array, check_real

__all__ = ["Tuning", "tuning", "tuning_at", "best_frequency_map"]


@dataclass(frozen=True)
class Tuning:
    """Tuning of one response ``H(f)``.

    Attributes
    ----------
    best_frequency : float
        Hz.
    peak_gain : float
        ``20 log10 |H(BF)|``, dB.
    q10, qerb : float
        Dimensionless sharpness.
    phase : float
        Phase at BF, cycles (unwrapped from the lowest frequency).
    group_delay : float
        ``-d phi / d omega`` at BF, s.
    """

    best_frequency: float
    peak_gain: float
    q10: float
    qerb: float
    phase: float
    group_delay: float


def _crossing(logf, level, target, start, step):
    """Where ``level`` first falls to ``target`` walking from ``start`` by ``step``."""
    i = start
    while 0 <= i + step < len(level):
        j = i + step
        if level[j] <= target:
            t = (level[i] - target) / (level[i] - level[j])
            return logf[i] + t * (logf[j] - logf[i])
        i = j
    return None


def tuning(frequency, response) -> Tuning:
    """:class:`Tuning` of a complex response ``response`` (any unit) at ``frequency`` (Hz).

    Examples
    --------
    >>> import numpy as np
    >>> f = np.geomspace(100.0, 10e3, 2001)
    >>> r = f / 1e3
    >>> t = tuning(f, 1 / (1 - r**2 + 2j * 0.05 * r))     # a resonance, zeta = 0.05
    >>> round(t.best_frequency), round(t.qerb, 2)     # QERB ~ 1 / (pi zeta)
    (997, 6.41)
    """
    f = check_array("frequency", frequency, ndim=1)
    h = check_array("response", response, dtype=complex, ndim=1)
    if f.shape != h.shape or len(f) < 3:
        raise ValueError(f"frequency and response must be 1D of one shape with at least 3 "
                         f"samples, got {f.shape} and {h.shape}")
    if np.any(f <= 0) or np.any(np.diff(f) <= 0):
        raise ValueError("frequency must be positive and strictly increasing (Hz)")
    if np.any(h == 0):
        raise ValueError("response must be non-zero at every frequency (its level in dB)")
    logf = np.log(f)
    level = 20 * np.log10(np.abs(h))
    i = int(np.argmax(level))
    if i == 0 or i == len(f) - 1:
        raise ValueError(f"the response peaks at the sweep's end ({f[i]} Hz): widen the sweep")
    y0, y1, y2 = level[i - 1:i + 2]
    x0, x1, x2 = logf[i - 1:i + 2]
    # parabola through three (possibly unevenly spaced) points
    den = (x0 - x1) * (x0 - x2) * (x1 - x2)
    a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
    b = (x2**2 * (y0 - y1) + x1**2 * (y2 - y0) + x0**2 * (y1 - y2)) / den
    c = (x1 * x2 * (x1 - x2) * y0 + x2 * x0 * (x2 - x0) * y1 + x0 * x1 * (x0 - x1) * y2) / den
    lbf = -b / (2 * a) if a < 0 else x1
    peak = a * lbf**2 + b * lbf + c if a < 0 else y1
    bf = float(np.exp(lbf))
    lo = _crossing(logf, level, peak - 10, i, -1)
    hi = _crossing(logf, level, peak - 10, i, +1)
    if lo is None or hi is None:
        raise ValueError("the sweep does not reach 10 dB below the peak on both sides: "
                         "widen it for Q10")
    q10 = bf / (np.exp(hi) - np.exp(lo))
    power = np.abs(h) ** 2
    erb = float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(f)) / 10 ** (peak / 10))
    phase = np.unwrap(np.angle(h)) / (2 * np.pi)
    omega = 2 * np.pi * f
    delay = -np.gradient(phase * 2 * np.pi, omega)
    return Tuning(bf, float(peak), float(q10), bf / erb,
                  float(np.interp(lbf, logf, phase)), float(np.interp(lbf, logf, delay)))


def _column(ds, x):
    xs = ds["x"].values
    x = check_real("x", x)
    if not xs[0] <= x <= xs[-1]:
        raise ValueError(f"x must lie within the sweep's positions [{xs[0]}, {xs[-1]}] m, "
                         f"got {x!r}")
    v = ds["v_bm"].values
    if v.ndim != 2:
        raise ValueError(f"the sweep must have dims (frequency, x), got {ds['v_bm'].dims}; "
                         "select one model first (ds.isel(model=i))")
    n = int(np.argmin(np.abs(xs - x)))
    return ds["frequency"].values, v[:, n]


def tuning_at(ds, x: float) -> Tuning:
    """:func:`tuning` of a sweep's response at the element nearest ``x`` (m).

    ``ds``: an ``xarray.Dataset`` from :func:`cochlea.sweeps.sweep` (one model).
    """
    return tuning(*_column(ds, x))


def best_frequency_map(ds, x=None) -> tuple[np.ndarray, np.ndarray]:
    """The best frequency at each place (the tonotopic map): ``(x m, BF Hz)``.

    ``x``: the places, m (default: every element of the sweep). Places whose response peaks
    at an end of the sweep get ``nan``.
    """
    xs = ds["x"].values if x is None else np.atleast_1d(np.asarray(x, dtype=float))
    bf = np.full(len(xs), np.nan)
    for i, xi in enumerate(xs):
        f, h = _column(ds, xi)
        level = np.abs(h)
        k = int(np.argmax(level))
        if 0 < k < len(f) - 1:
            try:
                bf[i] = tuning(f, h).best_frequency
            except ValueError:     # no 10 dB band inside the sweep: BF alone, from its peak
                bf[i] = float(f[k])
    return xs, bf
