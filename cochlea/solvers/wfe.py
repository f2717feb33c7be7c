"""Sec. III b: the wave finite element method (Eqs. 26-32).

Each segment's condensed dynamic stiffness ``D~(n)`` (Eq. 25) is split into its left and
right faces (Eq. 28). The transfer matrix ``T(n)`` (Eq. 30) maps the state ``[p_L; q_L]``
to ``[p_R; -q_R]`` (Eq. 29); its eigenvalues ``lambda = exp(-i k Delta)`` (Eq. 32) give
the waves the segment can carry if repeated.

``T`` itself is never formed: forming it needs ``D~_LR^-1`` and its eigenproblem is
notoriously ill-conditioned (Waki et al. 2009b). A segment of this model is symmetric under
the mirror ``x -> -x`` about its centre, so ``D~_LL = D~_RR`` and ``D~_LR = D~_LR^T`` (checked
to round-off), and the wave condition ``D~_RL phi + (D~_LL + D~_RR) lambda phi +
D~_LR lambda^2 phi = 0`` reduces, with ``mu = lambda + 1/lambda = 2 cos(k Delta)``, to the
half-size generalized eigenproblem (Zhong's symplectic reduction for this symmetric case)

    (D~_LL + D~_RR) phi = -mu D~_LR phi,

``n_face x n_face`` instead of ``2 n_face``: 45 instead of 90 unknowns, one eigenvector per
pair ``lambda, 1/lambda`` (a forward and a backward wave with the same pressure shape and
opposite flux, exactly as Mace et al. 2005 note for a uniform guide). The flux parts are
``q_L = (D~_LL + lambda D~_LR) phi``. Because ``T`` is symplectic, its left eigenvectors
(rows of ``Q^-1``, Eq. 33) follow in closed form from the right ones:

    a+_j = (q-_j^T p - phi_j^T q) / N_j,   a-_j = (phi_j^T q - q+_j^T p) / N_j,
    N_j = (1/lambda_j - lambda_j) phi_j^T D~_LR phi_j,

for the amplitudes of a state ``[p; q]``; no 90 x 90 inverse is formed.

Forward waves (``|lambda| < 1``, ``Im k < 0``; by the sign of the power flow where
``|lambda|`` is 1 to round-off) are followed from segment to segment by the inner products
of one segment's left eigenvectors with the next segment's right eigenvectors (Ni 2012),
made scale-free and solved as an assignment problem
(``scipy.optimize.linear_sum_assignment``), not by a greedy choice. At the base they are
ordered by least-negative ``Im k``.

All the waves (the default) or, on fine cross-sections, only the ``m`` least attenuated
(``analyse(..., n_waves=m)``) are found without a dense eigenproblem of every face: by
continuation from segment to segment and by Arnoldi in the face's rigid-duct modes, with
LAPACK ``zgeev`` (``method="dense"``) as the reference; :mod:`cochlea.solvers.wfe_eigen`
holds these eigen-solutions and the tracking.
"""

from __future__ import annotations

import numbers
import warnings
from dataclasses import dataclass

import numpy as np

from ..base.blas import limit_threads
from ..base.validation import (
    _check_shapes,
    _freeze,
    _seal,
    check_array,
    check_index,
    check_instance,
    check_integer,
    check_real,
)
from ..discretisation.section import cross_section
from ..discretisation.segments import Segments, resolve
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from ..model.partition import partition_of
from .wfe_eigen import _all_by_continuation, _forward_waves, _from_pairs, _least_attenuated, _track

__all__ = ["Waves", "analyse", "segment_blocks", "AliasingWarning", "select_waves",
           "radial_bending_fraction", "transfer_matrix", "verify"]


class AliasingWarning(UserWarning):
    """A resolved wave has ``|Re k| Delta`` near pi: too few elements per wavelength.

    Examples
    --------
    >>> issubclass(AliasingWarning, UserWarning)
    True
    """


def _segments(seg) -> Segments:
    return check_instance("seg", seg, Segments,
                          "the Segments of cochlea.segments.segment_stiffness")


def _waves(waves) -> Waves:
    return check_instance("waves", waves, Waves, "the Waves of cochlea.wfe.analyse")


