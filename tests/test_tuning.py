"""cochlea.studies.tuning against a single resonance in closed form, and the sweep engine."""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
from models import FE_READING
from scipy.optimize import brentq

from cochlea import BoxModel, Mesh, sweeps, tuning

F0, ZETA = 1000.0, 0.05


def _sdof(f):
    r = np.asarray(f) / F0
    return 1 / (1 - r**2 + 2j * ZETA * r)


def test_tuning_of_a_resonance_in_closed_form():
    f = np.geomspace(F0 / 100, F0 * 100, 20001)
    t = tuning.tuning(f, _sdof(f))
    bf = F0 * math.sqrt(1 - 2 * ZETA**2)                  # peak of |H|
    peak = 1 / (2 * ZETA * math.sqrt(1 - ZETA**2))
    level = lambda x: abs(_sdof(x)) - peak / math.sqrt(10)   # noqa: E731
    lo, hi = brentq(level, 0.5 * F0, bf), brentq(level, bf, 2 * F0)
    erb = F0 * math.pi * ZETA * (1 - ZETA**2)             # int_0^inf |H|^2 df / |H|^2_max
    r = bf / F0
    delay = 2 * ZETA * (1 + r**2) / ((1 - r**2) ** 2 + 4 * ZETA**2 * r**2) / (2 * math.pi * F0)
    # Interpolation on a grid of 0.05% steps in f: ~1e-5 relative for BF and the band edges;
    # the ERB integral misses the tails below F0/100 (|H|^2 ~ 1 there): ~1e-3.
    assert t.best_frequency == pytest.approx(bf, rel=1e-5)
    assert t.peak_gain == pytest.approx(20 * math.log10(peak), abs=1e-4)
    assert t.q10 == pytest.approx(bf / (hi - lo), rel=1e-4)
    assert t.qerb == pytest.approx(bf / erb, rel=2e-3)
    assert t.group_delay == pytest.approx(delay, rel=1e-3)
    phase = -math.atan2(2 * ZETA * r, 1 - r**2) / (2 * math.pi)
    assert t.phase == pytest.approx(phase, abs=1e-4)


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(frequency=[1.0, 2.0], response=[1.0, 2.0]), ValueError, "at least 3 samples"),
    (dict(frequency=[3.0, 2.0, 1.0], response=[1, 2, 1]), ValueError, "strictly increasing"),
    (dict(frequency=[1.0, 2.0, 3.0], response=[1, 2, 3]), ValueError, "peaks at the sweep's end"),
    (dict(frequency=[1.0, 2.0, 3.0], response=[1, 2, 1]), ValueError, "10 dB below the peak"),
    (dict(frequency=[1.0, 2.0, 3.0], response=[1, 0, 1]), ValueError, "must be non-zero"),
])
def test_bad_tuning_input(kwargs, error, match):
    with pytest.raises(error, match=match):
        tuning.tuning(**kwargs)


SMALL = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # neither PlateWarning nor aliasing
FREQS = np.geomspace(500.0, 4000.0, 6)


@pytest.fixture(scope="module")
def serial():
    return sweeps.sweep(FE_READING, FREQS, SMALL)


def test_sweep_matches_single_solves(serial):
    from cochlea import fe

    assert serial.v_bm.dims == ("frequency", "x") and serial.x.attrs["units"] == "m"
    assert serial.frequency.attrs["units"] == "Hz" and serial.attrs["model_chambers"] == 2
    # the sweep's chunks are fe.solve_many's stacked elimination: bit for bit its results,
    # and fe.solve's to round-off (the same arithmetic in stacked LAPACK calls)
    many = fe.solve_many(FE_READING, FREQS, SMALL)
    np.testing.assert_array_equal(serial.v_bm.values, [r.v_bm for r in many])
    one = fe.solve(FE_READING, FREQS[2], SMALL).v_bm
    np.testing.assert_allclose(serial.v_bm.values[2], one, rtol=0, atol=1e-13 * abs(one).max())


def test_sweep_on_a_process_pool_equals_serial(serial):
    with ProcessPoolExecutor(2) as pool:
        par = sweeps.sweep(FE_READING, FREQS, SMALL, executor=pool, chunk_size=2)
    # the same LAPACK calls on the same inputs, BLAS on one thread in both: round-off at most
    np.testing.assert_allclose(par.v_bm.values, serial.v_bm.values, rtol=1e-12, atol=0)


def test_sweep_on_a_dask_client_equals_serial(serial):
    import distributed  # a test dependency (pyproject test extra, requirements/book.txt)
    # a local cluster on the loopback interface only; its HTTP server (always started) on a
    # free port: the default 8787 may be taken by a cluster of a test running beside this one
    with distributed.Client(n_workers=2, threads_per_worker=1, processes=True,
                            host="127.0.0.1", dashboard_address="127.0.0.1:0") as client:
        par = sweeps.sweep(FE_READING, FREQS, SMALL, executor=client)
    np.testing.assert_allclose(par.v_bm.values, serial.v_bm.values, rtol=1e-12, atol=0)


def test_sweep_over_models():
    models = [FE_READING, FE_READING.replace(chambers=1)]
    ds = sweeps.sweep(models, FREQS[:2], SMALL)
    assert ds.v_bm.dims == ("model", "frequency", "x")
    assert list(ds.chambers.values) == [2, 1]


