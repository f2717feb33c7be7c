"""The damping threshold of Sec. III b, two ways, and the searches that find it.

The paper states that wave 1 had a less negative imaginary part than wave 2 at apical
locations if the effective damping ratio were greater than about 0.14. Here:

* :func:`apical_gap` -- ``Im k_1 - Im k_2`` at the apex, rad/m, for the tracked WFE waves or
  the continuously followed roots of Eq. (9);
* :func:`damping_threshold` -- the damping ratio at which that gap changes sign, by
  :func:`bisect` (a :class:`Bisection`);
* :func:`exceptional_point` -- the place and damping ratio at which the slow wave and wave
  2 merge, a double eigenvalue of one segment's transfer matrix (an
  :class:`ExceptionalPoint`), found directly: an independent route to the threshold.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..base.blas import limit_threads
from ..base.validation import check_frequency, check_instance, check_integer, check_real
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from ..solvers import dispersion, fe, wfe

__all__ = ["Bisection", "bisect", "apical_gap", "damping_threshold", "ExceptionalPoint",
           "exceptional_point"]


@dataclass(frozen=True)
class Bisection:
    """Result of a bisection: the bracket ``[low, high]`` and its evaluations.

    Examples
    --------
    >>> b = Bisection(0.25, 0.5, ((0.0, -1.0), (1.0, 1.0)))
    >>> b.value
    0.375
    """

    low: float
    high: float
    steps: tuple[tuple[float, float], ...]

    @property
    def value(self) -> float:
        """Midpoint of the final bracket."""
        return 0.5 * (self.low + self.high)


def bisect(g: Callable[[float], float], low: float, high: float, *, tol: float,
           max_iter: int = 60) -> Bisection:
    """Bisect for the sign change of ``g`` on ``[low, high]`` (``g`` may jump there).

    Parameters
    ----------
    g : callable
        ``g(x) -> float``; its sign must differ at ``low`` and ``high``.
    low, high : float
        The bracket, ``low < high``, finite.
    tol : float
        Width of the final bracket, ``> 0``; no default, as it depends on the scale of ``x``.
    max_iter : int
        At most this many halvings; ``RuntimeError`` if the bracket is still wider than
        ``tol`` then.

    Examples
    --------
    >>> round(bisect(lambda x: x - 0.3, 0.0, 1.0, tol=1e-6).value, 6)
    0.3
    >>> bisect(lambda x: x - 0.3, 0.0, 1.0, tol=1e-6, max_iter=3)
    Traceback (most recent call last):
    ...
    RuntimeError: bisect: the bracket [0.25, 0.375] is still wider than tol=1e-06 after ...
    """
    if not callable(g):
        raise TypeError(f"g must be a callable g(x) -> float, got {type(g).__name__} {g!r}")
    max_iter = check_integer("max_iter", max_iter, 1)
    for name, v in (("low", low), ("high", high), ("tol", tol)):
        if isinstance(v, bool) or not isinstance(v, int | float | np.floating | np.integer) \
                or not np.isfinite(v):
            raise ValueError(f"{name} must be a finite real number, got {v!r}")
    if not low < high:
        raise ValueError(f"the bracket must have low < high, got low={low!r}, high={high!r}")
    if not tol > 0:
        raise ValueError(f"tol must be > 0, got {tol!r}")
    g_low, g_high = g(low), g(high)
    if not (np.isfinite(g_low) and np.isfinite(g_high)):
        raise ValueError(f"g is not finite at the bracket's ends: g({low}) = {g_low}, "
                         f"g({high}) = {g_high}")
    if np.sign(g_low) == np.sign(g_high):
        raise ValueError(f"no sign change on [{low}, {high}]: g = {g_low:.3g}, {g_high:.3g}")
    steps = [(low, g_low), (high, g_high)]
    for _ in range(max_iter):
        if high - low <= tol:
            return Bisection(low, high, tuple(steps))
        mid = 0.5 * (low + high)
        g_mid = g(mid)
        steps.append((mid, g_mid))
        if np.sign(g_mid) == np.sign(g_low):
            low, g_low = mid, g_mid
        else:
            high = mid
    if high - low <= tol:
        return Bisection(low, high, tuple(steps))
    raise RuntimeError(f"bisect: the bracket [{low}, {high}] is still wider than tol={tol} "
                       f"after max_iter={max_iter} halvings")


def apical_gap(model: BoxModel, frequency: float, mesh: Mesh | None = None, *,
               method: str = "wfe", analyse: Callable | None = None) -> float:
    """``Im k_1 - Im k_2`` at the apex (last segment / ``x = L``), rad/m.

    Positive when the tracked slow wave (wave 1) is less attenuated apically than wave 2,
    as in the paper's analytic Fig. 2; negative as in its WFE Fig. 5. ``method``:
    ``"wfe"`` (``mesh`` is used) or ``"analytic"`` (``mesh`` is ignored). ``analyse``: for
    ``"wfe"``, a function ``analyse(model) -> Waves`` that stands for
    ``wfe.analyse(model, frequency, mesh)`` (a :class:`~cochlea.paper.study.Study` passes
    its cached waves).

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> gap = apical_gap(BoxModel(stiffness_mass=0.3), 1000.0, method="analytic")
    >>> round(gap * 1e-3, 2)                         # 1/mm: wave 1 decays faster here
    -31.95
    """
    if method not in ("wfe", "analytic"):
        raise ValueError(f"method must be 'wfe' or 'analytic', got {method!r}")
    check_instance("model", model, BoxModel)
    check_frequency(frequency)
    if method == "wfe":
        k = (wfe.analyse(model, frequency, mesh) if analyse is None else analyse(model)).k[-1]
    elif method == "analytic":
        k = dispersion.wavenumbers_3d(model, frequency, [model.length])[0]
    else:
        raise ValueError(f"method must be 'wfe' or 'analytic', got {method!r}")
    return float(k[0].imag - k[1].imag)


@limit_threads
def damping_threshold(model: BoxModel, frequency: float = 1000.0, mesh: Mesh | None = None, *,
                      method: str = "wfe", bracket=(0.05, 0.3), tol: float = 2e-3,
                      analyse: Callable | None = None) -> Bisection:
    """The damping ratio at which wave 1's apical ``Im k`` crosses wave 2's, by bisection.

    Parameters
    ----------
    model : BoxModel
        ``damping_ratio`` is varied; everything else is kept.
    frequency : float
        Hz.
    mesh : Mesh, optional
        For ``method="wfe"``.
    method : {"wfe", "analytic"}
        Tracked WFE waves, or the continuously followed roots of Eq. (9).
    bracket : (float, float)
        Damping ratios between which the sign of :func:`apical_gap` changes.
    tol : float
        Width of the final bracket, ``> 0``.
    analyse : callable, optional
        For ``method="wfe"``: ``analyse(model) -> Waves`` in place of
        ``wfe.analyse(model, frequency, mesh)`` (as :func:`apical_gap`'s).

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> b = damping_threshold(BoxModel(stiffness_mass=0.3), method="analytic",
    ...                       bracket=(0.05, 0.5), tol=0.01)
    >>> round(b.value, 2)
    0.12
    """
    check_instance("model", model, BoxModel)
    check_frequency(frequency)
    if method not in ("wfe", "analytic"):
        raise ValueError(f"method must be 'wfe' or 'analytic', got {method!r}")
    if not isinstance(bracket, tuple | list) or len(bracket) != 2:
        raise TypeError(f"bracket must be a pair (low, high) of damping ratios, got "
                        f"{bracket!r}")
    low, high = (check_real(f"bracket[{i}]", v, 0.0) for i, v in enumerate(bracket))
    if not low < high:
        raise ValueError(f"bracket must have low < high, got {tuple(bracket)!r}")
    check_real("tol", tol, 0.0, open_low=True)
    def g(zeta: float) -> float:
        return apical_gap(model.replace(damping_ratio=zeta), frequency, mesh, method=method,
                          analyse=analyse)

    return bisect(g, bracket[0], bracket[1], tol=tol)


@dataclass(frozen=True)
class ExceptionalPoint:
    """Where two forward waves of a segment merge: a double eigenvalue of ``T``.

    Attributes
    ----------
    x : float
        Segment centre, m.
    damping_ratio : float
    k : complex
        The double wavenumber, rad/m.
    residual : float
        ``|k_a - k_b| / |k|`` at the solution.
    """

    x: float
    damping_ratio: float
    k: complex
    residual: float

    def guess(self) -> tuple[float, float, complex, complex]:
        """A start for :func:`exceptional_point` on another mesh: ``(x, zeta, k_a, k_b)``,
        the double wavenumber split by ``1e-3`` either way (the pair must differ).

        Examples
        --------
        >>> x, zeta, k_a, k_b = ExceptionalPoint(0.02, 0.17, 1e3 - 2e3j, 0.0).guess()
        >>> x, zeta, round(abs(k_a - k_b) / abs(1e3 - 2e3j), 12)
        (0.02, 0.17, 0.002)
        """
        return self.x, self.damping_ratio, self.k * (1 + 1e-3), self.k * (1 - 1e-3)


#: Least attenuated waves a segment of a fine face (more than ``fe.MODES_FROM`` nodes) gives
#: the exceptional point's search, by Arnoldi in duct modes (``wfe.analyse(n_waves=...)``):
#: the merging pair are the two least attenuated there (on the paper's grid the six equal the
#: dense solution's first six to round-off, a test).
SEGMENT_WAVES = 6


def _segment_waves(model: BoxModel, frequency: float, mesh: Mesh, x: float,
                   like=None) -> np.ndarray:
    """Forward wavenumbers of one segment of ``mesh`` centred at ``x``, rad/m: all of them,
    or on a face of more than ``fe.MODES_FROM`` nodes the :data:`SEGMENT_WAVES` least
    attenuated. ``like``: a segment of the same mesh and frequency whose fluid part is
    reused (:func:`cochlea.discretisation.segments.with_plate`)."""
    from ..discretisation.segments import segment_stiffness, with_plate

    seg = (segment_stiffness(model, frequency, mesh, centres=[x]) if like is None
           else with_plate(model, like, centres=[x]))
    n_waves = SEGMENT_WAVES if mesh.n_face > fe.MODES_FROM else None
    return wfe.analyse(seg, track=False, n_waves=n_waves).k[0]


@limit_threads
def exceptional_point(model: BoxModel, frequency: float, mesh: Mesh | None = None, *,
                      guess: tuple[float, float, complex, complex] | None = None,
                      ) -> ExceptionalPoint:
    """The place and damping at which the slow wave and wave 2 merge (one segment).

    The tracked WFE's damping threshold (:func:`damping_threshold`) is where the tracked
    slow wave stops ending on the strongly attenuated branch: as the damping crosses it,
    the two waves' paths along x swap partners, through a point ``(x*, zeta*)`` at which the
    two are one, a double eigenvalue of the segment's transfer matrix. That point is found
    here directly, on a single segment at a continuous position ``x``: the squared
    difference of the two wavenumbers, an analytic function of ``(x, zeta)``, is driven to
    zero (``scipy.optimize.least_squares``, its Jacobian by Broyden's secant updates after
    differences at the start, and from fresh differences again where the updates stall
    it), following the pair from the guess. It is an
    independent route to the threshold (no tracking along 512 segments), and cheap enough
    for refined cross-sections.

    Parameters
    ----------
    model : BoxModel
        Its ``damping_ratio`` is the starting damping when no ``guess`` is given.
    frequency : float
        Hz.
    mesh : Mesh, optional
        The segment's cross-section and length (``L / nx``).
    guess : tuple, optional
        Start ``(x, zeta, k_a, k_b)``: position (m), damping ratio, and the two wavenumbers
        (rad/m) to follow.
        Default: from the tracked WFE waves of ``model``, where waves 1 and 2 come closest.
    """
    from scipy.optimize import least_squares

    from ..discretisation.segments import segment_stiffness

    mesh = Mesh() if mesh is None else mesh
    if guess is None:
        w = wfe.analyse(model, frequency, mesh)
        n = int(np.argmin(np.abs(w.k[:, 0] - w.k[:, 1])))
        guess = (float(w.x[n]), float(model.damping_ratio), complex(w.k[n, 0]),
                 complex(w.k[n, 1]))
    try:
        x0, z0, ka, kb = (float(guess[0]), float(guess[1]), complex(guess[2]),
                          complex(guess[3]))
    except (TypeError, ValueError, IndexError):
        raise ValueError(f"guess must be (x m, damping ratio, k_a, k_b rad/m), got {guess!r}") \
            from None
    if not (0 <= x0 <= model.length and z0 > 0 and ka != kb):
        raise ValueError(f"guess must have 0 <= x <= L, zeta > 0 and k_a != k_b, got {guess!r}")
    scale = abs(ka) + abs(kb)
    state = {"pair": (ka, kb)}
    pairs: dict[tuple[float, float], tuple[complex, complex]] = {}
    # the fluid part of the segment, the same at every place and damping (built once)
    like = segment_stiffness(model, frequency, mesh, centres=[x0])

    def pair_at(p):
        key = (float(p[0]), float(p[1]))
        if key not in pairs:            # each point's segment solved once
            k = _segment_waves(model.replace(damping_ratio=key[1]), frequency, mesh,
                               key[0] * model.length, like)
            i = int(np.argmin(np.abs(k - state["pair"][0])))
            d = np.abs(k - state["pair"][1])
            d[i] = np.inf
            pairs[key] = k[i], k[int(np.argmin(d))]
        return pairs[key]

    def residual(p):
        a, b = pair_at(p)
        state["pair"] = (a, b)
        d = (a - b) ** 2 / scale**2
        return np.array([d.real, d.imag])

    start = [x0 / model.length, z0]
    for _ in range(1 + _RESTARTS):
        sol = least_squares(residual, start, jac=_Secant(residual, 2.0),
                            bounds=([0.0, 1e-3], [1.0, 2.0]), xtol=1e-12, ftol=1e-15,
                            gtol=1e-15, max_nfev=200)
        a, b = pair_at(sol.x)
        k = 0.5 * (a + b)
        res = float(abs(a - b) / abs(k))
        if sol.success and res <= 1e-3:
            break
        # the secant Jacobian can stall the trust region short of the root (its steps shrink
        # to xtol where the updates have made it wrong): differences afresh from there
        start = sol.x
    if not sol.success or res > 1e-3:
        raise RuntimeError(f"exceptional_point: no double eigenvalue found from the guess "
                           f"(x={x0!r} m, zeta={z0!r}); closest |k_a - k_b|/|k| = {res:.2e}")
    return ExceptionalPoint(float(sol.x[0] * model.length), float(sol.x[1]), complex(k), res)


#: Fresh starts of the secant iteration from where it stalled, at most (:func:`exceptional_point`).
_RESTARTS = 2


class _Secant:
    """A Jacobian for ``scipy.optimize.least_squares``: forward differences at the first
    point it is asked for, then Broyden's rank-one update from each point to the next
    (``J += (dr - J dx) dx^T / dx^T dx``), a secant method. Near the solution it converges
    superlinearly, as the differences do, without their ``n`` extra evaluations of ``fun``
    at every step (an evaluation of :func:`exceptional_point` is one segment's waves).
    ``upper``: the largest parameter value, which a forward step must not cross (it steps
    backwards there). Asked again at the same point, it returns the same Jacobian."""

    def __init__(self, fun, upper: float):
        self.fun, self.upper, self.last = fun, upper, None

    def __call__(self, p):
        p = np.asarray(p, dtype=float)
        r = self.fun(p)
        if self.last is None:
            jac = np.empty((len(r), len(p)))
            for j in range(len(p)):
                h = np.sqrt(np.finfo(float).eps) * max(1.0, abs(p[j]))
                h = -h if p[j] + h > self.upper else h
                q = p.copy()
                q[j] += h
                jac[:, j] = (self.fun(q) - r) / h
        else:
            q, s, jac = self.last
            dx, dr = p - q, r - s
            if dx @ dx > 0:             # asked again at the same point: no step, no update
                jac = jac + np.outer(dr - jac @ dx, dx) / (dx @ dx)
        self.last = p.copy(), r, jac
        return jac