def _which(which) -> str:
    if which not in ("forward", "backward"):
        raise ValueError(f"which must be 'forward' or 'backward', got {which!r}")
    return which


def segment_blocks(seg: Segments) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(D~_LL + D~_LR, D~_LR, D~_LL)`` of every segment, each ``(nx, n_face, n_face)``.

    The first, whose fluid part is ``(Delta/2)(Kyz - k0^2 Myz)``, is formed from the
    cross-section directly: ``D~_LL`` and ``D~_LR`` are both dominated by ``+-Myz/Delta``,
    which cancel in their sum, and long waves (``|k| Delta << 1``) live in what remains.
    Raises ``ValueError`` if a segment is not mirror-symmetric (``D~_LL != D~_RR`` or
    ``D~_LR`` not symmetric beyond round-off), which the half-size reduction needs.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, segments
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> seg = segments.segment_stiffness(BoxModel(bm_mass=0.2), 1000.0, mesh)
    >>> [b.shape for b in segment_blocks(seg)]
    [(256, 6, 6), (256, 6, 6), (256, 6, 6)]
    """
    _segments(seg)
    nf = seg.mesh.n_face
    nb = len(seg.bm_index) // 2
    node = seg.mesh.bm_face_nodes
    ix = np.ix_(node, node)
    f = seg.fluid.astype(complex)
    ll, rr, lr = f[:nf, :nf], f[nf:, nf:], f[:nf, nf:]
    bm = seg.bm
    scale = np.abs(f).max()
    asym = max(np.abs(ll - rr).max(), np.abs(lr - lr.T).max(),
               np.abs(bm[:, :nb, :nb] - bm[:, nb:, nb:]).max(),
               np.abs(bm[:, :nb, nb:] - np.swapaxes(bm[:, :nb, nb:], 1, 2)).max()) / scale
    if asym > 1e-10:
        raise ValueError(f"segments are not mirror-symmetric (relative asymmetry {asym:.2e})")
    nx = len(seg.x)
    cs = cross_section(seg.model, seg.mesh)
    k0sq = (seg.omega / seg.model.sound_speed) ** 2
    delta = seg.mesh.spacing(seg.model)
    fluid_sum = (delta / 2) * (cs.stiffness - k0sq * cs.mass)
    b = np.broadcast_to(fluid_sum.astype(complex), (nx, nf, nf)).copy()
    b[(slice(None), *ix)] += bm[:, :nb, :nb] + bm[:, :nb, nb:]
    c = np.broadcast_to(lr, (nx, nf, nf)).copy()
    c[(slice(None), *ix)] += bm[:, :nb, nb:]
    ll_all = np.broadcast_to(ll, (nx, nf, nf)).copy()
    ll_all[(slice(None), *ix)] += bm[:, :nb, :nb]
    return b, c, ll_all


@dataclass(frozen=True)
class Waves:
    """The waves of every segment at one frequency, forward waves tracked along x.

    Column ``j`` of every ``(nx, n_face)`` array is one physical wave followed from the base
    to the apex; column 0 is the slow wave (least attenuated at the base), then increasing
    attenuation at the base.

    Attributes
    ----------
    x : ndarray (nx,)
        Segment centres, m.
    k : ndarray (nx, n_face)
        Forward wavenumbers (Eq. 32), rad/m, ``Im k <= 0``.
    lam : ndarray (nx, n_face)
        Forward eigenvalues ``lambda = exp(-i k Delta)`` of ``T(n)``, ``|lambda| <= 1``.
    phi : ndarray (nx, n_face, n_face)
        Pressure part of the right eigenvectors, ``phi[n, :, j]`` (shared by the forward
        and backward wave of pair j), normalised to unit 2-norm, Pa (arbitrary scale).
    q_forward, q_backward : ndarray (nx, n_face, n_face)
        Flux parts ``(D~_LL + lambda^{+-1} D~_LR) phi`` of the state ``[p_L; q_L]``.
    norm : ndarray (nx, n_face)
        ``N_j = (1/lambda - lambda) phi^T D~_LR phi``, the symplectic normalisation.
    segments : Segments
        The segment matrices (shared with the full FE model).

    The arrays are read-only (``ValueError`` on writing); writable arrays given by a caller
    (e.g. through ``dataclasses.replace``) are copied first. Their shapes are checked.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, wfe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> waves = wfe.analyse(BoxModel(bm_mass=0.2), 1000.0, mesh)
    >>> waves.k.shape, waves.n_waves, waves.k.flags.writeable
    ((256, 6), 12, False)
    """

    x: np.ndarray
    k: np.ndarray
    lam: np.ndarray
    phi: np.ndarray
    q_forward: np.ndarray
    q_backward: np.ndarray
    norm: np.ndarray
    segments: Segments

    def __post_init__(self) -> None:
        check_instance("segments", self.segments, Segments,
                       "the Segments of cochlea.segments.segment_stiffness")
        _freeze(self, ("x", "k", "lam", "phi", "q_forward", "q_backward", "norm"))
        nx, nf = self.segments.n, self.segments.mesh.n_face
        m = self.k.shape[-1] if self.k.ndim == 2 else None
        _check_shapes(self, (("x", (nx,)), ("k", (nx, m)), ("lam", (nx, m)), ("norm", (nx, m)),
                             ("phi", (nx, nf, m)), ("q_forward", (nx, nf, m)),
                             ("q_backward", (nx, nf, m))), f" for mesh {self.segments.mesh}")

    @property
    def k_backward(self) -> np.ndarray:
        """The backward wavenumbers ``-k`` (the pair ``1/lambda``), rad/m, ``Im k >= 0``."""
        return -self.k

    @property
    def delta(self) -> float:
        """Segment length, m."""
        return self.segments.mesh.spacing(self.segments.model)

    @property
    def n_waves(self) -> int:
        """Number of eigenvalues of each ``T(n)`` held, ``2 n_face`` (90 on the paper's mesh)
        or twice the ``n_waves`` that :func:`analyse` was asked for."""
        return 2 * self.k.shape[1]

    def amplitudes(self, p: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Forward and backward wave amplitudes of the states ``[p; q]`` (Eqs. 34-36).

        ``p, q``: ``(nx, n_face)``, one state per segment (pressure Pa, flux m²/s² ...
        in the units of ``q = D~ p``). Returns ``(a_forward, a_backward)``, ``(nx, n_face)``.

        Examples
        --------
        >>> from cochlea import BoxModel, Mesh, wfe
        >>> w = wfe.analyse(BoxModel(bm_mass=0.2), 1000.0, Mesh(nx=256, ny_bm=1, ny_rest=1,
        ...                 nz=1))
        >>> a_f, a_b = w.amplitudes(w.phi[:, :, 0], w.q_forward[:, :, 0])   # wave 0 alone
        >>> bool(np.allclose(a_f[:, 0], 1) and np.allclose(a_b, 0, atol=1e-8))
        True
        """
        shape = (self.segments.n, self.segments.mesh.n_face)
        p = check_array("p", p, shape, dtype=complex, finite=False)
        q = check_array("q", q, shape, dtype=complex, finite=False)
        num_f = np.einsum("nkj,nk->nj", self.q_backward, p) - np.einsum("nkj,nk->nj", self.phi, q)
        num_b = np.einsum("nkj,nk->nj", self.phi, q) - np.einsum("nkj,nk->nj", self.q_forward, p)
        return num_f / self.norm, num_b / self.norm

    def bm_displacement(self, which: str = "forward") -> np.ndarray:
        """Plate DOFs of each wave in each segment for its unit right eigenvector.

        The segment's left face carries ``phi`` and its right face ``lambda phi``
        (``1/lambda`` for ``which="backward"``); Eq. (24). Returns ``(nx, n_plate, n_face)``.
        ``which``: ``"forward"`` or ``"backward"``.
        """
        lam = self.lam if _which(which) == "forward" else 1 / self.lam
        return self.segments.bm_displacement(self.phi, self.phi * lam[:, None, :])

    def bm_velocity(self, which: str = "forward") -> np.ndarray:
        """Modal BM velocity (Eq. 22) of each wave's unit eigenvector, ``(nx, n_face)``.

        ``which``: ``"forward"`` or ``"backward"``.
        """
        return self.segments.modal_velocity(self.bm_displacement(which))

    def bm_radial(self, which: str = "forward") -> np.ndarray:
        """Radial BM displacement shape ``w(y)`` of each wave, ``(nx, n_y, n_face)``.

        Sampled at ``segments.radial_y`` on each slice's centre line (unit eigenvectors).
        ``which``: ``"forward"`` or ``"backward"``.
        """
        return self.segments.radial @ self.bm_displacement(which)

    def power(self) -> np.ndarray:
        """Time-averaged power ``Im(p^H q_L) / (2 w rho)`` of each forward eigenvector, W."""
        rho, omega = self.segments.model.rho, self.segments.omega
        return np.einsum("nkj,nkj->nj", self.phi.conj(), self.q_forward).imag / (2 * omega * rho)


def _check_mirror(seg: Segments) -> None:
    """``ValueError`` unless the segments' BM blocks are mirror-symmetric (the fluid's are
    by construction): what :func:`segment_blocks` checks, without forming the face blocks."""
    nb = len(seg.bm_index) // 2
    bm = seg.bm
    scale = max(seg.fluid.max(), -seg.fluid.min())    # |fluid|'s largest, no temporary
    asym = max(np.abs(bm[:, :nb, :nb] - bm[:, nb:, nb:]).max(),
               np.abs(bm[:, :nb, nb:] - np.swapaxes(bm[:, :nb, nb:], 1, 2)).max()) / scale
    if asym > 1e-10:
        raise ValueError(f"segments are not mirror-symmetric (relative asymmetry {asym:.2e})")

#: ``method="auto"`` follows the waves by continuation from this many segments on.
_CONTINUE_FROM = 8


@limit_threads
def analyse(model: BoxModel | Segments, frequency: float | None = None,
            mesh: Mesh | None = None, *, track: bool = True,
            n_waves: int | None = None, near: complex | None = None,
            method: str = "auto") -> Waves:
    """Wavenumbers and wave shapes of every segment (Eqs. 26-32), tracked along x.

    Call it as ``analyse(seg)`` with the :class:`~cochlea.discretisation.segments.Segments` that
    :func:`cochlea.solvers.fe.solve` also takes, or as ``analyse(model, frequency, mesh=None)``.

    Parameters
    ----------
    model : BoxModel or Segments
    frequency : float
        Hz; only with a ``BoxModel``.
    mesh : Mesh, optional
        Default ``Mesh()``: 45 pressure DOFs per face, so 90 waves, 45 forward; only with a
        ``BoxModel``.
    track : bool
        Follow waves along x (default). If False, each segment's waves are ordered by
        least-negative ``Im k`` on their own.
    n_waves : int, optional
        ``None`` (default): all ``n_face`` forward waves of every segment, from the dense
        half-size eigenproblem (LAPACK ``zgeev``, ``O(n_face^3)`` a segment). An integer
        ``m`` in ``[1, n_face - 2]``: only the ``m`` least attenuated, for fine
        cross-sections, without a dense eigenproblem of the face: shift-invert Arnoldi
        (ARPACK) in the face's rigid-duct modes, where the pencil is diagonal plus rank
        ``n_bm`` and each product costs ``O(n_face n_bm)``. The candidates are the
        ``2 m + 4`` waves of smallest ``|k|`` (``|nu|`` of the pencil, Eq. 32 with
        ``nu = lambda + 1/lambda - 2``), of which the ``m`` of smallest ``|Im k|`` are kept,
        per segment: a wave of small ``|Im k|`` but a wavenumber longer than all candidates'
        would be missed (none is on the book's sections; tested against the dense path).
        With ``track`` (default) the ``m`` waves are those least attenuated in the first
        segment, each followed to the next segment by Rayleigh quotient iteration from its
        eigen-pair there (so the segments should be neighbours, as the mesh's own are);
        without, each segment's own ``m`` least attenuated, ordered by ``Im k``.
    near : complex, optional
        Only with ``n_waves``: instead of the least attenuated, the ``m`` waves whose ``k``
        lies nearest ``near`` (rad/m, finite; ``Im k < 0`` for a forward wave), by the same
        Arnoldi shifted to ``nu(near) = -4 sin^2(near Delta / 2)``, ordered by their distance
        from it (with ``track``: in the first segment, then followed). For a strongly
        attenuated wave, such as the slow wave apical of its peak, which is not among the
        least attenuated.
    method : str
        How all the waves (``n_waves=None``) are computed: ``"dense"``, LAPACK ``zgeev`` on
        every segment; ``"continuation"``, ``zgeev`` on the first segment and Rayleigh
        quotient iteration on all pairs at once from each segment to the next, in duct modes
        (``O(n_face^2 n_bm)`` a step), with ``zgeev`` wherever the pairs found are not the
        complete set to round-off (residuals, ``c``-orthogonality); both give every segment's
        complete set of eigen-pairs. ``"auto"`` (default): continuation from 8 segments on.
        With ``n_waves`` only ``"auto"``.

    Returns
    -------
    Waves

    Warns
    -----
    AliasingWarning
        If a resolved wave (``|lambda| > 1/2``) has ``|Re k| Delta > pi/2``: fewer than four
        elements per wavelength, and ``k`` would alias beyond ``pi/Delta``.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, wfe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> waves = wfe.analyse(BoxModel(bm_mass=0.2), 1000.0, mesh)
    >>> k = waves.k[:, 0]                          # the slow wave, tracked along x
    >>> bool(np.all(k.imag < 0)), round(float(k.real.max()) * 1e-3, 1)   # 1/mm
    (True, 8.9)

    The four least attenuated waves only (Arnoldi in duct modes), the same slow wave:

    >>> few = wfe.analyse(BoxModel(bm_mass=0.2), 1000.0, mesh, n_waves=4)
    >>> few.k.shape, bool(np.allclose(few.k[:, 0], k, rtol=1e-9))
    ((256, 4), True)
    """
    if not isinstance(track, bool | np.bool_):
        raise TypeError(f"track must be True or False, got {type(track).__name__} {track!r}")
    segments = resolve(model, frequency, mesh, "wfe.analyse")
    if n_waves is not None:
        n_waves = check_integer("n_waves", n_waves, 1, segments.mesh.n_face - 2)
    if method not in ("auto", "dense", "continuation"):
        raise ValueError(f"method must be 'auto', 'dense' or 'continuation', got {method!r}")
    if n_waves is not None and method != "auto":
        raise ValueError(f"method={method!r} is for all the waves: with n_waves only 'auto'")
    if near is not None:
        if n_waves is None:
            raise ValueError("near is for n_waves: give n_waves=m for the m waves nearest it")
        if isinstance(near, bool | np.bool_) or not isinstance(near, numbers.Number) or \
                not np.isfinite(complex(near)):
            raise (TypeError if not isinstance(near, numbers.Number) else ValueError)(
                f"near must be a finite complex wavenumber (rad/m), got {near!r}")
        near = complex(near)
    if method == "auto":
        method = "continuation" if segments.n >= _CONTINUE_FROM else "dense"
    delta = segments.mesh.spacing(segments.model)
    # |lambda| = 1 to round-off (a lossless propagating pair): forward = positive power flow;
    # with an active partition also every pair within 5 % of |lambda| = 1 (a forward wave may
    # grow; the evanescent fluid modes, which carry little power, lie further from it)
    marginal = 0.05 if partition_of(segments.model).active else 1e-10
    what = f"the WFE eigenproblem at frequency={segments.frequency} Hz"
    match = None                                  # the faces tracking matches waves across
    if n_waves is None and method == "dense":
        s, c, ll = segment_blocks(segments)
        k, lam, phi, qf, qb, norm = _forward_waves(ll, c, s, delta, what, marginal=marginal)
    elif n_waves is None:
        _check_mirror(segments)
        *pairs, fresh = _all_by_continuation(segments)
        k, lam, phi, qf, qb, norm = _from_pairs(*pairs, delta, what, marginal)
        match = fresh[1:]                         # into a zgeev segment; else continued
    else:
        _check_mirror(segments)
        k, lam, phi, qf, qb, norm = _from_pairs(
            *_least_attenuated(segments, n_waves, track, near), delta, what, marginal)
    order0 = np.argsort(-k[0].imag if near is None else np.abs(k[0] - near), kind="stable")
    if track and n_waves is not None:                 # each column followed already
        k, lam, phi, qf, qb, norm = (a[..., order0] for a in (k, lam, phi, qf, qb, norm))
    else:
        order = _track(phi, qf, qb, norm, order0, match=match) if track else \
            np.argsort(-k.imag, axis=1, kind="stable")
        take = np.take_along_axis
        k, lam, norm = (take(a, order, axis=1) for a in (k, lam, norm))
        phi, qf, qb = (take(a, order[:, None, :], axis=2) for a in (phi, qf, qb))
    resolved = np.abs(lam) > 0.5
    if np.any(resolved & (np.abs(k.real) * delta > np.pi / 2)):
        warnings.warn(
            f"a resolved wave has |Re k| Delta > pi/2 at frequency={segments.frequency} Hz: "
            "fewer than 4 elements per wavelength; refine the mesh (nx)",
            AliasingWarning, stacklevel=2)
    return Waves(
        x=segments.x,
        k=_seal(k),
        lam=_seal(lam),
        phi=_seal(phi),
        q_forward=_seal(qf),
        q_backward=_seal(qb),
        norm=_seal(norm),
        segments=segments,
    )


def radial_bending_fraction(waves: Waves, *, order: int = 2) -> np.ndarray:
    """Share of each wave's radial BM shape in ``sin(order pi y / B)``, ``(nx, n_face)``.

    ``|<w, s>|^2 / (<w, w> <s, s>)`` over the sampled radial shape: 1 for a pure
    ``order``-th bending mode, small for the others. ``order``: an integer >= 1.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, wfe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> waves = wfe.analyse(BoxModel(bm_mass=0.2), 1000.0, mesh)
    >>> f = radial_bending_fraction(waves, order=1)
    >>> f.shape, bool(np.all((f >= 0) & (f <= 1)))
    ((256, 6), True)
    """
    _waves(waves)
    order = check_integer("order", order, 1)
    y = waves.segments.radial_y
    s = np.sin(order * np.pi * y / y[-1])
    w = waves.bm_radial()
    num = np.abs(np.einsum("y,nyj->nj", s, w)) ** 2
    den = np.einsum("nyj,nyj->nj", w, w.conj()).real * (s @ s)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / den, 0.0)


