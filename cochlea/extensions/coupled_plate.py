"""The BM as an orthotropic plate joined along x: waves and FE model.

The paper's BM is locally reacting: its plate slices are not joined along x. Joined into the
orthotropic strip of :mod:`cochlea.extensions.plate_strip` (stiffness ratio ``e = D_x / D_y``,
Huber's twisting term ``2 sqrt(e) D_y w_xy^2``, simply supported edges), a wave
``w = W(y) exp(-i k x)``, ``p = P(y, z) exp(-i k x)`` of a section that is uniform at ``x``
obeys, with ``K = k^2``, the semi-analytic (SAFE) equations of the cross-section
(:mod:`cochlea.solvers.semi_analytic` is their ``e = 0`` case):

    plate:  D~ [Kb + 2 sqrt(e) K Gb + e K^2 Mb] W - w^2 m Mb W + c S P = 0
    fluid:  [Kyz - k0^2 Myz + K Myz] P + rho w^2 S^T W = 0

``Kb = int W''^2``, ``Gb = int W'^2``, ``Mb = int W^2`` over the cubic Hermite beam
elements across the BM (the ACM plate's x-uniform motions), ``D~ = kappa(x, w) / kappa_r``
the plate's complex bending stiffness from the partition
(:func:`cochlea.model.partition.plate_stiffness`), ``c = model.chambers``. It is a quadratic
eigenproblem in ``K``, solved in companion form (LAPACK ``zggev``); the forward roots are
``k = sqrt(K)`` with ``Im k <= 0``. In vacuo its plate wave is the strip's closed form
(:func:`cochlea.extensions.plate_strip.closed_form`).

This is the ``Delta -> 0`` limit of the WFE with the plate's unknowns on the face. Along
the whole, non-uniform cochlea the joined plate is built by :func:`segments`: each segment's
face carries the pressures *and* the plate edge's ``w, dw/dx, dw/dy`` (:class:`Faces`, the
plate simply supported along its long edges and at both ends), and

* :func:`solve` joins them into the full FE model (the block-tridiagonal elimination of
  :func:`cochlea.solvers.fe.block_tridiagonal_solve`), with :func:`power_balance`;
* :func:`analyse` computes each segment's waves (a pencil of size ``m + n_odd`` for the
  face's ``m`` unknowns, ``n_odd`` of them the rotations ``dw/dx`` that change sign under the
  segment's mirror) and tracks them along x as :func:`cochlea.solvers.wfe.analyse` does;
* :func:`decompose` splits the FE response into them (Eqs. 33-38).

:func:`faces_of` puts the paper's condensed segments (ratio 0: the slices not joined) into
the same form, so that the same three functions reproduce :func:`cochlea.solvers.fe.solve`,
:func:`cochlea.solvers.wfe.analyse` and :func:`cochlea.solvers.decomposition.decompose` to
round-off.

Examples
--------
>>> from cochlea import BoxModel, coupled_plate, semi_analytic
>>> m = BoxModel(bm_mass=0.2, stiffness_mass=0.644)
>>> k = coupled_plate.wavenumbers(m, 1000.0, 10e-3, 0.0)
>>> bool(abs(k[0] / semi_analytic.wavenumbers(m, 1000.0, 10e-3)[0] - 1) < 1e-6)   # e = 0: SAFE
True
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..base.blas import limit_threads
from ..base.validation import (
    _check_shapes,
    _freeze,
    _seal,
    check_array,
    check_frequency,
    check_index,
    check_instance,
    check_integer,
    check_positions,
    check_real,
)
from ..discretisation.elements import bm_slice, linear_1d
from ..discretisation.section import cross_section
from ..discretisation.segments import Segments, plate_modes, radial_eigenvalue, stapes_flux
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from ..model.partition import plate_stiffness
from ..solvers.decomposition import Decomposition
from ..solvers.fe import _plate_loss, block_tridiagonal_solve
from ..solvers.wfe import AliasingWarning
from ..solvers.wfe_eigen import _eig, _forward_lambda, _forward_waves, _track
from .plate_strip import _slice, closed_form

__all__ = ["beam_matrices", "wavenumbers", "wfe_wavenumbers", "propagating",
           "propagating_waves", "Faces", "segments", "faces_of", "Response", "solve",
           "power_balance", "FaceWaves", "analyse", "decompose", "flexural_wavenumber"]


def beam_matrices(bm_width: float, n_elements: int):
    """``Kb = int W''^2``, ``Gb = int W'^2``, ``Mb = int W^2`` of cubic Hermite beams.

    ``n_elements`` equal elements across ``bm_width`` (m), DOFs ``(W, dW/dy)`` per node with
    ``W = 0`` at both ends (simple supports), in the order of
    :attr:`cochlea.discretisation.elements.BMSlice.uniform`. Also returns the fluid coupling
    ``int N_beam N_fluid dy`` to the ``n_elements + 1`` linear fluid nodes (m). Units:
    1/m³, 1/m, m (for the ``W`` DOFs; one more power of m per rotation).

    Examples
    --------
    >>> kb, gb, mb, s = beam_matrices(0.3e-3, 4)
    >>> kb.shape, s.shape
    ((8, 8), (8, 5))
    >>> lowest = scipy.linalg.eigh(kb, mb, eigvals_only=True)[0]
    >>> round(float(lowest / (np.pi / 0.3e-3) ** 4), 2)           # (pi / B)^4
    1.0
    """
    b = check_real("bm_width", bm_width, 0.0, open_low=True)
    ny = int(n_elements)
    if ny < 1:
        raise ValueError(f"n_elements must be >= 1, got {n_elements!r}")
    h = b / ny
    ke = np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                   [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]]) / h**3
    ge = np.array([[36, 3 * h, -36, 3 * h], [3 * h, 4 * h * h, -3 * h, -h * h],
                   [-36, -3 * h, 36, -3 * h], [3 * h, -h * h, -3 * h, 4 * h * h]]) / (30 * h)
    me = np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                   [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]]
                  ) * h / 420
    # int N_hermite N_linear dy on one element: linear functions (1 - t), t
    se = np.array([[7, 3], [h, 2 * h / 3], [3, 7], [-2 * h / 3, -h]]) * h / 20
    n = 2 * (ny + 1)
    kb, gb, mb, s = (np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n)),
                     np.zeros((n, ny + 1)))
    for e in range(ny):
        dofs = np.arange(2 * e, 2 * e + 4)
        for big, small in ((kb, ke), (gb, ge), (mb, me)):
            big[np.ix_(dofs, dofs)] += small
        s[np.ix_(dofs, [e, e + 1])] += se
    keep = np.array([i for i in range(n) if i not in (0, 2 * ny)])
    return (kb[np.ix_(keep, keep)], gb[np.ix_(keep, keep)], mb[np.ix_(keep, keep)],
            s[keep])


def _section_inputs(model, frequency, x, ratio, mesh):
    """The public functions' common arguments, validated: ``(omega rad/s, x m, ratio, mesh)``."""
    check_instance("model", model, BoxModel)
    omega = 2 * math.pi * check_frequency(frequency)
    x = float(check_positions(x, model.length)[0])
    e = check_real("ratio", ratio, 0.0)
    mesh = Mesh() if mesh is None else check_instance("mesh", mesh, Mesh)
    mesh.check_fits(model)
    return omega, x, e, mesh


