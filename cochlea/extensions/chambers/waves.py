"""The two-chamber waves: every segment's WFE waves, tracked along x, and the decomposition.

The WFE (:func:`analyse`, Eqs. 26-32) of the segments of
:mod:`cochlea.extensions.chambers.model` uses the mirror symmetry of every segment in ``x``
(``D~_LL = D~_RR``, ``D~_LR`` symmetric), as :func:`cochlea.solvers.wfe.analyse` does, with
twice as many waves (``2 n_face`` pressures a face; for equal chambers, the antisymmetric and
symmetric families solved apart). :func:`decompose` splits the FE response of
:func:`cochlea.extensions.chambers.fe.solve` into them (Eqs. 33-38), and
:func:`wave_set_mismatch` matches them to sets of reference waves (rad/m), such as the
mirrored model's and the rigid duct's.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ...base.blas import limit_threads
from ...base.validation import _check_shapes, _freeze, _seal, check_array, check_instance
from ...discretisation.section import cross_section
from ...model.mesh import Mesh
from ...solvers.decomposition import Decomposition
from ...solvers.wfe import AliasingWarning
from ...solvers.wfe_eigen import _forward_waves, _track
from .fe import TwoChamberResult
from .model import TwoChamberModel, TwoChamberSegments, _resolve, _splits

__all__ = ["TwoChamberWaves", "analyse", "decompose", "wave_set_mismatch"]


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
    >>> from cochlea.extensions.chambers import plane_wavenumber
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
    >>> from cochlea.extensions.chambers import solve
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
    >>> from cochlea.extensions.chambers import mirrored, rigid_duct_wavenumbers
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
