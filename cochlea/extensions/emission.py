"""What roughness sends back: the stapes emission of an irregular BM, by three routes.

An irregular model (:func:`cochlea.model.roughness.irregular`, BM stiffness
``s(x)(1 + eps g(x))``) driven at the stapes by a unit velocity ``U`` differs from its smooth
twin in the mean pressure ``P(0)`` over the stapes face. Its change,

    Delta Z = (P_rough(0) - P_smooth(0)) / U,        relative to   Z0 = P_smooth(0) / U,

is the model's stimulus-frequency emission at the stapes (Pa s/m). Three routes:

1. **The full FE** (:func:`fe_emission`): both models solved (Eqs. 15-25); only the
   stapes face's pressure is needed, so each system is eliminated from the helicotrema to
   the stapes (the Schur complement of the faces beyond, a face at a time), and where the
   two models' segments are equal to the last bit (far from a bump) the elimination is
   shared.
2. **The waves** (:func:`wave_emission`): the state ``[p; q]`` on the stapes face of each
   FE response decomposed in the waves of the first segment (Eqs. 33-36); the reflection
   coefficient is the backward slow wave's amplitude over the forward one's,
   ``R = a-_0 / a+_0``, and ``Delta Z`` follows from ``R`` through the stapes face's load
   (:class:`StapesLoad`): with the stapes flux fixed and a backward slow wave coming in,

       Z(R) = Z_m + R C / (1 + R v_0),

   where ``Z_m`` is the impedance with no backward slow wave on the face and ``C``, ``v_0``
   come from the smooth model's base region (the first few millimetres, eliminated from the
   stapes face): what the stapes and the taper of the box turn the incoming slow wave into,
   forward waves and backward evanescent ones. Where the roughness leaves the base region
   smooth (a bump far from the stapes), both models are the smooth one there, so this is
   exact, to all orders in ``eps``; the first segment's waves alone (a uniform guide) would
   leave out the backward evanescent waves on the face, a first-order part of ``Delta Z``.
   Roughness within the base region sends backward evanescent waves to the stapes face
   itself, which ``R`` does not hold: a first-order part again.
3. **First-order scattering** (:func:`born_emission`, Born): from the smooth model's waves,
   one WFE per frequency and no FE. The textbook picture first: the forward slow wave
   alone (``incident="slow wave"``). The bilinear symplectic product
   ``W(u, v) = p_u^T q_v - q_u^T p_v`` of two solutions is the same on every face of a
   reciprocal guide (``D~`` complex symmetric), uniform or not. A change ``delta D~(n)`` of
   segment ``n`` is a source ``-delta D~ u``; across it ``W`` of the scattered field and
   the forward slow wave ``psi`` jumps by ``psi^T delta D~ psi``, and with only forward
   waves beyond and only the backward slow wave before it (``W(psi-, psi+) = -N``, Eq.
   33's normalisation),

       R = sum_n r_n,    r_n = a_n^2 psi_n^T delta D~(n) psi_n / N_0,

   ``psi_n = [phi_n; lambda_n phi_n]`` the slow wave's face pressures in segment ``n`` and
   ``a_n`` its amplitude, carried from segment to segment by the left eigenvectors
   (``a_0 = 1``): ``a_n^2`` is the round trip, ``psi^T delta D~ psi / N`` the local
   reflection. The segment's derivative with respect to the stiffness is, from Eq. (24),
   ``delta D~ = eps g (rho w^2 / c) alpha R^T K R`` on the BM nodes (``R`` the plate
   recovery ``-c A^-1 S``, ``alpha`` the plate's complex stiffness factor), so that
   ``psi^T delta D~ psi = eps g (rho w^2 / c) alpha w^T K w`` with ``w`` the wave's plate
   displacement: the reflection is the wave's bending energy (bilinear) weighted by the
   stiffness change. One WFE per frequency, no FE; for many roughness shapes the kernel
   ``r_n / (eps g_n)`` is computed once (:class:`BornKernel`). ``Delta Z = Z'(0) R``.

   In the tapered box the smooth field at the roughness is not one forward slow wave: it
   has its own backward wave (the slow wave's reflection by the taper, which the stapes
   face sees as ``r0``) and, near the slow wave's peak, the near field of the next
   (evanescent) wave pair. Both are in the response of the first wave pairs
   (:func:`cochlea.solvers.wave_field.wave_field`, the default ``incident="waves"``, two
   pairs, no FE), and by reciprocity the first order of any field ``u0`` per unit stapes
   velocity is (the stapes flux is the face's area weights times ``i w rho U``)

       Delta P(0) = -u0^T delta K u0 / (i w rho U A).

   Scattering the smooth FE response itself (``incident="fe"``) is the exact first order.
   The wave pairs' default reduced model is a Galerkin projection of the segments'
   equations on the waves' shapes (``method="galerkin"``): its stapes impedance is
   stationary, so this first order differs from the exact one by a part quadratic in the
   reduced field's error. Carried across the faces by the left eigenvectors instead
   (``method="transfer"``), the field's truncation enters the first order linearly.

Route 1 and route 3 with ``incident="fe"`` agree to first order in ``eps`` (their
difference is ``O(eps^2)``), and so does route 3 with the Galerkin wave pairs, to its
quadratic part; route 2 equals route 1 to round-off when the roughness leaves the base
region smooth (a bump), and otherwise differs by the backward evanescent waves that
roughness within the base region sends to the stapes face.

Examples
--------
>>> from cochlea import BoxModel, Mesh, roughness
>>> from cochlea.extensions import emission
>>> model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)
>>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
>>> rough = roughness.irregular(model, roughness.bump(model, 10e-3, width=0.5e-3), eps=1e-3)
>>> a = emission.fe_emission(rough, 4000.0, mesh)
>>> b = emission.born_emission(rough, 4000.0, mesh, incident="fe")
>>> bool(abs(b.delta_z / a.delta_z - 1) < 0.01)
True
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..base.blas import limit_threads
from ..base.validation import _freeze, _seal, check_frequency, check_instance, check_integer
from ..discretisation.section import cross_section
from ..discretisation.segments import (
    Segments,
    plate_modes,
    radial_stiffness,
    segment_stiffness,
    stapes_flux,
    with_plate,
)
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from ..model.partition import plate_stiffness
from ..model.roughness import Irregular, smooth_model
from ..solvers import fe, wfe
from ..solvers.wave_field import wave_field

__all__ = ["Emission", "StapesLoad", "BornKernel", "stapes_load", "born_kernel",
           "fe_emission", "wave_emission", "born_emission", "stapes_pressure", "INCIDENT",
           "REACH"]


@dataclass(frozen=True)
class Emission:
    """The emission of an irregular model at one frequency, by one route.

    Attributes
    ----------
    frequency : float
        Hz.
    z0 : complex
        The smooth model's input impedance ``P_smooth(0) / U``, Pa s/m.
    delta_z : complex
        ``(P_rough(0) - P_smooth(0)) / U``, Pa s/m.
    reflection : complex
        The reflection coefficient ``R`` of the slow wave at the stapes face, dimensionless:
        the rough model's ``a- / a+`` less the smooth model's (FE and wave routes), or
        ``sum r_n`` (Born).
    route : str
        ``"fe"``, ``"waves"`` or ``"born"``.
    x : ndarray (nx,)
        Segment centres, m (Born; empty otherwise).
    density : ndarray (nx,)
        Born's ``r_n`` of each segment (their sum is ``reflection``); empty otherwise.
    """

    frequency: float
    z0: complex
    delta_z: complex
    reflection: complex
    route: str
    x: np.ndarray = field(default_factory=lambda: np.empty(0))
    density: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=complex))

    def __post_init__(self) -> None:
        _freeze(self, ("x", "density"))

    @property
    def relative(self) -> complex:
        """``Delta Z / Z0``, dimensionless."""
        return self.delta_z / self.z0


@dataclass(frozen=True)
class StapesLoad:
    """The stapes face's impedance against the slow wave's reflection ``R`` (module, route 2).

    ``Z(R) = z_matched + R c / (1 + R v0)``, Pa s/m, ``R = a-_0 / a+_0`` in the first
    segment's waves, ``P = w^T p`` with ``w`` the face's area weights over its area. The
    smooth model's base region, segments ``0 .. m-1`` (``m`` such that the least attenuated
    evanescent wave decays by :data:`REACH` across it), is eliminated from the stapes face
    twice: driven by the stapes flux ``q_s`` with nothing coming in across face ``m``, and
    with no stapes flux and one backward slow wave coming in (on face ``m``, in segment
    ``m``'s waves: ``a-_j = delta_j0``). Every stapes-face state with the flux ``q_s`` and
    only a slow wave coming from beyond the region is the first plus a multiple of the
    second, whatever the region's forward and evanescent waves; ``R`` names the member, and
    ``Z(R)`` is its mean pressure.

    Attributes
    ----------
    z_matched, c, v0 : complex
        Pa s/m, Pa s/m, dimensionless.
    frequency : float
        Hz.
    region : float
        The base region's length ``m Delta``, m (0: the first segment's waves alone).
    """

    z_matched: complex
    c: complex
    v0: complex
    frequency: float
    region: float = 0.0

    def impedance(self, reflection) -> np.ndarray:
        """``Z(R)``, Pa s/m."""
        r = np.asarray(reflection, dtype=complex)
        return self.z_matched + r * self.c / (1 + r * self.v0)

    def reflection(self, impedance) -> np.ndarray:
        """``R`` of the impedance ``Z`` (Pa s/m): the inverse of :meth:`impedance`."""
        dz = np.asarray(impedance, dtype=complex) - self.z_matched
        return dz / (self.c - self.v0 * dz)


_gesv = scipy.linalg.lapack.get_lapack_funcs(("gesv",), dtype=np.complex128)[0]


def _smooth(model: BoxModel) -> BoxModel:
    check_instance("model", model, BoxModel)
    return smooth_model(model)


def _mesh(model: BoxModel, mesh) -> Mesh:
    mesh = Mesh() if mesh is None else check_instance("mesh", mesh, Mesh)
    mesh.check_fits(model)
    if isinstance(model.partition, Irregular):
        model.partition.fit(mesh)
    return mesh


@limit_threads
def stapes_load(model: BoxModel, frequency: float, mesh: Mesh | None = None, *,
                region: int | None = None) -> StapesLoad:
    """The stapes face's load :class:`~cochlea.extensions.emission.StapesLoad` of the smooth
    ``model`` (route 2).

    The base region's segments (Eqs. 23-25) eliminated from the stapes face, the waves of
    its first and last segment (Eqs. 26-36) and the stapes flux; no FE of the whole model.
    It reads the smooth FE state's own ``a- / a+`` from its input impedance to round-off.

    Parameters
    ----------
    model : BoxModel
        The smooth model, or an irregular one (its smooth twin is used).
    frequency : float
        Hz.
    mesh : Mesh, optional
    region : int, optional
        The base region's number of segments, ``0 <= region < nx``; default: the least
        attenuated evanescent wave decays by :data:`REACH` across it. ``0`` is the first
        segment's waves alone, a uniform guide: the stapes face's backward evanescent waves
        are left out.

    Returns
    -------
    StapesLoad

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, fe
    >>> from cochlea.extensions import emission
    >>> m, mesh = BoxModel(bm_mass=0.2), Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> load = emission.stapes_load(m, 1000.0, mesh)
    >>> z0 = emission.stapes_pressure(m, 1000.0, mesh)
    >>> r0 = load.reflection(z0)           # the smooth box's own a-/a+ on the stapes face
    >>> bool(abs(load.impedance(r0) / z0 - 1) < 1e-12)
    True
    """
    smooth = _smooth(model)
    mesh = _mesh(model, mesh)
    frequency = check_frequency(frequency)
    if region is not None:
        region = check_integer("region", region, 0, mesh.nx - 1)
    return _load(smooth, frequency, mesh, segments=region)


def _base_waves(smooth: BoxModel, frequency: float, mesh: Mesh, seg=None) -> wfe.Waves:
    """All the waves of the first segment (of ``seg``, the smooth model's segments, if
    given: its fluid part is reused)."""
    if seg is None:
        first = segment_stiffness(smooth, frequency, mesh, centres=mesh.x_centres(smooth)[:1])
    else:
        first = with_plate(smooth, seg, centres=seg.x[:1])
    return wfe.analyse(first, method="dense")


#: How far the stapes face's load (``stapes_load``) reaches into the smooth model. Over the
#: base region, the least attenuated evanescent wave of the first segment decays by this
#: factor.
REACH = 1e-8


def _region(waves: wfe.Waves, mesh: Mesh, smooth: BoxModel) -> int:
    """The number of segments of the base region: ``|Im k_1| m Delta >= ln(1 / REACH)``,
    ``k_1`` the least attenuated wave after the slow one (at most ``nx - 1``)."""
    decay = np.min(np.abs(waves.k[0, 1:].imag))
    m = int(np.ceil(np.log(1 / REACH) / (decay * mesh.spacing(smooth))))
    return min(m, mesh.nx - 1)


def _load(smooth: BoxModel, frequency: float, mesh: Mesh, waves=None, *,
          segments: int | None = None, seg=None) -> StapesLoad:
    """The stapes face's load of :func:`stapes_load`: the base region of ``segments``
    segments (default :func:`_region`) eliminated from the stapes face, with two right-hand
    sides (the stapes flux; a backward slow wave coming in across face ``m``), the
    radiation condition on face ``m`` in segment ``m``'s waves. ``segments=0`` is the
    uniform guide of the first segment: the face's forward waves alone convert the slow
    wave (the backward evanescent waves that the taper of the box sends to the stapes face
    left out). ``seg``: the smooth model's segments, if built already."""
    waves = _base_waves(smooth, frequency, mesh, seg) if waves is None else waves
    m = _region(waves, mesh, smooth) if segments is None else segments
    nf, nb = mesh.n_face, mesh.ny_bm + 1
    area = cross_section(smooth, mesh).face_area
    w = area / area.sum()
    q_s = stapes_flux(smooth, frequency, mesh).astype(complex)
    sigma, b, steps = np.zeros((nf, nf), dtype=complex), q_s, []
    if m > 0:
        if seg is None:
            seg = segment_stiffness(smooth, frequency, mesh,
                                    centres=mesh.x_centres(smooth)[:m + 1])
        ahead = wfe.analyse(with_plate(smooth, seg, centres=seg.x[m:m + 1]), method="dense")
        step = mesh.nz + 1
        sub = (slice(0, (nb - 1) * step + 1, step),) * 2        # the BM nodes of a face
        fluid = seg.fluid.astype(complex)
        ll, lr = fluid[:nf, :nf], fluid[:nf, nf:]
        # faces 0 .. m-1 eliminated upward: Sigma_{n+1} = D_RR - D_RL (Sigma_n + D_LL)^-1
        # D_LR with D_RR = D_LL and D_RL = D_LR^T (the segment's mirror symmetry), the
        # stapes flux condensed with them; then q_L(m) = b_m - Sigma_m p_m
        for n in range(m):
            bm = seg.bm[n]
            d_lr = lr.copy()
            d_lr[sub] += bm[:nb, nb:]
            a = sigma + ll
            a[sub] += bm[:nb, :nb]
            sol = _gesv(a, np.asfortranarray(np.column_stack([d_lr, b])), overwrite_a=True,
                        overwrite_b=True)[2]
            steps.append(sol)
            sigma = ll - d_lr.T @ sol[:, :nf]
            sigma[sub] += bm[nb:, nb:]
            b = -d_lr.T @ sol[:, nf]
    else:
        ahead = waves
    # face m: a-_j = (phi_j^T q - q+_j^T p) / N_j is 0 (the stapes drive) or delta_j0 (the
    # incoming slow wave, with no stapes flux)
    phi, qf, norm = ahead.phi[0], ahead.q_forward[0], ahead.norm[0]
    rhs = np.zeros((nf, 2), dtype=complex)
    rhs[:, 0], rhs[0, 1] = phi.T @ b, -norm[0]
    p = np.linalg.solve(phi.T @ sigma + qf.T, rhs)
    for sol in reversed(steps):                       # p_n = y_n - X_n p_{n+1}
        p = -sol[:, :nf] @ p
        p[:, 0] += sol[:, nf]
    (af_m, ab_m), (af_i, ab_i) = (_slow(waves, p[:, j], q) for j, q in
                                  ((0, q_s), (1, np.zeros_like(q_s))))
    z_in = w @ p[:, 1] / ab_i                          # per unit a-_0 on the stapes face
    h = af_i / ab_i
    return StapesLoad(z_matched=complex(w @ p[:, 0] - ab_m * z_in),
                      c=complex(z_in * (af_m - ab_m * h)), v0=complex(-h),
                      frequency=frequency, region=m * mesh.spacing(smooth))