@limit_threads
def wavenumbers(model: BoxModel, frequency: float, x: float, ratio: float,
                mesh: Mesh | None = None) -> np.ndarray:
    """Forward wavenumbers (``Im k <= 0``) of the coupled section at ``x``, rad/m.

    Least attenuated first. ``x`` in m (the section is uniform with the model's properties
    there); ``ratio`` ``e = D_x / D_y``, finite and ``>= 0`` (0: the locally reacting BM,
    :func:`cochlea.solvers.semi_analytic.wavenumbers`); ``mesh`` (default ``Mesh()``) sets the
    cross-section grid and the beam elements across the BM (``ny_bm``); ``frequency`` in Hz.
    """
    omega, x, e, mesh = _section_inputs(model, frequency, x, ratio, mesh)
    kb, gb, mb, sb = beam_matrices(model.bm_width, mesh.ny_bm)
    kappa_r = scipy.linalg.eigh(kb, mb, eigvals_only=True)[0]
    d = complex(plate_stiffness(model, x, frequency)) / kappa_r
    cs = cross_section(model, mesh)
    nb, nf = len(kb), mesh.n_face
    s = np.zeros((nb, nf))
    s[:, mesh.bm_face_nodes] = sb
    k0sq = (omega / model.sound_speed) ** 2
    q0 = np.block([[d * kb - omega**2 * model.bm_mass * mb, model.chambers * s],
                   [model.rho * omega**2 * s.T, cs.stiffness - k0sq * cs.mass]])
    z = np.zeros((nb, nf))
    q1 = np.block([[2 * math.sqrt(e) * d * gb, z], [z.T, cs.mass]])
    q2 = np.block([[e * d * mb, z], [z.T, np.zeros((nf, nf))]])
    # balance: K in units of (pi / B)^2, then rows and columns of the three matrices
    # equilibrated together (the plate's entries are ~1e14 times the fluid's)
    ks = (math.pi / model.bm_width) ** 2
    q0, q1, q2 = _balanced([q0, ks * q1, ks**2 * q2])
    if e == 0:                                   # linear in K
        ab = scipy.linalg.eigvals(q0, -q1, homogeneous_eigvals=True)
    else:
        # quadratic in K only in the plate's unknowns b (q2 is zero elsewhere): linearised
        # with v = K b, the pencil of (b, f, v), n + nb unknowns instead of the companion
        # form's 2 n (whose other n - nb roots are all infinite)
        zb, zf = np.zeros((nb, nb)), np.zeros((nb, nf))
        a = np.block([[q0, np.vstack([zb, zf.T])], [np.zeros((nb, nb + nf)), np.eye(nb)]])
        b = np.block([[q1, np.vstack([q2[:nb, :nb], zf.T])],
                      [-np.eye(nb), zf, zb]])
        ab = scipy.linalg.eigvals(a, -b, homogeneous_eigvals=True)
    # the singular right-hand matrix's infinite roots (beta ~ 0 to round-off) are dropped
    alpha, beta = ab
    finite = np.abs(beta) > 1e-10 * np.abs(alpha)
    k2 = ks * alpha[finite] / beta[finite]
    k = np.sqrt(k2.astype(complex))
    k = np.where(k.imag > 0, -k, k)
    # undamped (in vacuo, lossless fluid) propagating roots, Im k = 0 to round-off: Re k > 0
    real = np.abs(k.imag) <= 1e-9 * np.abs(k)
    k = np.where(real & (k.real < 0), -k, k)
    return k[np.argsort(-k.imag, kind="stable")]


def _balanced(qs):
    """Rows, then columns, of the matrices ``qs`` equilibrated together (same eigenvalues)."""
    r = 1 / np.max([np.abs(q).max(axis=1) for q in qs], axis=0)
    qs = [r[:, None] * q for q in qs]
    c = 1 / np.max([np.abs(q).max(axis=0) for q in qs], axis=0)
    return [q * c[None, :] for q in qs]


@limit_threads
def wfe_wavenumbers(model: BoxModel, frequency: float, x: float, ratio: float,
                    mesh: Mesh | None = None, length: float | None = None) -> np.ndarray:
    """Forward WFE wavenumbers of one segment with the joined plate's unknowns on its faces.

    The segment of :func:`segments` at ``x`` (length ``Delta``, the model's section there,
    taken as uniform), its face unknowns the pressures *and* the plate edge's ``w, dw/dx,
    dw/dy``, its waves those of :func:`analyse` (the pencil of ``_pairs``);
    ``k = i log(lambda) / Delta``, ``|lambda| < 1``, least attenuated first. Arguments as
    :func:`wavenumbers` (``ratio > 0``); ``length`` ``Delta`` in m, default
    ``B / (2 ny_bm)``. As ``Delta -> 0`` the roots converge to :func:`wavenumbers` at second
    order.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> m = BoxModel(bm_mass=0.2, stiffness_mass=0.644)
    >>> k = wfe_wavenumbers(m, 1000.0, 10e-3, 0.1)
    >>> bool(abs(k[0] / wavenumbers(m, 1000.0, 10e-3, 0.1)[0] - 1) < 1e-3)
    True
    """
    _, x, e, mesh = _section_inputs(model, frequency, x, ratio, mesh)
    delta = (model.bm_width / (2 * mesh.ny_bm) if length is None
             else check_real("length", length, 0.0, open_low=True))
    k = _pairs(segments(model, frequency, e, mesh, centres=[x], length=delta))[0][0]
    return k[np.argsort(-k.imag, kind="stable")]


def propagating(k, per_wavelength: float = 1.0) -> np.ndarray:
    """Which waves propagate: those losing less than ``per_wavelength`` nepers a wavelength.

    ``2 pi |Im k| / Re k < per_wavelength`` with ``Re k > 0``; ``k`` in rad/m (any shape),
    ``per_wavelength`` > 0 (1: the amplitude falls by less than a factor ``e`` over a
    wavelength).

    Examples
    --------
    >>> propagating([100 - 1j, 1 - 100j]).tolist()
    [True, False]
    """
    k = np.asarray(k, dtype=complex)
    per_wavelength = check_real("per_wavelength", per_wavelength, 0.0, open_low=True)
    return (k.real > 0) & (2 * math.pi * np.abs(k.imag) < per_wavelength * k.real)


