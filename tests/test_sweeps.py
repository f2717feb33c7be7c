"""Tests of cochlea.sweeps: bisection, peak places and mesh studies, and their input checks.

(The FE peak's place map is tested in test_fe::test_peak_place_follows_the_exponential_map.)
"""

import numpy as np
import pytest
from models import PAPER, SMALL

from cochlea import BoxModel, Mesh, fe, sweeps


def test_bisect_finds_a_jump():
    b = sweeps.bisect(lambda x: -1.0 if x < 0.37 else 1.0, 0.0, 1.0, 1e-9)
    assert b.low <= 0.37 <= b.high and b.high - b.low <= 1e-9   # the tolerance asked


def test_peak_places_and_mesh_study_agree_with_fe(small_result):
    peaks = sweeps.peak_places(PAPER, [1000.0], SMALL)
    assert tuple(peaks[0]) == fe.peak(small_result.x, small_result.v_bm)   # same solve: exact
    (res,) = sweeps.mesh_study(PAPER, 1000.0, [SMALL])
    np.testing.assert_array_equal(res.v_bm, small_result.v_bm)


@pytest.mark.parametrize("call, error, pattern", [
    (lambda: sweeps.bisect("g", 0.0, 1.0, 1e-3), TypeError, r"g must be a callable"),
    (lambda: sweeps.bisect(abs, 1.0, 0.0, 1e-3), ValueError, r"the bracket must have low < high"),
    (lambda: sweeps.bisect(abs, 0.0, 1.0, 0.0), ValueError, r"tol must be > 0"),
    (lambda: sweeps.bisect(abs, 0.0, np.inf, 1e-3), ValueError, r"high must be a finite real"),
    (lambda: sweeps.bisect(abs, True, 1.0, 1e-3), ValueError, r"low must be a finite real"),
    (lambda: sweeps.bisect(lambda x: x - 0.3, 0.0, 1.0, 1e-3, max_iter=0), ValueError,
     r"max_iter must be an integer >= 1, got 0"),
    (lambda: sweeps.bisect(lambda x: x - 0.3, 0.0, 1.0, 1e-9, max_iter=3), RuntimeError,
     r"still wider than tol=1e-09 after max_iter=3 halvings"),
    (lambda: sweeps.bisect(lambda x: x + 1, 0.0, 1.0, 1e-3), ValueError,
     r"no sign change on \[0\.0, 1\.0\]"),
    (lambda: sweeps.apical_gap(PAPER, 1000.0, method="fem"), ValueError,
     r"method must be 'wfe' or 'analytic', got 'fem'"),
    (lambda: sweeps.apical_gap(None, 1000.0, method="analytic"), TypeError,
     r"model must be a BoxModel, got NoneType"),
    (lambda: sweeps.apical_gap(PAPER, "1e3", method="analytic"), TypeError,
     r"frequency must be a real number in Hz"),
    (lambda: sweeps.damping_threshold(PAPER, bracket=(0.3, 0.05)), ValueError,
     r"bracket must have low < high, got \(0\.3, 0\.05\)"),
    (lambda: sweeps.damping_threshold(PAPER, bracket=0.1), TypeError,
     r"bracket must be a pair \(low, high\) of damping ratios"),
    (lambda: sweeps.damping_threshold(PAPER, bracket=(-0.1, 0.3)), ValueError,
     r"bracket\[0\] must be >= 0\.0, got -0\.1"),
    (lambda: sweeps.damping_threshold(PAPER, tol=-1.0), ValueError, r"tol must be > 0\.0"),
    (lambda: sweeps.damping_threshold(PAPER, method="x"), ValueError,
     r"method must be 'wfe' or 'analytic'"),
    (lambda: sweeps.peak_places(PAPER, [], SMALL), ValueError,
     r"frequencies must hold at least one frequency"),
    (lambda: sweeps.peak_places(PAPER, 1000.0, SMALL), TypeError,
     r"frequencies must be an iterable of frequencies in Hz, got float"),
    (lambda: sweeps.peak_places(PAPER, [1000.0, -5.0], SMALL), ValueError,
     r"frequencies\[1\] must be finite and > 0 Hz, got -5\.0"),
    (lambda: sweeps.peak_places(PAPER, [1000.0], SMALL, progress="yes"), TypeError,
     r"progress must be True or False"),
    (lambda: sweeps.peak_places("model", [1000.0], SMALL), TypeError,
     r"model must be a BoxModel, got str"),
    (lambda: sweeps.mesh_study(PAPER, 1000.0, []), ValueError,
     r"meshes must hold at least one Mesh"),
    (lambda: sweeps.mesh_study(PAPER, 1000.0, [SMALL, 512]), TypeError,
     r"meshes\[1\] must be a Mesh, got int"),
    (lambda: sweeps.mesh_study(PAPER, 1000.0, Mesh(nx=8)), TypeError,
     r"meshes must be an iterable of Mesh"),
    (lambda: sweeps.mesh_study(BoxModel(), 0.0, [SMALL]), ValueError,
     r"frequency must be finite and > 0 Hz"),
])
def test_bad_input_names_the_argument(call, error, pattern):
    with pytest.raises(error, match=pattern):
        call()
