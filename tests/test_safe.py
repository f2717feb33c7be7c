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
    # Observed 3e-5, 2e-5 and 1.9e-4 at nx = 512 (5, 10, 18 mm), 4e-6, 7e-7 and 5.3e-5 at
    # 1024: the WFE's discretisation along x, which the SAFE model has none of; where the
    # wave is shortest (18 mm) the fluid's O((k Delta)^2), a drop by 3.5, then 4.2 at 2048.
    # (With the slice calibrated on its radial eigenvalue rather than its compliance,
    # segments.radial_stiffness, its bending along x had added 9e-4 at 512 at every place.)
    assert errors[0] < 2.5e-4 and errors[1] < 6e-5, errors
    assert errors[1] < errors[0] / 3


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


# ---- the slow wave in duct modes (fine sections) and with the exact fluid -----------------
def test_slow_wave_in_duct_modes_is_the_dense_safe_root():
    """The duct-mode reduction gives the dense SAFE eigenproblem's slow wave."""
    import numpy as np

    from cochlea import BoxModel, Mesh, semi_analytic

    model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)
    x = np.linspace(0.0, 20e-3, 81)
    for mesh in (Mesh(), Mesh(512, 2, 2, 3)):
        k = semi_analytic.slow_wave(model, 1000.0, x, mesh=mesh)
        for i in (0, 40, 80):
            dense = semi_analytic.wavenumbers(model, 1000.0, x[i], mesh=mesh)
            assert abs(k[i] / dense[np.argmin(np.abs(dense - k[i]))] - 1) < 1e-8
        assert abs(k[0] / semi_analytic.wavenumbers(model, 1000.0, 0.0, mesh=mesh)[0] - 1) < 1e-8


def test_the_largest_re_k_first_rises_then_falls_with_the_section():
    """The SAFE (Delta -> 0) slow wave's largest Re k on finer sections: it rises from the
    paper's 8 x 4 and falls again, so no coarse section has converged it."""
    import numpy as np

    from cochlea import BoxModel, Mesh, semi_analytic

    model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)
    x = np.concatenate([np.linspace(0, 20e-3, 41)[:-1], np.arange(20e-3, 30e-3, 0.05e-3)])
    largest = [semi_analytic.slow_wave(model, 1000.0, x, mesh=Mesh(512, n, n, n)).real.max()
               for n in (4, 8, 16, 32)]
    d = np.diff(largest)
    assert d[0] > 0 and d[1] > 0 and d[2] < 0


def test_exact_fluid_converges_in_its_modes_and_meets_the_grid_basally():
    import numpy as np

    from cochlea import BoxModel, Mesh, semi_analytic

    model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)
    x = np.linspace(0.0, 15e-3, 31)
    few = semi_analytic.exact_fluid_slow_wave(model, 1000.0, x, n_modes=400)
    many = semi_analytic.exact_fluid_slow_wave(model, 1000.0, x, n_modes=1600)
    assert np.max(np.abs(few / many - 1)) < 1e-8
    # the fluid grid refined away from the BM (its beam of 4 elements kept) approaches it
    errors = [np.max(np.abs(many / semi_analytic.slow_wave(
        model, 1000.0, x, mesh=Mesh(512, 4, n, n)) - 1)) for n in (4, 16, 64)]
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-3


def test_the_exact_fluid_limit_of_the_largest_re_k():
    """With the exact fluid the largest Re k does not depend on the BM beam's elements: a
    property of the model, which the SAFE sections approach (from 32 x 16 on, from above)."""
    import numpy as np

    from cochlea import BoxModel, Mesh, semi_analytic

    model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)
    x = np.concatenate([np.linspace(0, 20e-3, 41)[:-1], np.arange(20e-3, 30e-3, 0.05e-3)])
    exact = [semi_analytic.exact_fluid_slow_wave(model, 1000.0, x, mesh=Mesh(512, n, n, n),
                                                 n_modes=400).real.max() for n in (4, 8)]
    assert abs(exact[1] / exact[0] - 1) < 2e-3
    safe = [semi_analytic.slow_wave(model, 1000.0, x, mesh=Mesh(512, n, n, n)).real.max()
            for n in (16, 32)]
    assert safe[0] > safe[1] > exact[1]
    assert safe[1] - exact[1] < (safe[0] - exact[1]) / 2
    with pytest.raises(ValueError, match="n_modes"):
        semi_analytic.exact_fluid_slow_wave(model, 1000.0, x, n_modes=0)
    with pytest.raises(ValueError, match="increase"):
        semi_analytic.slow_wave(model, 1000.0, x[::-1])