@limit_threads
def propagating_waves(model: BoxModel, frequency: float, x, ratio: float,
                      mesh: Mesh | None = None, n_waves: int = 2) -> np.ndarray:
    """The propagating waves (:func:`propagating`) at each position, rad/m, NaN if fewer.

    Returns ``(len(x), n_waves)``, each row's propagating wavenumbers by increasing
    ``Re k``; ``x`` in m (each position a uniform section, :func:`wavenumbers`).

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> k = propagating_waves(BoxModel(bm_mass=0.2, stiffness_mass=0.644), 1e3,
    ...                       [5e-3, 30e-3], 0.0)
    >>> k.shape, bool(np.isfinite(k[0, 0])), bool(np.isnan(k[1, 0]))   # slow wave basally
    ((2, 2), True, True)
    """
    x = check_positions(x, check_instance("model", model, BoxModel).length)
    n_waves = int(n_waves)
    out = np.full((len(x), n_waves), np.nan + 0j)
    for i, xi in enumerate(x):
        k = wavenumbers(model, frequency, float(xi), ratio, mesh)
        k = np.sort_complex(k[propagating(k)])[:n_waves]
        out[i, :len(k)] = k
    return out


# ---- the joined plate along the whole cochlea: segments, FE, WFE, decomposition ----------


@dataclass(frozen=True)
class Faces:
    """Segments whose face carries pressures *and* plate DOFs, for FE, WFE and decomposition.

    Each segment ``n`` has the dynamic stiffness :meth:`dense` ``(n)`` (complex symmetric)
    on its left-face then right-face unknowns, each face ``[p (n_face pressures, Pa); u (the
    plate edge's free w, dw/dx, dw/dy, scaled)]``: a part ``common`` to all segments plus
    ``varying[n]`` on the unknowns ``vary``. Built by :func:`segments` (the plate
    joined along x) or :func:`faces_of` (the paper's condensed, locally reacting segments,
    whose face holds the pressures only).

    Attributes
    ----------
    model, mesh, frequency, ratio
        ``frequency`` in Hz, ``ratio`` ``e = D_x / D_y`` (0 for :func:`faces_of`).
    x : ndarray (n,)
        Segment centres, m.
    delta : float
        Segment length, m.
    common : ndarray (2 m, 2 m)
        The part of every segment's dynamic stiffness (Eqs. 15, 16, 18; the plate rows
        times ``rho w^2 / c`` so that it is symmetric) that is the same for all: the fluid,
        and the plate-fluid coupling; ``m`` unknowns a face.
    vary : ndarray of int (n_v,)
        The segment unknowns ``varying`` acts on: some of the left face's, then the same of
        the right face's (``vary[n_v/2:] = vary[:n_v/2] + m``).
    varying : ndarray (n, n_v, n_v)
        Each segment's own part: its plate slice (or, condensed, its BM's load).
    sums_common : ndarray (m, m)
        The common part of ``D_LL + D_LR``, its fluid part ``(Delta/2)(Kyz - k0^2 Myz)``
        formed directly (no cancellation for long waves, as
        :func:`cochlea.solvers.wfe.face_blocks`).
    odd : ndarray of int
        Face unknowns that change sign under the mirror ``x -> -x`` (the plate's dw/dx).
    fixed_first, fixed_last : ndarray of int
        Face unknowns held at zero on the stapes face (x = 0) and the helicotrema face
        (x = L).
    drive : ndarray (m,)
        Load on the stapes face for a unit stapes velocity (the nodal flux, Pa m).
    recovery : ndarray (n, n_plate, 2 m)
        The slice's plate DOFs (m and rad) from the segment's unknowns (Eq. 24).
    modal : ndarray (n_plate,)
        ``s`` with ``v_BM = 2 i w s^T w(n)`` (Eq. 22).
    plate : ndarray (n_plate, n_plate)
        The slice's stiffness for a unit bending stiffness (N m) on those DOFs.
    loss : ndarray (n,)
        ``Im`` of each slice's complex bending stiffness, N m (``D(n) eta`` passively).

    The arrays are read-only (``ValueError`` on writing); writable arrays given by a caller
    are copied first. Their shapes are checked.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)     # the FE figures' reading
    >>> f = segments(model, 1e3, 1.0, Mesh(nx=512, ny_bm=2, ny_rest=1, nz=1))
    >>> f.common.shape, f.varying.shape, f.vary.tolist()  # the plate slices: 2 x 5 DOFs
    ((26, 26), (512, 10, 10), [8, 9, 10, 11, 12, 21, 22, 23, 24, 25])
    >>> d = f.dense([7])[0]
    >>> bool(np.allclose(d, d.T))                                # complex symmetric
    True
    """

    model: BoxModel
    mesh: Mesh
    frequency: float
    ratio: float
    x: np.ndarray
    delta: float
    common: np.ndarray
    vary: np.ndarray
    varying: np.ndarray
    sums_common: np.ndarray
    odd: np.ndarray
    fixed_first: np.ndarray
    fixed_last: np.ndarray
    drive: np.ndarray
    recovery: np.ndarray
    modal: np.ndarray
    plate: np.ndarray
    loss: np.ndarray

    def __post_init__(self) -> None:
        _freeze(self, ("x", "common", "vary", "varying", "sums_common", "odd", "fixed_first",
                       "fixed_last", "drive", "recovery", "modal", "plate", "loss"))
        n, m = len(self.x), self.sums_common.shape[-1]
        p, nv = self.modal.shape[0], len(self.vary)
        _check_shapes(self, (("common", (2 * m, 2 * m)), ("sums_common", (m, m)),
                             ("varying", (n, nv, nv)), ("drive", (m,)),
                             ("recovery", (n, p, 2 * m)), ("plate", (p, p)), ("loss", (n,))),
                      f" for {n} segments")
        h = nv // 2
        if nv % 2 or not np.array_equal(self.vary[h:], self.vary[:h] + m):
            raise ValueError(f"vary must be some left-face unknowns then the same of the "
                             f"right face (+ m = {m}), got {self.vary.tolist()}")

    @property
    def omega(self) -> float:
        """Angular frequency, rad/s."""
        return 2 * math.pi * self.frequency

    @property
    def n_unknowns(self) -> int:
        """Unknowns a face, ``m``."""
        return self.sums_common.shape[-1]

    def dense(self, index=slice(None)) -> np.ndarray:
        """The segments' dynamic stiffness ``(n, 2 m, 2 m)`` (``index``: of those only)."""
        varying = self.varying[index]
        d = np.broadcast_to(self.common, (len(varying),) + self.common.shape).astype(complex)
        d[(slice(None), *np.ix_(self.vary, self.vary))] += varying
        return d

    def left_blocks(self, index=slice(None)) -> tuple[np.ndarray, np.ndarray]:
        """``(D_LL, D_LR)`` of the segments, each ``(n, m, m)`` (``index``: of those only)."""
        varying = self.varying[index]
        h, m = len(self.vary) // 2, self.n_unknowns
        ix = (slice(None), *np.ix_(self.vary[:h], self.vary[:h]))
        out = []
        for block, part in ((self.common[:m, :m], varying[:, :h, :h]),
                            (self.common[:m, m:], varying[:, :h, h:])):
            b = np.broadcast_to(block, (len(varying), m, m)).astype(complex)
            b[ix] += part
            out.append(b)
        return out[0], out[1]

    def sums(self, index=slice(None)) -> np.ndarray:
        """``D_LL + D_LR`` of the segments ``(n, m, m)``, formed without cancellation."""
        varying = self.varying[index]
        h = len(self.vary) // 2
        s = np.broadcast_to(self.sums_common, (len(varying),) + self.sums_common.shape)
        s = s.astype(complex)
        left = self.vary[:h]
        s[(slice(None), *np.ix_(left, left))] += varying[:, :h, :h] + varying[:, :h, h:]
        return s

    def slice_dofs(self, u_left: np.ndarray, u_right: np.ndarray, index=None) -> np.ndarray:
        """Plate DOFs of every slice ``(n, n_plate, ...)`` from its faces' unknowns
        ``(n, m, ...)`` (Eq. 24); ``index``: of those segments only (default all)."""
        u = np.concatenate([u_left, u_right], axis=1)
        recovery = self.recovery if index is None else self.recovery[index]
        w = recovery @ u.reshape(u.shape[0], u.shape[1], -1)
        return w.reshape(w.shape[:2] + u.shape[2:])

    def modal_velocity(self, w: np.ndarray) -> np.ndarray:
        """``v_BM = 2 i w s^T w(n)`` (Eq. 22), m/s, from plate DOFs ``(n, n_plate, ...)``."""
        return 2j * self.omega * np.tensordot(self.modal, w, axes=(0, 1))


