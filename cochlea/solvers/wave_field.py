"""The response to the stapes from a few WFE wave pairs alone: a reduced model, no FE.

A guide whose sections change slowly along ``x`` is, segment by segment, a uniform guide:
each segment ``n`` has its waves (Eqs. 26-33), and across the face between segments ``n``
and ``n + 1`` the state ``[p; q]`` that segment ``n``'s waves leave is read in segment
``n + 1``'s waves by the closed-form left eigenvectors (Eq. 36). Kept to the ``m`` least
attenuated wave pairs (tracked along ``x``: the slow wave, then the evanescent waves that
carry its near field), this gives each face a ``2m x 2m`` transfer of the amplitudes
``(a+, a-)`` (on each segment's left face):

    a(n + 1) = M(n) a(n),   M = [[M++, M+-], [M-+, M--]],

whose off-diagonal blocks are the taper's coupling of forward and backward waves (zero in
a uniform guide, where ``M`` is ``diag(lambda, 1 / lambda)``). The backward amplitudes
follow from the forward ones by a reflection matrix, ``a- = Rho(n) a+``, computed from the
helicotrema down (a Riccati recursion, stable in that direction):

    Rho(n) = (M--(n) - Rho(n + 1) M+-(n))^-1 (Rho(n + 1) M++(n) - M-+(n)),

starting at the last segment from ``p = 0`` on the helicotrema face (``a-_j = -lambda_j^2
a+_j``: forward and backward waves share their face pressures). On the stapes face the
drive (a uniform stapes velocity, the flux ``q_s``) is met in all the first segment's waves,
with the ``m`` tracked ones coming back through ``Rho(0)``:

    (Q+ + Q- Rho_0) a+ = q_s,    P(0) = w^T Phi (a+ + Rho_0 a+),

``w`` the face's area weights over its area; the forward amplitudes are then carried up,
``a+(n + 1) = (M++(n) + M+-(n) Rho(n)) a+(n)``, and the plate displacements follow from the
waves' face pressures (Eq. 24). It costs one WFE (:func:`cochlea.solvers.wfe.analyse` with
``n_waves=m``). With ``m = 1`` it is the slow wave and its reflection by the taper; the near
field of the next pair is what a scattering calculation near the slow wave's peak needs
(:func:`cochlea.extensions.emission.born_kernel`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..base.blas import limit_threads
from ..base.validation import _check_shapes, _freeze, _seal, check_integer
from ..discretisation.section import cross_section
from ..discretisation.segments import Segments, resolve, segment_stiffness, stapes_flux
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from .wfe import analyse

__all__ = ["WaveField", "wave_field"]

_gesv = scipy.linalg.lapack.get_lapack_funcs(("gesv",), dtype=np.complex128)[0]


@dataclass(frozen=True)
class WaveField:
    """The response of :func:`~cochlea.solvers.wave_field.wave_field` per unit stapes velocity.

    Attributes
    ----------
    x : ndarray (nx,)
        Segment centres, m.
    forward, backward : ndarray (nx, m)
        The tracked waves' amplitudes on each segment's left face (for the unit-norm
        ``phi`` of :class:`cochlea.solvers.wfe.Waves`), Pa s/m per unit stapes velocity.
    w : ndarray (nx, n_plate)
        Plate displacements (Eq. 24), m and rad per unit stapes velocity (m/s).
    v_bm : ndarray (nx,)
        Modal BM velocity (Eq. 22), m/s per unit stapes velocity.
    impedance : complex
        The mean pressure over the stapes face per unit stapes velocity, Pa s/m.
    segments : Segments
        The segments the waves are of.
    """

    x: np.ndarray
    forward: np.ndarray
    backward: np.ndarray
    w: np.ndarray
    v_bm: np.ndarray
    impedance: complex
    segments: Segments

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


@limit_threads
def wave_field(model: BoxModel | Segments, frequency: float | None = None,
               mesh: Mesh | None = None, *, pairs: int = 2) -> WaveField:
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
        How many wave pairs are kept (the least attenuated, tracked), 1 to ``n_face``.

    Returns
    -------
    WaveField

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, fe
    >>> from cochlea.solvers.wave_field import wave_field
    >>> model, mesh = BoxModel(bm_mass=0.2), Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> field = wave_field(model, 1000.0, mesh)
    >>> res = fe.solve(model, 1000.0, mesh)
    >>> bool(abs(field.v_bm - res.v_bm).max() < 0.01 * abs(res.v_bm).max())
    True
    """
    seg = resolve(model, frequency, mesh, "wave_field")
    model, frequency, mesh = seg.model, seg.frequency, seg.mesh
    m = check_integer("pairs", pairs, 1, mesh.n_face)
    waves = analyse(seg, n_waves=m)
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
    base = analyse(segment_stiffness(model, frequency, mesh,
                                     centres=mesh.x_centres(model)[:1]), method="dense")
    phi0, qf0, qb0 = base.phi[0], base.q_forward[0], base.q_backward[0]
    which = np.array([np.argmin(np.abs(base.lam[0] - lam[0, j])) for j in range(m)])
    scale = np.einsum("kj,kj->j", waves.phi[0].conj(), phi0[:, which])  # tracked = scale * base
    if len(set(which)) < m or np.any(np.abs(np.abs(scale) - 1) > 1e-6):
        raise RuntimeError(f"the {m} tracked waves of the first segment are not {m} distinct "
                           "waves of its full set (a degenerate pair?): ask for fewer pairs")
    back = np.zeros((mesh.n_face, mesh.n_face), dtype=complex)
    back[np.ix_(which, which)] = rho[0] * scale[None, :] / scale[:, None]
    a0 = np.linalg.solve(qf0 + qb0 @ back, stapes_flux(model, frequency, mesh))
    area = cross_section(model, mesh).face_area
    impedance = complex(area @ (phi0 @ (a0 + back @ a0)) / area.sum())
    forward = np.empty((nx, m), dtype=complex)
    forward[0] = scale * a0[which]
    for n in range(nx - 1):
        forward[n + 1] = (ff[n] + fb[n] @ rho[n]) @ forward[n]
    backward = np.einsum("nij,nj->ni", rho, forward)
    phi = waves.phi
    lam_ = lam[:, None, :]
    w = (seg.bm_displacement(phi * forward[:, None, :], lam_ * phi * forward[:, None, :])
         + seg.bm_displacement(phi * backward[:, None, :], phi * backward[:, None, :] / lam_))
    w = w.sum(axis=2)
    return WaveField(x=seg.x, forward=_seal(forward), backward=_seal(backward), w=_seal(w),
                     v_bm=_seal(seg.modal_velocity(w)), impedance=impedance, segments=seg)