def _slow(waves: wfe.Waves, p0: np.ndarray, q: np.ndarray) -> tuple[complex, complex]:
    """``a+, a-`` of the slow wave in the stapes face's state ``[p0; q]`` (Eq. 36)."""
    phi, qf, qb, n = (waves.phi[0, :, 0], waves.q_forward[0, :, 0], waves.q_backward[0, :, 0],
                      waves.norm[0, 0])
    return (qb @ p0 - phi @ q) / n, (phi @ q - qf @ p0) / n


def _ratio(waves: wfe.Waves, p0: np.ndarray, q_s: np.ndarray) -> complex:
    """``a- / a+`` of the slow wave in the stapes face's state ``[p0; q_s]`` (Eq. 36)."""
    a_f, a_b = _slow(waves, p0, q_s)
    return complex(a_b / a_f)


# ---- route 1: the stapes face's pressure, eliminated from the helicotrema -------------------


def _sweep_down(seg: Segments, top: int, stop: int, sigma):
    """The Schur complement at face ``stop`` of the faces from ``stop`` to the helicotrema:
    ``Sigma_n = D_LL(n) - D_LR(n) (D_RR(n) + Sigma_{n+1})^-1 D_LR(n)^T`` from ``n = top - 1``
    down to ``stop``, starting from ``sigma`` (``Sigma_top``; ``None`` for ``top = nx``,
    where ``p = 0``)."""
    mesh = seg.mesh
    nf, nb = mesh.n_face, mesh.ny_bm + 1
    step = mesh.nz + 1
    nodes = slice(0, (nb - 1) * step + 1, step)
    sub = (nodes, nodes)
    f = seg.fluid.astype(complex)
    ll, lr = f[:nf, :nf], f[:nf, nf:]
    bm = seg.bm
    for n in range(top - 1, stop - 1, -1):
        d_ll = ll.copy()
        d_ll[sub] += bm[n, :nb, :nb]
        if sigma is None:
            sigma = d_ll
            continue
        d_lr = lr.copy()
        d_lr[sub] += bm[n, :nb, nb:]
        a = sigma.copy()
        a[sub] += bm[n, nb:, nb:]
        a += ll                                   # D_RR = D_LL (the fluid's mirror)
        x = _gesv(a, np.asfortranarray(d_lr.T), overwrite_a=True)[2]
        sigma = d_ll - d_lr @ x
    return sigma


