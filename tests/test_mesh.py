"""Tests of cochlea.model.mesh: the structured grid's counts, coordinates and input checks."""

import numpy as np
import pytest
from models import PAPER

from cochlea import BoxModel, Mesh


def test_paper_mesh_counts():
    mesh = Mesh()
    # Sec. III a: 512 x (8 x 4) elements, 9 x 5 = 45 pressure nodes per face (exact)
    assert (mesh.nx, mesh.ny, mesh.nz, mesh.n_face) == (512, 8, 4, 45)
    assert mesh.n_nodes == 513 * 45
    np.testing.assert_array_equal(mesh.bm_face_nodes, [0, 5, 10, 15, 20])


def test_coordinates():
    mesh = Mesh(nx=16)
    y, z = mesh.face_coordinates(PAPER)
    assert y.shape == z.shape == (mesh.n_face,)
    # the BM's edge y = B is a node (the fluid nodes line up with the plate's); exact
    assert PAPER.bm_width in mesh.y_nodes(PAPER)
    assert mesh.x_nodes(PAPER)[-1] == PAPER.length
    assert mesh.spacing(PAPER) == PAPER.length / 16


def test_mesh_without_rest_fits_a_bm_spanning_the_chamber():
    wide = BoxModel(bm_width=1e-3)
    Mesh(nx=8, ny_rest=0).check_fits(wide)
    with pytest.raises(ValueError, match=r"ny_rest must be 0 when the BM spans the chamber"):
        Mesh(nx=8).check_fits(wide)


@pytest.mark.parametrize("kwargs, error, pattern", [
    ({"nx": 0}, ValueError, r"nx must be an integer >= 1, got 0"),
    ({"nx": -3}, ValueError, r"nx must be an integer >= 1, got -3"),
    ({"nx": 2.0}, TypeError, r"nx must be an integer, got float 2\.0"),
    ({"nx": True}, TypeError, r"nx must be an integer, got bool True"),
    ({"nx": "512"}, TypeError, r"nx must be an integer, got str '512'"),
    ({"nx": None}, TypeError, r"nx must be an integer, got NoneType None"),
    ({"ny_bm": 0}, ValueError, r"ny_bm must be an integer >= 1, got 0"),
    ({"ny_rest": -1}, ValueError, r"ny_rest must be an integer >= 0, got -1"),
    ({"nz": 1.5}, TypeError, r"nz must be an integer, got float 1\.5"),
])
def test_bad_counts(kwargs, error, pattern):
    with pytest.raises(error, match=pattern):
        Mesh(**kwargs)


def test_numpy_integers_accepted():
    assert Mesh(nx=np.int64(64)).nx == 64 and type(Mesh(nx=np.int64(64)).nx) is int


@pytest.mark.parametrize("method", ["check_fits", "x_nodes", "x_centres", "spacing", "y_nodes",
                                    "z_nodes", "face_coordinates"])
def test_methods_need_a_box_model(method):
    with pytest.raises(TypeError, match=r"model must be a BoxModel, got"):
        getattr(Mesh(nx=8), method)(None)
