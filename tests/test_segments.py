"""Tests of cochlea.discretisation.segments: input checks, read-only segments and their methods.

The physics of D~(n) is tested through the FE model (test_fe), the WFE (test_wfe) and the
plate slice (test_elements); here: what the public functions accept and return.
"""

import numpy as np
import pytest
from models import PAPER, SMALL

from cochlea import Mesh, section, segments
from cochlea.model.partition import plate_stiffness


def test_dense_equals_fluid_plus_bm(small_segments):
    seg = small_segments
    d = seg.dense(3)
    ref = seg.fluid.astype(complex)
    ref[np.ix_(seg.bm_index, seg.bm_index)] += seg.bm[3]
    np.testing.assert_array_equal(d, ref)            # the same sums: exact


def test_bm_displacement_and_modal_velocity_shapes(small_segments, small_result):
    w = small_segments.bm_displacement(small_result.pressure[:-1], small_result.pressure[1:])
    np.testing.assert_array_equal(w, small_result.w)   # fe.solve's own recovery: exact
    np.testing.assert_array_equal(small_segments.modal_velocity(w), small_result.v_bm)


def test_resolve_passes_segments_through(small_segments):
    assert segments.resolve(small_segments, None, None, "f") is small_segments


@pytest.mark.parametrize("change", [dict(damping_ratio=0.3), dict(bm_mass=0.3, rho=1100.0),
                                    dict(chambers=1)])
def test_with_plate_equals_segment_stiffness(change):
    # only the plate is condensed again: the same operations on the same numbers (exact)
    seg = segments.segment_stiffness(PAPER, 1000.0, SMALL, centres=[5e-3, 9e-3])
    model = PAPER.replace(**change)
    new = segments.with_plate(model, seg, centres=[20e-3])
    ref = segments.segment_stiffness(model, 1000.0, SMALL, centres=[20e-3])
    assert new.fluid is seg.fluid and new.model == model
    for name in ("x", "fluid", "bm_index", "bm", "recovery", "bending_stiffness"):
        np.testing.assert_array_equal(getattr(new, name), getattr(ref, name))


def test_stapes_flux_is_linear_in_velocity():
    q1 = segments.stapes_flux(PAPER, 1000.0, SMALL)
    q2 = segments.stapes_flux(PAPER, 1000.0, SMALL, velocity=2j)
    np.testing.assert_allclose(q2, 2j * q1, rtol=1e-15)   # round-off