def _first_difference(smooth: Segments, rough: Segments) -> int:
    """One past the last segment whose BM blocks differ between the two (0 if none)."""
    differ = np.flatnonzero(np.any(smooth.bm != rough.bm, axis=(1, 2)))
    return 0 if len(differ) == 0 else int(differ[-1]) + 1


@limit_threads
def _stapes_pressures(smooth: Segments, rough: Segments):
    """The stapes face's nodal pressures of both systems, the apical elimination shared
    where their segments are equal."""
    nx = smooth.n
    top = _first_difference(smooth, rough)
    shared = _sweep_down(smooth, nx, top, None) if top < nx else None
    q_s = stapes_flux(smooth.model, smooth.frequency, smooth.mesh).astype(complex)
    out = []
    for seg in (smooth, rough):
        sigma = _sweep_down(seg, top if top < nx else nx, 0, shared)
        out.append(np.linalg.solve(sigma, q_s))
    return out[0], out[1], q_s


@limit_threads
def stapes_pressure(model: BoxModel, frequency: float, mesh: Mesh | None = None) -> complex:
    """The mean pressure over the stapes face per unit stapes velocity, Pa s/m (the input
    impedance), by the elimination from the helicotrema of
    :func:`~cochlea.extensions.emission.fe_emission`.

    Equal to ``fe.solve``'s to round-off.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, fe, section
    >>> m, mesh = BoxModel(bm_mass=0.2), Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> area = section.cross_section(m, mesh).face_area
    >>> p = area @ fe.solve(m, 1000.0, mesh).pressure[0] / area.sum()
    >>> bool(abs(stapes_pressure(m, 1000.0, mesh) / p - 1) < 1e-10)
    True
    """
    check_instance("model", model, BoxModel)
    mesh = _mesh(model, mesh)
    seg = segment_stiffness(model, frequency, mesh)
    sigma = _sweep_down(seg, seg.n, 0, None)
    area = cross_section(model, mesh).face_area
    p0 = np.linalg.solve(sigma, stapes_flux(model, seg.frequency, mesh).astype(complex))
    return complex(area @ p0 / area.sum())