def _ratio_of(ratio) -> float:
    return check_real("ratio", ratio, 0.0)


@limit_threads
def segments(model: BoxModel, frequency: float, ratio: float, mesh: Mesh | None = None,
             centres=None, length: float | None = None) -> Faces:
    """The segments of the box model with its BM joined along x into one orthotropic plate.

    Each segment is the fluid of :mod:`cochlea.discretisation.segments` and the slice of the
    orthotropic plate of :mod:`cochlea.extensions.plate_strip` under it (ACM elements, ``ny_bm``
    across, strain energy ``(D_y / 2)[e w_xx^2 + w_yy^2 + 2 sqrt(e) w_xy^2]``, Huber's twisting
    term), coupled as in Eqs. (15), (16), (18). Neighbouring slices share their edge's ``w, dw/dx,
    dw/dy``, which stand on the face beside the pressures; nothing is condensed. ``D_y(n)`` is
    calibrated as in :func:`cochlea.discretisation.segments.segment_stiffness` (the slice's radial
    mode has the stiffness of Eq. 12), with the partition's complex stiffness
    (:func:`cochlea.model.partition.plate_stiffness`). The plate rows are multiplied by
    ``rho w^2 / c`` (``c = model.chambers``), which makes each segment's matrix complex
    symmetric, and the plate DOFs are scaled (``w`` by one length, the rotations by it over
    the element width) to the fluid's magnitude.

    Boundary conditions of the plate: simply supported along its two long edges
    (``y = 0, B``: ``w = 0``, as the paper's slices) and at its two ends, the stapes
    (``x = 0``) and the helicotrema (``x = L``): ``w = 0`` (so ``dw/dy = 0``) there, the
    rotation ``dw/dx`` free.

    Parameters
    ----------
    model : BoxModel
    frequency : float
        Hz.
    ratio : float
        ``e = D_x / D_y``, finite and >= 0. At 0 the joined plate's rotations ``dw/dx`` have
        no stiffness: its segments' waves are still those of the locally reacting section
        in the limit ``Delta -> 0`` (:func:`wfe_wavenumbers`), but :func:`solve` refuses it
        (its response has a spurious layer at the stapes); the paper's locally reacting BM
        is :func:`faces_of` of its own segments. A small ratio makes the flexural wave
        short (``|k| ~ e^(-1/4)``): :class:`cochlea.solvers.wfe.AliasingWarning` when the segments
        do not resolve it (:func:`flexural_wavenumber`).
    mesh : Mesh, optional
        Default ``Mesh()``.
    centres : array_like, optional
        Segment centres (m), default the mesh's; each segment is the section there.
    length : float, optional
        Segment length (m), default the mesh's spacing (other values for single-segment
        wave analyses, as :func:`wfe_wavenumbers`).

    Returns
    -------
    Faces

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> mesh = Mesh(nx=512, ny_bm=2, ny_rest=1, nz=1)     # small and fast
    >>> f = segments(BoxModel(bm_mass=0.2, stiffness_mass=0.644), 1e3, 1.0, mesh)
    >>> f.dense().shape, f.n_unknowns, f.odd.tolist()   # 8 pressures, 5 plate DOFs a face
    ((512, 26, 26), 13, [10])
    """
    check_instance("model", model, BoxModel)
    omega = 2 * math.pi * check_frequency(frequency)
    e = check_real("ratio", ratio, 0.0)
    mesh = Mesh() if mesh is None else check_instance("mesh", mesh, Mesh)
    mesh.check_fits(model)
    delta = (mesh.spacing(model) if length is None
             else check_real("length", length, 0.0, open_low=True))
    x = mesh.x_centres(model) if centres is None else check_positions(centres, model.length)
    ny, nf, nodes = mesh.ny_bm, mesh.n_face, mesh.bm_face_nodes
    cs = cross_section(model, mesh)
    kx, mx = linear_1d(delta)
    k0sq = (omega / model.sound_speed) ** 2
    fluid = np.kron(kx, cs.mass) + np.kron(mx, cs.stiffness - k0sq * cs.mass)
    sl = bm_slice(delta, model.bm_width, ny)
    k_e, m_e, nfp = _slice(delta, model.bm_width, ny, e, scaled=False)
    kappa = plate_stiffness(model, x, frequency) / radial_eigenvalue(sl)      # (n,) N m
    if e > 0:
        _check_resolved(model, frequency, e, kappa.real, delta)     # kappa: D_y(n), N m
    a = kappa[:, None, None] * k_e - omega**2 * model.bm_mass * m_e
    # plate DOF scales: w by sigma, rotations by sigma / h (fluid-sized entries)
    comp = sl.free_dofs[:nfp] % 3
    h = model.bm_width / ny
    fold = model.rho * omega**2 / model.chambers
    sigma = math.sqrt(np.abs(fluid).max() / (fold * np.median(np.abs(a).max(axis=(1, 2)))))
    t = np.where(comp == 0, sigma, sigma / h)
    t2 = np.concatenate([t, t])
    m = nf + nfp
    n = len(x)
    pl = np.r_[nf:m, m + nf:2 * m]                        # plate unknowns of the segment
    bm = np.concatenate([nodes, m + nodes])               # the pressures on the BM
    common = np.zeros((2 * m, 2 * m), dtype=complex)
    pp = np.r_[0:nf, m:m + nf]                            # pressure unknowns
    common[np.ix_(pp, pp)] = fluid
    cpl = model.rho * omega**2 * t2[:, None] * sl.coupling         # (2 nfp, 2 (ny + 1))
    common[np.ix_(pl, bm)] = cpl
    common[np.ix_(bm, pl)] = cpl.T
    sums = common[:m, :m] + common[:m, m:]
    sums[:nf, :nf] = (delta / 2) * (cs.stiffness - k0sq * cs.mass)
    plate = fold * (t2[:, None] * a * t2[None, :])
    recovery = np.zeros((2 * nfp, 2 * m))
    recovery[np.arange(2 * nfp), pl] = t2
    ends = nf + np.flatnonzero(comp != 1)                 # w = 0 (so dw/dy = 0) at the ends
    drive = np.zeros(m, dtype=complex)
    drive[:nf] = 1j * omega * model.rho * cs.face_area
    return Faces(
        model=model, mesh=mesh, frequency=float(frequency), ratio=e, x=_seal(x),
        delta=float(delta), common=_seal(common), vary=_seal(pl), varying=_seal(plate),
        sums_common=_seal(sums),
        odd=_seal(nf + np.flatnonzero(comp == 1)), fixed_first=_seal(ends),
        fixed_last=_seal(np.concatenate([np.arange(nf), ends])), drive=_seal(drive),
        recovery=_seal(np.broadcast_to(recovery, (n,) + recovery.shape)),
        modal=_seal(sl.modal), plate=_seal(k_e), loss=_seal(np.imag(kappa)))


