"""Tests of cochlea.paper.figures: figure data on a small study, and input checks."""

import pytest

from cochlea import Mesh, Study, figures

# 2 plate elements across the BM: enough for the second bending mode that Fig. 5 selects
SMALL_STUDY = Study(mesh=Mesh(nx=320, ny_bm=2, ny_rest=1, nz=1))


@pytest.mark.parametrize("name", figures.NAMES)
def test_every_figure_is_made(name):
    fig = figures.make(name, SMALL_STUDY)
    assert len(fig.axes) >= 1


def test_table1_csv_rows():
    lines = figures.table1_csv(SMALL_STUDY).splitlines()
    assert lines[0] == "parameter,symbol,value" and len(lines) == 13   # Table 1's 12 rows


@pytest.mark.parametrize("call, error, pattern", [
    (lambda: figures.make("fig9", SMALL_STUDY), ValueError, r"unknown figure 'fig9'; known"),
    (lambda: figures.make("fig1", None), TypeError, r"study must be a cochlea\.Study, got"),
    (lambda: figures.fig2_data(SMALL_STUDY, order="random"), ValueError,
     r"order must be 'attenuation' or 'continuous', got 'random'"),
    (lambda: figures.fig2_data(SMALL_STUDY, case="nope"), ValueError, r"case must be one of"),
    (lambda: figures.fig5_data("study"), TypeError, r"study must be a cochlea\.Study"),
    (lambda: figures.fig6_data(SMALL_STUDY, x=0.04), ValueError,
     r"x must be <= 0\.035, got 0\.04"),
    (lambda: figures.fig6_data(SMALL_STUDY, x="20 mm"), TypeError,
     r"x must be a finite real number"),
    (lambda: figures.table1_csv(1000.0), TypeError, r"study must be a cochlea\.Study"),
])
def test_bad_input_names_the_argument(call, error, pattern):
    with pytest.raises(error, match=pattern):
        call()