def select_waves(waves: Waves, *, n_least: int = 4, threshold: float = 0.5) -> np.ndarray:
    """The paper's five waves (Fig. 5): columns of ``waves`` to plot.

    The ``n_least`` waves least attenuated at the base (the tracked columns
    ``0 ... n_least - 1``), plus the wave whose radial BM shape is the second bending mode:
    among the other tracked waves, those whose shape is mostly ``sin(2 pi y / B)``
    (:func:`radial_bending_fraction` above ``threshold``) somewhere along the cochlea, the
    one that is least attenuated there (the second bending mode "cuts on" apically).
    ``n_least``: an integer in ``[1, n_face - 1]``; ``threshold`` in ``[0, 1]``.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, wfe
    >>> mesh = Mesh(nx=320, ny_bm=2, ny_rest=1, nz=1)   # 2 plate elements across the BM
    >>> waves = wfe.analyse(BoxModel(bm_mass=0.2), 1000.0, mesh)
    >>> select_waves(waves).tolist()
    [0, 1, 2, 3, 5]
    >>> select_waves(waves, n_least=0)
    Traceback (most recent call last):
    ...
    ValueError: n_least must be an integer in [1, 7], got 0
    """
    _waves(waves)
    n_least = check_integer("n_least", n_least, 1, waves.k.shape[1] - 1)
    threshold = check_real("threshold", threshold, 0.0, 1.0)
    frac = radial_bending_fraction(waves, order=2)
    cols = np.arange(n_least, waves.k.shape[1])
    ok = frac[:, cols] > threshold
    if not ok.any():
        raise ValueError("no wave has a second-bending-mode radial shape on this mesh")
    im = np.where(ok, waves.k[:, cols].imag, -np.inf)
    best = cols[np.argmax(im.max(axis=0))]
    return np.append(np.arange(n_least), best)