def flexural_wavenumber(model: BoxModel, frequency: float, ratio: float, x) -> np.ndarray:
    """The in-vacuo plate's first radial waves at ``x`` (m), rad/m, ``(len(x), 2)``.

    The two forward roots of the strip's closed form
    (:func:`cochlea.extensions.plate_strip.closed_form`) with the plate's radial bending stiffness
    there, ``D_y = Re kappa(x) / (pi / B)^4``: ``[:, 0]`` the flexural wave (propagating above the
    local resonance), ``[:, 1]`` its evanescent partner, whose near field at the plate's ends decays
    over ``1 / |k|``. The fluid's added mass makes the loaded flexural wave shorter still: a lower
    bound on what the mesh must resolve. ``ratio > 0``; ``frequency`` in Hz.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> k = flexural_wavenumber(BoxModel(bm_mass=0.2), 1e3, 1.0, [1e-3, 30e-3])
    >>> bool(k[0, 0].real == 0 and k[1, 0].real > 1e4)   # evanescent basally, then a wave
    True
    """
    check_instance("model", model, BoxModel)
    check_frequency(frequency)
    check_real("ratio", ratio, 0.0, open_low=True)
    x = check_positions(x, model.length)
    d_y = np.real(plate_stiffness(model, x, frequency)) / (math.pi / model.bm_width) ** 4
    return _flexural(model, frequency, ratio, d_y)


def _flexural(model, frequency, e, d_y) -> np.ndarray:
    return np.array([closed_form(e, frequency, model.bm_width, model.bm_mass, float(d))
                     for d in d_y])


def _check_resolved(model, frequency, e, d_y, delta) -> None:
    """Warn (AliasingWarning) if the plate's flexural wave has fewer than 4 segments a
    wavelength, or its evanescent near field decays within ``Delta / pi``.

    Both ``|Re k|`` and the partner's ``|k|`` grow as ``D_y`` falls, so the softest slice
    (``d_y``: each slice's, N m) is the one to check."""
    k = _flexural(model, frequency, e, [np.min(d_y)])
    wave, near = np.abs(k[:, 0].real).max() * delta, np.abs(k[:, 1]).max() * delta
    if wave > np.pi / 2 or near > np.pi:
        warnings.warn(
            f"the joined plate at ratio={e} is not resolved by segments of {delta:.3g} m (in "
            f"vacuo: flexural |Re k| Delta up to {wave:.2f}, bound pi/2; near field "
            f"|k| Delta up to {near:.2f}, bound pi); refine the mesh (nx) or take a larger "
            "ratio", AliasingWarning, stacklevel=3)


def faces_of(seg: Segments) -> Faces:
    """The paper's condensed segments (:func:`cochlea.discretisation.segments.segment_stiffness`) as
    :class:`Faces`: the locally reacting BM, ratio 0, its face the pressures only.

    Through :func:`solve`, :func:`analyse` and :func:`decompose` they give
    :func:`cochlea.solvers.fe.solve`, :func:`cochlea.solvers.wfe.analyse` and
    :func:`cochlea.solvers.decomposition.decompose` to round-off.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, segments as sg
    >>> seg = sg.segment_stiffness(BoxModel(bm_mass=0.2), 1e3, Mesh(nx=256, ny_bm=1,
    ...                            ny_rest=1, nz=1))
    >>> f = faces_of(seg)
    >>> f.n_unknowns, f.odd.size, f.ratio
    (6, 0, 0.0)
    """
    check_instance("seg", seg, Segments, "the Segments of cochlea.segments.segment_stiffness")
    nf = seg.mesh.n_face
    cs = cross_section(seg.model, seg.mesh)
    k0sq = (seg.omega / seg.model.sound_speed) ** 2
    # as cochlea.solvers.wfe.face_blocks: the fluid part of D_LL + D_LR formed directly
    sums = ((seg.mesh.spacing(seg.model) / 2) * (cs.stiffness - k0sq * cs.mass)).astype(complex)
    recovery = np.zeros((seg.n,) + seg.recovery.shape[1:2] + (2 * nf,), dtype=complex)
    recovery[:, :, seg.bm_index] = seg.recovery
    sl = plate_modes(seg.model, seg.mesh)[0]
    return Faces(
        model=seg.model, mesh=seg.mesh, frequency=seg.frequency, ratio=0.0, x=seg.x,
        delta=seg.mesh.spacing(seg.model), common=_seal(seg.fluid.astype(complex)),
        vary=seg.bm_index, varying=seg.bm, sums_common=_seal(sums),
        odd=_seal(np.zeros(0, dtype=int)), fixed_first=_seal(np.zeros(0, dtype=int)),
        fixed_last=_seal(np.arange(nf)),
        drive=_seal(stapes_flux(seg.model, seg.frequency, seg.mesh)),
        recovery=_seal(recovery), modal=seg.modal, plate=_seal(sl.stiffness),
        loss=_seal(_plate_loss(seg)))


def _faces(faces) -> Faces:
    return check_instance("faces", faces, Faces,
                          "the Faces of cochlea.coupled_plate.segments or faces_of")