def _pair(model: BoxModel, frequency: float, mesh: Mesh):
    """The smooth and the rough model's segments, the fluid part built once."""
    smooth = _smooth(model)
    seg_s = segment_stiffness(smooth, frequency, mesh)
    seg_r = seg_s if smooth == model else with_plate(model, seg_s)
    return smooth, seg_s, seg_r


@limit_threads
def fe_emission(model: BoxModel, frequency: float, mesh: Mesh | None = None) -> Emission:
    """Route 1: ``Delta Z`` from the full FE model of the rough and the smooth BM.

    Parameters
    ----------
    model : BoxModel
        The irregular model (:func:`cochlea.model.roughness.irregular`); a smooth one gives
        ``Delta Z = 0``.
    frequency : float
        Hz.
    mesh : Mesh, optional
        Default ``Mesh()``.

    Returns
    -------
    Emission
        ``reflection``: the slow wave's ``a-/a+`` on the stapes face (the rough model's
        less the smooth's), from the two stapes-face states in the first segment's waves
        (Eq. 36); :class:`StapesLoad` reads the same from the two impedances, to
        round-off.
    """
    mesh = _mesh(model, mesh)
    frequency = check_frequency(frequency)
    smooth, seg_s, seg_r = _pair(model, frequency, mesh)
    p_s, p_r, q_s = _stapes_pressures(seg_s, seg_r)
    area = cross_section(model, mesh).face_area
    z0, z = (complex(area @ p / area.sum()) for p in (p_s, p_r))
    waves = _base_waves(smooth, frequency, mesh, seg_s)
    r = _ratio(waves, p_r, q_s) - _ratio(waves, p_s, q_s)
    return Emission(frequency=frequency, z0=z0, delta_z=z - z0, reflection=r, route="fe")


