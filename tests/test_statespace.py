"""The 1D state-space model and the stable range of Zweig's gain."""

from __future__ import annotations

import numpy as np
import pytest

from cochlea import BoxModel, onedim, partition, statespace

MODEL_1D = BoxModel(bm_mass=0.3)


def _zweig(gain):
    return MODEL_1D.replace(partition=partition.Zweig(gain=gain))


def test_pade_is_all_pass_and_accurate():
    p, r, d = statespace.pade(8)
    w = np.linspace(0.0, 8.0, 50)
    h = d + np.sum(r[None, :] / (1j * w[:, None] - p[None, :]), axis=1)
    np.testing.assert_allclose(np.abs(h), 1.0, rtol=1e-10)          # round-off
    # phase within 2e-4 rad of -w up to w = q (the docstring's statement)
    assert np.abs(np.angle(h * np.exp(1j * w))).max() < 2e-4


def test_passive_box_is_stable():
    rate, _ = statespace.growth_rate(MODEL_1D, n=60)
    assert rate < 0


def test_growth_rate_converged_in_pade_order_and_cells():
    """The rightmost eigenvalue at gain 0.2: Padé 6 against 8, 60 against 120 cells."""
    base = statespace.growth_rate(_zweig(0.2), n=60, order=6)
    for n, q in ((60, 8), (120, 6)):
        rate, freq = statespace.growth_rate(_zweig(0.2), n=n, order=q)
        # observed 1e-8 (order) and 2e-3 (cells) relative; bounds 1e-5 and 1e-2
        assert abs(rate - base[0]) < (1e-5 if n == 60 else 1e-2) * abs(base[0])
        assert abs(freq - base[1]) < 1e-2 * base[1]


def test_stable_gain_lies_above_the_passive_bound_and_flips_the_sign():
    model = _zweig(1.0)
    bound = model.partition.low_frequency_bound(model)
    g = statespace.stable_gain(model, n=60, tol=5e-3)
    assert bound < g < 2.0
    assert statespace.growth_rate(_zweig(g), n=60)[0] < 0
    assert statespace.growth_rate(_zweig(g + 5e-3), n=60)[0] > 0


def test_irregularity_is_seeded():
    a = statespace.irregularity(50, 0.03, seed=7)
    np.testing.assert_array_equal(a, statespace.irregularity(50, 0.03, seed=7))
    assert not np.array_equal(a, statespace.irregularity(50, 0.03, seed=8))
    ss = statespace.state_space(_zweig(0.1), n=50, order=4, roughness=a)
    np.testing.assert_allclose(ss.stiffness, MODEL_1D.stiffness(ss.x) * (1 + a))


@pytest.mark.parametrize("kwargs, err", [({"n": 2}, ValueError), ({"order": 0}, ValueError),
                                         ({"roughness": np.full(10, -1.0)}, ValueError),
                                         ({"roughness": np.zeros(9)}, ValueError)])
def test_bad_state_space_input(kwargs, err):
    args = {"n": 10, **kwargs}
    with pytest.raises(err):
        statespace.state_space(_zweig(0.1), **args)


def test_stable_gain_needs_zweig():
    with pytest.raises(TypeError, match="Zweig"):
        statespace.stable_gain(MODEL_1D)


@pytest.mark.parametrize("gain", [0.0, 0.1])
def test_discretised_model_converges_to_the_exact_1d_response(gain):
    """The state space's model at 1 kHz against onedim.solve: second order in the cells."""
    model = _zweig(gain)
    errors = []
    for n in (100, 200, 400):
        x, v = statespace.frequency_response(model, 1000.0, n=n)
        ref = onedim.solve(model, 1000.0, x).v_bm
        errors.append(np.abs(v - ref).max() / np.abs(ref).max())
    # observed 8.7e-2, 2.2e-2, 5.4e-3 (passive; active alike): bounds 1 %, 3.5x per halving
    assert errors[-1] < 1e-2 and all(a > 3.5 * b for a, b in zip(errors, errors[1:],
                                                                    strict=False)), errors
    # the Padé delay of the state space against the exact one: observed 4e-4 (order 8)
    _, v8 = statespace.frequency_response(model, 1000.0, n=200, order=8)
    _, v_exact = statespace.frequency_response(model, 1000.0, n=200)
    assert np.abs(v8 - v_exact).max() < 1e-3 * np.abs(v_exact).max()
