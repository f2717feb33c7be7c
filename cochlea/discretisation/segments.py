"""The condensed dynamic stiffness of every segment (Eqs. 23-25).

One segment is one element thick: its fluid has the ``2 n_face`` pressure DOFs of its left
and right faces, its BM plate slice has internal DOFs ``w(n)``. In the frequency domain
(``exp(i w t)``), with ``p`` the pressure in the modelled chamber and, for
``model.chambers = 2`` (the default), ``-p`` in its mirror image, so that the pressure
difference across the BM is ``c p`` with ``c = model.chambers`` (``2p``; ``p`` for one chamber):

    plate:  [K(n)(1 + i eta) - w^2 M] w(n) + c S p(n) = 0                   (Eqs. 15, 18)
    fluid:  [H - w^2 Q] p(n) + rho w^2 S^T w(n) = q(n)                       (Eqs. 16, 18)

``w`` is positive into the modelled chamber (+z), ``q`` is the nodal flux
``int N dp/dn dS`` (outward normal), ``eta = 2 zeta``. Condensing the plate (Eq. 24),

    w(n) = -c A(n)^-1 S p(n),       A(n) = K(n)(1 + i eta) - w^2 M,
    D~(n) = H - w^2 Q - c rho w^2 S^T A(n)^-1 S                              (Eq. 25)

which is complex symmetric. The fluid part is the same for every segment; the BM part
touches only the ``2 (ny_bm + 1)`` nodes on the BM and is evaluated for all segments at
once (one batched LU solve of the small plate systems; on fine cross-sections one banded
LU per slice, ``BANDED_FROM``).

The plate's bending stiffness ``D(n)`` is set so that, under a uniform pressure, the slice is
as compliant as its x-uniform radial beam of stiffness ``s(x_n)`` (Eq. 12) at the segment
centre, a beam whose natural frequency is ``sqrt(s(x_n) / m_0)`` (Eq. 11): see
:func:`radial_stiffness`.
"""

from __future__ import annotations

import dataclasses
import functools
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
    check_positions,
)
from ..model.mesh import Mesh
from ..model.parameters import BoxModel, warn_above_base
from ..model.partition import plate_stiffness
from .elements import BMSlice, bm_slice, linear_1d
from .section import CrossSection, _model_mesh, cross_section

__all__ = ["Segments", "segment_stiffness", "plate_modes",
           "PlateWarning", "radial_eigenvalue", "radial_stiffness", "radial_volume_excess",
           "with_plate",
           "stapes_flux"]


def stapes_flux(model: BoxModel, frequency: float, mesh: Mesh, *, velocity: complex = 1.0):
    """Nodal flux of the stapes drive on the ``x = 0`` face, Pa m.

    ``q = i w rho V_s int N dS``: a uniform normal fluid velocity ``V_s`` (m/s) into the
    chamber (a finite number, complex for a phase); ``frequency`` in Hz.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> q = stapes_flux(BoxModel(), 1000.0, Mesh(nx=16))
    >>> q.shape, round(float(q.imag.sum()) / (2 * math.pi * 1000 * 1000 * 1e-6), 9)
    ((45,), 1.0)
    """
    _model_mesh(model, mesh)
    omega = 2 * math.pi * check_frequency(frequency)
    velocity = complex(check_array("velocity", velocity, (), dtype=complex))
    return 1j * omega * model.rho * velocity * cross_section(model, mesh).face_area


@limit_threads
def plate_modes(model: BoxModel, mesh: Mesh):
    """In-vacuo modes of one BM slice for unit bending stiffness and unit mass per area.

    Returns ``(slice, eigenvalues, modes)`` with ``K phi = kappa M phi``, ``phi^T M phi = 1``,
    ascending ``kappa`` (1/m⁴ for ``D = 1`` N m, ``m = 1`` kg/m²). Computed once per slice
    geometry (segment length, BM width, ``ny_bm``) and shared: the arrays are read-only.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> sl, kappa, phi = plate_modes(BoxModel(), Mesh(nx=512))
    >>> bool(np.all(np.diff(kappa) >= 0)), phi.shape == sl.mass.shape
    (True, True)
    """
    mesh = _model_mesh(model, mesh)
    return _plate(mesh.spacing(model), model.bm_width, mesh.ny_bm)[:3]