@limit_threads
def wave_emission(model: BoxModel, frequency: float, mesh: Mesh | None = None) -> Emission:
    """Route 2: ``R`` from the FE responses' stapes-face state in waves, ``Delta Z`` from ``R``.

    The state ``[p(0); q_s]`` of each model (rough and smooth) is decomposed in the first
    segment's waves (Eq. 36); ``R`` is the change of the slow wave's ``a- / a+`` and
    ``Delta Z = Z(R_rough) - Z(R_smooth)`` (:class:`StapesLoad`, the smooth base region's
    load). Where the roughness leaves the base region smooth it equals route 1 to
    round-off; roughness within it sends backward evanescent waves to the stapes face,
    which ``R`` does not hold.

    Parameters and returns as :func:`fe_emission`.
    """
    mesh = _mesh(model, mesh)
    frequency = check_frequency(frequency)
    smooth, seg_s, seg_r = _pair(model, frequency, mesh)
    p_s, p_r, q_s = _stapes_pressures(seg_s, seg_r)
    waves = _base_waves(smooth, frequency, mesh, seg_s)
    load = _load(smooth, frequency, mesh, waves, seg=seg_s)
    r_s, r_r = _ratio(waves, p_s, q_s), _ratio(waves, p_r, q_s)
    area = cross_section(model, mesh).face_area
    z0 = complex(area @ p_s / area.sum())
    dz = complex(load.impedance(r_r) - load.impedance(r_s))
    return Emission(frequency=frequency, z0=z0, delta_z=dz, reflection=r_r - r_s,
                    route="waves")


