"""The damping threshold two ways: the tracked bisection and the double eigenvalue."""

from __future__ import annotations

import pytest

from cochlea import Mesh, Study, thresholds
from cochlea.paper.readings import FIGURES, LITERAL, Reading


@pytest.fixture(scope="module")
def study():
    return Study()


@pytest.mark.parametrize("reading", [FIGURES, Reading(1, "added")])
def test_double_eigenvalue_equals_the_tracked_bisection(study, reading):
    ep = study.exceptional_point(reading)
    assert ep.residual < 1e-4
    # The tracked waves' apical order must change sign within +-0.005 of the double
    # eigenvalue's damping (bisect raises otherwise), and the bracket halved to 0.002 must
    # hold it: the two routes agree to within half the final bracket.
    bisection = study.damping_threshold(reading, bracket=(ep.damping_ratio - 0.005,
                                                          ep.damping_ratio + 0.005))
    assert abs(ep.damping_ratio - bisection.value) <= 1e-3 + 1e-9


def test_threshold_does_not_depend_on_the_stiffness_mass(study):
    """Eq. (12)'s stiffness mass only translates the exponential map along x by
    l ln sqrt(m_s' / m_s): the double eigenvalue moves, its damping does not."""
    a, b = study.exceptional_point(LITERAL), study.exceptional_point(FIGURES)
    assert b.damping_ratio == pytest.approx(a.damping_ratio, abs=1e-8)
    import math
    m_a, m_b = (study.model(r).effective_stiffness_mass for r in (LITERAL, FIGURES))
    shift = study.model(LITERAL).length_scale * math.log(math.sqrt(m_b / m_a))
    assert b.x - a.x == pytest.approx(shift, rel=1e-6)


def test_refined_cross_section_by_continuation(study):
    fine = Mesh(nx=512, ny_bm=8, ny_rest=8, nz=8)
    ep = study.exceptional_point(FIGURES, mesh=fine)
    coarse = study.exceptional_point(FIGURES)
    assert ep.residual < 1e-4
    assert abs(ep.damping_ratio - coarse.damping_ratio) < 0.02   # observed -0.005


def test_fine_faces_find_the_point_from_their_least_attenuated_waves(study, monkeypatch):
    """On faces of more than fe.MODES_FROM nodes each evaluation takes only the
    thresholds.SEGMENT_WAVES least attenuated waves (Arnoldi in duct modes); the point is the one
    the segment's dense eigen-solution gives (16 x 8; observed difference 4e-16)."""
    from cochlea import fe

    fine = Mesh(nx=512, ny_bm=8, ny_rest=8, nz=8)
    assert fine.n_face > fe.MODES_FROM
    start = study.exceptional_point(FIGURES)
    guess = (start.x, start.damping_ratio, start.k * (1 + 1e-3), start.k * (1 - 1e-3))
    model = study.model(FIGURES)
    arnoldi = thresholds.exceptional_point(model, 1000.0, fine, guess=guess)
    monkeypatch.setattr(fe, "MODES_FROM", fine.n_face)        # every wave, dense
    dense = thresholds.exceptional_point(model, 1000.0, fine, guess=guess)
    assert arnoldi.damping_ratio == pytest.approx(dense.damping_ratio, abs=1e-8)
    assert arnoldi.x == pytest.approx(dense.x, abs=1e-9)


def test_no_double_eigenvalue_from_a_bad_guess(study):
    with pytest.raises(RuntimeError, match="no double eigenvalue"):
        thresholds.exceptional_point(study.model(FIGURES), 1000.0, Mesh(),
                                     guess=(1e-3, 0.1, 30e3 - 1j, -5e3j))