@functools.lru_cache(maxsize=32)
def _plate(delta: float, bm_width: float, ny_bm: int):
    """The slice, its in-vacuo modes, its radial eigenvalue and its radial stiffness, computed
    once per geometry (a pure function of the three numbers; the arrays are read-only so that
    the cached values cannot be changed by a caller)."""
    sl = bm_slice(delta, bm_width, ny_bm)
    sl = BMSlice(**{f.name: _seal(getattr(sl, f.name)) for f in dataclasses.fields(sl)})
    kappa, phi = scipy.linalg.eigh(sl.stiffness, sl.mass)
    return sl, _seal(kappa), _seal(phi), radial_eigenvalue(sl), radial_stiffness(sl)


#: Slices of more DOFs than this are solved as band matrices (:func:`_plate_solve`): for 512
#: slices, measured, 22 DOFs (the paper's ``ny_bm = 4``) 6.5 ms batched dense against 9.8 ms
#: banded, 46 DOFs (``ny_bm = 8``) 41 ms against 27 ms.
BANDED_FROM = 32


@functools.lru_cache(maxsize=32)
def _plate_band(delta: float, bm_width: float, ny_bm: int):
    """The slice of :func:`_plate` reordered to a narrow band (reverse Cuthill-McKee; the
    ACM slice's DOFs couple only across neighbouring nodes in y): the order, its inverse,
    the half-bandwidth, and ``K``, ``M`` in LAPACK's ``gbsv`` band storage (with the
    ``kl`` rows of fill-in), and the reordered coupling."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    sl = _plate(delta, bm_width, ny_bm)[0]
    nonzero = (sl.stiffness != 0) | (sl.mass != 0)
    order = reverse_cuthill_mckee(csr_matrix(nonzero), symmetric_mode=True)
    i, j = np.nonzero(nonzero[np.ix_(order, order)])
    width = int(np.max(np.abs(i - j)))
    bands = []
    for a in (sl.stiffness, sl.mass):
        band = np.zeros((3 * width + 1, len(order)))
        band[2 * width + i - j, j] = a[np.ix_(order, order)][i, j]
        bands.append(_seal(band))
    coupling = np.asfortranarray(sl.coupling[order], dtype=complex)
    return order, np.argsort(order), width, bands[0], bands[1], coupling


_gbsv = scipy.linalg.lapack.get_lapack_funcs(("gbsv",), dtype=np.complex128)[0]


def _plate_solve(key: tuple, alpha: np.ndarray, beta: float) -> np.ndarray:
    """``A(n)^-1 S`` for every slice, ``A(n) = alpha_n K - beta M`` (``S``: the coupling) of
    the slice of :func:`_plate` ``(*key)`` (``key``: segment length, BM width, ``ny_bm``):
    one batched LU of the dense slices when they are small, else one banded LU (LAPACK
    ``gbsv``, partial pivoting within the band) per slice, of the slice reordered to a band
    of half-width 11 (:func:`_plate_band`): on 64 x 32 (190 DOFs) 0.32 s instead of 0.91 s
    for 512 slices, equal to round-off."""
    sl = _plate(*key)[0]
    n = sl.stiffness.shape[0]
    if n <= BANDED_FROM:
        a = alpha[:, None, None] * sl.stiffness - beta * sl.mass
        return np.linalg.solve(a, np.broadcast_to(sl.coupling, (len(alpha),) +
                                                  sl.coupling.shape))
    order, inverse, width, k, m, coupling = _plate_band(*key)
    bands = alpha[:, None, None] * k - beta * m
    out = np.empty((len(alpha), n, coupling.shape[1]), dtype=complex)
    for i, band in enumerate(bands):
        _, _, out[i], info = _gbsv(width, width, band, coupling)
        if info > 0:
            raise np.linalg.LinAlgError(f"the BM slice {i} is singular (gbsv info {info})")
    return out[:, inverse]


def radial_eigenvalue(sl) -> float:
    """First eigenvalue of a slice's x-uniform motions (its first radial mode), 1/m⁴.

    The slice bending across the width like a beam, ``~ (pi/B)^4`` for unit ``D`` and mass.
    The ACM plate is non-conforming: when a slice is longer than its elements are wide
    (``Delta > B / ny_bm``), a mode that also bends the slice along x falls *below* this one
    (on the paper's mesh by 0.1%, with 256 segments by 2%, with 64 by 55%). The plate's
    stiffness is calibrated on :func:`radial_stiffness`, which equals this eigenvalue in
    the continuum limit.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> sl = plate_modes(BoxModel(), Mesh())[0]
    >>> round(radial_eigenvalue(sl) / (np.pi / 0.3e-3) ** 4, 2)     # beam: (pi / B)^4
    1.0
    """
    check_instance("sl", sl, BMSlice, "a cochlea.elements.BMSlice")
    u = sl.uniform
    return float(scipy.linalg.eigh(u.T @ sl.stiffness @ u, u.T @ sl.mass @ u,
                                   eigvals_only=True)[0])


def radial_stiffness(sl) -> float:
    """The stiffness per unit bending stiffness on which the plate is calibrated, 1/m⁴.

    ``D(x) = s(x) / kappa_s`` (Eq. 12) with ``kappa_s = kappa_r C_u / C``: ``kappa_r`` the
    :func:`radial_eigenvalue`, ``C`` the modal displacement ``modal^T K^-1 f`` (the BM
    displacement of Eq. 22) of the slice under a uniform unit pressure ``f`` and ``C_u`` the
    same within its x-uniform motions. The slice then has, under a uniform pressure, the
    compliance that its x-uniform radial beam (the continuum's slice, which bends only
    across the width) has with ``D = s / kappa_r``. The ACM slice also bends along x under
    that pressure, so ``C > C_u``: by 1.7e-3 on the paper's 512 segments, about 15 times
    less at each doubling of ``nx`` (``O(Delta^4)``), and by 2.1e-2 on 256, where the slice
    has a spurious mode (:func:`radial_eigenvalue`). Calibrated on ``kappa_r``, the FE's long slow
    wave carried that softness: on 512 segments its wavenumber at 1 mm at 4 kHz was 9e-4
    above 1024 segments' (with ``kappa_s`` 1.4e-5), and a reflection from 10 mm changed by
    1 % from 512 to 1024 segments (with ``kappa_s`` 0.15 %, a test).

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> sl = plate_modes(BoxModel(), Mesh())[0]
    >>> round(radial_stiffness(sl) / radial_eigenvalue(sl), 4)
    0.9983
    """
    check_instance("sl", sl, BMSlice, "a cochlea.elements.BMSlice")
    load, u = sl.coupling.sum(axis=1), sl.uniform
    full = sl.modal @ np.linalg.solve(sl.stiffness, load)
    uniform = sl.modal @ u @ np.linalg.solve(u.T @ sl.stiffness @ u, u.T @ load)
    return radial_eigenvalue(sl) * float(uniform / full)


def radial_volume_excess(sl) -> float:
    """How much more volume a uniform pressure displaces in a slice's radial beam than in its
    first radial mode alone, relative (dimensionless).

    ``V / V_1 - 1``, with ``V = f^T K_u^-1 f`` the volume that the slice's x-uniform motions
    displace under a uniform unit pressure (``f`` its consistent load, which is also the
    volume functional) and ``V_1 = (f^T phi_1)^2 / kappa_1`` its first radial mode's share.
    In the continuum the modes ``sin(n pi y / B)`` (odd ``n``) share it as ``n^-6``, so the
    excess is ``pi^6 / 960 - 1 = 1.45e-3``. A one-mode model of the partition, as Eq. (6)'s
    effective height and :func:`cochlea.extensions.chambers.analytic.long_wave_wavenumbers`
    are, leaves it out: where the BM's stiffness rules, ``k^2`` goes with its volume
    compliance, and the FE's long slow wave is above such a model's by half the excess.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> sl = plate_modes(BoxModel(), Mesh(nx=512, ny_bm=16))[0]
    >>> round(radial_volume_excess(sl) / (np.pi ** 6 / 960 - 1), 3)    # the continuum's
    1.0
    """
    check_instance("sl", sl, BMSlice, "a cochlea.elements.BMSlice")
    u = sl.uniform
    k, load = u.T @ sl.stiffness @ u, u.T @ sl.coupling.sum(axis=1)
    kappa, phi = scipy.linalg.eigh(k, u.T @ sl.mass @ u)
    volume = load @ np.linalg.solve(k, load)
    return float(volume * kappa[0] / (load @ phi[:, 0]) ** 2 - 1)


@dataclass(frozen=True)
class Segments:
    """The condensed dynamic stiffness ``D~(n)`` of all segments at one frequency (Eq. 25).

    ``D~(n) = fluid`` everywhere except on the BM nodes ``bm_index`` (left face then right
    face), where ``bm[n]`` is added. Use :meth:`dense` for the full matrices.

    The arrays are read-only (``ValueError`` on writing): the FE model, the WFE waves and
    the decomposition share them. Arrays given by a caller that are still writable are
    copied first.

    Attributes
    ----------
    model, mesh : BoxModel, Mesh
    frequency : float
        Hz.
    x : ndarray (nx,)
        Segment centres, m.
    fluid : ndarray (2 n_face, 2 n_face)
        ``H - w^2 Q`` of one segment (the same for all), left-face DOFs first.
    bm_index : ndarray (2 (ny_bm + 1),)
        Positions within the segment's ``2 n_face`` DOFs of the nodes touching the BM.
    bm : ndarray (nx, 2 (ny_bm + 1), 2 (ny_bm + 1))
        ``-c rho w^2 S^T A(n)^-1 S`` on those nodes (``c = model.chambers``).
    recovery : ndarray (nx, n_plate, 2 (ny_bm + 1))
        ``-c A(n)^-1 S``: the plate displacement from the BM nodes' pressures (Eq. 24).
    modal : ndarray (n_plate,)
        ``s`` with ``v_BM = 2 i w s^T w(n)`` (Eq. 22).
    radial_y : ndarray (n_y,)
        Radial sample positions across the BM, m.
    radial : ndarray (n_y, n_plate)
        ``w(y)`` on the slice's centre line from its plate DOFs.
    bending_stiffness : ndarray (nx,)
        Plate bending stiffness ``D(n)``, N m.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> seg = segment_stiffness(BoxModel(bm_mass=0.2), 1000.0, Mesh(nx=256, ny_bm=1,
    ...                         ny_rest=1, nz=1))
    >>> seg.bm.shape, seg.dense(0).shape, seg.bm.flags.writeable
    ((256, 4, 4), (12, 12), False)
    """

    model: BoxModel
    mesh: Mesh
    frequency: float
    x: np.ndarray
    fluid: np.ndarray
    bm_index: np.ndarray
    bm: np.ndarray
    recovery: np.ndarray
    modal: np.ndarray
    radial_y: np.ndarray
    radial: np.ndarray
    bending_stiffness: np.ndarray

    def __post_init__(self) -> None:
        check_instance("model", self.model, BoxModel)
        check_instance("mesh", self.mesh, Mesh)
        object.__setattr__(self, "frequency", check_frequency(self.frequency))
        _freeze(self, ("x", "fluid", "bm_index", "bm", "recovery", "modal", "radial_y",
                       "radial", "bending_stiffness"))
        # one entry per segment: the mesh's nx, or the centres segment_stiffness was given
        nx, nb, nf = len(self.x), 2 * (self.mesh.ny_bm + 1), 2 * self.mesh.n_face
        if self.x.ndim != 1 or nx == 0:
            raise ValueError(f"x must be a non-empty 1D array of segment centres, got shape "
                             f"{self.x.shape}")
        _check_shapes(self, (("fluid", (nf, nf)), ("bm_index", (nb,)),
                             ("bm", (nx, nb, nb)), ("bending_stiffness", (nx,))),
                      f" for mesh {self.mesh}")

    @property
    def omega(self) -> float:
        """Angular frequency, rad/s."""
        return 2 * math.pi * self.frequency

    @property
    def n(self) -> int:
        """The number of segments, ``mesh.nx`` or as many as the centres they were built at."""
        return len(self.x)

    def dense(self, n=None) -> np.ndarray:
        """``D~(n)`` as dense ``(2 n_face, 2 n_face)`` matrices, for segment ``n`` (all).

        ``n``: ``None`` (all segments, ``(nx, 2 n_face, 2 n_face)``) or an index
        ``0 <= n < nx``.
        """
        if n is not None:
            n = check_index("n", n, self.n)
        bm = self.bm if n is None else self.bm[n]
        d = np.broadcast_to(self.fluid, bm.shape[:-2] + self.fluid.shape).astype(complex)
        ix = np.ix_(self.bm_index, self.bm_index)
        d[(..., *ix)] += bm
        return d

    def bm_displacement(self, p_left: np.ndarray, p_right: np.ndarray) -> np.ndarray:
        """Plate DOFs ``w(n)`` from the face pressures of every segment (Eq. 24).

        ``p_left``, ``p_right``: ``(nx, n_face, ...)`` pressures, Pa. Returns
        ``(nx, n_plate, ...)`` displacements (m and rad).
        """
        p_left = _face_pressures("p_left", p_left, self.n, self.mesh)
        p_right = _face_pressures("p_right", p_right, self.n, self.mesh)
        if p_left.shape != p_right.shape:
            raise ValueError(f"p_left and p_right must have the same shape, got "
                             f"{p_left.shape} and {p_right.shape}")
        nodes = self.mesh.bm_face_nodes
        p_bm = np.concatenate([p_left[:, nodes], p_right[:, nodes]], axis=1)
        # batched matmul, not einsum (several times slower for these shapes)
        w = self.recovery @ p_bm.reshape(p_bm.shape[0], p_bm.shape[1], -1)
        return w.reshape(w.shape[:2] + p_bm.shape[2:])

    def modal_velocity(self, w: np.ndarray) -> np.ndarray:
        """Modal BM velocity ``v_BM = 2 i w s^T w(n)`` (Eq. 22), m/s, from plate DOFs.

        ``w``: ``(nx, n_plate, ...)``, as from :meth:`bm_displacement`.
        """
        w = check_array("w", w, dtype=complex, finite=False)
        if w.ndim < 2 or w.shape[:2] != self.recovery.shape[:2]:
            raise ValueError(f"w must have shape (nx, n_plate, ...) = "
                             f"{self.recovery.shape[:2]} + (...), got {w.shape}")
        return 2j * self.omega * np.tensordot(self.modal, w, axes=(0, 1))


def _face_pressures(name: str, p, n: int, mesh: Mesh) -> np.ndarray:
    p = check_array(name, p, dtype=complex, finite=False)
    if p.ndim < 2 or p.shape[:2] != (n, mesh.n_face):
        raise ValueError(f"{name} must have shape (nx, n_face, ...) = "
                         f"{(n, mesh.n_face)} + (...), got {p.shape}")
    return p


def resolve(model, frequency, mesh, caller: str) -> Segments:
    """The segments of ``caller(model, frequency, mesh)`` or of ``caller(segments)``.

    The shared argument handling of :func:`cochlea.solvers.fe.solve` and
    :func:`cochlea.solvers.wfe.analyse`: either the first argument is a :class:`Segments` (then
    ``frequency`` and ``mesh`` must be left out: they are the segments' own), or it is a
    :class:`~cochlea.model.parameters.BoxModel` and ``frequency`` (Hz) is required.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> seg = resolve(BoxModel(), 1000.0, Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1), "f")
    >>> resolve(seg, None, None, "f") is seg
    True
    >>> resolve(seg, 2000.0, None, "f")
    Traceback (most recent call last):
    ...
    TypeError: f(segments) takes no frequency: ...
    """
    if isinstance(model, Segments):
        extra = [n for n, v in (("frequency", frequency), ("mesh", mesh)) if v is not None]
        if extra:
            raise TypeError(f"{caller}(segments) takes no {' or '.join(extra)}: the segments "
                            f"carry their own (frequency={model.frequency} Hz, "
                            f"mesh={model.mesh}); got {', '.join(extra)} as well")
        warn_above_base(model.model, model.frequency, caller, stacklevel=4)
        return model
    if not isinstance(model, BoxModel):
        raise TypeError(f"{caller}: model must be a BoxModel or the Segments of "
                        f"cochlea.segments.segment_stiffness, got {type(model).__name__} "
                        f"{model!r}")
    if frequency is None:
        raise TypeError(f"{caller}(model, frequency, mesh=None): frequency (Hz) is required "
                        "with a BoxModel")
    seg = segment_stiffness(model, frequency, mesh)
    warn_above_base(model, seg.frequency, caller, stacklevel=4)
    return seg


class PlateWarning(UserWarning):
    """A BM slice has an in-vacuo mode well below its radial (x-uniform) first mode.

    Examples
    --------
    >>> issubclass(PlateWarning, UserWarning)
    True
    """


@limit_threads
def segment_stiffness(model: BoxModel, frequency: float, mesh: Mesh | None = None, *,
                      centres=None) -> Segments:
    """Condensed dynamic stiffness ``D~(n)`` of every segment at ``frequency`` (Eqs. 23-25).

    Parameters
    ----------
    model : BoxModel
        ``bm_mass`` is the plate's mass per area (the paper's FE uses 0.2 kg/m²).
    frequency : float
        Hz.
    mesh : Mesh, optional
        Defaults to the paper's ``Mesh()``.
    centres : array_like, optional
        Centre positions (m) of the segments to build, each of the mesh's length
        ``Delta``; default the mesh's own ``nx`` centres. Other positions give segments
        of a waveguide that is uniform at those places (for single-segment wave analyses).

    Returns
    -------
    Segments

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> seg = segment_stiffness(BoxModel(bm_mass=0.2), 1000.0, Mesh(nx=256, ny_bm=1,
    ...                         ny_rest=1, nz=1))
    >>> seg.x.shape, seg.fluid.shape                # 256 segments, 2 x 6 face DOFs
    ((256,), (12, 12))
    """
    mesh = _model_mesh(model, mesh)
    omega = 2 * math.pi * check_frequency(frequency)
    delta = mesh.spacing(model)
    cs = cross_section(model, mesh)
    kx, mx = linear_1d(delta)
    k0sq = (omega / model.sound_speed) ** 2
    fluid = _fluid(kx, mx, cs, k0sq)
    sl, kappa, _, kappa_radial, _ = _plate(delta, model.bm_width, mesh.ny_bm)
    if kappa[0] < 0.99 * kappa_radial:
        warnings.warn(
            f"the BM slice (Delta = {delta:.3g} m, {mesh.ny_bm} plate elements across "
            f"B = {model.bm_width:.3g} m) has a spurious mode at {kappa[0] / kappa_radial:.2f} "
            "of the radial mode's stiffness: the ACM plate is non-conforming when "
            "Delta > B / ny_bm; use more segments (nx)", PlateWarning, stacklevel=2)
    x = mesh.x_centres(model) if centres is None else check_positions(centres, model.length)
    return _assemble(model, mesh, frequency, x, _seal(fluid))


def _fluid(kx: np.ndarray, mx: np.ndarray, cs: CrossSection, k0sq: float) -> np.ndarray:
    """``Kx (x) Myz + Mx (x) (Kyz - k0^2 Myz)``, one segment's fluid part, block by block:
    the two face blocks are equal, and so are the two between the faces (``Kx`` and ``Mx``
    are symmetric with equal diagonals), so two ``n_face``-square blocks are formed and
    copied, instead of two Kronecker products of the whole ``(2 n_face)^2`` and their sum
    (on a 64 x 32 face, 0.1 s instead of 1.1 s)."""
    nf = len(cs.mass)
    h = cs.stiffness - k0sq * cs.mass
    fluid = np.empty((2 * nf, 2 * nf))
    for (i, j) in ((0, 0), (0, 1)):
        block = kx[i, j] * cs.mass
        block += mx[i, j] * h
        fluid[:nf, j * nf:(j + 1) * nf] = block
        fluid[nf:, (1 - j) * nf:(2 - j) * nf] = block
    return fluid


def _assemble(model: BoxModel, mesh: Mesh, frequency: float, x: np.ndarray,
              fluid: np.ndarray) -> Segments:
    """The segments centred at ``x`` (m) from their fluid part: the plate's condensation."""
    omega = 2 * math.pi * frequency
    sl, _, _, _, kappa_s = _plate(mesh.spacing(model), model.bm_width, mesh.ny_bm)
    # D(n): the slice's compliance under a uniform pressure is its radial beam's, 1 / s(x_n)
    # (radial_stiffness)
    bending = model.stiffness(x) / kappa_s
    # A(n) = D(n)(1 + i eta) K - w^2 m0 M, solved by LU with partial pivoting (the slice's
    # in-vacuo eigenvalues span many decades when Delta << B / ny_bm, so a modal expansion
    # of A^-1 would lose the radial mode's accuracy)
    alpha = plate_stiffness(model, frequency, x) / kappa_s
    beta = omega**2 * model.bm_mass
    key = (mesh.spacing(model), model.bm_width, mesh.ny_bm)
    recovery = -model.chambers * _plate_solve(key, alpha, beta)
    bm = (omega**2 * model.rho) * (sl.coupling.T @ recovery)
    nodes = mesh.bm_face_nodes
    bm_index = np.concatenate([nodes, nodes + mesh.n_face])
    return Segments(
        model=model, mesh=mesh, frequency=float(frequency), x=_seal(x), fluid=fluid,
        bm_index=_seal(bm_index), bm=_seal(bm), recovery=_seal(recovery),
        modal=_seal(sl.modal), radial_y=_seal(sl.radial_y), radial=_seal(sl.radial),
        bending_stiffness=_seal(bending),
    )


