r"""Both chambers explicitly: the fast wave, the round window, and what the mirror hides.

The rest of the package models one chamber and its mirror image (``BoxModel.chambers``).
Here the scala vestibuli (SV, ``0 <= z <= H_SV``) and the scala tympani (ST,
``-H_ST <= z <= 0``) are both meshed, on the same ``Mesh`` (``nz`` elements across each
height), and the BM on ``0 <= y <= B`` is loaded by ``p_SV - p_ST``. In the frequency domain,
with ``w`` positive into the SV (+z), the plate and the two fluids (Eqs. 15-18):

    plate:  A(n) w(n) + S (p_SV(n) - p_ST(n)) = 0,    A(n) = K(n)(1 + i eta) - w^2 M
    SV:     [H_SV - w^2 Q_SV] p_SV(n) + rho w^2 S^T w(n) = q_SV(n)
    ST:     [H_ST - w^2 Q_ST] p_ST(n) - rho w^2 S^T w(n) = q_ST(n)

(the ST sign: a BM moving into the SV moves away from the ST fluid). Condensing the plate,
``w = -A^-1 S (p_SV - p_ST)`` (Eq. 24), and with ``G(n) = -rho w^2 S^T A(n)^-1 S`` (the
one-chamber BM block of :func:`cochlea.discretisation.segments.segment_stiffness`, ``chambers=1``),

    D~(n) = diag(D_SV, D_ST) + [[G, -G], [-G, G]]   on the BM nodes         (Eq. 25)

A face carries ``2 n_face`` pressures, SV nodes first, then ST nodes in the same
``(y, |z|)`` order. For equal chambers the antisymmetric fields ``p_ST = -p_SV`` see
``D_SV + 2G``, the mirrored model's matrix exactly, and the symmetric fields ``p_ST = p_SV``
see ``D_SV`` alone: a rigid duct, whatever the BM does.

Ends and joins (the modelling choices):

* **stapes**: a uniform normal velocity ``V_s`` into the SV at ``x = 0`` (nodal flux
  ``i w rho V_s int N dS``, as :func:`cochlea.discretisation.segments.stapes_flux`);
* **round window**: the ST's ``x = 0`` face is a membrane of specific acoustic impedance
  ``Z_RW`` (Pa s/m; ``p = Z_RW v_n`` with ``v_n`` the membrane's outward velocity), which
  adds ``(i w rho / Z_RW) int N N dS`` to that face's block. ``Z_RW = 0`` (the default) is a
  pressure-release window (``p_ST = 0`` there, imposed exactly); ``Z_RW = inf`` a rigid
  wall, which a ``window_velocity`` may drive (a piston);
* **helicotrema**: the chambers are joined at ``x = L`` by pressure and flux continuity,
  node by node: the SV's end face *is* the ST's end face (a zero-length U-turn; for unequal
  heights the node ``(y, z)`` joins ``(y, -z H_ST / H_SV)``). Optionally an **opening** of
  length ``helicotrema_length`` (rounded to whole segments): over ``x >= L - L_h`` the
  partition is absent, its SV and ST nodes (``z = 0``, the whole width) being one node.
  For equal chambers and an antisymmetric field, the join gives ``p = 0`` at ``x = L``: the
  mirrored model's helicotrema exactly.

The FE model (:func:`solve`) joins the segments into one block-tridiagonal system of
``2 n_face`` pressures a face, solved by :func:`cochlea.solvers.fe.block_tridiagonal_solve`; a
joined node is a change of variables and a released one an identity row. For equal chambers
without an opening it splits exactly instead: the antisymmetric field is the mirrored
model's system, the symmetric one the rigid duct's (scalar chains, one per cross-sectional
mode), each condensed onto the base face, where the round window couples them. The WFE
(:func:`analyse`) uses the mirror symmetry of every segment in ``x`` (``D~_LL = D~_RR``,
``D~_LR`` symmetric), as :func:`cochlea.solvers.wfe.analyse` does, with twice as many waves (for
equal chambers, the two families solved apart).

The long-wave two-duct model (:func:`long_wave_wavenumbers`) gives the closed-form fast
and slow waves; for the fast wave see :func:`plane_wavenumber`.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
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
    check_instance,
    check_positions,
    check_real,
)
from ..discretisation.elements import linear_1d
from ..discretisation.section import cross_section
from ..discretisation.segments import Segments, added_mass, plate_modes, segment_stiffness
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from ..solvers.decomposition import Decomposition
from ..solvers.fe import _plate_loss
from ..solvers.wfe import AliasingWarning
from ..solvers.wfe_eigen import _forward_lambda, _forward_waves, _track

__all__ = ["TwoChamberModel", "TwoChamberSegments", "TwoChamberResult", "TwoChamberWaves",
           "two_chamber_segments", "solve", "analyse", "decompose", "plane_wavenumber",
           "rigid_duct_wavenumbers", "long_wave_wavenumbers", "mirrored", "power_balance",
           "compression_factor", "round_window_sweep", "wave_set_mismatch"]


def _check_impedance(value) -> complex:
    if not isinstance(value, numbers.Number) or isinstance(value, bool | np.bool_):
        raise TypeError(f"round_window_impedance must be a complex number (Pa s/m), got "
                        f"{type(value).__name__} {value!r}")
    z = complex(value)
    if math.isnan(z.real) or math.isnan(z.imag):
        raise ValueError(f"round_window_impedance must not be NaN, got {value!r}")
    if z.real < 0:
        raise ValueError(f"round_window_impedance must have a real part >= 0 (a passive "
                         f"membrane, Pa s/m; 0 = pressure release, inf = rigid), got {value!r}")
    return z


@dataclass(frozen=True)
class TwoChamberModel:
    """The box model with both chambers meshed: SV above, ST below the partition.

    Parameters
    ----------
    box : BoxModel
        Table 1's geometry, BM and fluid (its ``height`` is the default of both heights;
        its ``chambers`` field is not used: both chambers are explicit here).
    height_sv, height_st : float, optional
        Heights of the scala vestibuli (``z > 0``) and scala tympani (``z < 0``), m, > 0;
        ``None`` (default): ``box.height`` (Table 1's H).
    round_window_impedance : complex
        Specific acoustic impedance of the round window at the ST's base, Pa s/m, with
        ``Re >= 0`` (passive). ``0`` (default): pressure release; ``math.inf``: rigid.
    helicotrema_length : float
        Length of the opening between the chambers at the apex, m, ``0 <= L_h < L``;
        ``0`` (default): the chambers join at ``x = L`` only.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> m = TwoChamberModel(BoxModel(bm_mass=0.2), height_st=0.5e-3)
    >>> m.heights                                    # m
    (0.001, 0.0005)
    >>> TwoChamberModel(height_sv=0.0)
    Traceback (most recent call last):
    ...
    ValueError: height_sv must be > 0.0, got 0.0
    """

    box: BoxModel = BoxModel()
    height_sv: float | None = None
    height_st: float | None = None
    round_window_impedance: complex = 0.0
    helicotrema_length: float = 0.0

    def __post_init__(self) -> None:
        check_instance("box", self.box, BoxModel)
        for name in ("height_sv", "height_st"):
            v = getattr(self, name)
            object.__setattr__(self, name, self.box.height if v is None
                               else check_real(name, v, 0.0, open_low=True))
        object.__setattr__(self, "round_window_impedance",
                           _check_impedance(self.round_window_impedance))
        object.__setattr__(self, "helicotrema_length",
                           check_real("helicotrema_length", self.helicotrema_length, 0.0,
                                      self.box.length, open_high=True))

    @property
    def heights(self) -> tuple[float, float]:
        """``(H_SV, H_ST)``, m."""
        return self.height_sv, self.height_st

    def chamber(self, which: str) -> BoxModel:
        """The one-chamber ``BoxModel`` of ``which`` (``"sv"`` or ``"st"``): its height,
        ``chambers=1`` (the BM loaded by that chamber's pressure alone)."""
        if which not in ("sv", "st"):
            raise ValueError(f"which must be 'sv' or 'st', got {which!r}")
        h = self.height_sv if which == "sv" else self.height_st
        return self.box.replace(height=h, chambers=1)

    def replace(self, **changes) -> TwoChamberModel:
        """A copy with some fields changed (``dataclasses.replace``), validated again."""
        return dataclasses.replace(self, **changes)

    @property
    def compression_stiffness(self) -> float:
        """Stiffness per area of the fluid behind the round window, Pa/m.

        Pushing the window in by ``xi`` compresses both chambers' fluid, volume
        ``W (H_SV + H_ST) L``, by ``W H_ST xi``: ``p = rho c^2 H_ST / ((H_SV + H_ST) L) xi``
        (``rho c^2 / (2L)`` for equal chambers). A window much more compliant than this is
        a pressure release for the fast wave; one as stiff or stiffer is not.
        """
        box = self.box
        return (box.rho * box.sound_speed**2 * self.height_st
                / ((self.height_sv + self.height_st) * box.length))

    @property
    def release(self) -> bool:
        """Whether the round window is a pressure release (``Z_RW = 0``)."""
        return self.round_window_impedance == 0


def mirrored(model: TwoChamberModel) -> BoxModel:
    """Today's mirrored model of the same box: one SV-height chamber, BM loaded by ``2p``.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> mirrored(TwoChamberModel(BoxModel(bm_mass=0.2))).chambers
    2
    """
    check_instance("model", model, TwoChamberModel)
    return model.box.replace(height=model.height_sv, chambers=2)


def _bm_nodes(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    node = mesh.bm_face_nodes
    return node, node + mesh.n_face


def _scatter(out: np.ndarray, g: np.ndarray, rows: tuple, cols: tuple) -> None:
    """Add ``[[g, -g], [-g, g]]`` on (SV, ST) node pairs ``rows`` x ``cols`` of ``out``."""
    for i, r in enumerate(rows):
        for j, c in enumerate(cols):
            out[(slice(None), *np.ix_(r, c))] += g if i == j else -g


@dataclass(frozen=True)
class TwoChamberSegments:
    """The condensed dynamic stiffness of every two-chamber segment (Eq. 25).

    A segment's ``4 n_face`` pressures are ordered left face (SV, ST), right face (SV, ST).

    Attributes
    ----------
    model : TwoChamberModel
    mesh : Mesh
    frequency : float
        Hz.
    x : ndarray (nx,)
        Segment centres, m.
    fluid_sv, fluid_st : ndarray (2 n_face, 2 n_face)
        ``H - w^2 Q`` of one segment of each chamber (left-face DOFs first).
    bm : ndarray (nx, 2 (ny_bm + 1), 2 (ny_bm + 1))
        ``G(n) = -rho w^2 S^T A(n)^-1 S`` on the BM nodes (left, then right face).
    sv : Segments
        The SV chamber alone (``chambers=1``), whose plate recovery (``-A^-1 S``) and modal
        vector the two-chamber model shares.
    st_face_mass : ndarray (n_face, n_face)
        ``int N N dS`` over an ST face, m² (the round window's membrane term).

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> seg = two_chamber_segments(TwoChamberModel(BoxModel(bm_mass=0.2)), 1000.0,
    ...                            Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1))
    >>> seg.dense(0).shape, seg.n_face                 # 2 faces x 2 chambers x 6 nodes
    ((24, 24), 12)
    """

    model: TwoChamberModel
    mesh: Mesh
    frequency: float
    x: np.ndarray
    fluid_sv: np.ndarray
    fluid_st: np.ndarray
    bm: np.ndarray
    sv: Segments
    st_face_mass: np.ndarray

    def __post_init__(self) -> None:
        check_instance("model", self.model, TwoChamberModel)
        check_instance("mesh", self.mesh, Mesh)
        check_instance("sv", self.sv, Segments)
        object.__setattr__(self, "frequency", check_frequency(self.frequency))
        _freeze(self, ("x", "fluid_sv", "fluid_st", "bm", "st_face_mass"))
        nf, nb, nx = self.mesh.n_face, 2 * (self.mesh.ny_bm + 1), self.mesh.nx
        _check_shapes(self, (("x", (nx,)), ("fluid_sv", (2 * nf, 2 * nf)),
                             ("fluid_st", (2 * nf, 2 * nf)), ("bm", (nx, nb, nb)),
                             ("st_face_mass", (nf, nf))), f" for mesh {self.mesh}")

    @property
    def omega(self) -> float:
        """Angular frequency, rad/s."""
        return 2 * math.pi * self.frequency

    @property
    def n(self) -> int:
        """Number of segments, ``mesh.nx``."""
        return len(self.x)

    @property
    def n_face(self) -> int:
        """Pressures on one face of both chambers, ``2 mesh.n_face`` (90)."""
        return 2 * self.mesh.n_face

    def blocks(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(D~_LL, D~_LR, D~_LL + D~_LR)`` of every segment, each ``(nx, 2 nf, 2 nf)``.

        The sum's fluid part ``(Delta/2)(Kyz - k0^2 Myz)`` is formed from the cross-sections
        directly (the ``+-Myz/Delta`` of the other two cancel in it), as in
        :func:`cochlea.solvers.wfe.face_blocks`. ``D~_RR = D~_LL`` and ``D~_RL = D~_LR^T =
        D~_LR`` (a segment is mirror-symmetric in x).
        """
        nf, nx = self.mesh.n_face, self.n
        k0sq = (self.omega / self.model.box.sound_speed) ** 2
        delta = self.mesh.spacing(self.model.box)
        ll = np.zeros((nx, 2 * nf, 2 * nf), complex)
        lr = np.zeros_like(ll)
        s = np.zeros_like(ll)
        for i, (fl, which) in enumerate(((self.fluid_sv, "sv"), (self.fluid_st, "st"))):
            sl = slice(i * nf, (i + 1) * nf)
            cs = cross_section(self.model.chamber(which), self.mesh)
            ll[:, sl, sl] = fl[:nf, :nf]
            lr[:, sl, sl] = fl[:nf, nf:]
            s[:, sl, sl] = (delta / 2) * (cs.stiffness - k0sq * cs.mass)
        nb = self.bm.shape[1] // 2
        g_ll, g_lr = self.bm[:, :nb, :nb], self.bm[:, :nb, nb:]
        nodes = _bm_nodes(self.mesh)
        _scatter(ll, g_ll, nodes, nodes)
        _scatter(lr, g_lr, nodes, nodes)
        _scatter(s, g_ll + g_lr, nodes, nodes)
        return ll, lr, s

    def blocks_of_family(self, sign: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Equal chambers: ``(D~_LL, D~_LR, D~_LL + D~_LR)`` of the antisymmetric
        (``sign = +1``: ``p_ST = -p_SV``, BM block ``2G``, the mirrored model's segments,
        ``(nx, nf, nf)``) or the symmetric fields (``-1``: the rigid duct, ``(1, nf, nf)``).
        """
        if sign not in (1, -1):
            raise ValueError(f"sign must be +1 or -1, got {sign!r}")
        if not _splits(self):
            raise ValueError(f"the fields split only for equal chambers, got heights "
                             f"{self.model.heights} m")
        nf = self.mesh.n_face
        k0sq = (self.omega / self.model.box.sound_speed) ** 2
        cs = cross_section(self.model.chamber("sv"), self.mesh)
        f = self.fluid_sv.astype(complex)
        blocks = [f[:nf, :nf], f[:nf, nf:],
                  (self.mesh.spacing(self.model.box) / 2) * (cs.stiffness - k0sq * cs.mass)]
        if sign == -1:
            return tuple(b[None].astype(complex) for b in blocks)
        nb = self.bm.shape[1] // 2
        g_ll, g_lr = self.bm[:, :nb, :nb], self.bm[:, :nb, nb:]
        ix = np.ix_(self.mesh.bm_face_nodes, self.mesh.bm_face_nodes)
        out = []
        for b, g in zip(blocks, (g_ll, g_lr, g_ll + g_lr), strict=True):
            b = np.broadcast_to(b, (self.n, nf, nf)).astype(complex)
            b[(slice(None), *ix)] += 2 * g
            out.append(b)
        return tuple(out)

    def dense(self, n: int | None = None) -> np.ndarray:
        """``D~(n)`` as ``(4 nf, 4 nf)`` matrices (faces L, R; chambers SV, ST), all or one."""
        nf = self.mesh.n_face
        d = np.zeros((self.n, 4 * nf, 4 * nf), complex)
        for i, fl in enumerate((self.fluid_sv, self.fluid_st)):
            idx = np.r_[i * nf:(i + 1) * nf, (2 + i) * nf:(3 + i) * nf]
            d[(slice(None), *np.ix_(idx, idx))] = fl
        node = self.mesh.bm_face_nodes
        sv = np.r_[node, node + 2 * nf]
        _scatter(d, self.bm, (sv, sv + nf), (sv, sv + nf))
        return d if n is None else d[n]

    def bm_displacement(self, p_left: np.ndarray, p_right: np.ndarray) -> np.ndarray:
        """Plate DOFs ``w(n) = -A^-1 S (p_SV - p_ST)`` (Eq. 24) from the face pressures.

        ``p_left``, ``p_right``: ``(nx, 2 nf, ...)`` (SV then ST), Pa. Returns
        ``(nx, n_plate, ...)`` (m and rad).
        """
        nf = self.mesh.n_face
        shape = (self.n, 2 * nf)
        p_left = check_array("p_left", p_left, dtype=complex, finite=False)
        p_right = check_array("p_right", p_right, dtype=complex, finite=False)
        for name, p in (("p_left", p_left), ("p_right", p_right)):
            if p.shape[:2] != shape:
                raise ValueError(f"{name} must have shape {shape} + (...), got {p.shape}")
        if p_left.shape != p_right.shape:
            raise ValueError(f"p_left and p_right must have the same shape, got "
                             f"{p_left.shape} and {p_right.shape}")
        node = self.mesh.bm_face_nodes                 # only the BM nodes load the plate
        dp = np.concatenate([p_left[:, node] - p_left[:, nf + node],
                             p_right[:, node] - p_right[:, nf + node]], axis=1)
        r = self.sv.recovery
        return (r @ dp) if dp.ndim == 3 else (r @ dp.reshape(dp.shape[:2] + (-1,))).reshape(
            (r.shape[0], r.shape[1]) + dp.shape[2:])

    def modal_velocity(self, w: np.ndarray) -> np.ndarray:
        """Modal BM velocity ``2 i w s^T w(n)`` (Eq. 22), m/s."""
        return self.sv.modal_velocity(w)


@limit_threads
def two_chamber_segments(model: TwoChamberModel, frequency: float,
                         mesh: Mesh | None = None) -> TwoChamberSegments:
    """The two-chamber segments of ``model`` at ``frequency`` (Hz) on ``mesh`` (Eq. 25).

    ``mesh``: default the paper's ``Mesh()``, ``nz`` elements across each chamber.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> seg = two_chamber_segments(TwoChamberModel(BoxModel(bm_mass=0.2)), 1000.0)
    >>> seg.n, seg.n_face
    (512, 90)
    """
    check_instance("model", model, TwoChamberModel)
    mesh = Mesh() if mesh is None else check_instance("mesh", mesh, Mesh)
    sv = segment_stiffness(model.chamber("sv"), frequency, mesh)
    omega = 2 * math.pi * sv.frequency
    kx, mx = linear_1d(mesh.spacing(model.box))
    cs = cross_section(model.chamber("st"), mesh)
    k0sq = (omega / model.box.sound_speed) ** 2
    fluid_st = np.kron(kx, cs.mass) + np.kron(mx, cs.stiffness - k0sq * cs.mass)
    # int N N dS over a face: the y-z mass matrix (Myz) of the cross-section
    return TwoChamberSegments(model=model, mesh=mesh, frequency=sv.frequency, x=sv.x,
                              fluid_sv=sv.fluid, fluid_st=_seal(fluid_st), bm=sv.bm, sv=sv,
                              st_face_mass=_seal(cs.mass))


def _resolve(model, frequency, mesh, caller: str) -> TwoChamberSegments:
    if isinstance(model, TwoChamberSegments):
        if frequency is not None or mesh is not None:
            raise TypeError(f"{caller}(segments) takes no frequency or mesh: the segments "
                            "carry their own")
        return model
    if not isinstance(model, TwoChamberModel):
        raise TypeError(f"{caller}: model must be a TwoChamberModel or TwoChamberSegments, "
                        f"got {type(model).__name__} {model!r}"[:300])
    if frequency is None:
        raise TypeError(f"{caller}(model, frequency, mesh=None): frequency (Hz) is required")
    return two_chamber_segments(model, frequency, mesh)


def _opening_segments(model: TwoChamberModel, mesh: Mesh) -> int:
    """Segments in the helicotrema opening: ``round(L_h / Delta)``, at most ``nx - 1``."""
    n_open = int(round(model.helicotrema_length / mesh.spacing(model.box)))
    if n_open > mesh.nx - 1:
        raise ValueError(f"helicotrema_length must leave at least one segment of partition; "
                         f"got {model.helicotrema_length} m = {n_open} of the mesh's "
                         f"nx = {mesh.nx} segments")
    return n_open


def _face_constraints(model: TwoChamberModel, mesh: Mesh) -> dict[int, tuple]:
    """The faces whose ST nodes are not their own DOFs: ``{face: (joined, to, released)}``.

    ``joined`` ST nodes (the helicotrema's end face; the opening's partition nodes) take
    the pressure of SV nodes ``to``; ``released`` ST nodes (the round window) are zero.
    """
    nf, nx = mesh.n_face, mesh.nx
    partition = np.arange(mesh.ny + 1) * (mesh.nz + 1)      # z = 0 nodes, whole width
    out = {}
    for i in range(nx - _opening_segments(model, mesh), nx):
        out[i] = (partition, partition, np.array([], int))
    out[nx] = (np.arange(nf), np.arange(nf), np.array([], int))
    if model.release:
        out[0] = (np.array([], int), np.array([], int), np.arange(nf))
    return out


def _change_of_variables(nf: int, joined, to) -> np.ndarray:
    """``T`` with ``p = T z``: a joined ST node's pressure is its SV node's plus ``z``'s own
    (then constrained to zero), every other pressure is its ``z``."""
    t = np.eye(2 * nf)
    t[nf + joined, to] = 1.0
    return t


def _solve_general(seg: TwoChamberSegments, q0: np.ndarray) -> np.ndarray:
    """All faces' ``2 nf`` pressures by one block-tridiagonal elimination
    (:func:`cochlea.solvers.fe.block_tridiagonal_solve`). A joined node is a change of variables,
    ``p_ST = p_SV + d``, and ``d`` (like a released node's pressure) is held at zero by an
    identity row and column, so every block keeps its size and the system its symmetry."""
    from ..solvers.fe import block_tridiagonal_solve

    nf, nx = seg.mesh.n_face, seg.mesh.nx
    ll, lr, _ = seg.blocks()
    diag = np.zeros((nx + 1, 2 * nf, 2 * nf), complex)
    diag[:nx] += ll                   # D~_LL(i)
    diag[1:] += ll                    # D~_RR(i - 1) = D~_LL(i - 1)
    diag[0] += _round_window(seg)
    upper = lr
    rhs = np.zeros((nx + 1, 2 * nf), complex)
    rhs[0] = q0
    transforms = {}
    for i, (joined, to, released) in _face_constraints(seg.model, seg.mesh).items():
        t = _change_of_variables(nf, joined, to)
        transforms[i] = t
        fixed = nf + np.concatenate([joined, released])
        diag[i] = t.T @ diag[i] @ t
        rhs[i] = t.T @ rhs[i]
        diag[i][fixed, :] = 0
        diag[i][:, fixed] = 0
        diag[i][fixed, fixed] = 1
        rhs[i][fixed] = 0
        if i < nx:
            upper[i] = t.T @ upper[i]
            upper[i][fixed, :] = 0
        if i > 0:
            upper[i - 1] = upper[i - 1] @ t
            upper[i - 1][:, fixed] = 0
    z = block_tridiagonal_solve(diag, upper, rhs)
    for i, t in transforms.items():
        z[i] = t @ z[i]
    return z


def _splits(seg: TwoChamberSegments) -> bool:
    """Equal chambers: the fields split exactly into symmetric and antisymmetric ones."""
    return seg.model.height_sv == seg.model.height_st


def _round_window(seg: TwoChamberSegments) -> np.ndarray:
    """The round window's ``(i w rho / Z_RW) int N N dS`` on the ST part of face 0."""
    nf = seg.mesh.n_face
    r = np.zeros((2 * nf, 2 * nf), complex)
    z = seg.model.round_window_impedance
    if not seg.model.release and math.isfinite(abs(z)):
        r[nf:, nf:] = (1j * seg.omega * seg.model.box.rho / z) * seg.st_face_mass
    return r


def _condense(diag: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, list]:
    """Eliminate a block-tridiagonal system from its last face to its first (no sources
    beyond the first face): the first face's Schur complement and the factors ``g_i`` with
    ``x_{i+1} = -g_i x_i``."""
    a = diag[-1]
    g = [None] * (len(diag) - 1)
    for i in range(len(diag) - 2, -1, -1):
        g[i] = np.linalg.solve(a, upper[i].T)
        a = diag[i] - upper[i] @ g[i]
    return a, g


def _solve_split(seg: TwoChamberSegments, q0: np.ndarray) -> np.ndarray:
    """Equal chambers: ``u = (p_SV + p_ST)/sqrt 2`` sees the rigid duct (faces 0..nx, the
    helicotrema face free), ``a = (p_SV - p_ST)/sqrt 2`` the mirrored model (``a = 0`` at
    ``x = L``); each is condensed onto face 0, where the round window couples them."""
    nf, nx = seg.mesh.n_face, seg.mesh.nx
    f = seg.fluid_sv.astype(complex)
    ll_f, lr_f = f[:nf, :nf], f[:nf, nf:]
    nb = seg.bm.shape[1] // 2
    ix = np.ix_(seg.mesh.bm_face_nodes, seg.mesh.bm_face_nodes)
    ll_a = np.broadcast_to(ll_f, (nx, nf, nf)).copy()
    ll_a[(slice(None), *ix)] += 2 * seg.bm[:, :nb, :nb]
    lr_a = np.broadcast_to(lr_f, (nx, nf, nf)).copy()
    lr_a[(slice(None), *ix)] += 2 * seg.bm[:, :nb, nb:]
    diag_a = ll_a.copy()
    diag_a[1:] += ll_a[:-1]
    s_a, g_a = _condense(diag_a, lr_a[:-1])
    # the symmetric field is the rigid duct, the same in every segment: in the
    # cross-section's modes (Kyz psi = kappa^2 Myz psi, psi^T Myz psi = 1) its blocks are
    # diagonal, and each mode is a scalar chain along x, condensed for all modes at once
    cs = cross_section(seg.model.chamber("sv"), seg.mesh)
    _, psi = scipy.linalg.eigh(cs.stiffness, cs.mass)
    d_ll = np.einsum("ki,kl,li->i", psi, ll_f, psi)      # psi^T D~_LL psi (diagonal)
    d_lr = np.einsum("ki,kl,li->i", psi, lr_f, psi)
    g_s = np.empty((nx, nf), complex)
    a_s = d_ll.astype(complex)                            # the helicotrema face (one segment)
    for i in range(nx - 1, -1, -1):
        g_s[i] = d_lr / a_s
        a_s = (d_ll if i == 0 else 2 * d_ll) - d_lr * g_s[i]
    m_psi = cs.mass @ psi
    s_s = (m_psi * a_s) @ m_psi.T                         # back in nodal pressures
    eye = np.eye(nf)
    t = np.block([[eye, eye], [eye, -eye]]) / math.sqrt(2)
    zero = np.zeros((nf, nf))
    k0 = t @ np.block([[s_s, zero], [zero, s_a]]) @ t + _round_window(seg)
    rhs0 = q0.astype(complex)
    if seg.model.release:            # p_ST = 0 on the base face: an identity row and column
        k0[nf:, :] = 0
        k0[:, nf:] = 0
        k0[nf:, nf:] = np.eye(nf)
        rhs0[nf:] = 0
    p0 = np.linalg.solve(k0, rhs0)
    ua = t @ p0
    a = np.zeros((nx + 1, nf), complex)
    a[0] = ua[nf:]
    for i in range(nx - 1):
        a[i + 1] = -g_a[i] @ a[i]
    u_modal = np.empty((nx + 1, nf), complex)
    u_modal[0] = m_psi.T @ ua[:nf]
    u_modal[1:] = u_modal[0] * np.cumprod(-g_s, axis=0)
    u = u_modal @ psi.T
    p = np.concatenate([u + a, u - a], axis=1) / math.sqrt(2)
    p[0] = p0                      # the base face as solved (released nodes exactly zero)
    return p


@dataclass(frozen=True)
class TwoChamberResult:
    """The two-chamber FE response at one frequency (per m/s of stapes velocity).

    Attributes
    ----------
    x : ndarray (nx,)
        Segment centres, m.
    v_bm : ndarray (nx,)
        Modal BM velocity (Eq. 22), m/s per m/s; positive into the SV.
    p_sv, p_st : ndarray (nx + 1, n_face)
        Nodal pressures of the scala vestibuli and the scala tympani on every face, Pa per
        m/s (the ST's on the ``x = 0`` face are zero for a pressure-release round window).
    w : ndarray (nx, n_plate)
        Plate DOFs, per m/s.
    segments : TwoChamberSegments
    stapes_velocity, window_velocity : complex
        The drive: velocities into the SV at the stapes and into the ST at its window, m/s.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> res = solve(TwoChamberModel(BoxModel(bm_mass=0.2)), 1000.0,
    ...             Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1))
    >>> res.p_sv.shape, float(abs(res.p_st[0]).max())        # round window: released
    ((257, 6), 0.0)
    """

    x: np.ndarray
    v_bm: np.ndarray
    p_sv: np.ndarray
    p_st: np.ndarray
    w: np.ndarray
    segments: TwoChamberSegments
    stapes_velocity: complex = 1.0
    window_velocity: complex = 0.0

    def __post_init__(self) -> None:
        check_instance("segments", self.segments, TwoChamberSegments)
        _freeze(self, ("x", "v_bm", "p_sv", "p_st", "w"))
        mesh = self.segments.mesh
        _check_shapes(self, (("x", (mesh.nx,)), ("v_bm", (mesh.nx,)),
                             ("p_sv", (mesh.nx + 1, mesh.n_face)),
                             ("p_st", (mesh.nx + 1, mesh.n_face))))

    @property
    def pressure(self) -> np.ndarray:
        """Face pressures of both chambers, ``(nx + 1, 2 n_face)``: SV then ST."""
        return np.concatenate([self.p_sv, self.p_st], axis=1)

    def face_flux(self) -> tuple[np.ndarray, np.ndarray]:
        """Nodal fluxes ``(q_L(n), q_R(n))`` of every segment, ``q = D~ p`` (Eq. 25)."""
        seg = self.segments
        p = self.pressure
        ll, lr, _ = seg.blocks()
        pl, pr = p[:-1], p[1:]
        q_l = (ll @ pl[:, :, None] + lr @ pr[:, :, None])[:, :, 0]
        q_r = (np.swapaxes(lr, 1, 2) @ pl[:, :, None] + ll @ pr[:, :, None])[:, :, 0]
        return q_l, q_r

    def mean_pressure(self) -> tuple[np.ndarray, np.ndarray]:
        """Face-averaged pressures ``(SV, ST)`` on every face, ``(nx + 1,)`` each, Pa."""
        out = []
        for which, p in (("sv", self.p_sv), ("st", self.p_st)):
            area = cross_section(self.segments.model.chamber(which),
                                 self.segments.mesh).face_area
            out.append(p @ area / area.sum())
        return out[0], out[1]


@limit_threads
def solve(model: TwoChamberModel | TwoChamberSegments, frequency: float | None = None,
          mesh: Mesh | None = None, *, stapes_velocity: complex = 1.0,
          window_velocity: complex = 0.0, split: bool | None = None) -> TwoChamberResult:
    """The two-chamber FE response (Eqs. 18-22) to a stapes (and ST window) drive.

    Parameters
    ----------
    model : TwoChamberModel or TwoChamberSegments
    frequency : float
        Hz; only with a model.
    mesh : Mesh, optional
        Default ``Mesh()``; only with a model.
    stapes_velocity : complex
        Uniform velocity into the SV at ``x = 0``, m/s (default 1).
    window_velocity : complex
        Uniform velocity into the ST at ``x = 0``, m/s (default 0): a piston in the round
        window's place (in parallel with its impedance; not allowed with a
        pressure-release window). ``-stapes_velocity`` with a rigid window is the
        antisymmetric drive of the mirrored model.
    split : bool, optional
        Equal chambers without a helicotrema opening (``None``, the default, decides):
        the symmetric and antisymmetric fields are eliminated apart (blocks of ``n_face``)
        and coupled on the base face only. ``False``: one elimination of the ``2 n_face``
        faces (for checks; the only way for unequal chambers or an opening).

    Returns
    -------
    TwoChamberResult

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, fe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> tc = TwoChamberModel(BoxModel(bm_mass=0.2), round_window_impedance=math.inf)
    >>> res = solve(tc, 1000.0, mesh, window_velocity=-1.0)       # antisymmetric drive
    >>> ref = fe.solve(mirrored(tc), 1000.0, mesh)
    >>> bool(np.abs(res.v_bm - ref.v_bm).max() < 1e-10 * np.abs(ref.v_bm).max())
    True
    """
    seg = _resolve(model, frequency, mesh, "chambers.solve")
    model, mesh = seg.model, seg.mesh
    v_s = complex(check_array("stapes_velocity", stapes_velocity, (), dtype=complex))
    v_w = complex(check_array("window_velocity", window_velocity, (), dtype=complex))
    if model.release and v_w != 0:
        raise ValueError(f"window_velocity must be 0 with a pressure-release round window "
                         f"(round_window_impedance=0), got {window_velocity!r}")
    nf = mesh.n_face
    omega, rho = seg.omega, model.box.rho
    area_sv = cross_section(model.chamber("sv"), mesh).face_area
    area_st = cross_section(model.chamber("st"), mesh).face_area
    q0 = np.concatenate([1j * omega * rho * v_s * area_sv, 1j * omega * rho * v_w * area_st])
    can_split = _splits(seg) and _opening_segments(model, mesh) == 0
    if split is not None and not isinstance(split, bool | np.bool_):
        raise TypeError(f"split must be None, True or False, got {type(split).__name__} "
                        f"{split!r}")
    if split and not can_split:
        raise ValueError(f"split=True needs equal chambers and no helicotrema opening, got "
                         f"heights {model.heights} m, helicotrema_length "
                         f"{model.helicotrema_length} m")
    if can_split if split is None else split:
        p = _solve_split(seg, q0)
    else:
        p = _solve_general(seg, q0)
    if not np.all(np.isfinite(p)):
        raise ValueError(f"the two-chamber FE system at frequency={seg.frequency} Hz gave a "
                         "non-finite solution (singular system?)")
    w = seg.bm_displacement(p[:-1], p[1:])
    return TwoChamberResult(x=seg.x, v_bm=_seal(seg.modal_velocity(w)), p_sv=_seal(p[:, :nf]),
                            p_st=_seal(p[:, nf:]), w=_seal(w), segments=seg,
                            stapes_velocity=v_s, window_velocity=v_w)


@limit_threads
def power_balance(res: TwoChamberResult) -> tuple[float, float]:
    """Time-averaged power in at the windows and out through the BM and round window, W.

    In: ``(1/2) Re(p^H V int N dS)`` at the stapes (SV) and at a driven window (ST). Out:
    the plate's hysteretic loss ``(w eta / 2) sum_n D(n) w(n)^H K w(n)`` (as
    :func:`cochlea.solvers.fe.power_balance`) plus the round window's ``(1/2) Re(1/Z_RW) p^H M p``
    (its membrane's loss; none when released or rigid). The fluid is lossless, so the two
    are equal: a check of every end condition and of the plate's load in both chambers.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> tc = TwoChamberModel(BoxModel(bm_mass=0.2), round_window_impedance=2e6 + 1e6j)
    >>> p_in, p_out = power_balance(solve(tc, 1000.0, Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)))
    >>> bool(abs(p_out / p_in - 1) < 1e-9)
    True
    """
    check_instance("res", res, TwoChamberResult, "the TwoChamberResult of chambers.solve")
    seg = res.segments
    model, mesh = seg.model, seg.mesh
    p_in = 0.0
    for which, p, v in (("sv", res.p_sv[0], res.stapes_velocity),
                        ("st", res.p_st[0], res.window_velocity)):
        area = cross_section(model.chamber(which), mesh).face_area
        p_in += 0.5 * float(np.real(np.conj(p) @ area * v))
    sl = plate_modes(model.chamber("sv"), mesh)[0]
    energy = np.einsum("ni,ij,nj->n", res.w.conj(), sl.stiffness, res.w).real
    p_out = 0.5 * seg.omega * float(np.sum(_plate_loss(seg.sv) * energy))
    z = model.round_window_impedance
    if not model.release and math.isfinite(abs(z)):
        p = res.p_st[0]
        p_out += 0.5 * (1 / z).real * float(np.real(p.conj() @ seg.st_face_mass @ p))
    return p_in, p_out


def compression_factor(reference, model: TwoChamberModel) -> complex:
    """The mirrored response's factor under the physiological drive, long-wave estimate.

    With a pressure-release round window and equal chambers, the stapes' volume velocity
    ``V A`` splits: the antisymmetric (slow) field takes ``V_d A``, and the symmetric field,
    whose pressure ``p_c = Delta p(0) / 2`` is nearly uniform over the cochlea (the fast
    wave, ``k_0 L << 1``), compresses both chambers' fluid, ``2 A L`` in volume, at the rate
    ``i w 2 A L p_c / (rho c^2)``; half of that is drawn through the SV. So
    ``V_d = V - i w L p_c / (rho c^2)``, and with ``Delta p(0) = 2 Z_m V_d`` (``Z_m`` the
    mirrored model's mean base pressure per unit stapes velocity, Pa s/m)

        v_BM(two chambers) / v_BM(mirrored) = 1 / (1 + i w L Z_m / (rho c^2)),

    the same at every x, to ``O((k_0 L)^2)`` of the correction (``p_c``'s non-uniformity).

    Parameters
    ----------
    reference : cochlea.solvers.fe.FEResult
        The mirrored model's response (:func:`mirrored`), per unit stapes velocity.
    model : TwoChamberModel
        Equal chambers, a pressure-release window.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, fe
    >>> tc = TwoChamberModel(BoxModel(bm_mass=0.2))
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> factor = compression_factor(fe.solve(mirrored(tc), 1000.0, mesh), tc)
    >>> bool(abs(factor - 1) < 0.02)
    True
    """
    from ..solvers.fe import FEResult

    check_instance("reference", reference, FEResult, "the FEResult of cochlea.fe.solve")
    check_instance("model", model, TwoChamberModel)
    if not model.release or model.height_sv != model.height_st:
        raise ValueError("compression_factor needs equal chambers and a pressure-release "
                         f"round window, got heights {model.heights} m, "
                         f"round_window_impedance {model.round_window_impedance}")
    if reference.segments.model != mirrored(model):
        raise ValueError("reference must be the response of mirrored(model)")
    area = cross_section(reference.segments.model, reference.segments.mesh).face_area
    z_m = complex(reference.pressure[0] @ area / area.sum())
    box = model.box
    omega = reference.segments.omega
    return 1 / (1 + 1j * omega * box.length * z_m / (box.rho * box.sound_speed**2))


@dataclass(frozen=True)
class TwoChamberWaves:
    """The waves of every two-chamber segment, forward waves tracked along x (Eqs. 26-32).

    As :class:`cochlea.solvers.wfe.Waves`, with ``m = 2 n_face`` (SV, then ST) pressures a face:
    twice as many waves. Column 0 is the slow wave (the least attenuated at the base apart
    from the fast one), column 1 the fast wave (the most nearly uniform pressure over both
    chambers at the base), then increasing attenuation at the base.

    Attributes
    ----------
    x : ndarray (nx,)
    k, lam, norm : ndarray (nx, m)
        Forward wavenumbers (rad/m, ``Im k <= 0``), eigenvalues ``exp(-i k Delta)``, and the
        symplectic normalisation ``(1/lambda - lambda) phi^T D~_LR phi``.
    phi, q_forward, q_backward : ndarray (nx, m, m)
        Pressure parts (unit 2-norm) and the forward and backward flux parts of the states.
    segments : TwoChamberSegments

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> waves = analyse(TwoChamberModel(BoxModel(bm_mass=0.2)), 1000.0,
    ...                 Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1))
    >>> waves.k.shape, round(float(waves.antisymmetry()[0, 1]), 12)   # fast: symmetric
    ((256, 12), 0.0)
    """

    x: np.ndarray
    k: np.ndarray
    lam: np.ndarray
    phi: np.ndarray
    q_forward: np.ndarray
    q_backward: np.ndarray
    norm: np.ndarray
    segments: TwoChamberSegments

    def __post_init__(self) -> None:
        check_instance("segments", self.segments, TwoChamberSegments)
        _freeze(self, ("x", "k", "lam", "phi", "q_forward", "q_backward", "norm"))
        nx, m = self.segments.n, self.segments.n_face
        _check_shapes(self, (("x", (nx,)), ("k", (nx, m)), ("lam", (nx, m)), ("norm", (nx, m)),
                             ("phi", (nx, m, m)), ("q_forward", (nx, m, m)),
                             ("q_backward", (nx, m, m))))

    def antisymmetry(self) -> np.ndarray:
        """``|phi_SV - phi_ST|^2 / (2 |phi|^2)`` node by node, ``(nx, m)``: 1 for a wave of
        opposite pressures in the two chambers (the mirrored model's), 0 for equal ones."""
        nf = self.segments.mesh.n_face
        sv, st = self.phi[:, :nf], self.phi[:, nf:]
        num = np.sum(np.abs(sv - st) ** 2, axis=1)
        return num / (2 * np.sum(np.abs(self.phi) ** 2, axis=1))

    def side_ratio(self) -> np.ndarray:
        """Mean ST over mean SV pressure of each wave on the partition's BM nodes, ``(nx, m)``
        (``-1`` for the mirrored model's waves, ``+1`` for a BM-free one)."""
        nf = self.segments.mesh.n_face
        node = self.segments.mesh.bm_face_nodes
        return self.phi[:, nf + node].mean(axis=1) / self.phi[:, node].mean(axis=1)

    def amplitudes(self, p: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Forward and backward amplitudes of the states ``[p; q]``, ``(nx, m)`` each
        (Eqs. 34-36, the closed-form left eigenvectors)."""
        shape = (self.segments.n, self.segments.n_face)
        p = check_array("p", p, shape, dtype=complex, finite=False)
        q = check_array("q", q, shape, dtype=complex, finite=False)
        def dot(a, v):           # sum_k a[n, k, j] v[n, k]
            return (v[:, None, :] @ a)[:, 0]

        pq = dot(self.phi, q)
        num_f = dot(self.q_backward, p) - pq
        num_b = pq - dot(self.q_forward, p)
        return num_f / self.norm, num_b / self.norm

    def bm_velocity(self, which: str = "forward") -> np.ndarray:
        """Modal BM velocity (Eq. 22) of each wave's unit eigenvector, ``(nx, m)``:
        ``phi`` on the segment's left face, ``lambda^{+-1} phi`` on its right."""
        if which not in ("forward", "backward"):
            raise ValueError(f"which must be 'forward' or 'backward', got {which!r}")
        lam = self.lam if which == "forward" else 1 / self.lam
        seg = self.segments
        return seg.modal_velocity(seg.bm_displacement(self.phi, self.phi * lam[:, None, :]))


@limit_threads
def analyse(model: TwoChamberModel | TwoChamberSegments, frequency: float | None = None,
            mesh: Mesh | None = None, *, track: bool = True,
            split: bool | None = None) -> TwoChamberWaves:
    """The two-chamber waves of every segment (Eqs. 26-32), tracked along x.

    The half-size reduction of :func:`cochlea.solvers.wfe.analyse` (``(D~_LL + D~_RR) phi =
    -mu D~_LR phi``, shifted), its forward selection (by power flow where ``|lambda| = 1``)
    and its tracking (assignment on the left-right eigenvector products) on faces of
    ``2 n_face`` pressures. ``track=False``: each segment's slow and fast waves first, the
    others by ``Im k`` (within each family when split).

    Warns :class:`cochlea.solvers.wfe.AliasingWarning`, as :func:`cochlea.solvers.wfe.analyse` does,
    if a resolved wave (``|lambda| > 1/2``) has ``|Re k| Delta > pi/2``.

    ``split``: for equal chambers (``None``, the default, decides) the problem splits
    exactly into the antisymmetric waves (the mirrored model's segments) and the symmetric
    ones (the rigid duct), each of ``n_face`` pressures, solved and tracked apart: 8 times
    fewer operations. ``split=False`` solves the full ``2 n_face`` problem (for checks).

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> waves = analyse(TwoChamberModel(BoxModel(bm_mass=0.2)), 1000.0, mesh)
    >>> k_fast = plane_wavenumber(waves.segments.model, 1000.0, mesh)
    >>> bool(np.allclose(waves.k[:, 1], k_fast, rtol=1e-9, atol=0))
    True
    """
    if not isinstance(track, bool | np.bool_):
        raise TypeError(f"track must be True or False, got {type(track).__name__} {track!r}")
    seg = _resolve(model, frequency, mesh, "chambers.analyse")
    if split is None:
        split = _splits(seg)
    elif not isinstance(split, bool | np.bool_):
        raise TypeError(f"split must be None, True or False, got {type(split).__name__} "
                        f"{split!r}")
    elif split and not _splits(seg):
        raise ValueError(f"split=True needs equal chambers, got heights {seg.model.heights} m")
    delta = seg.mesh.spacing(seg.model.box)
    area = np.concatenate([cross_section(seg.model.chamber(w), seg.mesh).face_area
                           for w in ("sv", "st")])
    if split:
        k, lam, phi, qf, qb, norm = _family_waves(seg, delta, track, area)
    else:
        ll, c, s = seg.blocks()
        k, lam, phi, qf, qb, norm = _pairs(ll, c, s, seg.omega, delta)
        if track:
            order = _track(phi, qf, qb, norm, _kind_order(k[:1], phi[:1], area)[0])
        else:
            order = _kind_order(k, phi, area)
        take = np.take_along_axis
        k, lam, norm = (take(a, order, axis=1) for a in (k, lam, norm))
        phi, qf, qb = (take(a, order[:, None, :], axis=2) for a in (phi, qf, qb))
    if np.any((np.abs(lam) > 0.5) & (np.abs(k.real) * delta > np.pi / 2)):
        warnings.warn(
            f"a resolved wave has |Re k| Delta > pi/2 at frequency={seg.frequency} Hz: "
            "fewer than 4 elements per wavelength; refine the mesh (nx)",
            AliasingWarning, stacklevel=2)
    return TwoChamberWaves(x=seg.x, k=_seal(k), lam=_seal(lam), phi=_seal(phi),
                           q_forward=_seal(qf), q_backward=_seal(qb), norm=_seal(norm),
                           segments=seg)


def _kind_order(k: np.ndarray, phi: np.ndarray, area: np.ndarray) -> np.ndarray:
    """Column order of each segment's waves: the slow wave (the least attenuated but the
    fast one), the fast wave (the most uniform pressure over both chambers' faces), then
    by attenuation. ``(n, m)``."""
    uniform = np.abs(np.einsum("k,nkj->nj", area, phi)) ** 2 / (
        area.sum() * np.einsum("k,nkj->nj", area, np.abs(phi) ** 2))
    fast = np.argmax(uniform, axis=1)
    order = np.empty(k.shape, dtype=int)
    for n in range(len(k)):
        rest = [j for j in np.argsort(-k[n].imag, kind="stable") if j != fast[n]]
        order[n] = [rest[0], fast[n]] + rest[1:]
    return order


def _pairs(ll, c, s, omega: float, delta: float):
    """Forward waves of segments ``(D~_LL, D~_LR, D~_LL + D~_LR)``, untracked: ``k, lam,
    phi, q_forward, q_backward, norm`` as :func:`cochlea.solvers.wfe.analyse` forms them."""
    return _forward_waves(ll, c, s, delta,
                          f"the two-chamber WFE eigenproblem at omega={omega} rad/s")


def _family_waves(seg: TwoChamberSegments, delta: float, track: bool, area: np.ndarray):
    """Equal chambers: the antisymmetric waves (``p_ST = -p_SV``: the mirrored model's
    segments, BM block ``2G``) and the symmetric ones (``p_ST = p_SV``: the rigid duct, the
    same in every segment), each solved (and tracked) on ``n_face`` pressures, then embedded
    in the ``2 n_face`` faces, in :class:`TwoChamberWaves`' column order."""
    nf, nx = seg.mesh.n_face, seg.n
    anti = _pairs(*seg.blocks_of_family(+1), seg.omega, delta)
    order0 = np.argsort(-anti[0][0].imag, kind="stable")
    order = (_track(*anti[2:], order0) if track
             else np.argsort(-anti[0].imag, axis=1, kind="stable"))
    # untracked: each segment by attenuation, slow (column 0) first within its family
    sym = _pairs(*seg.blocks_of_family(-1), seg.omega, delta)
    a_sv = area[:nf]
    uniform = np.abs(a_sv @ sym[2][0]) ** 2 / (a_sv.sum() * (a_sv @ np.abs(sym[2][0]) ** 2))
    fast = int(np.argmax(uniform))
    # columns: the slow wave, the fast wave, then the rest by attenuation at the base
    k0 = np.concatenate([anti[0][0, order[0]], sym[0][0]])
    rest = [j for j in np.argsort(-k0.imag, kind="stable") if j not in (0, nf + fast)]
    perm = np.array([0, nf + fast] + rest)
    # tracked columns of the concatenated (antisymmetric, symmetric) waves, then perm
    cols = np.concatenate([order, np.broadcast_to(nf + np.arange(nf), (nx, nf))], axis=1)
    cols = cols[:, perm]
    take = np.take_along_axis
    r = 1 / math.sqrt(2)
    out = []
    for a, b in zip(anti, sym, strict=True):
        if a.ndim == 2:
            o = np.concatenate([a, np.broadcast_to(b, (nx, nf))], axis=1)
            out.append(take(o, cols, axis=1))
        else:
            o = np.empty((nx, 2 * nf, 2 * nf), complex)
            o[:, :nf, :nf] = a
            o[:, nf:, :nf] = -a
            o[:, :nf, nf:] = b
            o[:, nf:, nf:] = b
            o *= r
            out.append(take(o, cols[:, None, :], axis=2))
    return out


@limit_threads
def decompose(res: TwoChamberResult, waves: TwoChamberWaves | None = None) -> Decomposition:
    """The two-chamber FE modal BM velocity split into its waves (Eqs. 33-38).

    As :func:`cochlea.solvers.decomposition.decompose`: each segment's right-face state
    ``[p_R; -q_R]`` read with the closed-form left eigenvectors. Columns as in ``waves``
    (0 slow, 1 fast). Meaningful on the partitioned segments (not in a helicotrema opening).

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> res = solve(TwoChamberModel(BoxModel(bm_mass=0.2)), 1000.0,
    ...             Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1))
    >>> dec = decompose(res)
    >>> bool(dec.residual() < 1e-9), bool(np.abs(dec.forward[:, 1]).max() < 1e-12)
    (True, True)
    """
    check_instance("res", res, TwoChamberResult, "the TwoChamberResult of chambers.solve")
    if waves is None:
        waves = analyse(res.segments)
    check_instance("waves", waves, TwoChamberWaves, "the TwoChamberWaves of chambers.analyse")
    if waves.segments is not res.segments and (
            waves.segments.model != res.segments.model
            or waves.segments.frequency != res.segments.frequency
            or waves.segments.mesh != res.segments.mesh):
        raise ValueError("res and waves must come from the same model, frequency and mesh")
    _, q_r = res.face_flux()
    a_f, a_b = waves.amplitudes(res.pressure[1:], -q_r)
    v_f = waves.bm_velocity("forward") * a_f / waves.lam
    v_b = waves.bm_velocity("backward") * a_b * waves.lam
    return Decomposition(x=res.x, forward=_seal(v_f), backward=_seal(v_b),
                         a_forward=_seal(a_f), a_backward=_seal(a_b), total=res.v_bm)


def _grid_k(s: np.ndarray, delta: float) -> np.ndarray:
    """Forward k of linear elements along x for ``p'' = s p`` modes: ``cos k Delta =
    (1 + s Delta^2 / 3) / (1 - s Delta^2 / 6)``; via ``nu = 2 cos k Delta - 2``."""
    nu = (s * delta**2) / (1 - s * delta**2 / 6)
    lam, log_lam = _forward_lambda(np.asarray(nu, complex))
    k = 1j * log_lam / delta
    return np.where(np.abs(np.abs(lam) - 1) < 1e-12, np.abs(k.real) + 0j, k)


def plane_wavenumber(model: TwoChamberModel, frequency: float, mesh: Mesh | None = None):
    """The fast wave's wavenumber on the grid, closed form, rad/m (a float).

    The plane wave (uniform and equal pressure in both chambers) does not load the BM, so
    it is the rigid duct's: with linear elements of length ``Delta`` along x,
    ``cos k Delta = (1 - k0^2 Delta^2 / 3) / (1 + k0^2 Delta^2 / 6)``, ``k0 = w / c``, i.e.
    ``k = k0 (1 - k0^2 Delta^2 / 24 + ...)``. Any heights.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> k = plane_wavenumber(TwoChamberModel(BoxModel()), 1000.0)
    >>> k0 = 2 * math.pi * 1000 / 1500                              # rad/m
    >>> delta = 35e-3 / 512
    >>> bool(abs(k / k0 - (1 - (k0 * delta) ** 2 / 24)) < 1e-15)    # (k0 Delta)^4 ~ 1e-14
    True
    """
    check_instance("model", model, TwoChamberModel)
    mesh = Mesh() if mesh is None else check_instance("mesh", mesh, Mesh)
    k0 = 2 * math.pi * check_frequency(frequency) / model.box.sound_speed
    delta = mesh.spacing(model.box)
    return float(np.real(_grid_k(np.array(-k0**2), delta)))


def rigid_duct_wavenumbers(model: TwoChamberModel, frequency: float, mesh: Mesh | None = None,
                           which: str = "sv") -> np.ndarray:
    """Forward wavenumbers of one chamber's rigid duct on the grid, ``(n_face,)``, rad/m.

    The cross-section's modes ``Kyz psi = kappa^2 Myz psi`` (the y-z grid, rigid walls, the
    partition rigid too) each propagate along x with linear elements as
    ``cos k Delta = (1 + s Delta^2/3) / (1 - s Delta^2/6)``, ``s = kappa^2 - k0^2``: the
    waves of equal chambers' symmetric fields, which do not move the BM. Ascending
    ``kappa``: the first is the plane (fast) wave. ``which``: ``"sv"`` or ``"st"``.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> k = rigid_duct_wavenumbers(TwoChamberModel(BoxModel()), 1000.0, Mesh(nx=64))
    >>> k.shape, bool(k[0].imag == 0 and np.all(k[1:].imag < 0))   # one propagates
    ((45,), True)
    """
    check_instance("model", model, TwoChamberModel)
    mesh = Mesh() if mesh is None else check_instance("mesh", mesh, Mesh)
    k0 = 2 * math.pi * check_frequency(frequency) / model.box.sound_speed
    cs = cross_section(model.chamber(which), mesh)
    kappa2 = np.clip(scipy.linalg.eigh(cs.stiffness, cs.mass, eigvals_only=True), 0, None)
    kappa2[0] = 0.0                         # the plane mode, exactly (round-off otherwise)
    return _grid_k(kappa2 - k0**2, mesh.spacing(model.box))


def long_wave_wavenumbers(model: TwoChamberModel, x, frequency: float,
                          mesh: Mesh | None = None) -> tuple[np.ndarray, np.ndarray]:
    r"""Fast and slow forward wavenumbers of the long-wave two-duct model, rad/m.

    Derivation. Let ``p_1, p_2`` be the SV and ST pressures (uniform over each section,
    areas ``A_i = W H_i``), ``U_i`` their volume velocities along +x and ``v`` the modal BM
    velocity (positive into the SV) of the radial shape ``sin(pi y / B)``, whose volume
    velocity per length is ``(2B/pi) v``. Momentum and mass with compressibility give

    .. math::

        p_i' = -\frac{i\omega\rho}{A_i} U_i, \qquad
        U_1' = -\frac{i\omega A_1}{\rho c^2} p_1 + \frac{2B}{\pi} v, \qquad
        U_2' = -\frac{i\omega A_2}{\rho c^2} p_2 - \frac{2B}{\pi} v,

    and the BM's modal equation (the generalised force of a uniform pressure difference on
    the mode is ``(2B/pi)(p_2 - p_1)``, the modal mass ``B/2`` of the mass per area)
    ``v = (4/pi)(p_2 - p_1) / Z``. With ``exp(-ikx)`` and ``h_i = pi^2 W H_i / (8B)``
    (Eq. 6's effective height):

    .. math::

        (k_0^2 - k^2) p_1 = \frac{i\omega\rho}{h_1 Z}(p_1 - p_2), \qquad
        (k_0^2 - k^2) p_2 = -\frac{i\omega\rho}{h_2 Z}(p_1 - p_2).

    Its determinant is the quadratic in ``k^2``

    .. math::

        (k_0^2 - k^2)\left[k_0^2 - k^2 - \frac{i\omega\rho}{Z}
        \left(\frac{1}{h_1} + \frac{1}{h_2}\right)\right] = 0,

    whose roots are the **fast wave** ``k^2 = k_0^2`` with ``p_1 = p_2`` (the BM does not
    move in it, whatever the heights) and the **slow wave**
    ``k^2 = k_0^2 - i w rho (1/h_1 + 1/h_2) / Z`` with ``h_1 p_1 = -h_2 p_2``; for equal
    chambers, Eq. (7) plus the compressibility ``k_0^2``. ``Z`` is the partition's modal
    impedance per area as the FE plate has it: ``i w (m_0 + m_a) + s (1 + i eta) / (i w)``
    (hysteretic damping ``eta = 2 zeta``, Sec. III a) with ``m_a`` the long-wave near-field
    added mass of the two chambers' grid cross-sections
    (:func:`cochlea.discretisation.segments.added_mass`, one chamber each).

    Parameters
    ----------
    model : TwoChamberModel
    x : array_like
        Positions, m, within ``[0, L]``.
    frequency : float
        Hz.
    mesh : Mesh, optional
        The grid whose cross-sections give ``m_a`` (default ``Mesh()``).

    Returns
    -------
    (k_fast, k_slow) : ndarray (len(x),) each, complex, ``Im k <= 0``.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> kf, ks = long_wave_wavenumbers(TwoChamberModel(BoxModel(bm_mass=0.2)), [5e-3], 1e3)
    >>> round(float(kf[0].real), 4), bool(ks[0].imag < 0 < ks[0].real)
    (4.1888, True)
    """
    check_instance("model", model, TwoChamberModel)
    mesh = Mesh() if mesh is None else check_instance("mesh", mesh, Mesh)
    box = model.box
    x = check_positions(x, box.length)
    omega = 2 * math.pi * check_frequency(frequency)
    k0sq = (omega / box.sound_speed) ** 2
    m_a = sum(added_mass(model.chamber(w), mesh) for w in ("sv", "st"))
    z = (1j * omega * (box.bm_mass + m_a)
         + box.stiffness(x) * (1 + 2j * box.damping_ratio) / (1j * omega))
    h = [math.pi**2 * box.width * hi / (8 * box.bm_width) for hi in model.heights]
    k_slow = np.sqrt(k0sq - 1j * omega * box.rho * (1 / h[0] + 1 / h[1]) / z + 0j)
    k_slow = np.where(k_slow.imag > 0, -k_slow, k_slow)
    return np.full(len(x), math.sqrt(k0sq) + 0j), k_slow


@limit_threads
def round_window_sweep(model: TwoChamberModel, frequency: float, stiffness_ratios,
                       mesh: Mesh | None = None, reference=None) -> tuple[np.ndarray, np.ndarray]:
    """The BM response at the mirrored model's peak against the round window's stiffness.

    The window is a pure stiffness ``Z_RW = s_RW / (i w)`` with ``s_RW = r s_c`` for each
    ratio ``r`` of ``stiffness_ratios`` (> 0) to :attr:`TwoChamberModel.compression_stiffness`
    ``s_c``; the stapes drives the SV alone. Returns the level (dB) and phase (cycles) of
    ``v_BM`` relative to the mirrored model's at its peak place, one per ratio. ``model``'s
    own ``round_window_impedance`` is replaced. ``reference``: the mirrored model's
    :class:`cochlea.solvers.fe.FEResult` at ``frequency`` on ``mesh``, if already solved. A stiff
    window halves the antisymmetric field's share of the prescribed stapes volume velocity
    (``-6`` dB): the ST's base then carries no flux, and the other half compresses the
    fluid.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> db, cyc = round_window_sweep(TwoChamberModel(BoxModel(bm_mass=0.2)), 1000.0,
    ...                              [1e-3, 1e3], Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1))
    >>> bool(abs(db[0]) < 0.1), round(float(db[1]), 1)   # compliant: as released; stiff:
    (True, -6.0)
    """
    from ..solvers.fe import solve as solve_mirrored

    check_instance("model", model, TwoChamberModel)
    ratios = check_array("stiffness_ratios", stiffness_ratios, ndim=1)
    if np.any(ratios <= 0):
        raise ValueError(f"stiffness_ratios must be > 0, got {ratios!r}")
    omega = 2 * math.pi * check_frequency(frequency)
    if reference is None:
        ref = solve_mirrored(mirrored(model), frequency, mesh)
    else:
        from ..solvers.fe import FEResult

        ref = check_instance("reference", reference, FEResult, "an FEResult or None")
        mesh = Mesh() if mesh is None else mesh
        seg = ref.segments
        if seg.model != mirrored(model) or seg.frequency != float(frequency) \
                or seg.mesh != mesh:
            raise ValueError("reference must be fe.solve(mirrored(model), frequency, mesh)")
    n_peak = int(np.argmax(np.abs(ref.v_bm)))
    out = []
    for r in ratios:
        z = r * model.compression_stiffness / (1j * omega)
        res = solve(model.replace(round_window_impedance=z), frequency, ref.segments.mesh)
        out.append(res.v_bm[n_peak] / ref.v_bm[n_peak])
    out = np.array(out)
    return 20 * np.log10(np.abs(out)), np.angle(out) / (2 * np.pi)


def wave_set_mismatch(waves: TwoChamberWaves, *wavenumbers) -> float:
    """Largest relative mismatch between each segment's waves and a union of wave sets.

    Each of ``wavenumbers`` is ``(nx, m_i)`` (per segment) or ``(m_i,)`` (the same in every
    segment), rad/m, with ``sum m_i`` = the number of forward waves. Per segment, the waves
    are matched one to one to the union by the assignment of least total relative
    distance (``scipy.optimize.linear_sum_assignment``: robust to degenerate pairs, whose
    eigenvectors mix); returns the largest matched ``|k - k_ref| / |k_ref|``.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, segments, wfe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> tc = TwoChamberModel(BoxModel(bm_mass=0.2))
    >>> full = analyse(tc, 1000.0, mesh, split=False)
    >>> mirror = wfe.analyse(segments.segment_stiffness(mirrored(tc), 1000.0, mesh))
    >>> bool(wave_set_mismatch(full, mirror.k, rigid_duct_wavenumbers(tc, 1000.0, mesh)) < 1e-8)
    True
    """
    from scipy.optimize import linear_sum_assignment

    check_instance("waves", waves, TwoChamberWaves, "the TwoChamberWaves of chambers.analyse")
    nx, m = waves.k.shape
    sets = []
    for i, k in enumerate(wavenumbers):
        k = check_array(f"wavenumbers[{i}]", k, dtype=complex)
        if k.ndim == 1:
            k = np.broadcast_to(k, (nx, len(k)))
        if k.ndim != 2 or k.shape[0] != nx:
            raise ValueError(f"wavenumbers[{i}] must have shape ({nx}, m_i) or (m_i,), got "
                             f"{k.shape}")
        sets.append(k)
    ref = np.concatenate(sets, axis=1) if sets else np.zeros((nx, 0))
    if ref.shape[1] != m:
        raise ValueError(f"the wave sets must hold {m} waves in all, got {ref.shape[1]}")
    worst = 0.0
    for n in range(nx):
        cost = np.abs(waves.k[n][:, None] - ref[n][None, :]) / np.abs(ref[n])[None, :]
        rows, cols = linear_sum_assignment(cost)
        worst = max(worst, float(cost[rows, cols].max()))
    return worst
