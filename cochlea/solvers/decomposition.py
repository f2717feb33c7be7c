"""Sec. IV: the full FE response decomposed into wave components (Eqs. 33-38).

For each segment ``n`` the FE face pressures give the state on its right face,
``[p_R; -q_R]`` with ``q = D~(n) p`` (Eq. 25). Its wave amplitudes are
``a_R(n) = Q^-1(n) [p_R; -q_R]`` (Eq. 36), by the closed-form left eigenvectors of
:class:`cochlea.solvers.wfe.Waves`. Wave ``m`` alone puts ``a_R phi_m`` on the right face and
``a_R phi_m / lambda_m`` on the left (Eq. 35); its BM displacement follows from Eq. (24)
and its modal BM velocity from Eq. (38). The contributions of all ``2 n_face`` waves add up
to the FE modal BM velocity (the eigenvectors are complete).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..base.blas import limit_threads
from ..base.validation import (
    _check_shapes,
    _freeze,
    _seal,
    check_index,
    check_instance,
    check_integer,
    check_real,
)
from .fe import FEResult
from .wfe import Waves, analyse

__all__ = ["Decomposition", "decompose", "WKBNormalisation", "wkb_normalise", "decompose_wkb",
           "FLOOR_RATIO", "ROUND_OFF_FLOOR", "iteration_jacobian"]


@dataclass(frozen=True)
class Decomposition:
    """Wave components of an FE response, columns in the order of ``Waves`` (tracked).

    Attributes
    ----------
    x : ndarray (nx,)
        Segment centres, m.
    forward, backward : ndarray (nx, n_face)
        Each wave's contribution to the modal BM velocity (Eq. 38), m/s.
    a_forward, a_backward : ndarray (nx, n_face)
        Wave amplitudes on each segment's right face (Eq. 36), for the unit-norm ``phi``.
    total : ndarray (nx,)
        The FE modal BM velocity being decomposed, m/s.

    The arrays are read-only (``ValueError`` on writing); writable arrays given by a caller
    are copied first. Their shapes must agree.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, decomposition, fe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> dec = decomposition.decompose(fe.solve(BoxModel(bm_mass=0.2), 1000.0, mesh))
    >>> dec.forward.shape, bool(dec.residual() < 1e-10), dec.total.flags.writeable
    ((256, 6), True, False)
    """

    x: np.ndarray
    forward: np.ndarray
    backward: np.ndarray
    a_forward: np.ndarray
    a_backward: np.ndarray
    total: np.ndarray

    def __post_init__(self) -> None:
        _freeze(self, ("x", "forward", "backward", "a_forward", "a_backward", "total"))
        n = self.x.shape[0] if self.x.ndim == 1 else None
        m = self.forward.shape[-1] if self.forward.ndim == 2 else None
        _check_shapes(self, (("x", (n,)), ("total", (n,)), ("forward", (n, m)),
                             ("backward", (n, m)), ("a_forward", (n, m)), ("a_backward", (n, m))),
                      " (x is (nx,), forward (nx, n_waves))")

    def backward_level(self, window: tuple[float, float], column: int = 0) -> float:
        """Median level of a forward wave above its backward partner over ``window`` (m), dB.

        ``window``: ``(low, high)`` positions, ``low < high``, holding at least one segment
        centre; ``column``: the wave, ``0 <= column < n_waves``.
        """
        window = _window(window)
        column = check_index("column", column, self.forward.shape[1])
        sel = (self.x > window[0]) & (self.x < window[1])
        if not sel.any():
            raise ValueError(f"window must hold at least one segment centre, got {window}")
        ratio = np.abs(self.forward[sel, column]) / np.abs(self.backward[sel, column])
        return float(np.median(20 * np.log10(ratio)))

    def residual(self) -> float:
        """``max |sum of all contributions - total| / max |total|`` (completeness)."""
        s = self.forward.sum(axis=1) + self.backward.sum(axis=1)
        return float(np.abs(s - self.total).max() / np.abs(self.total).max())


def _window(window) -> tuple[float, float]:
    if not isinstance(window, tuple | list) or len(window) != 2:
        raise TypeError(f"window must be a pair (low, high) of positions in m, got {window!r}")
    low, high = (check_real(f"window[{i}]", v) for i, v in enumerate(window))
    if not low < high:
        raise ValueError(f"window must have low < high, got {window!r}")
    return low, high


def _check_same(res: FEResult, waves: Waves) -> None:
    a, b = res.segments, waves.segments
    if a.mesh != b.mesh or a.model != b.model or a.frequency != b.frequency:
        raise ValueError("res and waves must come from the same model, frequency and mesh; "
                         f"got {a.model}, {a.frequency} Hz, {a.mesh} and "
                         f"{b.model}, {b.frequency} Hz, {b.mesh}")


def _waves_of(res: FEResult, waves: Waves | None) -> Waves:
    if not isinstance(res, FEResult):
        raise TypeError(f"res must be the FEResult of cochlea.fe.solve, got "
                        f"{type(res).__name__}")
    if waves is None:
        return analyse(res.segments)
    if not isinstance(waves, Waves):
        raise TypeError(f"waves must be the Waves of cochlea.wfe.analyse (or None), got "
                        f"{type(waves).__name__}")
    _check_same(res, waves)
    return waves


@limit_threads
def decompose(res: FEResult, waves: Waves | None = None) -> Decomposition:
    """Split the FE modal BM velocity into forward and backward wave contributions.

    Parameters
    ----------
    res : FEResult
        From :func:`cochlea.solvers.fe.solve`.
    waves : Waves, optional
        From :func:`cochlea.solvers.wfe.analyse` for the same segments; computed from
        ``res.segments`` when not given.

    Returns
    -------
    Decomposition

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, decomposition, fe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> dec = decomposition.decompose(fe.solve(BoxModel(bm_mass=0.2), 1000.0, mesh))
    >>> bool(dec.residual() < 1e-10)               # the waves are complete
    True
    >>> decomposition.decompose(None)
    Traceback (most recent call last):
    ...
    TypeError: res must be the FEResult of cochlea.fe.solve, got NoneType
    """
    waves = _waves_of(res, waves)
    _, q_r = res.face_flux()
    a_f, a_b = waves.amplitudes(res.pressure[1:], -q_r)
    # unit contributions: bm_velocity has phi on the left face, lambda^{+-1} phi on the right
    v_f = waves.bm_velocity("forward") * a_f / waves.lam
    v_b = waves.bm_velocity("backward") * a_b * waves.lam
    return Decomposition(x=res.x, forward=_seal(v_f), backward=_seal(v_b),
                         a_forward=_seal(a_f), a_backward=_seal(a_b), total=res.v_bm)


@dataclass(frozen=True)
class WKBNormalisation:
    """The WKB-normalised transfer matrices' eigen-solution, per wave and segment.

    Attributes
    ----------
    k : ndarray (nx, n_face)
        Wavenumbers ``i log(lambda_cd) / Delta``, rad/m (forward).
    lam : ndarray (nx, n_face)
        Forward eigenvalues of each wave's own normalised transfer matrix.
    ratio : ndarray (nx, n_face)
        ``r = sqrt(k_R / k_L)``: the WKB scaling's change across each segment.
    history : ndarray (n_iter, n_face)
        ``max_n |k_new - k| / |k|`` of each wave after each iteration.
    converged : ndarray (n_face,) of bool
        Whether each wave's iteration converged; a wave that did not keeps the one-step
        values (scaling from the plain WFE wavenumbers).

    The arrays are read-only (``ValueError`` on writing); writable arrays given by a caller
    are copied first.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, decomposition, wfe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> norm = decomposition.wkb_normalise(wfe.analyse(BoxModel(bm_mass=0.2), 1000.0, mesh))
    >>> norm.k.shape, bool(norm.converged.any()), norm.k.flags.writeable
    ((256, 6), False, False)
    """

    def __post_init__(self) -> None:
        _freeze(self, ("k", "lam", "ratio", "history", "converged"))
        shape = self.k.shape
        if self.k.ndim != 2 or self.lam.shape != shape or self.ratio.shape != shape:
            raise ValueError(f"k, lam and ratio must have one shape (nx, n_waves), got "
                             f"{self.k.shape}, {self.lam.shape}, {self.ratio.shape}")
        if self.history.ndim != 2 or self.history.shape[1] != shape[1] \
                or self.converged.shape != shape[1:]:
            raise ValueError(f"history must be (n_iter, {shape[1]}) and converged "
                             f"({shape[1]},), got {self.history.shape}, "
                             f"{self.converged.shape}")

    k: np.ndarray
    lam: np.ndarray
    ratio: np.ndarray
    history: np.ndarray
    converged: np.ndarray

    @property
    def beta_forward(self) -> np.ndarray:
        """Right/left face pressure ratio of each forward wave, ``lambda / r``."""
        return self.lam / self.ratio

    @property
    def beta_backward(self) -> np.ndarray:
        """Right/left face pressure ratio of each backward wave, ``1 / (lambda r)``."""
        return 1 / (self.lam * self.ratio)


def _face_values(k: np.ndarray) -> np.ndarray:
    """Wavenumbers on the ``nx + 1`` faces from segment centres (geometric mean inside)."""
    inner = k[:-1] * np.sqrt(k[1:] / k[:-1])
    first = k[0] ** 2 / inner[0]
    last = k[-1] ** 2 / inner[-1]
    return np.vstack([first[None], inner, last[None]])


def _normalised_step(waves: Waves, mu: np.ndarray, k: np.ndarray):
    """One evaluation: ``r`` from ``k``, then the normalised eigenvalues and wavenumbers."""
    kf = _face_values(k)
    r = np.sqrt(kf[1:] / kf[:-1])
    nu = mu * (r + 1 / r) / 2
    s = np.sqrt(nu * nu / 4 - 1 + 0j)
    z1, z2 = nu / 2 - s, nu / 2 + s
    lam = np.where(np.abs(z1 - waves.lam) <= np.abs(z2 - waves.lam), z1, z2)
    return r, lam, 1j * np.log(lam) / waves.delta


#: A change below this many times ``tol`` that has stopped falling is round-off, and
#: :func:`wkb_normalise` counts the wave as converged there.
ROUND_OFF_FLOOR = 100.0
#: A change at least this fraction of the previous one no longer falls, for
#: :func:`wkb_normalise` (an iteration that contracts by 2 a step still converges).
FLOOR_RATIO = 0.9


@limit_threads
def wkb_normalise(waves: Waves, *, iterate: bool = False, tol: float = 1e-12,
                  max_iter: int = 60) -> WKBNormalisation:
    """Solve the WKB-normalised transfer matrices of every wave (Sec. IV, after Eq. 39).

    Writing each wave's state as ``p = (k Delta)^(-1/2) c`` and ``q = (k Delta)^(1/2) d``
    turns ``T(n)`` into ``T_cd = S_R^-1 T S_L`` with ``S = diag((k Delta)^(-1/2),
    (k Delta)^(1/2))`` on the left and right faces. Because the segments are
    mirror-symmetric, its eigenvectors keep the pressure shapes ``phi`` of ``T`` and its
    eigenvalues solve ``lambda_cd + 1/lambda_cd = mu (r + 1/r) / 2`` with ``mu = lambda +
    1/lambda`` and ``r = sqrt(k_R / k_L)``: an exact, closed form.

    By default (``iterate=False``) the scaling uses the plain WFE wavenumbers, the local
    dispersion relation's, as the classical WKB amplitude law does. With ``iterate=True``
    the wavenumbers that set ``r`` are replaced by the normalised ones until the largest
    relative change of a wave is below ``tol`` (the paper's iterative procedure), or until
    it has reached its round-off floor: a change below ``ROUND_OFF_FLOOR * tol`` that no
    longer falls (it is at least :data:`FLOOR_RATIO` of the previous one; a contracting
    iteration falls steadily, by the factor it contracts with, until round-off stops it,
    so one that contracts more slowly than that near its floor would be taken as at it). A
    wave whose iteration does neither in ``max_iter`` steps, or grows (a change above 1), is
    flagged in ``converged`` and keeps its one-step values. Hitting ``max_iter`` with a wave still
    changing warns (``RuntimeWarning``, naming the waves).

    Parameters
    ----------
    waves : Waves
        From :func:`cochlea.solvers.wfe.analyse`.
    iterate : bool
    tol : float
        ``> 0``, relative.
    max_iter : int
        ``>= 1``: the iteration's cap.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, decomposition, wfe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> waves = wfe.analyse(BoxModel(bm_mass=0.2), 1000.0, mesh)
    >>> norm = decomposition.wkb_normalise(waves, iterate=True)
    >>> norm.history.shape[0] <= 61, norm.converged.shape
    (True, (6,))
    """
    check_instance("waves", waves, Waves, "the Waves of cochlea.wfe.analyse")
    if not isinstance(iterate, bool | np.bool_):
        raise TypeError(f"iterate must be True or False, got {type(iterate).__name__} "
                        f"{iterate!r}")
    tol = check_real("tol", tol, 0.0, open_low=True)
    max_iter = check_integer("max_iter", max_iter, 1)
    mu = waves.lam + 1 / waves.lam
    r0, lam0, k0 = _normalised_step(waves, mu, waves.k)
    m = waves.k.shape[1]
    history = [np.max(np.abs(k0 - waves.k) / np.abs(waves.k), axis=0)]
    converged = np.zeros(m, dtype=bool)
    active = np.ones(m, dtype=bool) if iterate else np.zeros(m, dtype=bool)
    r, lam, k = r0.copy(), lam0.copy(), k0.copy()
    previous = np.full(m, np.inf)
    for _ in range(max_iter if iterate else 0):
        r_new, lam_new, k_new = _normalised_step(waves, mu, k)
        change = np.max(np.abs(k_new - k) / np.abs(k), axis=0)
        floor = (change < ROUND_OFF_FLOOR * tol) & (change >= FLOOR_RATIO * previous)
        previous = change
        history.append(np.where(active, change, np.nan))
        grow = active & ~(change <= 1.0)
        active &= ~grow
        upd = active[None, :]
        r, lam, k = (np.where(upd, r_new, r), np.where(upd, lam_new, lam),
                     np.where(upd, k_new, k))
        done = active & ((change < tol) | floor)
        converged |= done
        active &= ~done
        if not active.any():
            break
    else:
        if iterate and active.any():
            warnings.warn(f"wkb_normalise: waves {np.flatnonzero(active).tolist()} did not "
                          f"converge to tol={tol} in max_iter={max_iter} iterations; they keep "
                          "their one-step values (converged=False)", RuntimeWarning,
                          stacklevel=2)
    keep = ~converged[None, :] if iterate else np.zeros((1, m), dtype=bool)
    return WKBNormalisation(
        k=_seal(np.where(keep, k0, k)), lam=_seal(np.where(keep, lam0, lam)),
        ratio=_seal(np.where(keep, r0, r)), history=_seal(np.array(history)),
        converged=_seal(converged if iterate else np.zeros(m, bool)))


def iteration_jacobian(waves: Waves, *, column: int = 0, step: float = 1e-7) -> np.ndarray:
    """The linearised step of :func:`~cochlea.solvers.decomposition.wkb_normalise`'s iteration for
    one wave, ``(nx, nx)``.

    ``J[n, j]`` is the relative change of the normalised wavenumber of segment ``n`` per
    relative change of the iterate's wavenumber in segment ``j``, at the plain WFE
    wavenumbers (where the iteration starts): a relative error ``eta`` of the iterate comes
    back as ``J eta``. The step depends on a segment's wavenumber only through the face
    values next to it, so ``J`` is tridiagonal; it is formed by finite differences of the
    step itself (three evaluations, ``step`` relative). Its spectral radius is the growth
    (above 1) or contraction per iteration that :func:`cochlea.solvers.wkb.iteration_gains`
    derives.

    Examples
    --------
    >>> import numpy as np
    >>> from cochlea import BoxModel, Mesh, decomposition, wfe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> waves = wfe.analyse(BoxModel(bm_mass=0.2), 1000.0, mesh)
    >>> J = decomposition.iteration_jacobian(waves)
    >>> J.shape, bool(np.all(np.triu(J, 2) == 0) and np.all(np.tril(J, -2) == 0))
    ((256, 256), True)
    """
    check_instance("waves", waves, Waves, "the Waves of cochlea.wfe.analyse")
    nx, m = waves.k.shape
    column = check_integer("column", column, 0, m - 1)
    step = check_real("step", step, 0.0, 1e-3, open_low=True)
    mu = waves.lam + 1 / waves.lam
    base = _normalised_step(waves, mu, waves.k)[2][:, column]
    n = np.arange(nx)
    jac = np.zeros((nx, nx), dtype=complex)
    for colour in range(3):
        bump = np.where(n % 3 == colour, step, 0.0)
        moved = _normalised_step(waves, mu, waves.k * (1 + bump)[:, None])[2][:, column]
        d = (moved - base) / (base * step)
        for off in (-1, 0, 1):
            j = n + off
            ok = (j >= 0) & (j < nx) & (j % 3 == colour)
            jac[n[ok], j[ok]] = d[ok]
    return jac


@limit_threads
def decompose_wkb(res: FEResult, waves: Waves | None = None,
                  norm: WKBNormalisation | None = None):
    """The decomposition with each wave's WKB-normalised eigenvectors (Sec. IV, Eq. 39).

    Wave ``m``'s amplitude is read with the left eigenvectors of its own normalised
    transfer matrix (:func:`wkb_normalise`); its pressure is ``a phi / lambda_cd`` on the
    left face and ``a phi / r`` on the right. Returns ``(Decomposition, WKBNormalisation)``.
    The contributions no longer add up exactly to the FE response (each wave is read in
    its own basis).

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, decomposition, fe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> dec, norm = decomposition.decompose_wkb(fe.solve(BoxModel(bm_mass=0.2), 1000.0, mesh))
    >>> dec.forward.shape == norm.k.shape
    True
    """
    waves = _waves_of(res, waves)
    if norm is not None:
        check_instance("norm", norm, WKBNormalisation,
                       "the WKBNormalisation of wkb_normalise(waves), or None")
    norm = wkb_normalise(waves) if norm is None else norm
    if norm.k.shape != waves.k.shape:
        raise ValueError("norm must come from wkb_normalise(waves) of the same waves")
    _, q_r = res.face_flux()
    u_p, u_q = res.pressure[1:], -q_r
    phi, lam = waves.phi, waves.lam
    c_phi = (waves.q_forward - waves.q_backward) / (lam - 1 / lam)[:, None, :]
    d_phi = waves.q_forward - lam[:, None, :] * c_phi
    phi_c_phi = np.sum(phi * c_phi, axis=1)
    bf, bb, r = norm.beta_forward, norm.beta_backward, norm.ratio
    pq = np.einsum("nkj,nk->nj", phi, u_q)
    dq = np.einsum("nkj,nk->nj", d_phi, u_p)
    cq = np.einsum("nkj,nk->nj", c_phi, u_p)
    # a+ = (phi^T u_q / r - r q-^T u_p) / ((b+ - b-) phi^T C phi), q-+ = (D_LL + b-+ C) phi
    a_f = (pq / r - r * (dq + bb * cq)) / ((bf - bb) * phi_c_phi)
    a_b = (pq / r - r * (dq + bf * cq)) / ((bb - bf) * phi_c_phi)
    seg = waves.segments

    def unit_velocity(beta):
        return seg.modal_velocity(seg.bm_displacement(phi, phi * beta[:, None, :]))

    v_f = unit_velocity(bf) * a_f / norm.lam
    v_b = unit_velocity(bb) * a_b * norm.lam
    dec = Decomposition(x=res.x, forward=_seal(v_f), backward=_seal(v_b),
                        a_forward=_seal(a_f), a_backward=_seal(a_b), total=res.v_bm)
    return dec, norm