#: The model's fields on which a segment's fluid part depends (:func:`with_plate`).
_FLUID_FIELDS = ("length", "width", "height", "bm_width", "sound_speed")


@limit_threads
def with_plate(model: BoxModel, seg: Segments, *, centres=None) -> Segments:
    """The segments of ``model`` at ``centres``, with the fluid part of ``seg`` reused.

    The fluid part ``H - w^2 Q`` of a segment depends on the frequency, the mesh, the
    cross-section and the sound speed only; a model that differs from ``seg.model`` in its
    plate alone (damping, stiffness, mass, partition, chambers, density) gets the same, and
    only its plate is condensed again. That is what a search over damping and place needs on
    a refined cross-section, where the fluid part (``(2 n_face)^2`` entries) costs as much
    as the rest of one segment's wave analysis
    (:func:`cochlea.studies.thresholds.exceptional_point`).

    Parameters
    ----------
    model : BoxModel
        Equal to ``seg.model`` in the fields the fluid part depends on.
    seg : Segments
    centres : array_like, optional
        Segment centres, m (default those of ``seg``).

    Returns
    -------
    Segments
        Equal to ``segment_stiffness(model, seg.frequency, seg.mesh, centres=centres)``.

    Raises
    ------
    ValueError
        If ``model`` differs from ``seg.model`` in a field the fluid part depends on.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> seg = segment_stiffness(BoxModel(bm_mass=0.2), 1000.0, mesh, centres=[0.01])
    >>> other = with_plate(seg.model.replace(damping_ratio=0.1), seg, centres=[0.02])
    >>> ref = segment_stiffness(seg.model.replace(damping_ratio=0.1), 1000.0, mesh, centres=[0.02])
    >>> bool(np.array_equal(other.bm, ref.bm) and other.fluid is seg.fluid)
    True
    """
    seg = check_instance("seg", seg, Segments,
                         "the Segments of cochlea.segments.segment_stiffness")
    check_instance("model", model, BoxModel)
    differ = [f for f in _FLUID_FIELDS if getattr(model, f) != getattr(seg.model, f)]
    if differ:
        raise ValueError(f"with_plate: model differs from the segments' model in "
                         f"{', '.join(differ)}, on which the fluid part depends; build its "
                         "segments with segment_stiffness")
    x = seg.x if centres is None else check_positions(centres, model.length, "centres")
    return _assemble(model, seg.mesh, seg.frequency, np.asarray(x, dtype=float), seg.fluid)
