r"""Closed forms for both chambers: the grid's plane and rigid-duct waves, the long-wave model.

The plane (fast) wave does not load the BM, so it is the rigid duct's, and with linear
elements along x both it (:func:`plane_wavenumber`) and the rigid duct's other waves
(:func:`rigid_duct_wavenumbers`) have closed forms on the grid. The long-wave two-duct model
(:func:`long_wave_wavenumbers`) gives the fast and slow waves of any heights in closed form,
and :func:`compression_factor` the factor by which the fluid's compression (the fast wave,
``k_0 L << 1``) scales the mirrored model's response. Wavenumbers in rad/m, positions in m,
frequencies in Hz.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from ...base.validation import check_frequency, check_instance, check_positions
from ...discretisation.section import cross_section
from ...model.mesh import Mesh
from ...solvers.added_mass import added_mass
from ...solvers.wfe_eigen import _forward_lambda
from .model import TwoChamberModel, mirrored

__all__ = ["plane_wavenumber", "rigid_duct_wavenumbers", "long_wave_wavenumbers",
           "compression_factor"]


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
                           *, which: str = "sv") -> np.ndarray:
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


def long_wave_wavenumbers(model: TwoChamberModel, frequency: float, x, *,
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
    (:func:`cochlea.solvers.added_mass.added_mass`, one chamber each).

    The partition moves in its first radial mode alone. A plate's higher radial modes add
    :func:`cochlea.discretisation.segments.radial_volume_excess` to its volume compliance
    (``pi^6 / 960 - 1 = 1.45e-3`` in the continuum), so where the BM's stiffness rules the
    FE's long slow wave is above this root by half of that.

    Parameters
    ----------
    model : TwoChamberModel
    frequency : float
        Hz.
    x : array_like
        Positions, m, within ``[0, L]``.
    mesh : Mesh, optional
        The grid whose cross-sections give ``m_a`` (default ``Mesh()``).

    Returns
    -------
    (k_fast, k_slow) : ndarray (len(x),) each, complex, ``Im k <= 0``.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> kf, ks = long_wave_wavenumbers(TwoChamberModel(BoxModel(bm_mass=0.2)), 1e3, [5e-3])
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


def compression_factor(model: TwoChamberModel, reference) -> complex:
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
    model : TwoChamberModel
        Equal chambers, a pressure-release window.
    reference : cochlea.solvers.fe.FEResult
        The mirrored model's response
        (:func:`cochlea.extensions.chambers.model.mirrored`), per unit stapes velocity.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, fe
    >>> tc = TwoChamberModel(BoxModel(bm_mass=0.2))
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> factor = compression_factor(tc, fe.solve(mirrored(tc), 1000.0, mesh))
    >>> bool(abs(factor - 1) < 0.02)
    True
    """
    from ...solvers.fe import FEResult

    check_instance("model", model, TwoChamberModel)
    check_instance("reference", reference, FEResult, "the FEResult of cochlea.fe.solve")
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