# ---- route 3: first-order scattering -------------------------------------------------------
#: The fields that the first-order scattering starts from, the WFE's forward slow wave or
#: the smooth FE field (the ``incident`` of :func:`born_kernel`).
INCIDENT = ("waves", "slow wave", "fe")


@dataclass(frozen=True)
class BornKernel:
    """The smooth model's first-order emission per unit stiffness change, by segment.

    ``Delta Z = sum_n kernel[n] eps g(x_n)`` (module docstring, route 3), to first order in
    ``eps``; the reflection follows through the stapes face's load linearised at the smooth
    model's own reflection ``r0``: ``R = Delta Z / Z'(r0)``.

    Attributes
    ----------
    x : ndarray (nx,)
        Segment centres, m.
    kernel : ndarray (nx,)
        ``Delta Z_n / (eps g_n)``, Pa s/m.
    load : StapesLoad
        The stapes face's load.
    r0 : complex
        The smooth model's ``a- / a+`` on the stapes face at which the load is linearised:
        0 for ``incident="slow wave"``, that of the field scattered otherwise.
    incident : str
        :data:`INCIDENT`.
    response : ndarray (nx,) or None
        The smooth model's modal BM velocity per unit stapes velocity (``incident`` ``"fe"``
        or ``"waves"``).
    """

    x: np.ndarray
    kernel: np.ndarray
    load: StapesLoad
    r0: complex
    incident: str
    response: np.ndarray | None = None

    def __post_init__(self) -> None:
        _freeze(self, ("x", "kernel") + (() if self.response is None else ("response",)))

    @property
    def slope(self) -> complex:
        """The load's change per unit reflection, ``Z'(r0) = c / (1 + r0 v0)^2`` (Pa s/m)."""
        ld = self.load
        return ld.c / (1 + self.r0 * ld.v0) ** 2

    def density(self, model: BoxModel) -> np.ndarray:
        """Each segment's reflection ``r_n`` for the irregular ``model``'s ``eps g``."""
        from ..model.roughness import profile

        check_instance("model", model, BoxModel)
        return self.kernel * profile(model, self.x) / self.slope

    def emission(self, model: BoxModel) -> Emission:
        """The :class:`Emission` of the irregular ``model`` (route ``"born"``)."""
        density = self.density(model)
        r = complex(density.sum())
        z0 = complex(self.load.impedance(self.r0))
        return Emission(frequency=self.load.frequency, z0=z0, delta_z=r * self.slope,
                        reflection=r, route="born", x=self.x, density=_seal(density))


