"""The hot paths' BLAS threads: set inside, the caller's restored on return."""

import threading

import pytest
from threadpoolctl import threadpool_limits

from cochlea import BoxModel, Mesh, blas, blas_threads, fe, wfe
from cochlea.solvers import wfe_eigen

COARSE = Mesh(nx=64, ny_bm=2, ny_rest=2, nz=2)
pytestmark = pytest.mark.filterwarnings("ignore::cochlea.discretisation.segments.PlateWarning",
                                        "ignore::cochlea.solvers.wfe.AliasingWarning")


@blas.limit_threads
def _inside() -> int:
    return blas.current()


@pytest.fixture
def spy(monkeypatch):
    """The BLAS threads seen inside fe's block elimination and the WFE's eigensolver."""
    seen = []
    for module, name in ((fe, "_solve_blocks"), (wfe_eigen, "_eig")):
        original = getattr(module, name)

        def wrapped(*args, _original=original, **kwargs):
            seen.append(blas.current())
            return _original(*args, **kwargs)

        monkeypatch.setattr(module, name, wrapped)
    return seen


@pytest.mark.parametrize("caller", [1, 2])
def test_a_solve_runs_on_one_thread_and_restores_the_callers_limits(spy, caller, monkeypatch):
    monkeypatch.delenv(blas.ENV, raising=False)
    with threadpool_limits(limits=caller, user_api="blas"):
        fe.solve(BoxModel(), 1e3, COARSE, method="blocks")
        wfe.analyse(BoxModel(), 1e3, COARSE, method="dense")
        assert blas.current() == caller
    assert spy and set(spy) == {1}


def test_the_limits_are_restored_when_the_call_raises(monkeypatch):
    monkeypatch.delenv(blas.ENV, raising=False)
    with threadpool_limits(limits=2, user_api="blas"):
        with pytest.raises(TypeError, match="model"):
            fe.solve(None, 1e3)
        assert blas.current() == 2


def test_the_environment_variable_and_the_context_manager_choose(monkeypatch):
    with threadpool_limits(limits=2, user_api="blas"):
        monkeypatch.setenv(blas.ENV, "2")
        assert _inside() == 2
        monkeypatch.setenv(blas.ENV, "inherit")
        with threadpool_limits(limits=1, user_api="blas"):
            assert _inside() == 1
        assert _inside() == 2
        monkeypatch.delenv(blas.ENV)
        assert _inside() == blas.DEFAULT == 1
        monkeypatch.setenv(blas.ENV, "2")
        with blas_threads(1):                    # the context manager over the variable
            assert _inside() == 1
            with blas_threads(None):
                assert _inside() == 2
        assert blas.current() == 2


def test_nested_and_overlapping_calls_restore_once():
    """Two threads in limited calls at once: the limit stays until the last one returns,
    and the caller's comes back after."""
    started, release = threading.Barrier(3), threading.Event()
    seen, before = [], blas.current()

    @blas.limit_threads
    def hold():
        started.wait(timeout=30)
        release.wait(timeout=30)
        seen.append(_inside())                   # nested inside a limited call

    with threadpool_limits(limits=2, user_api="blas"):
        workers = [threading.Thread(target=hold) for _ in range(2)]
        for w in workers:
            w.start()
        try:
            started.wait(timeout=30)
            assert blas.current() == 1
        finally:
            release.set()
            for w in workers:
                w.join()
        assert seen == [1, 1]
        assert blas.current() == 2
    assert blas.current() == before


def test_a_call_from_another_thread_limits_and_restores():
    """A thread of the caller's (not the one that set the caller's limits) still gets its
    hot path on one thread, and the limits are the caller's again after it returns."""
    seen = []
    with threadpool_limits(limits=2, user_api="blas"):
        worker = threading.Thread(target=lambda: seen.append(_inside()))
        worker.start()
        worker.join()
        assert seen == [1] and blas.current() == 2


@pytest.mark.parametrize("value", ["0", "-1", "two", "1.5"])
def test_a_bad_environment_variable_is_named(monkeypatch, value):
    monkeypatch.setenv(blas.ENV, value)
    with pytest.raises(ValueError, match=blas.ENV):
        _inside()


@pytest.mark.parametrize("value, error", [(0, ValueError), (1.5, ValueError),
                                          ("x", ValueError), (True, TypeError)])
def test_a_bad_thread_count_is_named(value, error):
    with pytest.raises(error, match="n must be"):
        with blas_threads(value):
            pass


def test_the_decorated_functions_keep_their_signatures_and_docstrings():
    import inspect

    assert list(inspect.signature(fe.solve).parameters)[:3] == ["model", "frequency", "mesh"]
    assert fe.solve.__module__ == "cochlea.solvers.fe" and "stapes" in fe.solve.__doc__
