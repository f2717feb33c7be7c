"""cochlea.study and cochlea.quantities: frozen cases, cache keys, the readings matrix."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cochlea import Mesh, Study, claims, quantities
from cochlea.paper.readings import FIGURES, LITERAL, Reading

SMALL = Mesh(nx=64)


def test_study_is_frozen_and_keys_its_cache():
    s = Study()
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.frequency = 2000.0
    a, b = Study(1000.0), Study(2000.0)
    assert a.model("fe") == b.model("fe")
    # results are keyed on the reading: the literal and the figures' models differ
    assert a.model(LITERAL) != a.model(FIGURES)
    assert a.model("fe_reading") == a.model(FIGURES) == a.model(("fe", FIGURES))


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(frequency=-1.0), ValueError, "frequency must be finite and > 0"),
    (dict(frequency=True), TypeError, "frequency must be a real number"),
    (dict(frequency="1k"), TypeError, "frequency must be a real number"),
    (dict(mesh="fine"), TypeError, "mesh must be a cochlea.Mesh"),
])
def test_bad_study(kwargs, error, match):
    with pytest.raises(error, match=match):
        Study(**kwargs)


@pytest.mark.parametrize("case", ["fe_readings", ("fe", "literal"), ("2d", LITERAL), 3])
def test_bad_case(case):
    with pytest.raises(ValueError, match="case must be one of"):
        Study().model(case)


def test_recording_sees_the_readings_used():
    s = Study()
    with s.recording() as used:
        s.model(FIGURES)
        s.model(("analytic", LITERAL))
    assert used == {("fe", FIGURES), ("analytic", LITERAL)}


def test_departure():
    x = np.linspace(0.0, 10e-3, 11)
    a = np.ones(11)
    b = 10 ** (np.linspace(0.0, 10.0, 11) / 20)      # 0, 1, ..., 10 dB apart
    assert quantities.departure(x, a, b, 3.5, start=0.5e-3) == pytest.approx(3.5e-3)
    assert np.isnan(quantities.departure(x, a, 10 * b, 3.0, start=0.5e-3))  # never within
    assert quantities.departure(x, a, a, 3.0) == x[-1]                   # never departs
    with pytest.raises(ValueError, match="tol_db must be finite and > 0"):
        quantities.departure(x, a, b, 0.0)
    with pytest.raises(ValueError, match="x, v_a and v_b must be 1D of one shape"):
        quantities.departure(x, a[:5], b, 3.0)
    with pytest.raises(ValueError, match="no sample of x lies beyond start"):
        quantities.departure(x, a, b, 3.0, start=1.0)


@pytest.fixture(scope="module")
def matrix():
    # the paper's mesh: on coarse ones (nx = 64) the segments are too long for the slow wave
    # near its peak and the double eigenvalue of the threshold is not found (a RuntimeError)
    return quantities.readings_matrix(Study(), readings=[LITERAL, Reading(1, "added")])


def test_readings_matrix(matrix):
    m, s = matrix, Study(mesh=SMALL)
    assert m.values.shape == (len(m.rows), 2)
    # one chamber: exactly half the grid's added mass
    assert m.value("grid added mass", Reading(1, "added")) == pytest.approx(
        m.value("grid added mass", LITERAL) / 2, rel=1e-12)
    text = m.to_markdown(claims.SENTENCES)
    html = m.to_html(claims.SENTENCES)
    assert html.count("<tr>") == len(m.rows) + 1 and "overflow-wrap" in html
    assert html.count("<b>") == text.count("**") // 2        # the same entries in bold
    assert text.count("\n") == len(m.rows) + 1 and "closest" in text
    with pytest.raises(ValueError, match="label must be one of"):
        m.value("no such row", LITERAL)
    with pytest.raises(ValueError, match="reading must be one of the matrix's readings"):
        m.value("peak place", FIGURES)
    with pytest.raises(ValueError, match="readings must be a non-empty sequence of Reading"):
        quantities.readings_matrix(s, readings=["literal"])


@pytest.mark.parametrize("call, match", [
    (lambda s: quantities.re_k_convergence(s, nxs=(512,)), "nxs must be at least two"),
    (lambda s: quantities.re_k_convergence(s, nxs=(512, 256)), "nxs must be at least two"),
    (lambda s: quantities.launch_offsets(s.model("fe"), 1000.0, n=2), "n must be an integer"),
    (lambda s: quantities.iteration_study(s.model("fe"), 1000.0, [0.0]), "length_scales"),
])
def test_bad_quantity_arguments(call, match):
    with pytest.raises(ValueError, match=match):
        call(Study(mesh=SMALL))


def test_claims_reject_bad_input():
    with pytest.raises(TypeError, match="study must be a cochlea.Study"):
        claims.check(None, "h")
    with pytest.raises(ValueError, match="number must be a number"):
        claims.interval("about", number="twenty")


def test_near_field_justifies_comparisons_from_1_mm():
    """NEAR_FIELD: beyond it the least attenuated of the other waves is below exp(-3)."""
    level = quantities.near_field_decay(Study(), case="fe_reading")
    assert level < 20 * np.log10(np.exp(-3))          # observed -27.6 dB


def test_re_k_convergence_window_is_the_full_analysis():
    """The finer meshes are analysed only near the largest Re k: the same numbers as along
    the whole cochlea (the window's segments are the mesh's own, the wave the tracked one)."""
    study, mesh = Study(), Mesh(nx=1024)
    full = study.waves("fe_reading", mesh=mesh)
    x, k = quantities._slow_wave_window(study.model("fe_reading"), study.frequency, mesh,
                                        full.x, full.k[:, 0], 25e-3)
    inside = np.isin(full.x, x)
    assert inside.sum() == len(x) > 100
    np.testing.assert_allclose(k, full.k[inside, 0], rtol=1e-12)
    conv = quantities.re_k_convergence(study, nxs=(512, 1024))
    assert conv.re_k[1] == pytest.approx(full.k[:, 0].real.max() / 1e3, rel=1e-12)
