"""The long-wave fluid added mass: one function, four routes (cochlea.solvers.added_mass)."""

from __future__ import annotations

import pytest

from cochlea import BoxModel, Mesh
from cochlea.solvers.added_mass import METHODS, added_mass


@pytest.mark.parametrize("sections", [(4, 4, 4), (2, 6, 3), (16, 16, 16), (32, 32, 32)])
@pytest.mark.parametrize("chambers", [1, 2])
def test_added_mass_in_duct_modes_is_the_constrained_solve(sections, chambers):
    """The duct-mode sum (no plane mode, Kyz diagonal) and the (n_face + 1)-square solve with
    the zero-mean constraint: the same number to round-off (observed 5e-14), up to 64 x 32."""
    model, mesh = BoxModel(chambers=chambers), Mesh(512, *sections)
    fast = added_mass(model, mesh)
    assert fast == pytest.approx(added_mass(model, mesh, method="grid-dense"), rel=1e-12)


def test_eq8_is_the_model_s_own():
    for model in (BoxModel(), BoxModel(chambers=1), BoxModel(a=1e-6)):
        assert added_mass(model, method="eq8") == model.added_mass


def test_the_grid_approaches_the_series_from_below():
    """The grid's near field converges to the exact potential flow as the section refines."""
    model = BoxModel()
    exact = added_mass(model, method="series")
    grid = [added_mass(model, Mesh(512, n, n, n)) for n in (4, 8, 16)]
    assert all(a < b < exact for a, b in zip(grid, grid[1:], strict=False))
    assert exact - grid[-1] < 0.5 * (exact - grid[0])


M = BoxModel()


@pytest.mark.parametrize("call, error, pattern", [
    (lambda: added_mass("model"), TypeError, r"model must be a BoxModel, got str"),
    (lambda: added_mass([M], method="series"), TypeError,
     r"model must be a BoxModel, got list"),
    (lambda: added_mass(M, Mesh(), method="lu"), ValueError,
     r"method must be one of 'grid', 'grid-dense', 'series', 'eq8', got 'lu'"),
    (lambda: added_mass(M, method="series", n_terms=0), ValueError,
     r"n_terms must be an integer >= 1, got 0"),
    (lambda: added_mass(M, method="series", n_terms=1e4), TypeError,
     r"n_terms must be an integer, got float"),
    (lambda: added_mass(M, Mesh(), method="series"), ValueError,
     r"mesh applies to method 'grid' or 'grid-dense' only, got method 'series'"),
    (lambda: added_mass(M, n_terms=10), ValueError,
     r"n_terms applies to method 'series' only, got method 'grid'"),
    (lambda: added_mass(M, method="eq8", n_terms=10), ValueError,
     r"n_terms applies to method 'series' only, got method 'eq8'"),
    (lambda: added_mass(M, "mesh"), TypeError, r"mesh must be a Mesh, got str"),
    (lambda: added_mass(M, Mesh(), "grid"), TypeError, r"positional argument"),
])
def test_bad_input_names_the_argument(call, error, pattern):
    with pytest.raises(error, match=pattern):
        call()


def test_methods_are_the_documented_four():
    assert METHODS == ("grid", "grid-dense", "series", "eq8")
