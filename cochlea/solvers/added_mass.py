"""The long-wave fluid added mass on the BM mode, by every route the package has, kg/m².

As ``k -> 0`` the fluid's pressure on the BM has a part that stays finite, ``i w m_a V``: the
near field across the chamber's cross-section that a BM velocity ``V sin(pi y / B)`` drives.
Its mass ``m_a`` per area has three values here, one function and one ``method`` each:

* ``"grid"``: the FE grid's cross-section (the paper's Sec. III a model), solved in the face's
  rigid-duct modes; ``"grid-dense"`` the same number by a dense constrained solve (the
  reference, to round-off);
* ``"series"``: the exact potential flow of the rectangular chamber, a series of duct modes
  (Steele and Taber 1979; Elliott et al. 2011);
* ``"eq8"``: the ``k -> 0`` limit of Eq. (8), ``2 rho (a - b) / h``, the fitted counterpart
  (:attr:`cochlea.model.parameters.BoxModel.added_mass`, the model's own property).

Each is for the model's chambers: two equal chambers load the BM with the pressure
difference ``2p``, one with ``p``, half the mass (``c = model.chambers`` below).

Examples
--------
>>> from cochlea import BoxModel, Mesh
>>> m = BoxModel()
>>> round(added_mass(m, Mesh()), 3), round(added_mass(m, method="eq8"), 3)     # kg/m^2
(0.444, 0.263)
>>> round(added_mass(m, method="series", n_terms=2000), 3)
0.472
"""

from __future__ import annotations

import numpy as np

from ..base.blas import limit_threads
from ..base.validation import check_instance, check_integer
from ..discretisation.section import _model_mesh, cross_section, duct_basis
from ..model.mesh import Mesh
from ..model.parameters import BoxModel

__all__ = ["added_mass", "METHODS", "SERIES_TERMS"]

#: The routes of :func:`added_mass`.
METHODS = ("grid", "grid-dense", "series", "eq8")
#: Terms of the duct-mode series of ``method="series"`` unless ``n_terms`` says otherwise.
SERIES_TERMS = 20000


def added_mass(model: BoxModel, mesh: Mesh | None = None, *, method: str = "grid",
               n_terms: int | None = None) -> float:
    """The long-wave fluid added mass of ``model``'s chambers on the BM mode, kg/m².

    Parameters
    ----------
    model : BoxModel
    mesh : Mesh, optional
        The FE grid of ``method="grid"`` or ``"grid-dense"`` (default ``Mesh()``, the
        paper's); the other methods have no grid and reject one.
    method : {"grid", "grid-dense", "series", "eq8"}
        The route (module docstring).
    n_terms : int, optional
        Terms of the series of ``method="series"``, an integer >= 1 (default
        :data:`SERIES_TERMS`); the other methods reject it.

    Notes
    -----
    The grid (``"grid"``, ``"grid-dense"``): the near-field part of the pressure that a BM
    velocity ``V sin(pi y / B)`` drives in the incompressible cross-section as ``k -> 0``, the
    zero-mean solution ``P'`` of ``Kyz P' = f - Myz 1 (1^T f) / (1^T Myz 1)``, with
    ``f = int N sin(pi y/B) dy`` on the BM nodes, projected back on the mode with the pressure
    difference ``c p`` (Eqs. 2, 20): ``m_a = (2 c rho / B) f^T P'``, so one chamber adds
    exactly half the mass of two. ``"grid"`` solves it in the face's rigid-duct modes
    (:func:`cochlea.discretisation.section.duct_basis`), where ``Kyz`` is diagonal: ``P'`` has
    no plane-mode part (it is the zero-mean solution) and
    ``f^T P' = sum_m (Phi_m^T f)^2 / kappa_m^2`` over the other modes, ``O(n_face n_bm)``;
    ``"grid-dense"`` solves the ``(n_face + 1)``-square system with the zero-mean constraint.

    The series (``"series"``): potential flow in the chamber ``0 < y < W``, ``0 < z < H``
    driven by a BM velocity ``V sin(pi y / B)`` on ``0 < y < B``, expanded in the duct modes
    ``cos(n pi y / W)``; with the pressure difference ``2p`` and the modal projection
    ``(2/B) int ... sin(pi y/B) dy`` (``p`` alone for ``chambers=1``, half the value), the
    part of the modal pressure that stays finite as ``k -> 0`` is ``i w m_a V`` with

        m_a = (4 rho / (B W)) [ I_0^2 H / 3 + sum_{n>=1} 2 I_n^2 coth(n pi H / W) / (n pi / W) ],

    ``I_n = int_0^B sin(pi y/B) cos(n pi y/W) dy``, ``n_terms`` terms of the sum. The
    ``H/3`` term is the plane mode's near field across the height, which 1D coupling (Eq. 6)
    leaves out.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> m = BoxModel()
    >>> abs(added_mass(m, Mesh(), method="grid-dense") / added_mass(m) - 1) < 1e-12
    True
    >>> added_mass(m, method="eq8") == m.added_mass
    True
    >>> added_mass(m, Mesh(), method="eq8")
    Traceback (most recent call last):
    ...
    ValueError: mesh applies to method 'grid' or 'grid-dense' only, got method 'eq8' and a Mesh
    """
    check_instance("model", model, BoxModel)
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(map(repr, METHODS))}, "
                         f"got {method!r}")
    if method in ("grid", "grid-dense"):
        if n_terms is not None:
            raise ValueError(f"n_terms applies to method 'series' only, got method {method!r} "
                             f"and n_terms={n_terms!r}")
        return _grid(model, mesh, dense=method == "grid-dense")
    if mesh is not None:
        raise ValueError(f"mesh applies to method 'grid' or 'grid-dense' only, got method "
                         f"{method!r} and a {type(mesh).__name__}")
    if method == "series":
        return _series(model, SERIES_TERMS if n_terms is None else n_terms)
    if n_terms is not None:
        raise ValueError(f"n_terms applies to method 'series' only, got method 'eq8' and "
                         f"n_terms={n_terms!r}")
    return model.added_mass


