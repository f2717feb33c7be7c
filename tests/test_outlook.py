"""Sec. V's predictions as numbers: Eq. (9) with an active BM, and the propagating waves of
the section with the BM joined along x."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from cochlea import (
    BoxModel,
    Study,
    coupled_plate,
    dispersion,
    partition,
    predictions,
    semi_analytic,
)


def test_zero_gain_is_the_passive_bm():
    c = predictions.active_change(BoxModel(), 1000.0, 0.0)
    assert c.change.max() < 1e-12
    assert c.largest_change(0) < 1e-12


def test_active_waves_solve_eq9_with_the_active_impedance():
    m = BoxModel()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", partition.UnstableWarning)
        c = predictions.active_change(m, 1000.0, 0.2, np.linspace(0, 15e-3, 31))
        residual = dispersion.eq9_residual(m.replace(partition=partition.Zweig(0.2)),
                                           1000.0, c.x, c.active)
    assert np.abs(residual).max() < 1e-9


def test_the_waves_are_identified_basally_as_sec_ii_says():
    c = predictions.active_change(BoxModel(), 1000.0, 0.1)
    assert c.identified[0] and not c.identified[-1]      # near the base, not at the apex
    assert abs(c.passive[0, 1] / c.fluid_mode - 1) < 0.02      # -i/sqrt(b): 0.1 mm decay
    assert 0 < c.extent < c.x[-1]
    assert c.identified[c.x <= c.extent].all()


def test_no_identified_place_gives_nan():
    c = predictions.active_change(BoxModel(), 1000.0, 0.1, [30e-3, 35e-3])
    assert not c.identified.any()
    assert math.isnan(c.extent) and math.isnan(c.largest_change(0))


@pytest.mark.parametrize("kwargs, error, pattern", [
    (dict(model=None), TypeError, "model must be"),
    (dict(gain=-0.1), ValueError, "gain must be >= 0"),
    (dict(gain=math.nan), ValueError, "gain must be"),
    (dict(frequency=0.0), ValueError, "frequency"),
    (dict(tolerance=0.0), ValueError, "tolerance must be > 0"),
    (dict(x=[-1e-3]), ValueError, "x"),
    (dict(model=BoxModel(partition=partition.Zweig(0.1))), ValueError, "model must be passive"),
])
def test_active_change_bad_input(kwargs, error, pattern):
    args = dict(model=BoxModel(), frequency=1000.0, gain=0.1) | kwargs
    with pytest.raises(error, match=pattern):
        predictions.active_change(**args)


def test_largest_change_bad_wave():
    with pytest.raises(ValueError, match="wave must be 0"):
        predictions.active_change(BoxModel(), 1000.0, 0.1, [0.0]).largest_change(2)


def test_locally_reacting_counts_are_safe_counts():
    m = Study().model("fe_reading")
    x = np.array([5e-3, 15e-3, 25e-3])
    p = predictions.propagating_counts(m, [1e3, 2e3], [0.0], x)
    expected = [[int(coupled_plate.propagating(semi_analytic.wavenumbers(m, f, xi)).sum())
                 for xi in x]
                for f in (1e3, 2e3)]
    assert p.counts[:, 0, :].tolist() == expected
    assert p.most() == 1 and p.most("basal") == 1


def test_joined_plate_brings_waves_apical_of_the_place():
    m = Study().model("fe_reading")
    p = predictions.propagating_counts(m, [4e3], [0.0, 1.0], [5e-3, 20e-3, 33e-3])
    assert p.counts[0, 0].tolist() == [1, 0, 0]          # e = 0: the slow wave, basally
    assert p.counts[0, 1, 2] >= 2 and p.most() >= 2       # joined: flexural waves, apically
    assert p.most("basal") == 1
    first = p.first(2)
    assert math.isnan(first[0, 0]) and first[0, 1] > p.places[0]


@pytest.mark.parametrize("kwargs, error, pattern", [
    (dict(ratios=[-1.0]), ValueError, "ratios must be >= 0"),
    (dict(ratios=[math.inf]), ValueError, "ratios must be"),
    (dict(frequencies=[-1.0]), ValueError, "frequency"),
    (dict(model="box"), TypeError, "model must be"),
])
def test_propagating_counts_bad_input(kwargs, error, pattern):
    args = dict(model=BoxModel(), frequencies=[1e3], ratios=[0.0], x=[5e-3]) | kwargs
    with pytest.raises(error, match=pattern):
        predictions.propagating_counts(**args)


def test_most_bad_where():
    p = predictions.propagating_counts(BoxModel(), [1e3], [0.0], [5e-3])
    with pytest.raises(ValueError, match="where must be"):
        p.most("apical")


def test_results_are_read_only():
    p = predictions.propagating_counts(BoxModel(), [1e3], [0.0], [5e-3])
    with pytest.raises(ValueError, match="read-only"):
        p.counts[0, 0, 0] = 5


def test_study_caches_the_outlook():
    st = Study()
    assert st.active_change() is st.active_change("analytic")
    assert st.propagation("fe", (1e3,), (0.0,)) is st.propagation("fe", [1000.0], [0])
    with pytest.raises(ValueError, match="analytic case"):
        st.active_change("fe")