@limit_threads
def transfer_matrix(seg: Segments, n: int) -> np.ndarray:
    """The explicit transfer matrix ``T(n)`` of Eq. (30), ``2 n_face`` square (for checks).

    ``[p_R; -q_R] = T [p_L; q_L]``. Forming it needs ``D~_LR^-1``; :func:`analyse` never
    does. Use it to verify the half-size solution (:func:`verify`). ``n``: a segment index,
    ``0 <= n < nx`` (negative indices are rejected, not wrapped).

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, segments
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> seg = segments.segment_stiffness(BoxModel(bm_mass=0.2), 1000.0, mesh)
    >>> transfer_matrix(seg, 0).shape
    (12, 12)
    >>> transfer_matrix(seg, 256)
    Traceback (most recent call last):
    ...
    ValueError: n must be an integer in [0, 255], got 256
    """
    n = check_index("n", n, _segments(seg).n)
    d = seg.dense(n)
    nf = seg.mesh.n_face
    ll, lr, rl, rr = d[:nf, :nf], d[:nf, nf:], d[nf:, :nf], d[nf:, nf:]
    lr_inv = np.linalg.inv(lr)
    return np.block([[-lr_inv @ ll, lr_inv], [-rl + rr @ lr_inv @ ll, -rr @ lr_inv]])


