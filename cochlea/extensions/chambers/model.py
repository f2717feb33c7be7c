r"""The two-chamber model and its segments: both fluids and the plate, condensed (Eq. 25).

The scala vestibuli (SV, ``0 <= z <= H_SV``) and the scala tympani (ST, ``-H_ST <= z <= 0``)
are both meshed, on the same ``Mesh`` (``nz`` elements across each height), and the BM on
``0 <= y <= B`` is loaded by ``p_SV - p_ST``. In the frequency domain, with ``w`` positive
into the SV (+z), the plate and the two fluids (Eqs. 15-18):

    plate:  A(n) w(n) + S (p_SV(n) - p_ST(n)) = 0,    A(n) = K(n)(1 + i eta) - w^2 M
    SV:     [H_SV - w^2 Q_SV] p_SV(n) + rho w^2 S^T w(n) = q_SV(n)
    ST:     [H_ST - w^2 Q_ST] p_ST(n) - rho w^2 S^T w(n) = q_ST(n)

(the ST sign: a BM moving into the SV moves away from the ST fluid). Condensing the plate,
``w = -A^-1 S (p_SV - p_ST)`` (Eq. 24), and with ``G(n) = -rho w^2 S^T A(n)^-1 S`` (the
one-chamber BM block of :func:`cochlea.discretisation.segments.segment_stiffness`,
``chambers=1``),

    D~(n) = diag(D_SV, D_ST) + [[G, -G], [-G, G]]   on the BM nodes         (Eq. 25)

A face carries ``2 n_face`` pressures (Pa), SV nodes first, then ST nodes in the same
``(y, |z|)`` order. For equal chambers the antisymmetric fields ``p_ST = -p_SV`` see
``D_SV + 2G``, the mirrored model's matrix exactly (:func:`mirrored`), and the symmetric
fields ``p_ST = p_SV`` see ``D_SV`` alone: a rigid duct, whatever the BM does.

The ends and joins (stapes, round window, helicotrema) are the FE model's,
:mod:`cochlea.extensions.chambers.fe`.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass

import numpy as np

from ...base.blas import limit_threads
from ...base.validation import (
    _check_shapes,
    _freeze,
    _seal,
    check_array,
    check_frequency,
    check_instance,
    check_real,
)
from ...discretisation.elements import linear_1d
from ...discretisation.section import cross_section
from ...discretisation.segments import Segments, segment_stiffness
from ...model.mesh import Mesh
from ...model.parameters import BoxModel

__all__ = ["TwoChamberModel", "TwoChamberSegments", "two_chamber_segments", "mirrored"]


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
        :func:`cochlea.solvers.wfe.segment_blocks`. ``D~_RR = D~_LL`` and ``D~_RL = D~_LR^T =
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


def _splits(seg: TwoChamberSegments) -> bool:
    """Equal chambers: the fields split exactly into symmetric and antisymmetric ones."""
    return seg.model.height_sv == seg.model.height_st