def _amplitudes(waves: wfe.Waves) -> np.ndarray:
    """The slow wave's amplitude ``a_n`` on each segment's left face, ``a_0 = 1``, carried
    across each face by the next segment's left eigenvector (Eq. 33)."""
    phi, qf, qb = waves.phi[:, :, 0], waves.q_forward[:, :, 0], waves.q_backward[:, :, 0]
    lam, norm = waves.lam[:, 0], waves.norm[:, 0]
    step = lam[:-1] * (np.einsum("nk,nk->n", qb[1:], phi[:-1])
                       - np.einsum("nk,nk->n", phi[1:], qf[:-1])) / norm[1:]
    return np.concatenate([[1.0 + 0j], np.cumprod(step)])


def _bending(seg: Segments, w: np.ndarray) -> np.ndarray:
    """``(rho w^2 / c) alpha_n w_n^T K w_n`` of plate displacements ``w`` (nx, n_plate):
    ``psi^T (d D~ / d(eps g)) psi`` of the face pressures that give them."""
    model = seg.model
    sl = plate_modes(model, seg.mesh)[0]
    alpha = plate_stiffness(model, seg.frequency, seg.x) / radial_stiffness(sl)
    energy = np.einsum("ni,ij,nj->n", w, sl.stiffness, w)
    return (model.rho * seg.omega**2 / model.chambers) * alpha * energy


