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

On fine cross-sections (``analyse(..., n_waves=m)``) only the ``m`` least attenuated waves are
computed, without a dense eigenproblem of the face: in the face's rigid-duct modes the
half-size pencil is diagonal plus rank ``n_bm``, so ARPACK's shift-invert Arnoldi finds them
in the first segment at ``O(n_face n_bm)`` a product, and each is followed along x by
Rayleigh quotient iteration from its eigen-pair in the segment before.

All the waves (the default) are found the same way, by continuation
(``method="continuation"``, the default from 8 segments on): ``zgeev`` on the first segment
of each run of 32, then Rayleigh quotient iteration on all 45 pairs at once from each segment
to the next, the runs side by side, in the duct modes, where each step costs
``O(n_face^2 n_bm)`` instead of ``zgeev``'s ``O(n_face^3)``. A segment whose pairs are not
its complete set to round-off (a residual, or two pairs not ``D~_LR``-orthogonal, as distinct
eigen-pairs of a complex symmetric pencil are) is solved by ``zgeev`` instead; so both
methods give the same eigen-pairs (tested to 1e-10 and better), and ``method="dense"``
(``zgeev`` on every segment) stays as the reference.
"""

from __future__ import annotations

import numbers
import os
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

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

__all__ = ["Waves", "analyse", "face_blocks", "AliasingWarning", "select_waves",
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


def face_blocks(seg: Segments) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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
    >>> [b.shape for b in face_blocks(seg)]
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
        """Backward wavenumbers, rad/m: ``-k`` (the pair ``1/lambda``), ``Im k >= 0``."""
        return -self.k

    @property
    def delta(self) -> float:
        """Segment length, m."""
        return self.segments.mesh.spacing(self.segments.model)

    @property
    def n_waves(self) -> int:
        """Number of eigenvalues of each ``T(n)`` held: ``2 n_face`` (90 on the paper's mesh),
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


def _solve_pairs(s: np.ndarray, c: np.ndarray):
    """Eigen-pairs of ``2 s phi = -nu c phi``, batched: ``nu = mu - 2``, ``s = D~_LL + D~_LR``.

    Equivalent to ``(D~_LL + D~_RR) phi = -mu D~_LR phi`` shifted by 2, so that a long wave's
    small ``nu = -4 sin^2(k Delta / 2)`` is computed without cancellation. ``D~_LR`` is
    dominated by ``-Myz / Delta`` (a mass matrix), so ``c^-1 s`` is formed safely; LAPACK
    ``zgeev`` (with balancing) then runs on the stack of segments, split over the machine's
    cores with threads (the LAPACK calls release the GIL; BLAS threads would only
    oversubscribe on matrices this small). Returns ``nu (nx, m)``, ``phi``.
    """
    mu, phi = _eig(-2 * np.linalg.solve(c, s))
    phi = phi / np.linalg.norm(phi, axis=1, keepdims=True)
    return mu, phi


def _eig(a: np.ndarray):
    """``numpy.linalg.eig`` of a stack of matrices ``a``, split over the machine's cores
    with threads (the LAPACK calls release the GIL; BLAS threads would only oversubscribe
    on matrices this small)."""
    workers = max(1, min(os.cpu_count() or 1, 4, len(a) // 64))
    if workers == 1:
        return np.linalg.eig(a)
    with ThreadPoolExecutor(workers) as pool:
        parts = list(pool.map(np.linalg.eig, np.array_split(a, workers)))
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def _forward_lambda(nu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The root of ``lambda^2 - (2 + nu) lambda + 1 = 0`` with ``|lambda| <= 1``.

    Returns ``(lambda, log lambda)``, the logarithm by ``log1p`` so that ``k`` keeps its
    relative accuracy when ``|k| Delta << 1``.
    """
    s = np.sqrt(nu * (1 + nu / 4) + 0j)
    d1, d2 = nu / 2 - s, nu / 2 + s          # lambda - 1 of the two roots
    first = np.abs(1 + d1) <= np.abs(1 + d2)
    d = np.where(first, d1, d2)
    return 1 + d, np.log1p(d)


def _forward_waves(ll, c, s, delta: float, what: str, marginal: float = 1e-10):
    """The forward waves of segments with blocks ``D~_LL``, ``D~_LR`` and ``s = D~_LL + D~_LR``,
    untracked: ``k`` (rad/m), ``lam``, ``phi``, ``q_forward``, ``q_backward``, ``norm``.

    Of each pair ``lambda, 1/lambda`` the one with ``|lambda| < 1`` is forward; a pair within
    ``marginal`` of ``|lambda| = 1`` is split by its power flow instead (forward: positive).
    ``what`` names the problem in the error raised for non-finite wavenumbers.
    """
    nu, phi = _solve_pairs(s, c)
    return _from_pairs(nu, phi, ll @ phi, c @ phi, delta, what, marginal)


def _from_pairs(nu, phi, ll_phi, c_phi, delta: float, what: str, marginal: float):
    """The forward waves of eigen-pairs ``nu`` (nx, m), ``phi`` (nx, n_face, m), given
    ``D~_LL phi`` and ``D~_LR phi``: as :func:`_forward_waves` returns them."""
    lam, log_lam = _forward_lambda(nu)
    qf = ll_phi + lam[:, None, :] * c_phi
    near = np.abs(np.abs(lam) - 1) < marginal
    if near.any():
        flip = near & (np.einsum("nkj,nkj->nj", phi.conj(), qf).imag < 0)
        lam, log_lam = np.where(flip, 1 / lam, lam), np.where(flip, -log_lam, log_lam)
        qf = ll_phi + lam[:, None, :] * c_phi
    qb = ll_phi + (1 / lam)[:, None, :] * c_phi
    norm = (1 / lam - lam) * np.sum(phi * c_phi, axis=1)
    k = 1j * log_lam / delta
    if not np.all(np.isfinite(k)):
        raise ValueError(f"{what} gave non-finite wavenumbers (singular segment matrices?)")
    return k, lam, phi, qf, qb, norm


def _check_mirror(seg: Segments) -> None:
    """``ValueError`` unless the segments' BM blocks are mirror-symmetric (the fluid's are
    by construction): what :func:`face_blocks` checks, without forming the face blocks."""
    nb = len(seg.bm_index) // 2
    bm = seg.bm
    scale = max(seg.fluid.max(), -seg.fluid.min())    # |fluid|'s largest, no temporary
    asym = max(np.abs(bm[:, :nb, :nb] - bm[:, nb:, nb:]).max(),
               np.abs(bm[:, :nb, nb:] - np.swapaxes(bm[:, :nb, nb:], 1, 2)).max()) / scale
    if asym > 1e-10:
        raise ValueError(f"segments are not mirror-symmetric (relative asymmetry {asym:.2e})")


def _duct_pencil(seg: Segments):
    """The half-size pencil ``2 s phi = -nu c phi`` of every segment in the face's
    rigid-duct modes (:mod:`cochlea.solvers.duct_modes`): ``(ds, d, lr, e, et)`` with the fluid's
    ``2 s = diag(d)``, ``d = Delta (kappa^2 - k0^2)`` formed directly (``2 (ll + lr)`` would
    cancel for long waves), its ``c = diag(lr)``, and the BM rows ``E`` (``et = E^T``); each
    segment adds ``E^T g E`` to ``2 s`` and ``E^T c_n E`` to ``c`` (:func:`_bm_parts`)."""
    from .duct_modes import duct_segments

    ds = duct_segments(seg)
    e = ds.basis.bm_rows
    k0sq = (seg.omega / seg.model.sound_speed) ** 2
    d = (seg.mesh.spacing(seg.model) * (ds.basis.eigenvalues - k0sq)).astype(complex)
    return ds, d, ds.lr, e, np.ascontiguousarray(e.T)


def _bm_parts(seg: Segments, n: int):
    """Segment ``n``'s BM parts ``(g, c)`` of the duct-mode pencil (``n_bm x n_bm``)."""
    nb = len(seg.bm_index) // 2
    c = seg.bm[n, :nb, nb:]
    return 2 * (seg.bm[n, :nb, :nb] + c), c


def _real_times(a: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``a @ p`` for a real matrix ``a`` and complex ``p (..., n, m)``, as one real product
    with ``p``'s real and imaginary parts side by side (``a @ p`` would first copy ``a`` to
    complex: 0.6 GB on a 64 x 32 face)."""
    shape = p.shape
    q = np.moveaxis(p, -2, 0).reshape(shape[-2], -1)          # (n, ... m)
    out = a @ np.concatenate([q.real, q.imag], axis=1)         # one pass over a
    out = out[:, :q.shape[1]] + 1j * out[:, q.shape[1]:]
    return np.moveaxis(out.reshape((a.shape[0],) + shape[:-2] + shape[-1:]), 0, -2)


def _to_nodes(seg: Segments, ds, nu, phi):
    """Eigen-pairs in duct modes ``phi (nx, n_face, m)`` to the nodal ``phi`` (unit 2-norm,
    the largest component real and positive, as ``zgeev`` returns them), ``D~_LL phi`` and
    ``D~_LR phi``, as :func:`_from_pairs` takes them with ``nu``: the nodal vectors once
    (``Phi a``), then the face blocks applied to them as :func:`_forward_waves` does (the
    fluid's, the same on every face, plus the BM's on its nodes)."""
    basis = ds.basis
    n_seg, nf, m = phi.shape
    ny, nz = len(basis.y_eigenvalues), len(basis.z_eigenvalues)
    if nf <= 100:                           # one product with Phi = Phi_y (x) Phi_z
        p = np.kron(basis.y_modes, basis.z_modes) @ phi
    else:                                   # two (O(n (ny + nz)) instead of O(n^2))
        p = phi.reshape(n_seg, ny, nz, m).transpose(0, 1, 3, 2).reshape(-1, nz)
        p = (p @ basis.z_modes.T).reshape(n_seg, ny, m, nz).transpose(0, 2, 3, 1)
        p = (p.reshape(-1, ny) @ basis.y_modes.T).reshape(n_seg, m, nz, ny)
        p = np.ascontiguousarray(p.transpose(0, 3, 2, 1)).reshape(n_seg, nf, m)
    # zgeev's normalisation of the nodal vectors (unit 2-norm, the largest component real
    # and positive), so that the waves' phases along x are as smooth as the dense path's
    top = np.take_along_axis(p, np.argmax(np.abs(p), axis=1)[:, None, :], axis=1)
    p *= top.conj() / np.abs(top) / np.linalg.norm(p, axis=1, keepdims=True)
    nb = len(seg.bm_index) // 2
    node = seg.mesh.bm_face_nodes
    ll_p, c_p = _real_times(seg.fluid[:nf, :nf], p), _real_times(seg.fluid[:nf, nf:], p)
    pb = p[:, node, :]
    ll_p[:, node, :] += seg.bm[:, :nb, :nb] @ pb
    c_p[:, node, :] += seg.bm[:, :nb, nb:] @ pb
    return nu, p, ll_p, c_p


#: ``method="auto"`` follows the waves by continuation from this many segments on.
_CONTINUE_FROM = 8

#: Continuation's acceptance of a segment's eigen-pairs: the largest relative residual
#: ``|(2 s + nu c) x| / (|2 s| + |nu| |c|)`` (``|.|`` the largest entry) and the largest
#: normalised ``|x_i^T c x_j|`` (``i != j``) of the computed eigenvectors.
_RESIDUAL, _BIORTHOGONAL = 1e-13, 1e-6
#: ... and the largest relative change of a converged pair's quotient in its last step.
_STILL = 1e-13
#: Rayleigh quotient steps a segment before a pair that has not converged sends it to zgeev.
_STEPS = 6


def _dense_duct(d, lr, e, et, g, c):
    """All eigen-pairs of one segment's duct-mode pencil, by LAPACK ``zgeev``."""
    s2 = np.diag(d) + et @ g @ e
    cm = np.diag(lr.astype(complex)) + et @ c @ e
    nu, x = np.linalg.eig(-np.linalg.solve(cm, s2))
    return nu, x / np.linalg.norm(x, axis=0)


def _continue_pairs(d, lr, e, eo, g, c, x):
    """Rayleigh quotient iteration on every eigen-pair of a batch of segments at once.

    ``g, c (B, n_bm, n_bm)``: the BM parts of ``B`` segments (:func:`_bm_parts`);
    ``x (B, m, n_face)``: the starting vectors (rows, duct modes), the eigenvectors of each
    segment's neighbour, whose quotients on this segment's pencil are the first shifts. Each
    step solves ``(2 s + nu_j c) y_j = c x_j`` by the Woodbury identity on
    ``diag(d + nu_j lr) + E^T (g + nu_j c) E`` (``eo``: the products ``E_i E_k`` of ``E``'s
    rows, so that every ``E diag(.) E^T`` is one product) and takes the quotient
    ``nu_j = -y_j^T 2 s y_j / y_j^T c y_j`` (the pencil is complex symmetric: cubic
    convergence); a pair stops when its residual is within :data:`_RESIDUAL` and its
    quotient moved by at most :data:`_STILL` in the step.
    Returns ``nu``, ``x`` (unit rows) and, per segment, whether its pairs are the complete
    set: all converged within :data:`_STEPS` steps and ``c``-orthogonal to
    :data:`_BIORTHOGONAL` (two pairs converged to one, or a pair near an exceptional point,
    are not)."""
    n_b, m, nf = x.shape
    nb = len(e)
    scale_s = np.abs(d).max() + np.abs(g).max(axis=(1, 2))
    scale_c = np.abs(lr).max() + np.abs(c).max(axis=(1, 2))
    seg = np.repeat(np.arange(n_b), m)                   # the segment of each pair
    x = x.reshape(n_b * m, nf).copy()
    cx = np.empty_like(x)

    def quotient(y, gs, cs, s):
        ey = y @ e.T
        sy = d * y + np.einsum("aij,aj->ai", gs, ey) @ e
        cy = lr * y + np.einsum("aij,aj->ai", cs, ey) @ e
        q = -np.sum(y * sy, axis=1) / np.sum(y * cy, axis=1)
        res = np.linalg.norm(sy + q[:, None] * cy, axis=1) / (scale_s[s] + np.abs(q) * scale_c[s])
        return q, res, cy

    nu, _, cx[:] = quotient(x, g[seg], c[seg], seg)          # the first shifts
    active = np.arange(n_b * m)
    eye = np.eye(nb)
    ok = True
    for _ in range(_STEPS):
        if not active.size:
            break
        s = seg[active]
        gs, cs, na = g[s], c[s], nu[active]
        dv = 1 / (d + na[:, None] * lr)
        t = dv * cx[active]
        f = (dv @ eo.T).reshape(len(active), nb, nb)       # E diag(dv_j) E^T
        h = gs + na[:, None, None] * cs
        try:
            z = np.linalg.solve(eye + h @ f, h @ (t @ e.T)[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            ok = False
            break
        y = t - dv * (z @ e)
        y /= np.linalg.norm(y, axis=1, keepdims=True)
        q, res, cy = quotient(y, gs, cs, s)
        x[active], nu[active], cx[active] = y, q, cy
        # converged: a backward-stable pair, whose quotient no longer moves (so that a
        # small nu, a long wave, is accurate relative to itself, not only to |2 s|)
        active = active[~((res <= _RESIDUAL) & (np.abs(q - na) <= _STILL * np.abs(q)))]
    accepted = np.full(n_b, ok)
    accepted[seg[active]] = False
    x, nu, cx = x.reshape(n_b, m, nf), nu.reshape(n_b, m), cx.reshape(n_b, m, nf)
    accepted &= np.all(np.isfinite(nu), axis=1) & np.all(np.isfinite(x), axis=(1, 2))
    gram = x @ np.swapaxes(cx, 1, 2)
    diag = np.sqrt(np.abs(np.diagonal(gram, axis1=1, axis2=2)))
    off = np.abs(gram) / (diag[:, :, None] * diag[:, None, :])
    off[:, np.arange(m), np.arange(m)] = 0.0
    accepted &= ~(off.max(axis=(1, 2)) > _BIORTHOGONAL)
    return nu, x, accepted


#: Segments a run of continuation covers (from one zgeev at its start); runs go side by side.
_RUN = 32


def _all_by_continuation(seg: Segments):
    """All ``n_face`` eigen-pairs of every segment's half-size pencil, by continuation.

    The pencil of :func:`_solve_pairs`, ``2 s phi = -nu c phi``, is diagonal plus rank
    ``n_bm`` in the face's rigid-duct modes (:func:`_duct_pencil`), and it changes little
    from one segment to the next. The segments are split into runs of :data:`_RUN`; the first
    segment of each run is solved by LAPACK ``zgeev``, and each next segment of all runs at
    once by Rayleigh quotient iteration on all its pairs, started from the segment before
    (:func:`_continue_pairs`, ``O(n_face^2 n_bm)`` a step instead of ``zgeev``'s
    ``O(n_face^3)``). A segment whose pairs fail its tests (not converged, two pairs on one,
    an exceptional point) is solved by ``zgeev`` instead, so that every segment gets the
    complete set of eigen-pairs to round-off, as the dense path does.
    Returns ``nu (nx, n_face)``, the nodal ``phi``, ``D~_LL phi``, ``D~_LR phi``
    (:func:`_to_nodes`) and the number of segments solved by ``zgeev``.
    """
    ds, d, lr, e, et = _duct_pencil(seg)
    nf, nb = len(d), len(e)
    eo = (e[:, None, :] * e[None, :, :]).reshape(nb * nb, nf)
    half = len(seg.bm_index) // 2
    c_all = seg.bm[:, :half, half:]
    g_all = 2 * (seg.bm[:, :half, :half] + c_all)
    nu = np.empty((seg.n, nf), dtype=complex)
    rows = np.empty((seg.n, nf, nf), dtype=complex)    # eigenvectors as rows
    starts = np.arange(0, seg.n, _RUN)
    for n in starts:
        nu[n], x = _dense_duct(d, lr, e, et, g_all[n], c_all[n])
        rows[n] = x.T
    dense = len(starts)
    # zgeev's pairs are backward stable, a long wave's small nu only to |2 s|: refined
    a, x, accepted = _continue_pairs(d, lr, e, eo, g_all[starts], c_all[starts],
                                     rows[starts])
    nu[starts[accepted]], rows[starts[accepted]] = a[accepted], x[accepted]
    for step in range(1, _RUN):
        now = starts + step
        now = now[now < seg.n]
        if not now.size:
            break
        a, x, accepted = _continue_pairs(d, lr, e, eo, g_all[now], c_all[now],
                                         rows[now - 1])
        for i in np.flatnonzero(~accepted):
            a[i], xi = _dense_duct(d, lr, e, et, g_all[now[i]], c_all[now[i]])
            x[i] = xi.T
            dense += 1
        nu[now], rows[now] = a, x
    return (*_to_nodes(seg, ds, nu, np.swapaxes(rows, 1, 2)), dense)


#: Arnoldi restarts at most per segment (ARPACK's maxiter): on 8 x 4 to 32 x 16 the
#: least attenuated waves took 46-89 products (one or two restarts of ``ncv`` = 45-49), the
#: waves nearest a wavenumber 107-162 (five to eight of ``ncv`` = 21).
_ARNOLDI_RESTARTS = 100


def _least_attenuated(seg: Segments, n_waves: int, follow: bool, near: complex | None = None):
    """Eigen-pairs of ``n_waves`` least attenuated waves of every segment, by Arnoldi.

    In the rigid-duct modes of the face (:mod:`cochlea.solvers.duct_modes`), the half-size pencil
    ``2 s phi = -nu c phi`` of :func:`_solve_pairs` is diagonal plus rank ``n_bm``:
    ``2 s = diag(Delta (kappa^2 - k0^2)) + E^T 2 (B_LL + B_LR) E`` and
    ``c = diag(lr) + E^T B_LR E``, so that ``(2 s + nu c)^-1`` costs ``O(n_face n_bm)`` a
    product by the Woodbury identity. ARPACK's implicitly restarted Arnoldi
    (``scipy.sparse.linalg.eigs``, to machine precision) gives the eigenvalues of largest
    modulus of ``(2 s)^-1 c``: the pairs of smallest ``|nu|`` (``nu = -4 sin^2(k Delta/2)``,
    the smallest ``|k|``); of ``2 n_waves + 4`` such candidates the ``n_waves`` of smallest
    ``|Im k|`` are kept and refined by Rayleigh quotient iteration (below).
    ``follow=False``: so in every segment. ``follow=True``: so in the first segment only;
    ``near``: the eigenvalues of largest modulus of ``(2 s + nu0 c)^-1 c`` instead, the pairs
    nearest ``nu0 = -4 sin^2(near Delta/2)`` (``nu = nu0 - 1/theta``), of which the
    ``n_waves`` with ``k`` nearest ``near`` are kept.
    each wave is then followed from segment to segment by Rayleigh quotient iteration,
    started from its eigen-pair in the segment before (the pencil is complex symmetric, so
    its left eigenvectors are the right ones transposed and the quotient ``nu = -x^T 2 s x /
    x^T c x`` converges cubically; a few steps a segment).
    Returns ``nu (nx, m)``, and the nodal ``phi``, ``D~_LL phi``, ``D~_LR phi``
    (``(nx, n_face, m)``, ``phi`` of unit 2-norm) for :func:`_from_pairs`.
    """
    from scipy.sparse.linalg import ArpackNoConvergence, LinearOperator, eigs

    ds, d, lr, e, et = _duct_pencil(seg)
    mesh = seg.mesh
    nf, n_seg = mesh.n_face, seg.n
    delta = mesh.spacing(seg.model)
    n_cand = min(nf - 2, 2 * n_waves + 4)
    ncv = min(nf, max(2 * n_cand + 1, 20))
    nu = np.empty((n_seg, n_waves), dtype=complex)
    phi = np.empty((n_seg, nf, n_waves), dtype=complex)
    v0 = np.ones(nf, dtype=complex)
    dinv = 1 / d
    p_fac = dinv[:, None] * et
    nu0 = None if near is None else -4 * np.sin(near * delta / 2) ** 2
    ep = e @ p_fac
    nb = len(e)
    for n in range(n_seg):
        g, c = _bm_parts(seg, n)
        if follow and n > 0:
            nu[n], phi[n] = _rayleigh(d, lr, e, et, g, c, nu[n - 1], phi[n - 1])
            continue
        if near is None:
            mk = np.linalg.solve(np.eye(nb) + g @ ep, g)
            dn, pn, gn = dinv, p_fac, g
        else:                                 # (2 s + nu0 c) = diag(d + nu0 lr) + E^T gn E
            dn = 1 / (d + nu0 * lr)
            pn = dn[:, None] * et
            gn = g + nu0 * c
            mk = np.linalg.solve(np.eye(nb) + gn @ (e @ pn), gn)

        def op(v, c=c, mk=mk, dn=dn, pn=pn):
            t = dn * (lr * v + et @ (c @ (e @ v)))
            return t - pn @ (mk @ (e @ t))

        try:
            theta, vec = eigs(LinearOperator((nf, nf), matvec=op, dtype=complex), k=n_cand,
                              which="LM", v0=v0, ncv=ncv, tol=0, maxiter=_ARNOLDI_RESTARTS)
        except ArpackNoConvergence:
            target = "the least attenuated waves" if near is None else \
                f"the waves nearest near={near!r} rad/m"
            raise RuntimeError(
                f"the Arnoldi iteration for {target} did not converge in {_ARNOLDI_RESTARTS} "
                f"restarts at segment {n} (x = {seg.x[n]!r} m): the candidates may be a "
                "cluster; ask for more waves (n_waves) or use all the waves (n_waves=None)"
            ) from None
        mu = -1 / theta if near is None else nu0 - 1 / theta
        k = 1j * _forward_lambda(mu)[1] / delta
        keep = np.argsort(np.abs(k.imag) if near is None else np.abs(k - near),
                          kind="stable")[:n_waves]
        # Ritz pairs to about 1e-9; a Rayleigh quotient step or two makes them round-off
        nu[n], phi[n] = _rayleigh(d, lr, e, et, g, c, mu[keep], vec[:, keep])
        v0 = vec[:, keep].sum(axis=1)
    return _to_nodes(seg, ds, nu, phi)


def _rayleigh(d, lr, e, et, g, c, nu, phi, steps: int = 8):
    """Rayleigh quotient iteration on ``(diag(d) + E^T g E) x = -nu (diag(lr) + E^T c E) x``
    for all the columns of ``phi`` (duct modes, ``(n_face, m)``) at once, from ``nu`` (m,)."""
    nb = len(g)
    x = phi
    def shifted(rhs, shift):
        # (2 s + shift c) y = rhs, by Woodbury on diag(d + shift lr) + E^T (g + shift c) E
        dinv = 1 / (d[:, None] + lr[:, None] * shift[None, :])       # (n_face, m)
        t = dinv * rhs
        gm = g[None] + shift[:, None, None] * c[None]                # (m, nb, nb)
        k = np.eye(nb) + gm @ ((e[None] * dinv.T[:, None, :]) @ et)
        z = np.linalg.solve(k, (gm @ (e @ t).T[:, :, None]))[:, :, 0]   # (m, nb)
        return t - dinv * (et @ z.T)

    for _ in range(steps):
        rhs = lr[:, None] * x + et @ (c @ (e @ x))
        try:
            y = shifted(rhs, nu)
        except np.linalg.LinAlgError:
            # a quotient that is an eigenvalue to round-off can make the capacitance exactly
            # singular: a shift 1e-13 away gives the same eigenvector (inverse iteration)
            y = shifted(rhs, nu * (1 + 1e-13))
        y = y / np.linalg.norm(y, axis=0)
        sy = d[:, None] * y + et @ (g @ (e @ y))
        cy = lr[:, None] * y + et @ (c @ (e @ y))
        new = -np.sum(y * sy, axis=0) / np.sum(y * cy, axis=0)
        done = np.abs(new - nu) <= 1e-14 * np.abs(new)
        nu, x = new, y
        if done.all():
            break
    return nu, x


def _track(phi, qf, qb, norm, order0, phi_b=None):
    """Follow each forward wave from segment to segment; returns the column orders.

    ``phi_b``: the backward waves' face unknowns where they differ from the forward ones'
    (a face with plate rotations, :mod:`cochlea.extensions.coupled_plate`); default ``phi``.
    """
    nx, m = norm.shape
    phi_b = phi if phi_b is None else phi_b
    # y_i(n)^T psi_j(n+1) and y_j(n+1)^T psi_i(n): left eigenvector of one segment with the
    # right eigenvector of the next; their product is independent of eigenvector scaling.
    t = np.swapaxes
    a = (t(qb[:-1], 1, 2) @ phi[1:] - t(phi_b[:-1], 1, 2) @ qf[1:]) / norm[:-1, :, None]
    bt = (t(phi[:-1], 1, 2) @ qb[1:] - t(qf[:-1], 1, 2) @ phi_b[1:]) / norm[1:, None, :]
    sim = np.abs(a * bt)
    order = np.empty((nx, m), dtype=int)
    order[0] = order0
    for n in range(nx - 1):
        rows, cols = linear_sum_assignment(sim[n], maximize=True)
        match = np.empty(m, dtype=int)
        match[rows] = cols
        order[n + 1] = match[order[n]]
    return order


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
    if n_waves is None and method == "dense":
        s, c, ll = face_blocks(segments)
        k, lam, phi, qf, qb, norm = _forward_waves(ll, c, s, delta, what, marginal=marginal)
    elif n_waves is None:
        _check_mirror(segments)
        k, lam, phi, qf, qb, norm = _from_pairs(*_all_by_continuation(segments)[:4], delta,
                                                what, marginal)
    else:
        _check_mirror(segments)
        k, lam, phi, qf, qb, norm = _from_pairs(
            *_least_attenuated(segments, n_waves, track, near), delta, what, marginal)
    order0 = np.argsort(-k[0].imag if near is None else np.abs(k[0] - near), kind="stable")
    if track and n_waves is not None:
        order = np.broadcast_to(order0, k.shape)      # each column followed already
    elif track:
        order = _track(phi, qf, qb, norm, order0)
    else:
        order = np.argsort(-k.imag, axis=1, kind="stable")
    take = np.take_along_axis
    k = take(k, order, axis=1)
    resolved = np.abs(take(lam, order, axis=1)) > 0.5
    if np.any(resolved & (np.abs(k.real) * delta > np.pi / 2)):
        warnings.warn(
            f"a resolved wave has |Re k| Delta > pi/2 at frequency={segments.frequency} Hz: "
            "fewer than 4 elements per wavelength; refine the mesh (nx)",
            AliasingWarning, stacklevel=2)
    return Waves(
        x=segments.x,
        k=_seal(k),
        lam=_seal(take(lam, order, axis=1)),
        phi=_seal(take(phi, order[:, None, :], axis=2)),
        q_forward=_seal(take(qf, order[:, None, :], axis=2)),
        q_backward=_seal(take(qb, order[:, None, :], axis=2)),
        norm=_seal(take(norm, order, axis=1)),
        segments=segments,
    )


def radial_bending_fraction(waves: Waves, order: int = 2) -> np.ndarray:
    """Share of each wave's radial BM shape in ``sin(order pi y / B)``, ``(nx, n_face)``.

    ``|<w, s>|^2 / (<w, w> <s, s>)`` over the sampled radial shape: 1 for a pure
    ``order``-th bending mode, small for the others. ``order``: an integer >= 1.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, wfe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> waves = wfe.analyse(BoxModel(bm_mass=0.2), 1000.0, mesh)
    >>> f = radial_bending_fraction(waves, 1)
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


def select_waves(waves: Waves, n_least: int = 4, threshold: float = 0.5) -> np.ndarray:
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
    frac = radial_bending_fraction(waves, 2)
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

