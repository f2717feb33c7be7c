"""WFE against SAFE (:mod:`cochlea.solvers.semi_analytic`): an independent route to the slow wave.

The semi-analytic finite element (SAFE) method of the cross-section (Bartoli et al. 2006;
Nilsson and Finnveden 2008, in the paper) assumes p(x, y, z) = P(y, z) exp(-ikx) and a BM
that bends across its width only, and solves a linear eigenproblem in k^2 on the 2D grid:

    [Kyz - k0^2 Myz - 2 rho w^2 S^T A^-1 S] P = -k^2 Myz P,  A = D(1 + i eta) Kb - w^2 m Mb

with the same cross-section matrices and the BM slice's x-uniform (beam) motions, per unit
length. It shares no code with the WFE's segments, transfer matrices or tracking; as
Delta -> 0 the WFE slow wave must converge to its least-attenuated root.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import scipy.linalg

from cochlea import BoxModel, Mesh, section, segments, semi_analytic, wfe

MODEL = BoxModel(bm_mass=0.2, stiffness_mass=0.644)


def safe_wavenumbers(model, frequency, mesh, x):
    return semi_analytic.wavenumbers(model, frequency, x, mesh=mesh)


def _wfe_slow_at(x: float, nx: int) -> complex:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", segments.PlateWarning)
        w = wfe.analyse(MODEL, 1000.0, Mesh(nx=nx))
    return complex(np.interp(x, w.x, w.k[:, 0].real) + 1j * np.interp(x, w.x, w.k[:, 0].imag))


@pytest.mark.parametrize("x", [5e-3, 10e-3, 18e-3])
def test_wfe_slow_wave_converges_to_safe(x):
    k_safe = safe_wavenumbers(MODEL, 1000.0, Mesh(), x)[0]
    errors = [abs(_wfe_slow_at(x, nx) / k_safe - 1) for nx in (512, 1024)]
    # Observed 9e-4 / 1.2e-3 at nx = 512, 6e-5 / 4e-5 at 1024: the WFE's discretisation
    # along x (the fluid's O((k Delta)^2) and the plate slice's faster-decaying x-bending
    # pollution) -- the SAFE model has none. Bounds: 2e-3 and 1.5e-4, and a drop by >4x.
    assert errors[0] < 2e-3 and errors[1] < 1.5e-4, errors
    assert errors[1] < errors[0] / 4


def test_safe_rigid_bm_limit_is_the_duct():
    """With a rigid BM the SAFE roots are the duct modes k^2 = k0^2 - kappa^2."""
    rigid = MODEL.replace(omega_base=2 * math.pi * 1e9)
    mesh = Mesh()
    k = safe_wavenumbers(rigid, 1000.0, mesh, 0.0)
    cs = section.cross_section(rigid, mesh)
    kappa2 = scipy.linalg.eigh(cs.stiffness, cs.mass, eigvals_only=True)
    k0sq = (2 * math.pi * 1000.0 / rigid.sound_speed) ** 2
    duct = np.sqrt((k0sq - kappa2).astype(complex))
    duct = np.where(duct.imag > 0, -duct, duct)
    duct = duct[np.argsort(-duct.imag)]
    # round-off plus the BM's residual compliance (stiffness 1e10 times the paper's)
    np.testing.assert_allclose(k[:5], duct[:5], rtol=1e-6)