@limit_threads
def born_kernel(model: BoxModel, frequency: float, mesh: Mesh | None = None, *,
                incident: str = "waves", pairs: int = 2,
                method: str = "galerkin") -> BornKernel:
    """Route 3's kernel: first-order scattering of the smooth model's field at the stapes.

    Parameters
    ----------
    model : BoxModel
        The smooth model, or an irregular one (its smooth twin is used).
    frequency : float
        Hz.
    mesh : Mesh, optional
    incident : str
        What is scattered. ``"waves"`` (default): the smooth model's response from its first
        ``pairs`` WFE wave pairs, the reduced model ``method``
        (:func:`cochlea.solvers.wave_field.wave_field`: one WFE, no FE), by reciprocity:
        ``Delta P(0) = -u^T delta K u / (i w rho U A)`` (the stapes flux is ``i w rho U``
        times the face's area weights, ``A`` its area). ``"slow wave"``: the WFE's forward
        slow wave alone, the textbook picture: ``r_n = a_n^2 psi_n^T delta D~(n) psi_n /
        N_0`` with the wave's amplitude ``a_n`` carried by the left eigenvectors,
        ``Delta Z = Z'(0) R``. ``"fe"``: the smooth FE response itself, the exact first
        order. ``r0`` is the smooth reflection of the field scattered (0 for the slow wave).
    pairs : int
        The wave pairs of ``incident="waves"`` (1 to the face's nodes less 2; unused
        otherwise).
    method : str
        The reduced model of the wave pairs, one of
        :data:`cochlea.solvers.wave_field.METHODS` (unused unless ``incident="waves"``).

    Returns
    -------
    BornKernel
    """
    smooth = _smooth(model)
    mesh = _mesh(model, mesh)
    frequency = check_frequency(frequency)
    if incident not in INCIDENT:
        raise ValueError(f"incident must be one of {INCIDENT}, got {incident!r}")
    seg = segment_stiffness(smooth, frequency, mesh)
    base = _base_waves(smooth, frequency, mesh, seg)
    load = _load(smooth, frequency, mesh, base, seg=seg)
    area = cross_section(smooth, mesh).face_area.sum()
    if incident in ("fe", "waves"):
        if incident == "fe":
            res = fe.solve(seg)
            z0 = complex(cross_section(smooth, mesh).face_area @ res.pressure[0] / area)
            w, v = res.w, res.v_bm
        else:
            smooth_field = wave_field(seg, pairs=pairs, method=method, first=base)
            z0, w, v = smooth_field.impedance, smooth_field.w, smooth_field.v_bm
        kernel = -_bending(seg, w) / (1j * seg.omega * smooth.rho * area)
        return BornKernel(x=seg.x, kernel=_seal(kernel), load=load,
                          r0=complex(load.reflection(z0)), incident=incident, response=v)
    waves = wfe.analyse(seg, n_waves=1)
    # the slow wave of the first segment in the tracked waves and in the base's full set
    # are the same wave (its eigenvector's scale and phase may differ: a_n is scale-free)
    phi, lam = waves.phi[:, :, :1], waves.lam[:, :1]
    w = seg.bm_displacement(phi, phi * lam[:, None, :])[:, :, 0]       # (nx, n_plate)
    r = _bending(seg, w) * _amplitudes(waves) ** 2 / waves.norm[0, 0]
    return BornKernel(x=seg.x, kernel=_seal(r * load.c), load=load, r0=0j, incident=incident)


@limit_threads
def born_emission(model: BoxModel, frequency: float, mesh: Mesh | None = None, *,
                  incident: str = "waves", pairs: int = 2,
                  method: str = "galerkin") -> Emission:
    """Route 3: first-order scattering, ``R = sum r_n`` and ``Delta Z = Z'(r0) R``.

    ``density`` holds each segment's ``r_n``: where along x the reflection comes from.
    ``incident``, ``pairs`` and ``method`` as for :func:`born_kernel`. Parameters and returns as
    :func:`fe_emission`.
    """
    mesh = _mesh(model, mesh)
    return born_kernel(model, frequency, mesh, incident=incident, pairs=pairs,
                       method=method).emission(model)