def test_tonotopic_map_follows_the_exponential_map(serial):
    # BF falls along the cochlea; each BF lies inside the sweep
    x = np.array([14e-3, 18e-3, 22e-3])
    _, bf = tuning.best_frequency_map(serial, x)
    assert np.all(np.isfinite(bf)) and np.all(np.diff(bf) < 0)


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(model="fe"), TypeError, "model must be a BoxModel or a sequence"),
    (dict(model=[]), ValueError, "model must hold at least one BoxModel"),
    (dict(frequencies=[]), ValueError, "frequencies must hold at least one"),
    (dict(frequencies=[-1.0]), ValueError, r"frequencies\[0\]"),
    (dict(executor=object()), TypeError, "executor must have a submit"),
    (dict(chunk_size=0), ValueError, "chunk_size"),
])
def test_bad_sweep_input(kwargs, error, match):
    args = dict(model=BoxModel(bm_mass=0.2), frequencies=[1000.0], mesh=SMALL)
    args.update(kwargs)
    with pytest.raises(error, match=match):
        sweeps.sweep(**args)


def test_tuning_map_equals_tuning_at_each_place(serial):
    x = [14e-3, 18e-3, 34e-3]
    m = tuning.tuning_map(serial, x)
    t = tuning.tuning_at(serial, 14e-3)
    assert (m.best_frequency[0], m.q10[0], m.group_delay[0]) == (t.best_frequency, t.q10,
                                                                 t.group_delay)
    assert m.delay_cycles[1] == m.group_delay[1] * m.best_frequency[1]
    assert np.isnan(m.q10[2])                         # 34 mm: BF below the sweep


@pytest.fixture(scope="module")
def fe_wkb():
    return tuning.fe_and_wkb(FE_READING, FREQS, 15e-3, mesh=SMALL)


def test_fe_and_wkb_shares_the_fe_sweep(fe_wkb, serial):
    # the FE column is the sweep's: the same segments, solved one frequency at a time (the
    # sweep stacks them, fe.solve_many), so equal to round-off
    n = int(np.argmin(np.abs(serial.x.values - 15e-3)))
    ref = serial.v_bm.values[:, n]
    np.testing.assert_allclose(fe_wkb.fe, ref, rtol=0, atol=1e-13 * abs(ref).max())
    assert fe_wkb.x == serial.x.values[n]


def test_fe_and_wkb_matches_the_wkb_of_the_waves(fe_wkb):
    from cochlea import wfe, wkb

    w = wfe.analyse(FE_READING, FREQS[3], SMALL)
    n = int(np.argmin(np.abs(w.x - 15e-3)))
    assert fe_wkb.wkb[3] == wkb.bm_velocity_flux(w, column=0)[n]
    assert fe_wkb.level_difference()[3] == pytest.approx(
        20 * np.log10(abs(fe_wkb.wkb[3] / fe_wkb.fe[3])), rel=1e-12)
    assert abs(fe_wkb.phase_difference()).max() <= 0.5


def test_fe_and_wkb_on_a_process_pool_equals_serial(fe_wkb):
    with ProcessPoolExecutor(2) as pool:
        par = tuning.fe_and_wkb(FE_READING, FREQS, 15e-3, mesh=SMALL, executor=pool)
    # the same LAPACK calls on one BLAS thread: round-off at most
    np.testing.assert_allclose(par.wkb, fe_wkb.wkb, rtol=1e-12, atol=0)
    np.testing.assert_allclose(par.fe, fe_wkb.fe, rtol=1e-12, atol=0)


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(model="fe"), TypeError, "model must be a BoxModel"),
    (dict(frequencies=[]), ValueError, "frequencies must be a non-empty 1D array"),
    (dict(frequencies=[1000.0, -1.0]), ValueError, r"frequencies\[1\] must be finite and > 0"),
    (dict(x=0.04), ValueError, r"x must lie in \[0, 0.035\]"),
    (dict(mesh="m"), TypeError, "mesh must be a Mesh"),
    (dict(executor=object()), TypeError, "executor must have a submit"),
])
def test_bad_fe_and_wkb_input(kwargs, error, match):
    args = dict(model=FE_READING, frequencies=[1000.0], x=10e-3, mesh=SMALL)
    args.update(kwargs)
    with pytest.raises(error, match=match):
        tuning.fe_and_wkb(**args)


def test_bad_tuning_map_places(serial):
    with pytest.raises(ValueError, match=r"x must lie in \[0, 0.035\]"):
        tuning.tuning_map(serial, [-1e-3])


def test_fe_and_wkb_on_the_click_mesh_reads_as_on_the_paper_mesh():
    # The chapter compares FE and WKB on a cheaper cross-section (4 x 2, the reading's rule
    # applied on it). Its WKB-over-FE level must read as on the paper's mesh: within 0.5 dB,
    # a twelfth of the 6 dB of "reasonable agreement" the chapter judges it by.
    from models import PAPER_MESH

    from cochlea import Study

    study, cheap = Study(), Mesh(nx=512, ny_bm=2, ny_rest=2, nz=2)
    model = study.model("fe_reading")
    on_cheap = model.replace(stiffness_mass=model.bm_mass + study.fe_added_mass(cheap))
    freqs = [800.0, 2000.0]
    a = tuning.fe_and_wkb(on_cheap, freqs, 15e-3, mesh=cheap)
    b = tuning.fe_and_wkb(model, freqs, 15e-3, mesh=PAPER_MESH)
    np.testing.assert_allclose(a.level_difference(), b.level_difference(), rtol=0, atol=0.5)
