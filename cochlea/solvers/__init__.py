"""The solvers: the full FE model (blocks, duct modes), the WFE, the decomposition into waves,
WKB, the analytic dispersion relation, the 1D model and SAFE.
"""

from . import decomposition, dispersion, duct_modes, fe, onedim, semi_analytic, wfe, wfe_eigen, wkb

__all__ = ["decomposition", "dispersion", "duct_modes", "fe", "onedim", "semi_analytic", "wfe",
           "wfe_eigen", "wkb"]
