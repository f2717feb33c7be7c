"""The response to the stapes from a few WFE wave pairs alone: a reduced model, no FE.

A guide whose sections change slowly along ``x`` is, segment by segment, a uniform guide:
each segment ``n`` has its waves (Eqs. 26-33). Kept to the ``m`` least attenuated wave pairs
(tracked along ``x``: the slow wave, then the evanescent waves that carry its near field),
they give two reduced models of the box, both from one WFE
(:func:`cochlea.solvers.wfe.analyse` with ``n_waves=m``) and the segment matrices.

**Galerkin** (``method="galerkin"``, the default). The pressure on each face is sought in
the span of the ``m`` wave shapes ``phi`` of the two segments beside it (forward and
backward waves share their face pressures) and of one more shape, the near field that the
stapes drive launches in the first segment's other waves, carried as a uniform guide
carries them (``sum_d a_d lambda_d^n phi_d``): ``2 m + 1`` directions, orthonormalised. The
joined segments' equations (the FE's, face by face) are projected on the same directions::

    p(n) = V(n) c(n),
    V(n)^T [D~_RR(n-1) + D~_LL(n)] V(n) c(n) + V(n)^T D~_LR(n) V(n+1) c(n+1)
        + [V(n-1)^T D~_LR(n-1) V(n)]^T c(n-1) = V(n)^T q_s [n = 0],

a block-tridiagonal system of ``(2m + 1) x (2m + 1)`` blocks, with ``p = 0`` on the
helicotrema face. Two shapes of one wave on neighbouring segments span the wave and its
change along ``x``, so the reduced model follows the taper without a transfer across faces;
the launched near field makes it exact in a uniform guide. The transpose, not
the conjugate, keeps the reduced system complex-symmetric, as the FE's is (a reciprocal
guide); the stapes impedance ``q_s^T p(0)`` of such a projection is stationary: its error is
quadratic in the field's, ``e^T K e``, and so is the error of its first-order change with
the BM's stiffness (what :func:`cochlea.extensions.emission.born_kernel` computes). With
``2 m + 1`` at least the face's nodes it is the FE.

**Transfer** (``method="transfer"``, the coupled-mode picture). Across the face between
segments ``n`` and ``n + 1`` the state ``[p; q]`` that segment ``n``'s waves leave is read
in segment ``n + 1``'s waves by the closed-form left eigenvectors (Eq. 36), which gives
each face a ``2m x 2m`` transfer of the amplitudes ``(a+, a-)`` (on each segment's left
face):

    a(n + 1) = M(n) a(n),   M = [[M++, M+-], [M-+, M--]],

whose off-diagonal blocks are the taper's coupling of forward and backward waves (zero in
a uniform guide, where ``M`` is ``diag(lambda, 1 / lambda)``). The backward amplitudes
follow from the forward ones by a reflection matrix, ``a- = Rho(n) a+``, computed from the
helicotrema down (a Riccati recursion, stable in that direction):

    Rho(n) = (M--(n) - Rho(n + 1) M+-(n))^-1 (Rho(n + 1) M++(n) - M-+(n)),

starting at the last segment from ``p = 0`` on the helicotrema face (``a-_j = -lambda_j^2
a+_j``). On the stapes face the drive (a uniform stapes velocity, the flux ``q_s``) is met
in all the first segment's waves, with the ``m`` tracked ones coming back through
``Rho(0)``:

    (Q+ + Q- Rho_0) a+ = q_s,    P(0) = w^T Phi (a+ + Rho_0 a+),

``w`` the face's area weights over its area; the forward amplitudes are then carried up,
``a+(n + 1) = (M++(n) + M+-(n) Rho(n)) a+(n)``. What each face's reading leaves out of the
``m`` waves is lost, face after face: the truncation accumulates along ``x``, and it is
first order in the field (the package's tests measure both models against the FE).

In both, the plate displacements follow from the face pressures (Eq. 24). With ``m = 1``
the transfer is the slow wave and its reflection by the taper; the near field of the next
pair is what a scattering calculation near the slow wave's peak needs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..base.blas import limit_threads
from ..base.validation import _check_shapes, _freeze, _seal, check_instance, check_integer
from ..discretisation.section import cross_section
from ..discretisation.segments import Segments, resolve, stapes_flux, with_plate
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from .wfe import Waves, analyse

__all__ = ["METHODS", "WaveField", "wave_field"]

#: The reduced models of :func:`wave_field` (module docstring).
METHODS = ("galerkin", "transfer")

_gesv, _gbsv = scipy.linalg.lapack.get_lapack_funcs(("gesv", "gbsv"), dtype=np.complex128)


@dataclass(frozen=True)
class WaveField:
    """The response of :func:`~cochlea.solvers.wave_field.wave_field` per unit stapes velocity.

    Attributes
    ----------
    x : ndarray (nx,)
        Segment centres, m.
    forward, backward : ndarray (nx, m)
        The tracked waves' amplitudes on each segment's left face (for the unit-norm
        ``phi`` of :class:`cochlea.solvers.wfe.Waves`), Pa s/m per unit stapes velocity:
        the transfer's own, or the Galerkin field's state read in the waves (Eq. 36).
    w : ndarray (nx, n_plate)
        Plate displacements (Eq. 24), m and rad per unit stapes velocity (m/s).
    v_bm : ndarray (nx,)
        Modal BM velocity (Eq. 22), m/s per unit stapes velocity.
    impedance : complex
        The mean pressure over the stapes face per unit stapes velocity, Pa s/m.
    segments : Segments
        The segments the waves are of.
    method : str
        The reduced model, one of :data:`METHODS`.
    """

    x: np.ndarray
    forward: np.ndarray
    backward: np.ndarray
    w: np.ndarray
    v_bm: np.ndarray
    impedance: complex
    segments: Segments
    method: str = "galerkin"

    def __post_init__(self) -> None:
        _freeze(self, ("x", "forward", "backward", "w", "v_bm"))
        nx, m = self.forward.shape
        _check_shapes(self, (("x", (nx,)), ("backward", (nx, m)), ("v_bm", (nx,))))


def _transfers(waves):
    """``M(n)`` of every face but the last, as its four ``(nx - 1, m, m)`` blocks."""
    phi, qf, qb, norm = waves.phi, waves.q_forward, waves.q_backward, waves.norm
    lam = waves.lam[:-1, None, :]
    phi_t, qf_t, qb_t = (np.swapaxes(a[1:], 1, 2) for a in (phi, qf, qb))

    def read(p, q):     # states (nx-1, n_face, m) in the next segment's waves (Eq. 36)
        pq = phi_t @ q
        return (qb_t @ p - pq) / norm[1:, :, None], (pq - qf_t @ p) / norm[1:, :, None]

    ff, bf = read(lam * phi[:-1], lam * qf[:-1])       # a forward wave across its segment
    fb, bb = read(phi[:-1] / lam, qb[:-1] / lam)       # a backward one
    return ff, fb, bf, bb


def _first_waves(seg: Segments, first=None):
    """All the waves of the first segment (the dense WFE of the stapes' end): ``first`` if
    given (checked to be of ``seg``'s first segment), else computed."""
    if first is not None:
        check_instance("first", first, Waves, "the Waves of cochlea.wfe.analyse")
        fs = first.segments
        if (first.lam.shape != (1, seg.mesh.n_face) or fs.mesh != seg.mesh
                or fs.model != seg.model or fs.frequency != seg.frequency
                or fs.x[0] != seg.x[0]):
            raise ValueError("first must hold all the waves of the first of these segments "
                             "(analyse(..., method='dense') of that segment alone)")
        return first
    return analyse(with_plate(seg.model, seg, centres=seg.x[:1]), method="dense")


def _kept(base, waves, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Which of the first segment's waves (``base``) are the ``m`` tracked ones, by lambda,
    and the phase that makes each: ``waves.phi[0][:, j] = scale[j] * base.phi[0][:, which[j]]``."""
    which = np.array([np.argmin(np.abs(base.lam[0] - waves.lam[0, j])) for j in range(m)])
    scale = np.einsum("kj,kj->j", waves.phi[0].conj(), base.phi[0][:, which])
    if len(set(which)) < m or np.any(np.abs(np.abs(scale) - 1) > 1e-6):
        raise RuntimeError(f"the {m} tracked waves of the first segment are not {m} distinct "
                           "waves of its full set (a degenerate pair?): ask for fewer pairs")
    return which, scale


def _launched(seg: Segments, waves, m: int, first=None) -> np.ndarray:
    """``(nx, n_face)``: on each face the near field that the stapes drive launches in the
    first segment's other forward waves, carried as a uniform guide carries them
    (``sum_d a_d lambda_d^n phi_d``), each face's scaled to its largest term."""
    base = _first_waves(seg, first)
    others = np.setdiff1d(np.arange(seg.mesh.n_face), _kept(base, waves, m)[0])
    a = np.linalg.solve(base.q_forward[0], stapes_flux(seg.model, seg.frequency, seg.mesh))
    lam, phi = base.lam[0, others], base.phi[0][:, others]
    with np.errstate(divide="ignore"):                 # a wave the drive does not launch
        logs = np.arange(seg.mesh.nx)[:, None] * np.log(lam) + np.log(a[others].astype(complex))
    logs -= logs.real.max(axis=1, keepdims=True)
    return np.exp(logs) @ phi.T


def _times(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``a @ v[n]`` for every ``n`` as one product: ``a`` (k, k), ``v`` (nx, k, r)."""
    nx, k, r = v.shape
    return (a @ v.transpose(1, 0, 2).reshape(k, nx * r)).reshape(-1, nx, r).transpose(1, 0, 2)


def _band_solve(diag: np.ndarray, upper: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """:func:`cochlea.solvers.fe.block_tridiagonal_solve`'s system (``diag`` (n, r, r),
    ``upper`` (n - 1, r, r), lower blocks their transposes, ``rhs`` (n, r)) as one band
    matrix of half-bandwidth ``2 r - 1``, solved by LAPACK ``gbsv`` (partial pivoting within
    the band): for small blocks one call instead of one for each block row."""
    n, r, _ = diag.shape
    w = 2 * r - 1
    ab = np.zeros((3 * w + 1, n * r), dtype=complex)   # rows 0..w-1: gbsv's fill-in
    a, b = np.meshgrid(np.arange(r), np.arange(r), indexing="ij")
    i = np.arange(n)[:, None, None] * r + a            # A[i, j] at ab[2w + i - j, j]
    j = np.arange(n)[:, None, None] * r + b
    ab[2 * w + i - j, j] = diag
    ab[2 * w - r + i[:-1] - j[:-1], j[:-1] + r] = upper
    ab[2 * w + r + j[:-1] - i[:-1], i[:-1]] = upper    # A[j + r, i]: the lower block
    x, info = _gbsv(w, w, ab, rhs.reshape(-1), overwrite_ab=True)[2:]
    if info:
        raise np.linalg.LinAlgError(f"the Galerkin system is singular (gbsv info {info})")
    return x.reshape(n, r)


def _galerkin(seg: Segments, waves, m: int, first=None):
    """The Galerkin model's face pressures ``(nx + 1, n_face)`` and its wave amplitudes."""
    mesh = seg.mesh
    nf, nx, nb = mesh.n_face, mesh.nx, mesh.ny_bm + 1
    nodes = mesh.bm_face_nodes
    phi = waves.phi
    beside = np.concatenate([phi[1:2], phi[:-1]])      # face 0: the first two segments'
    # both segments' shapes and the stapes' near field, orthonormalised (all the face's
    # directions if 2 m + 1 >= n_face)
    v = np.linalg.qr(np.concatenate([phi, beside, _launched(seg, waves, m, first)[:, :, None]],
                                    axis=2))[0]
    vb = v[:, nodes]                                   # (nx, n_bm, r) on the BM's nodes
    vt, vbt = np.swapaxes(v, 1, 2), np.swapaxes(vb, 1, 2)
    f = seg.fluid.astype(complex)
    ll, rr, lr = f[:nf, :nf], f[nf:, nf:], f[:nf, nf:]
    bm = seg.bm
    diag = vt @ _times(ll, v) + vbt @ bm[:, :nb, :nb] @ vb
    diag[1:] += vt[1:] @ _times(rr, v[1:]) + vbt[1:] @ bm[:-1, nb:, nb:] @ vb[1:]
    upper = vt[:-1] @ _times(lr, v[1:]) + vbt[:-1] @ bm[:-1, :nb, nb:] @ vb[1:]
    rhs = np.zeros((nx, v.shape[2]), dtype=complex)
    rhs[0] = vt[0] @ stapes_flux(seg.model, seg.frequency, mesh)
    c = _band_solve(diag, upper, rhs)
    p = np.concatenate([np.einsum("nkr,nr->nk", v, c), np.zeros((1, nf), dtype=complex)])
    # the state [p; q] on each segment's left face, q = D~_LL p_L + D~_LR p_R, in the waves
    q = p[:-1] @ ll.T + p[1:] @ lr.T
    q[:, nodes] += (np.einsum("nij,nj->ni", bm[:, :nb, :nb], p[:-1, nodes])
                    + np.einsum("nij,nj->ni", bm[:, :nb, nb:], p[1:, nodes]))
    forward, backward = waves.amplitudes(p[:-1], q)
    return p, forward, backward


def _transfer(seg: Segments, waves, m: int, first=None):
    """The transfer model's face pressures on the stapes face ``(n_face,)``, its wave
    amplitudes ``(nx, m)`` each, and the plate displacements ``(nx, n_plate)``."""
    model, frequency, mesh = seg.model, seg.frequency, seg.mesh
    ff, fb, bf, bb = _transfers(waves)
    nx, lam = mesh.nx, waves.lam
    rho = np.empty((nx, m, m), dtype=complex)
    rho[-1] = np.diag(-lam[-1] ** 2)                   # p = 0 on the helicotrema face
    for n in range(nx - 2, -1, -1):                    # LAPACK directly: 2 us, not 12
        r = rho[n + 1]
        rho[n], info = _gesv(bb[n] - r @ fb[n], r @ ff[n] - bf[n])[2:]
        if info:
            raise np.linalg.LinAlgError(f"the Riccati recursion is singular at segment {n}")
    # the stapes face, in all the first segment's waves (the tracked ones matched by lambda)
    base = _first_waves(seg, first)
    phi0, qf0, qb0 = base.phi[0], base.q_forward[0], base.q_backward[0]
    which, scale = _kept(base, waves, m)
    back = np.zeros((mesh.n_face, mesh.n_face), dtype=complex)
    back[np.ix_(which, which)] = rho[0] * scale[None, :] / scale[:, None]
    a0 = np.linalg.solve(qf0 + qb0 @ back, stapes_flux(model, frequency, mesh))
    forward = np.empty((nx, m), dtype=complex)
    forward[0] = scale * a0[which]
    for n in range(nx - 1):
        forward[n + 1] = (ff[n] + fb[n] @ rho[n]) @ forward[n]
    backward = np.einsum("nij,nj->ni", rho, forward)
    phi = waves.phi
    lam_ = lam[:, None, :]
    w = (seg.bm_displacement(phi * forward[:, None, :], lam_ * phi * forward[:, None, :])
         + seg.bm_displacement(phi * backward[:, None, :], phi * backward[:, None, :] / lam_))
    return phi0 @ (a0 + back @ a0), forward, backward, w.sum(axis=2)


@limit_threads
def wave_field(model: BoxModel | Segments, frequency: float | None = None,
               mesh: Mesh | None = None, *, pairs: int = 2,
               method: str = "galerkin", first: Waves | None = None) -> WaveField:
    """The response to a unit stapes velocity from ``pairs`` WFE wave pairs (module).

    Parameters
    ----------
    model : BoxModel or Segments
        The model, or its segments (then without ``frequency`` and ``mesh``), as for
        :func:`cochlea.solvers.fe.solve`.
    frequency : float
        Hz.
    mesh : Mesh, optional
        The paper's ``Mesh()`` by default.
    pairs : int
        How many wave pairs are kept (the least attenuated, tracked), 1 to ``n_face - 2``.
    method : str
        The reduced model, :data:`METHODS`: ``"galerkin"`` (default), each face's pressure
        in the kept waves' shapes of the segments beside it and the stapes' near field, and
        the segments' equations projected on them; ``"transfer"``, the kept waves'
        amplitudes carried across the faces by the left eigenvectors (module docstring).
    first : Waves, optional
        All the waves of the first segment (:func:`cochlea.solvers.wfe.analyse` of it alone,
        ``method="dense"``), if already computed: both models meet the stapes in them.

    Returns
    -------
    WaveField

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, fe
    >>> from cochlea.solvers.wave_field import wave_field
    >>> model, mesh = BoxModel(bm_mass=0.2), Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> res = fe.solve(model, 1000.0, mesh)
    >>> peak = abs(res.v_bm).max()
    >>> for method in ("galerkin", "transfer"):     # the BM velocity's error, of its peak
    ...     field = wave_field(model, 1000.0, mesh, method=method)
    ...     print(method, f"{abs(field.v_bm - res.v_bm).max() / peak:.0e}")
    galerkin 7e-08
    transfer 4e-03
    """
    seg = resolve(model, frequency, mesh, "wave_field")
    model, mesh = seg.model, seg.mesh
    m = check_integer("pairs", pairs, 1, mesh.n_face - 2)
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    waves = analyse(seg, n_waves=m)
    area = cross_section(model, mesh).face_area
    if method == "galerkin":
        p, forward, backward = _galerkin(seg, waves, m, first)
        p0, w = p[0], seg.bm_displacement(p[:-1], p[1:])
    else:
        p0, forward, backward, w = _transfer(seg, waves, m, first)
    return WaveField(x=seg.x, forward=_seal(forward), backward=_seal(backward), w=_seal(w),
                     v_bm=_seal(seg.modal_velocity(w)), impedance=complex(area @ p0 / area.sum()),
                     segments=seg, method=method)