@limit_threads
def verify(waves: Waves, n: int) -> dict[str, float]:
    """Check segment ``n``'s waves against the explicit transfer matrix (Eq. 30).

    Returns the largest relative eigen-residual of the forward and backward states, per
    block (pressure and flux have different units): ``|(T psi - lambda psi)_b| /
    |lambda psi_b|`` for ``b`` = the p and the q rows; the largest relative mismatch
    between the eigenvalues of ``T`` (``numpy.linalg.eigvals``) and the pairs
    ``lambda, 1/lambda``; and the largest ``|Q^-1 Q - I|`` of the closed-form left
    eigenvectors. ``n``: a segment index, ``0 <= n < nx``.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, wfe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> waves = wfe.analyse(BoxModel(bm_mass=0.2), 1000.0, mesh)
    >>> bool(max(verify(waves, 100).values()) < 1e-6)
    True
    """
    n = check_index("n", n, _waves(waves).segments.n)
    t = transfer_matrix(waves.segments, n)
    phi, qf, qb, lam = waves.phi[n], waves.q_forward[n], waves.q_backward[n], waves.lam[n]
    psi_f, psi_b = np.vstack([phi, qf]), np.vstack([phi, qb])
    nf = len(phi)

    def residual(psi, ev):
        r = t @ psi - psi * ev
        return float(max(np.max(np.linalg.norm(r[b], axis=0)
                                / np.linalg.norm((psi * ev)[b], axis=0))
                         for b in (slice(0, nf), slice(nf, None))))

    ours = np.concatenate([lam, 1 / lam])
    theirs = np.linalg.eigvals(t)
    # match each of ours to the nearest of T's eigenvalues
    mismatch = np.min(np.abs(ours[:, None] - theirs[None, :]), axis=1) / np.abs(ours)
    # Q^-1 Q from the closed-form left eigenvectors: [[A_f(psi_f), A_f(psi_b)], [A_b(.), .]]
    def amps(psi):
        p, q = psi[:nf], psi[nf:]
        return np.vstack([qb.T @ p - phi.T @ q, phi.T @ q - qf.T @ p]) / np.tile(
            waves.norm[n], 2)[:, None]

    eye = np.hstack([amps(psi_f), amps(psi_b)])
    return {
        "forward_residual": residual(psi_f, lam),
        "backward_residual": residual(psi_b, 1 / lam),
        "eigenvalue_mismatch": float(mismatch.max()),
        "left_right_identity": float(np.abs(eye - np.eye(len(eye))).max()),
    }