@dataclass(frozen=True)
class Response:
    """The FE response of :class:`Faces` to a unit stapes velocity (1 m/s).

    Attributes
    ----------
    x : ndarray (n,)
        Segment centres, m.
    v_bm : ndarray (n,)
        Modal BM velocity (Eq. 22), m/s per m/s.
    u : ndarray (n + 1, m)
        Every face's unknowns (pressures Pa, scaled plate DOFs), per m/s.
    w : ndarray (n, n_plate)
        Plate DOFs of each slice (m and rad), per m/s.
    faces : Faces

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)     # the FE figures' reading
    >>> res = solve(segments(model, 1e3, 1.0, Mesh(nx=512, ny_bm=2, ny_rest=1, nz=1)))
    >>> res.u.shape, res.pressure.shape, res.w.shape
    ((513, 13), (513, 8), (512, 10))
    >>> f_l, f_r = res.face_flux()
    >>> bool(np.allclose(f_r[:-1], -f_l[1:]))        # the inner faces are in equilibrium
    True
    """

    x: np.ndarray
    v_bm: np.ndarray
    u: np.ndarray
    w: np.ndarray
    faces: Faces

    def __post_init__(self) -> None:
        _faces(self.faces)
        _freeze(self, ("x", "v_bm", "u", "w"))
        n, m = len(self.faces.x), self.faces.n_unknowns
        _check_shapes(self, (("x", (n,)), ("v_bm", (n,)), ("u", (n + 1, m)),
                             ("w", (n, self.faces.modal.shape[0]))))

    @property
    def pressure(self) -> np.ndarray:
        """Nodal pressures of every face ``(n + 1, n_face)``, Pa per m/s."""
        return self.u[:, :self.faces.mesh.n_face]

    def face_flux(self) -> tuple[np.ndarray, np.ndarray]:
        """Generalised loads ``(f_L(n), f_R(n))`` of every segment, ``dense(n) u``."""
        faces = self.faces
        m, v = faces.n_unknowns, faces.vary
        u = np.concatenate([self.u[:-1], self.u[1:]], axis=1)
        f = u @ faces.common.T
        f[:, v] += np.einsum("nij,nj->ni", faces.varying, u[:, v])
        return f[:, :m], f[:, m:]


@limit_threads
def solve(faces: Faces) -> Response:
    """The FE response of the joined segments to a unit stapes velocity (Eqs. 18-22).

    The segments are joined face to face (``diag = D_RR(n-1) + D_LL(n)``, ``upper =
    D_LR(n)``) into one block-tridiagonal system of the ``n + 1`` faces' unknowns, the
    stapes drives the first face's pressures (``q = i w rho V_s int N dS``), the fixed
    unknowns (:attr:`Faces.fixed_first`, :attr:`Faces.fixed_last`: the plate's ends, the
    helicotrema's zero pressure) are held at zero, and it is solved by
    :func:`cochlea.solvers.fe.block_tridiagonal_solve`; then the plate DOFs and the modal BM
    velocity (Eqs. 22, 24).

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)     # the FE figures' reading
    >>> faces = segments(model, 1e3, 1.0, Mesh(nx=512, ny_bm=2, ny_rest=1, nz=1))
    >>> res = solve(faces)
    >>> p_in, p_loss = power_balance(res)
    >>> bool(abs(p_loss / p_in - 1) < 1e-8)
    True
    """
    _faces(faces)
    if faces.odd.size and faces.ratio == 0:
        raise ValueError("faces: the joined plate at ratio 0 has no stiffness in its "
                         "rotations dw/dx, and its FE response a spurious layer at the "
                         "stapes; the locally reacting BM (ratio 0) is "
                         "faces_of(cochlea.segments.segment_stiffness(...)), or take a "
                         "ratio > 0")
    m, n = faces.n_unknowns, len(faces.x)
    c, var, h = faces.common, faces.varying, len(faces.vary) // 2
    ix = (slice(None), *np.ix_(faces.vary[:h], faces.vary[:h]))
    diag = np.empty((n + 1, m, m), dtype=complex)
    diag[:] = c[:m, :m] + c[m:, m:]                      # D_LL(n) + D_RR(n - 1)
    diag[0], diag[n] = c[:m, :m], c[m:, m:]
    diag[:-1][ix] += var[:, :h, :h]
    diag[1:][ix] += var[:, h:, h:]
    upper = np.empty((n, m, m), dtype=complex)
    upper[:] = c[:m, m:]
    upper[ix] += var[:, :h, h:]
    rhs = np.zeros((n + 1, m), dtype=complex)
    rhs[0] = faces.drive
    for face, fixed in ((0, faces.fixed_first), (n, faces.fixed_last)):
        diag[face][fixed, :] = 0
        diag[face][:, fixed] = 0
        diag[face][fixed, fixed] = 1
        rhs[face, fixed] = 0
    upper[0][faces.fixed_first, :] = 0
    upper[-1][:, faces.fixed_last] = 0
    u = block_tridiagonal_solve(diag, upper, rhs)
    if not np.all(np.isfinite(u)):
        raise ValueError(f"the FE system at frequency={faces.frequency!r} Hz gave a "
                         "non-finite solution (singular system?)")
    w = faces.slice_dofs(u[:-1], u[1:])
    return Response(x=faces.x, v_bm=_seal(faces.modal_velocity(w)), u=_seal(u), w=_seal(w),
                    faces=faces)


@limit_threads
def power_balance(res: Response) -> tuple[float, float]:
    """Power from the stapes and power dissipated in the plate, W (as
    :func:`cochlea.solvers.fe.power_balance`; the fluid is lossless, so the two are equal).

    ``c (1/2) Re(p^H int N V_s dS)`` against ``(w / 2) sum_n Im(D(n)) w(n)^H K w(n)`` with
    ``K`` the slice's stiffness for unit bending stiffness (the orthotropic one of ratio
    ``e`` for the joined plate).

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)     # the FE figures' reading
    >>> res = solve(segments(model, 1e3, 1.0, Mesh(nx=512, ny_bm=2, ny_rest=1, nz=1)))
    >>> p_in, p_loss = power_balance(res)
    >>> bool(p_in > 0 and abs(p_loss / p_in - 1) < 1e-10)
    True
    """
    check_instance("res", res, Response, "the Response of cochlea.coupled_plate.solve")
    f = res.faces
    area = cross_section(f.model, f.mesh).face_area
    p_in = f.model.chambers * 0.5 * float(np.real(np.conj(res.pressure[0]) @ area))
    energy = np.einsum("ni,ij,nj->n", res.w.conj(), f.plate, res.w).real
    return p_in, 0.5 * f.omega * float(np.sum(f.loss * energy))