def _bad_calls(seg, res):
    p = res.pressure
    return [
        (lambda: segments.segment_stiffness(None, 1000.0), TypeError,
         r"model must be a BoxModel, got NoneType"),
        (lambda: segments.segment_stiffness(PAPER, 1000.0, (256, 1, 1, 1)), TypeError,
         r"mesh must be a Mesh, got tuple"),
        (lambda: segments.segment_stiffness(PAPER, 0.0, SMALL), ValueError,
         r"frequency must be finite and > 0 Hz, got 0\.0"),
        (lambda: segments.segment_stiffness(PAPER, 1000.0, Mesh(nx=8, ny_rest=0)), ValueError,
         r"ny_rest must be >= 1 when the BM is narrower"),
        (lambda: section.cross_section(PAPER, "mesh"), TypeError, r"mesh must be a Mesh"),
        (lambda: segments.stapes_flux(PAPER, -1.0, SMALL), ValueError,
         r"frequency must be finite and > 0 Hz"),
        (lambda: segments.stapes_flux(PAPER, 1000.0, SMALL, velocity=np.nan), ValueError,
         r"velocity must be finite"),
        (lambda: segments.stapes_flux(PAPER, 1000.0, SMALL, velocity="1"), TypeError,
         r"velocity must be a numeric array, got str"),
        (lambda: segments.plate_modes(PAPER, 3), TypeError, r"mesh must be a Mesh, got int"),
        (lambda: segments.radial_eigenvalue(seg), TypeError,
         r"sl must be a cochlea\.elements\.BMSlice, got Segments"),
        (lambda: segments.resolve(seg, 1000.0, None, "f"), TypeError,
         r"f\(segments\) takes no frequency"),
        (lambda: segments.resolve(PAPER, None, None, "f"), TypeError,
         r"frequency \(Hz\) is required"),
        (lambda: seg.dense(-1), ValueError, r"n must be an integer in \[0, 255\], got -1"),
        (lambda: seg.dense(256), ValueError, r"n must be an integer in \[0, 255\], got 256"),
        (lambda: seg.bm_displacement(p[:-2], p[1:]), ValueError,
         r"p_left must have shape \(nx, n_face, \.\.\.\) = \(256, 6\)"),
        (lambda: seg.bm_displacement(p[:-1], p[1:, :5]), ValueError,
         r"p_right must have shape \(nx, n_face, \.\.\.\)"),
        (lambda: seg.modal_velocity(res.w[:, :3]), ValueError,
         r"w must have shape \(nx, n_plate, \.\.\.\)"),
        (lambda: segments.Segments(**{**_fields(seg), "bm": seg.bm[:-1]}), ValueError,
         r"bm must have shape \(256, 4, 4\)"),
        (lambda: segments.Segments(**{**_fields(seg), "frequency": "1 kHz"}), TypeError,
         r"frequency must be a real number in Hz"),
        (lambda: segments.with_plate(PAPER.replace(height=2e-3), seg), ValueError,
         r"with_plate: model differs from the segments' model in height"),
        (lambda: segments.with_plate(PAPER, seg, centres=[-1e-3]), ValueError,
         r"centres must lie in \[0, 0\.035\] m"),
        (lambda: segments.with_plate(PAPER, PAPER), TypeError, r"seg must be"),
    ]


def _fields(seg):
    return {f: getattr(seg, f) for f in seg.__dataclass_fields__}


@pytest.mark.parametrize("case", range(22))
def test_bad_input_names_the_argument(small_segments, small_result, case):
    call, error, pattern = _bad_calls(small_segments, small_result)[case]
    with pytest.raises(error, match=pattern):
        call()


def test_the_fluid_part_is_the_kronecker_form_exactly():
    from cochlea.discretisation.elements import linear_1d

    for mesh in (Mesh(nx=64), Mesh(nx=64, ny_bm=4, ny_rest=3, nz=5)):
        cs = section.cross_section(PAPER, mesh)
        kx, mx = linear_1d(mesh.spacing(PAPER))
        k0sq = (2 * np.pi * 1000.0 / PAPER.sound_speed) ** 2
        ref = np.kron(kx, cs.mass) + np.kron(mx, cs.stiffness - k0sq * cs.mass)
        assert np.array_equal(segments._fluid(kx, mx, cs, k0sq), ref)


@pytest.mark.parametrize("ny_bm", [8, 16])
def test_large_slices_are_solved_as_bands_to_round_off(ny_bm):
    mesh = Mesh(nx=512, ny_bm=ny_bm, ny_rest=4, nz=2)
    seg = segments.segment_stiffness(PAPER, 1000.0, mesh)
    sl = segments.plate_modes(PAPER, mesh)[0]
    assert sl.stiffness.shape[0] > segments.BANDED_FROM            # the banded path
    alpha = plate_stiffness(PAPER, 1000.0, seg.x) / segments.radial_stiffness(sl)
    a = alpha[:, None, None] * sl.stiffness - (2 * np.pi * 1000.0) ** 2 * PAPER.bm_mass * sl.mass
    dense = -PAPER.chambers * np.linalg.solve(a, np.broadcast_to(sl.coupling, (512,) +
                                                                 sl.coupling.shape))
    assert np.abs(seg.recovery - dense).max() < 1e-10 * np.abs(dense).max()
    assert segments._plate_band(mesh.spacing(PAPER), PAPER.bm_width, ny_bm)[2] == 11
