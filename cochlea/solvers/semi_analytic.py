"""The semi-analytic finite element (SAFE) eigenproblem of the cross-section: Δ → 0 along x.

Assuming ``p(x, y, z) = P(y, z) exp(-i k x)`` and a BM that bends across its width only, the
cross-section's finite elements give a linear eigenproblem in ``k^2`` (Bartoli et al. 2006;
the paper's SAFE references, Sec. III b):

    [Kyz - k0^2 Myz - c rho w^2 S^T A^-1 S] P = -k^2 Myz P,   A = D (1 + i eta) Kb - w^2 m Mb

with the same cross-section matrices as the FE model, the BM slice's x-uniform (beam)
motions per unit length, and ``c = model.chambers``. It shares no code with the WFE's
segments, transfer matrices or tracking, and is the limit of the WFE waves as the segment
length ``Delta -> 0``: an independent route to the slow wave, and the converged value of any
WFE wavenumber on a given cross-section.

Examples
--------
>>> from cochlea import BoxModel, semi_analytic
>>> k = semi_analytic.wavenumbers(BoxModel(bm_mass=0.2, stiffness_mass=0.644), 1000.0, 10e-3)
>>> k.shape, bool(k[0].imag < 0)
((45,), True)
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from ..base.blas import limit_threads
from ..base.validation import check_frequency, check_positions
from ..discretisation.elements import bm_slice
from ..discretisation.section import cross_section
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from ..model.partition import plate_stiffness

__all__ = ["wavenumbers", "follow"]


@limit_threads
def wavenumbers(model: BoxModel, frequency: float, x: float, *,
                mesh: Mesh | None = None) -> np.ndarray:
    """Forward SAFE wavenumbers at position ``x`` (m), least attenuated first, rad/m.

    ``mesh`` (default ``Mesh()``) sets the cross-section grid and the plate slice; its
    ``nx`` only sets the slice length the beam matrices are integrated over (divided out).
    """
    if not isinstance(model, BoxModel):
        raise TypeError(f"model must be a BoxModel, got {type(model).__name__}")
    omega = 2 * math.pi * check_frequency(frequency)
    x = float(check_positions(x, model.length)[0])
    mesh = Mesh() if mesh is None else mesh
    delta = mesh.spacing(model)
    cs = cross_section(model, mesh)
    sl = bm_slice(delta, model.bm_width, mesh.ny_bm)
    u = sl.uniform                                 # x-uniform motions: the beam across y
    kb = u.T @ sl.stiffness @ u / delta            # per unit length
    mb = u.T @ sl.mass @ u / delta
    sb = u.T @ sl.coupling
    nb = mesh.ny_bm + 1
    s = np.zeros((kb.shape[0], mesh.n_face))
    s[:, mesh.bm_face_nodes] = (sb[:, :nb] + sb[:, nb:]) / delta
    kappa = scipy.linalg.eigh(kb, mb, eigvals_only=True)[0]
    a = plate_stiffness(model, frequency, x) / kappa * kb - omega**2 * model.bm_mass * mb
    k0sq = (omega / model.sound_speed) ** 2
    lhs = (cs.stiffness - k0sq * cs.mass
           - model.chambers * model.rho * omega**2 * s.T @ np.linalg.solve(a, s))
    k = np.sqrt(scipy.linalg.eigvals(lhs, -cs.mass).astype(complex))
    k = np.where(k.imag > 0, -k, k)
    return k[np.argsort(-k.imag)]


@limit_threads
def follow(model: BoxModel, frequency: float, x, guide, *,
           mesh: Mesh | None = None) -> np.ndarray:
    """The SAFE root nearest ``guide`` (rad/m) at each position ``x`` (m).

    ``guide`` is a wave's wavenumber at ``x`` from another method (for example a tracked
    WFE wave, interpolated), so that the SAFE root is the same physical wave.
    """
    x = check_positions(x, model.length)
    guide = np.asarray(guide, dtype=complex)
    if guide.shape != x.shape:
        raise ValueError(f"guide must have the shape of x {x.shape}, got {guide.shape}")
    out = np.empty(len(x), dtype=complex)
    for i, (xi, g) in enumerate(zip(x, guide, strict=True)):
        k = wavenumbers(model, frequency, xi, mesh=mesh)
        out[i] = k[np.argmin(np.abs(k - g))]
    return out