@dataclass(frozen=True)
class FaceWaves:
    """The waves of every segment of :class:`Faces`, forward waves tracked along x.

    As :class:`cochlea.solvers.wfe.Waves`, with a face of ``m`` unknowns; a wave's backward partner
    has the mirrored shape (``dw/dx`` of opposite sign), so both are kept. The ``n`` segments
    analysed are ``faces``' segments ``index`` (all, or every few: :func:`analyse`).

    Attributes
    ----------
    x : ndarray (n,)
        Segment centres, m.
    index : ndarray of int (n,)
        Which of ``faces``' segments these are.
    k : ndarray (n, m)
        Forward wavenumbers (Eq. 32), rad/m; column 0 least attenuated at the base.
    lam : ndarray (n, m)
        ``lambda = exp(-i k Delta)``, ``|lambda| <= 1``.
    phi, phi_backward : ndarray (n, m, m)
        Left-face unknowns of each forward / backward wave (unit 2-norm forward).
    q_forward, q_backward : ndarray (n, m, m)
        Their left-face loads ``(D_LL + lambda^{+-1} D_LR) phi``.
    norm : ndarray (n, m)
        ``q_backward^T phi - phi_backward^T q_forward``: the symplectic normalisation.
    faces : Faces

    The arrays are read-only; their shapes are checked.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)     # the FE figures' reading
    >>> waves = analyse(segments(model, 1e3, 1.0, Mesh(nx=512, ny_bm=2, ny_rest=1, nz=1)),
    ...                 every=16)
    >>> waves.index[:3].tolist(), waves.k.shape
    ([0, 16, 32], (32, 13))
    >>> odd = waves.faces.odd                      # dw/dx: of opposite sign going back
    >>> bool(np.allclose(waves.phi_backward[:, odd], -waves.phi[:, odd]))
    True
    """

    x: np.ndarray
    index: np.ndarray
    k: np.ndarray
    lam: np.ndarray
    phi: np.ndarray
    phi_backward: np.ndarray
    q_forward: np.ndarray
    q_backward: np.ndarray
    norm: np.ndarray
    faces: Faces

    def __post_init__(self) -> None:
        _faces(self.faces)
        _freeze(self, ("x", "index", "k", "lam", "phi", "phi_backward", "q_forward",
                       "q_backward", "norm"))
        n, m = len(self.index), self.faces.n_unknowns
        _check_shapes(self, (("x", (n,)), ("k", (n, m)), ("lam", (n, m)), ("norm", (n, m)),
                             *((a, (n, m, m)) for a in ("phi", "phi_backward", "q_forward",
                                                        "q_backward"))))

    def amplitudes(self, u: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Forward and backward amplitudes ``(n, m)`` of the face states ``[u; f]``
        ``(n, m)`` (Eqs. 34-36), by the closed-form left eigenvectors."""
        shape = self.k.shape
        u = check_array("u", u, shape, dtype=complex, finite=False)
        f = check_array("f", f, shape, dtype=complex, finite=False)
        pu = np.einsum("nkj,nk->nj", self.q_backward, u)
        pf = np.einsum("nkj,nk->nj", self.phi_backward, f)
        qu = np.einsum("nkj,nk->nj", self.q_forward, u)
        qf = np.einsum("nkj,nk->nj", self.phi, f)
        return (pu - pf) / self.norm, (qf - qu) / self.norm

    def bm_velocity(self, which: str = "forward") -> np.ndarray:
        """Modal BM velocity (Eq. 22) of each wave with its unknowns ``phi`` on the left
        face and ``lambda^{+-1} phi`` on the right, ``(n, m)``."""
        if which not in ("forward", "backward"):
            raise ValueError(f"which must be 'forward' or 'backward', got {which!r}")
        phi, lam = ((self.phi, self.lam) if which == "forward"
                    else (self.phi_backward, 1 / self.lam))
        w = self.faces.slice_dofs(phi, phi * lam[:, None, :], self.index)
        return self.faces.modal_velocity(w)

    def share(self, dec: Decomposition, column: int, window) -> float:
        """RMS share of forward wave ``column`` in the FE response over ``window`` (m):
        ``||v_column|| / ||v_total||`` on the segment centres inside it."""
        column = check_index("column", column, self.k.shape[1])
        sel = (dec.x > window[0]) & (dec.x < window[1])
        if not sel.any():
            raise ValueError(f"window must hold at least one segment centre, got {window}")
        return float(np.linalg.norm(dec.forward[sel, column])
                     / np.linalg.norm(dec.total[sel]))


def _pairs(faces: Faces, index=slice(None)):
    """Untracked forward waves of every segment: ``k, lam, phi, phi_b, qf, qb, norm``.

    Without odd unknowns (the locally reacting segments) this is
    :func:`cochlea.solvers.wfe._forward_waves`, Zhong's half-size problem. With them (``P`` the
    mirror, ``-1`` on the odd unknowns), ``D_RR = P D_LL P`` and ``D_RL = P D_LR P``, the
    wave condition divided by ``lambda`` splits into even (E) and odd (O) unknowns,

        [[S_E + mu A, eta B], [eta C, S_O + mu D]] phi = 0,

    ``mu = lambda + 1/lambda = 2 + nu``, ``eta = lambda - 1/lambda``, ``S = D_LL + P D_LL P``
    and ``[[A, B], [C, D]] = D_LR``. With ``phi_O = eta chi`` and ``xi = nu chi`` it is the
    linear pencil of size ``m + n_odd``

        [[2 s_E, 0, 4 B], [C, 2 s_O, 0], [0, 0, I]] z = -nu [[A, 0, B], [0, D, 0], [0, -I, 0]] z,

    (``s = D_LL + D_LR``, formed without cancellation), solved for ``1 / nu`` (LAPACK
    ``zgeev`` on the batch); its ``n_odd`` infinite ``nu`` (the zero ``1 / nu`` of smallest
    modulus) are dropped. The forward wave has ``phi_O = eta chi``, its backward partner
    ``-eta chi``.
    """
    m = faces.n_unknowns
    ll, c = faces.left_blocks(index)
    s = faces.sums(index)
    what = f"the WFE eigenproblem at frequency={faces.frequency} Hz"
    odd = faces.odd
    if odd.size == 0:
        k, lam, phi, qf, qb, norm = _forward_waves(ll, c, s, faces.delta, what)
        return k, lam, phi, phi, qf, qb, norm
    even = np.setdiff1d(np.arange(m), odd)
    ne, no = len(even), len(odd)
    n = len(ll)
    ix = np.ix_
    l0 = np.zeros((n, m + no, m + no), dtype=complex)
    l1 = np.zeros_like(l0)
    e_, o_, x_ = np.arange(ne), ne + np.arange(no), m + np.arange(no)
    l0[(slice(None), *ix(e_, e_))] = 2 * s[(slice(None), *ix(even, even))]
    l0[(slice(None), *ix(e_, x_))] = 4 * c[(slice(None), *ix(even, odd))]
    l0[(slice(None), *ix(o_, e_))] = c[(slice(None), *ix(odd, even))]
    l0[(slice(None), *ix(o_, o_))] = 2 * s[(slice(None), *ix(odd, odd))]
    l0[:, x_, x_] = 1
    l1[(slice(None), *ix(e_, e_))] = c[(slice(None), *ix(even, even))]
    l1[(slice(None), *ix(e_, x_))] = c[(slice(None), *ix(even, odd))]
    l1[(slice(None), *ix(o_, o_))] = c[(slice(None), *ix(odd, odd))]
    l1[:, x_, o_] = -1
    theta, z = _eig(-np.linalg.solve(l0, l1))
    keep = np.sort(np.argsort(-np.abs(theta), axis=1)[:, :m], axis=1)
    theta = np.take_along_axis(theta, keep, axis=1)
    z = np.take_along_axis(z, keep[:, None, :], axis=2)
    lam, log_lam = _forward_lambda(1 / theta)
    eta = (lam - 1 / lam)[:, None, :]
    p_e, p_o = z[:, e_], eta * z[:, o_]
    scale = np.sqrt(np.sum(np.abs(p_e) ** 2, axis=1) + np.sum(np.abs(p_o) ** 2, axis=1))
    p_e, p_o = p_e / scale[:, None, :], p_o / scale[:, None, :]
    phi = np.zeros((n, m, m), dtype=complex)
    phi[:, even] = p_e
    phi_b = phi.copy()
    phi[:, odd], phi_b[:, odd] = p_o, -p_o
    # D phi = D_E phi_E + D_O phi_O and D phi_b = D_E phi_E - D_O phi_O
    ll_e, ll_o = ll[:, :, even] @ p_e, ll[:, :, odd] @ p_o
    c_e, c_o = c[:, :, even] @ p_e, c[:, :, odd] @ p_o
    lam_ = lam[:, None, :]
    qf = ll_e + ll_o + lam_ * (c_e + c_o)
    qb = ll_e - ll_o + (c_e - c_o) / lam_
    norm = np.sum(qb * phi, axis=1) - np.sum(phi_b * qf, axis=1)
    k = 1j * log_lam / faces.delta
    if not np.all(np.isfinite(k)):
        raise ValueError(f"{what} gave non-finite wavenumbers (singular segment matrices?)")
    return k, lam, phi, phi_b, qf, qb, norm


@limit_threads
def analyse(faces: Faces, *, track: bool = True, every: int = 1) -> FaceWaves:
    """Wavenumbers and wave shapes of every segment (Eqs. 26-32), tracked along x.

    The waves of :class:`Faces` (the pencil of ``_pairs``), followed from segment to segment as
    :func:`cochlea.solvers.wfe.analyse` does (its assignment on the left-right eigenvector
    products), column 0 the least
    attenuated at the base. ``track=False``: each segment's own order by ``Im k``.
    ``every`` (an integer >= 1): analyse the segments ``0, every, 2 every, ...`` only (the
    cost is proportional to their number; each segment's waves are its own, so that
    :func:`decompose` splits the response at those segments exactly; the tracking then
    steps ``every`` segments at a time).

    Warns
    -----
    AliasingWarning
        If a resolved wave (``|lambda| > 1/2``) has ``|Re k| Delta > pi/2``.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)     # the FE figures' reading
    >>> faces = segments(model, 1e3, 1.0, Mesh(nx=512, ny_bm=2, ny_rest=1, nz=1))
    >>> waves = analyse(faces)
    >>> waves.k.shape, bool(np.all(waves.k.imag <= 0))
    ((512, 13), True)
    """
    _faces(faces)
    if not isinstance(track, bool | np.bool_):
        raise TypeError(f"track must be True or False, got {type(track).__name__} {track!r}")
    every = check_integer("every", every, 1)
    index = np.arange(0, len(faces.x), every)
    k, lam, phi, phi_b, qf, qb, norm = _pairs(faces, index)
    order0 = np.argsort(-k[0].imag, kind="stable")
    order = (_track(phi, qf, qb, norm, order0, phi_b) if track
             else np.argsort(-k.imag, axis=1, kind="stable"))
    take = np.take_along_axis
    cols = order[:, None, :]
    k_t = take(k, order, axis=1)
    resolved = np.abs(take(lam, order, axis=1)) > 0.5
    if np.any(resolved & (np.abs(k_t.real) * faces.delta > np.pi / 2)):
        warnings.warn(
            f"a resolved wave has |Re k| Delta > pi/2 at frequency={faces.frequency} Hz, "
            f"ratio={faces.ratio}: fewer than 4 elements per wavelength (the plate's "
            "flexural wave, whose wavenumber grows as ratio^(-1/4)); refine the mesh (nx)",
            AliasingWarning, stacklevel=2)
    return FaceWaves(x=_seal(faces.x[index]), index=_seal(index),
                     k=_seal(take(k, order, axis=1)),
                     lam=_seal(take(lam, order, axis=1)), phi=_seal(take(phi, cols, axis=2)),
                     phi_backward=_seal(take(phi_b, cols, axis=2)),
                     q_forward=_seal(take(qf, cols, axis=2)),
                     q_backward=_seal(take(qb, cols, axis=2)),
                     norm=_seal(take(norm, order, axis=1)), faces=faces)


@limit_threads
def decompose(res: Response, waves: FaceWaves | None = None) -> Decomposition:
    """The FE response split into its waves (Eqs. 33-38), as
    :func:`cochlea.solvers.decomposition.decompose`: the state ``[u_R; -f_R]`` on each segment's
    right face, its amplitudes, and each wave's modal BM velocity; at the segments
    ``waves`` holds (:attr:`FaceWaves.index`: all, or every few).

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)     # the FE figures' reading
    >>> res = solve(segments(model, 1e3, 1.0, Mesh(nx=512, ny_bm=2, ny_rest=1, nz=1)))
    >>> bool(decompose(res).residual() < 1e-8)
    True
    """
    check_instance("res", res, Response, "the Response of cochlea.coupled_plate.solve")
    if waves is None:
        waves = analyse(res.faces)
    check_instance("waves", waves, FaceWaves, "the FaceWaves of cochlea.coupled_plate.analyse")
    if waves.faces is not res.faces:
        raise ValueError("res and waves must come from the same Faces")
    n = waves.index
    _, f_r = res.face_flux()
    a_f, a_b = waves.amplitudes(res.u[1:][n], -f_r[n])
    v_f = waves.bm_velocity("forward") * a_f / waves.lam
    v_b = waves.bm_velocity("backward") * a_b * waves.lam
    return Decomposition(x=_seal(res.x[n]), forward=_seal(v_f), backward=_seal(v_b),
                         a_forward=_seal(a_f), a_backward=_seal(a_b),
                         total=_seal(res.v_bm[n].copy()))