@limit_threads
def _grid(model: BoxModel, mesh: Mesh | None, dense: bool) -> float:
    """The FE cross-section's added mass, in duct modes or ``dense`` (:func:`added_mass`)."""
    mesh = _model_mesh(model, mesh)
    y = mesh.y_nodes(model)
    g, wg = np.polynomial.legendre.leggauss(8)
    t = (g + 1) / 2
    fy = np.zeros(len(y))
    for e in range(mesh.ny_bm):
        h = y[e + 1] - y[e]
        s = np.sin(np.pi * (y[e] + t * h) / model.bm_width) * wg / 2 * h
        fy[e] += np.sum((1 - t) * s)
        fy[e + 1] += np.sum(t * s)
    scale = 2 * model.chambers * model.rho / model.bm_width
    if not dense:
        basis = duct_basis(model, mesh)
        load = basis.bm_rows.T @ fy[: mesh.ny_bm + 1]          # Phi^T f
        kappa2 = basis.eigenvalues                              # [0]: the plane mode, 0
        return float(scale * np.sum(load[1:] ** 2 / kappa2[1:]))
    cs = cross_section(model, mesh)
    f = np.zeros(mesh.n_face)
    f[mesh.bm_face_nodes] = fy[: mesh.ny_bm + 1]
    m_one = cs.mass.sum(axis=1)
    rhs = f - m_one * f.sum() / m_one.sum()
    n = mesh.n_face
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n] = cs.stiffness
    aug[:n, n] = aug[n, :n] = m_one
    p = np.linalg.solve(aug, np.append(rhs, 0.0))[:n]
    return float(scale * f @ p)


def _series(model: BoxModel, n_terms: int) -> float:
    """The rectangular chamber's exact added mass, ``n_terms`` terms (:func:`added_mass`)."""
    n_terms = check_integer("n_terms", n_terms, 1)
    B, W, H = model.bm_width, model.width, model.height
    a = np.pi / B
    kn = np.arange(1, n_terms + 1) * np.pi / W
    with np.errstate(divide="ignore", invalid="ignore"):
        i_n = np.where(np.isclose(kn, a), B / 2 * 0.0, a * (1 + np.cos(kn * B)) / (a**2 - kn**2))
    i0 = 2 * B / np.pi
    series = np.sum(2 * i_n**2 / np.tanh(kn * H) / kn)
    return float(2 * model.chambers * model.rho / (B * W) * (i0**2 * H / 3 + series))
