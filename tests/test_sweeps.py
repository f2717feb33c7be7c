"""Tests of cochlea.studies.sweeps and thresholds: bisection, peak places and mesh studies, and
their input checks.

(The FE peak's place map is tested in test_fe::test_peak_place_follows_the_exponential_map.)
"""

import numpy as np
import pytest
from models import PAPER, SMALL

from cochlea import BoxModel, Mesh, fe, partition, sweeps, thresholds


def test_bisect_finds_a_jump():
    b = thresholds.bisect(lambda x: -1.0 if x < 0.37 else 1.0, 0.0, 1.0, tol=1e-9)
    assert b.low <= 0.37 <= b.high and b.high - b.low <= 1e-9   # the tolerance asked


def test_peak_places_and_mesh_study_agree_with_fe(small_result):
    peaks = sweeps.peak_places(PAPER, [1000.0], SMALL)
    assert tuple(peaks[0]) == fe.peak(small_result.x, small_result.v_bm)   # same solve: exact
    (res,) = sweeps.mesh_study(PAPER, 1000.0, [SMALL])
    np.testing.assert_array_equal(res.v_bm, small_result.v_bm)


@pytest.mark.parametrize("call, error, pattern", [
    (lambda: thresholds.bisect("g", 0.0, 1.0, tol=1e-3), TypeError, r"g must be a callable"),
    (lambda: thresholds.bisect(abs, 1.0, 0.0, tol=1e-3), ValueError,
     r"the bracket must have low < high"),
    (lambda: thresholds.bisect(abs, 0.0, 1.0, tol=0.0), ValueError, r"tol must be > 0"),
    (lambda: thresholds.bisect(abs, 0.0, np.inf, tol=1e-3), ValueError,
     r"high must be a finite real"),
    (lambda: thresholds.bisect(abs, True, 1.0, tol=1e-3), ValueError, r"low must be a finite real"),
    (lambda: thresholds.bisect(lambda x: x - 0.3, 0.0, 1.0, tol=1e-3, max_iter=0), ValueError,
     r"max_iter must be an integer >= 1, got 0"),
    (lambda: thresholds.bisect(lambda x: x - 0.3, 0.0, 1.0, tol=1e-9, max_iter=3), RuntimeError,
     r"still wider than tol=1e-09 after max_iter=3 halvings"),
    (lambda: thresholds.bisect(lambda x: x + 1, 0.0, 1.0, tol=1e-3), ValueError,
     r"no sign change on \[0\.0, 1\.0\]"),
    (lambda: thresholds.apical_gap(PAPER, 1000.0, method="fem"), ValueError,
     r"method must be 'wfe' or 'analytic', got 'fem'"),
    (lambda: thresholds.apical_gap(None, 1000.0, method="analytic"), TypeError,
     r"model must be a BoxModel, got NoneType"),
    (lambda: thresholds.apical_gap(PAPER, "1e3", method="analytic"), TypeError,
     r"frequency must be a real number in Hz"),
    (lambda: thresholds.damping_threshold(PAPER, bracket=(0.3, 0.05)), ValueError,
     r"bracket must have low < high, got \(0\.3, 0\.05\)"),
    (lambda: thresholds.damping_threshold(PAPER, bracket=0.1), TypeError,
     r"bracket must be a pair \(low, high\) of damping ratios"),
    (lambda: thresholds.damping_threshold(PAPER, bracket=(-0.1, 0.3)), ValueError,
     r"bracket\[0\] must be >= 0\.0, got -0\.1"),
    (lambda: thresholds.damping_threshold(PAPER, tol=-1.0), ValueError, r"tol must be > 0\.0"),
    (lambda: thresholds.damping_threshold(PAPER, method="x"), ValueError,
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


# ---- the sweep engine: storage, stores that survive faults, progress ----------------------
# (serial = process pool = Dask client, and the bad-input checks, are in test_tuning.py)
import _thread  # noqa: E402
import os  # noqa: E402
import signal  # noqa: E402
import threading  # noqa: E402
from concurrent.futures import Executor, ProcessPoolExecutor, ThreadPoolExecutor  # noqa: E402

import xarray as xr  # noqa: E402
from models import FE_READING  # noqa: E402

FREQS = np.geomspace(500.0, 4000.0, 8)


@pytest.fixture(scope="module")
def uninterrupted():
    """The serial sweep every faulty one is compared with."""
    return sweeps.sweep(FE_READING, FREQS, SMALL)


class Watched(Executor):
    """An executor around another that records the frequencies submitted and calls
    ``on_done(n)`` (in the thread that completes it) when the n-th task finishes."""

    def __init__(self, inner, on_done=None):
        self.inner, self.on_done, self.submitted, self.finished = inner, on_done, [], 0
        self.futures = []
        self._lock = threading.Lock()

    def submit(self, fn, *args, **kwargs):
        fut = self.inner.submit(fn, *args, **kwargs)
        self.futures.append(fut)
        self.submitted.extend(args[1])                  # _solve_chunk(model, freqs, mesh)
        fut.add_done_callback(self._done)
        return fut

    def _done(self, _fut):
        with self._lock:
            self.finished += 1
            n = self.finished
        if self.on_done is not None:
            self.on_done(n)


def _wait_for(condition, timeout: float = 10.0) -> None:
    import time

    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            raise TimeoutError(f"still waiting after {timeout} s")
        time.sleep(0.005)


def _done_in(path) -> int:
    return int(xr.open_zarr(path, consolidated=False)["done"].sum())


def _same(ds, ref):
    # the same LAPACK calls on the same inputs, BLAS on one thread in both: round-off at most
    np.testing.assert_allclose(ds.v_bm.values, ref.v_bm.values, rtol=1e-12, atol=0)
    np.testing.assert_allclose(ds.p_stapes.values, ref.p_stapes.values, rtol=1e-12, atol=0)


def test_netcdf_round_trip_keeps_complex_values_and_attrs(tmp_path, uninterrupted):
    import h5py

    models = [FE_READING, FE_READING.replace(stiffness_mass=None),
              FE_READING.replace(partition=partition.Zweig(gain=0.0))]   # labelled by repr
    for ds in (uninterrupted, sweeps.sweep(models, FREQS[:2], SMALL)):
        ds.to_netcdf(tmp_path / "s.nc")                 # no invalid_netcdf needed
        back = xr.load_dataset(tmp_path / "s.nc")
        xr.testing.assert_identical(back, ds)           # exact: complex128 stored as is
    with h5py.File(tmp_path / "s.nc") as f:             # the netCDF-C 4.9 complex layout
        assert f["v_bm"].id.get_type().get_nmembers() == 2
        assert [f["v_bm"].id.get_type().get_member_name(i) for i in (0, 1)] == [b"r", b"i"]
    uninterrupted.to_zarr(tmp_path / "s.zarr", consolidated=False)
    xr.testing.assert_identical(xr.open_zarr(tmp_path / "s.zarr", consolidated=False).load(),
                                uninterrupted)


def test_store_keeps_the_sweep_and_a_rerun_computes_nothing(tmp_path, uninterrupted):
    store = tmp_path / "sweep.zarr"
    first = sweeps.sweep(FE_READING, FREQS, SMALL, store=store, chunk_size=3)
    xr.testing.assert_identical(first, uninterrupted)   # stored and read back exactly
    assert _done_in(store) == len(FREQS)
    with ThreadPoolExecutor(1) as pool:
        again = Watched(pool)
        xr.testing.assert_identical(sweeps.sweep(FE_READING, FREQS, SMALL, executor=again,
                                                 store=str(store)), uninterrupted)
    assert again.submitted == []


def test_store_of_a_sweep_over_models(tmp_path):
    models = [FE_READING, FE_READING.replace(chambers=1)]
    plain = sweeps.sweep(models, FREQS[:2], SMALL)
    store = tmp_path / "models.zarr"
    xr.testing.assert_identical(sweeps.sweep(models, FREQS[:2], SMALL, store=store), plain)
    assert xr.open_zarr(store, consolidated=False)["done"].dims == ("model", "frequency")
    with ThreadPoolExecutor(1) as pool:
        again = Watched(pool)
        xr.testing.assert_identical(sweeps.sweep(models, FREQS[:2], SMALL, executor=again,
                                                 store=store), plain)
    assert again.submitted == []
    with pytest.raises(ValueError, match="different model"):
        sweeps.sweep(models[::-1], FREQS[:2], SMALL, store=store)


@pytest.mark.parametrize("change, what", [
    (dict(model=FE_READING.replace(damping_ratio=0.2)), "model"),
    (dict(model=FE_READING.replace(partition=partition.Zweig(gain=0.0))), "model"),
    (dict(mesh=Mesh(nx=128, ny_bm=1, ny_rest=1, nz=1)), "mesh"),
    (dict(frequencies=FREQS[:-1]), "frequency grid"),
    (dict(frequencies=FREQS * (1 + 1e-15)), "frequency grid"),
])
def test_store_of_another_sweep_is_refused(tmp_path, change, what):
    store = tmp_path / "sweep.zarr"
    args = dict(model=FE_READING, frequencies=FREQS[:2], mesh=SMALL, store=store)
    sweeps.sweep(**args)
    before = sorted(p.relative_to(store) for p in store.rglob("*"))
    args.update(change)
    if "frequencies" not in change:
        args["frequencies"] = FREQS[:2]
    with pytest.raises(ValueError, match=rf"store '.*sweep\.zarr' holds a sweep with a "
                                         rf"different {what}: it is refused, not mixed in"):
        sweeps.sweep(**args)
    assert sorted(p.relative_to(store) for p in store.rglob("*")) == before   # untouched


@pytest.mark.parametrize("store, error, match", [
    (3, TypeError, r"store must be the path \(str or os.PathLike\) of a Zarr store, got int 3"),
    ("", TypeError, r"store must be the path .* got str ''"),
    ("file", ValueError, r"store '.*file' exists and is not a sweep's Zarr store"),
])
def test_bad_store(tmp_path, monkeypatch, store, error, match):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file").write_text("not a store")
    with pytest.raises(error, match=match):
        sweeps.sweep(FE_READING, FREQS[:1], SMALL, store=store)


@pytest.fixture
def ctrl_c():
    """Ctrl-C raises KeyboardInterrupt here, as in a terminal: a shell that starts jobs in the
    background (``cmd &``, ``nohup``) starts them with SIGINT ignored, and then Python installs
    no handler and ``_thread.interrupt_main`` does nothing."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_interrupt_then_resume_computes_only_the_rest(tmp_path, uninterrupted, ctrl_c):
    store = tmp_path / "sweep.zarr"
    # Ctrl-C (SIGINT in the main thread) when the second of eight one-frequency chunks ends,
    # once the first is in the store; the one worker thread waits for that, and then for the
    # main thread to have cancelled the rest, so that no third chunk starts meanwhile (on a
    # busy machine the main thread may take that long to see the interrupt): deterministic
    def interrupt(n):
        if n == 2:
            _wait_for(lambda: any((store / "done" / "c").glob("*")))
            _thread.interrupt_main()
            _wait_for(lambda: sum(f.cancelled() for f in ex.futures) >= len(FREQS) - 2)

    with ThreadPoolExecutor(1) as pool:
        ex = Watched(pool, on_done=interrupt)
        with pytest.raises(KeyboardInterrupt):
            sweeps.sweep(FE_READING, FREQS, SMALL, executor=ex, chunk_size=1, store=store)
    kept = _done_in(store)
    assert 1 <= kept <= 2                # the chunk being recorded may be lost
    assert len(ex.submitted) == len(FREQS)
    # Ctrl-C stopped the work: the chunks not started (all but the first two) cancelled
    assert sum(f.cancelled() for f in ex.futures) == len(FREQS) - 2
    with ThreadPoolExecutor(2) as pool:
        resume = Watched(pool)
        ds = sweeps.sweep(FE_READING, FREQS, SMALL, executor=resume, chunk_size=1, store=store)
    assert len(resume.submitted) == len(FREQS) - kept   # only what was missing
    _same(ds, uninterrupted)


def test_lost_process_pool_worker_leaves_a_resumable_store(tmp_path, uninterrupted):
    store = tmp_path / "sweep.zarr"
    with ProcessPoolExecutor(2) as pool:
        def kill_one(n):
            if n == 1:                                  # SIGKILL a worker mid-sweep
                os.kill(next(iter(pool._processes)), signal.SIGKILL)

        ex = Watched(pool, on_done=kill_one)
        with pytest.raises(sweeps.SweepError, match=r"sweep: \d+ of 8 frequencies failed "
                           r"\(BrokenProcessPool: .*\); the \d+ finished are in the store "
                           r"'.*sweep\.zarr': rerun the same sweep with it") as info:
            sweeps.sweep(FE_READING, FREQS, SMALL, executor=ex, chunk_size=1, store=store)
    kept = _done_in(store)
    assert info.value.done == kept and info.value.total == len(FREQS) and kept >= 1
    with ProcessPoolExecutor(2) as pool:
        resume = Watched(pool)
        ds = sweeps.sweep(FE_READING, FREQS, SMALL, executor=resume, chunk_size=1, store=store)
    assert len(resume.submitted) == len(FREQS) - kept
    _same(ds, uninterrupted)


def test_lost_dask_worker_is_replaced_and_the_sweep_completes(tmp_path, uninterrupted):
    import distributed

    store = tmp_path / "sweep.zarr"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0") as cluster, \
            distributed.Client(cluster) as client:
        pids = list(client.run(os.getpid).values())

        def kill_one(n):
            if n == 1:
                os.kill(pids[0], signal.SIGKILL)

        ex = Watched(client, on_done=kill_one)
        ds = sweeps.sweep(FE_READING, FREQS, SMALL, executor=ex, chunk_size=1, store=store)
        assert pids[0] not in client.run(os.getpid).values()   # it was killed (and replaced)
    _same(ds, uninterrupted)
    assert _done_in(store) == len(FREQS)


def test_progress_reports_every_chunk(capsys):
    sweeps.sweep(FE_READING, FREQS[:6], SMALL, chunk_size=2, progress=True)
    err = capsys.readouterr().err
    for n in (0, 2, 4, 6):
        assert f"{n}/6" in err, f"no '{n}/6' in the progress bar:\n{err}"


class Failing(Executor):
    """Every task fails (as on a worker that lost its memory)."""

    def submit(self, fn, *args, **kwargs):
        from concurrent.futures import Future

        fut = Future()
        fut.set_exception(MemoryError("worker out of memory"))
        return fut


def test_failed_chunks_are_reported_with_what_is_kept():
    with pytest.raises(sweeps.SweepError, match=r"sweep: 2 of 2 frequencies failed "
                       r"\(MemoryError: worker out of memory\); nothing is kept: pass "
                       r"store=PATH") as info:
        sweeps.sweep(FE_READING, FREQS[:2], SMALL, executor=Failing(), chunk_size=1)
    assert isinstance(info.value.__cause__, MemoryError) and info.value.store is None


def test_the_secant_jacobian_finds_the_root_of_differences_in_fewer_evaluations():
    """exceptional_point's Jacobian (differences once, then Broyden's updates): on a smooth
    two-dimensional system it reaches the root that forward differences at every step
    reach, with fewer evaluations of the function, steps back at the upper bound, and
    is unchanged when asked again at the same point."""
    from scipy.optimize import least_squares

    root = np.array([0.6, 0.17])

    def counted():
        calls = []

        def fun(p):
            calls.append(p.copy())
            d = p - root
            return np.array([d[0] + 2 * d[1] + d[0] * d[1], np.sin(d[0]) - d[1] + d[1] ** 2])

        return fun, calls

    fun, calls_fd = counted()
    fd = least_squares(fun, [0.5, 0.3], bounds=([0, 1e-3], [1, 2]), xtol=1e-12, ftol=1e-15,
                       gtol=1e-15)
    fun, calls_secant = counted()
    secant = least_squares(fun, [0.5, 0.3], jac=thresholds._Secant(fun, 2.0),
                           bounds=([0, 1e-3], [1, 2]), xtol=1e-12, ftol=1e-15, gtol=1e-15)
    assert np.allclose(fd.x, root, atol=1e-12) and np.allclose(secant.x, root, atol=1e-12)
    assert len(calls_secant) < len(calls_fd)
    fun, calls = counted()
    thresholds._Secant(fun, 2.0)(np.array([0.5, 2.0]))          # at the bound: a backward step
    assert calls[-1][1] < 2.0 and calls[-2][0] > 0.5
    again = thresholds._Secant(fun, 2.0)
    first = again(np.array([0.5, 0.3]))
    assert np.array_equal(again(np.array([0.5, 0.3])), first)    # the same point: unchanged
