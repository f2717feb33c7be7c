"""cochlea.studies.parallel_scaling: the cost model's arithmetic, and its input checks;
plotting.sweep_scaling.

(A measurement itself runs in the docstring example, and in the performance chapter.)
"""

import math

import numpy as np
import pytest
from models import PAPER, SMALL

from cochlea import parallel_scaling, plotting


def _scaling(**changes):
    args = dict(kind="process", n_frequencies=10, chunk_size=3, workers=(1, 2),
                wall=(4.0, 2.5), startup=(0.1, 0.2), task_cost=(1e-3, 2e-3),
                peak_rss=(100.0, 110.0), unique=(40.0, 45.0), cores=(1.0, 1.9), t_solve=0.1,
                t_serial=0.01,
                load=0.5, cpus=2)
    args.update(changes)
    return parallel_scaling.Scaling(**args)


def test_cost_model_terms():
    s = _scaling()
    assert s.n_tasks == 4                                  # ceil(10 / 3)
    p = s.parts(1)                                         # two workers: two rounds of 3
    assert p == {"start-up": 0.2, "per-task cost": 4 * 2e-3, "solves": 2 * 3 * 0.1,
                 "serial": 0.01}
    assert s.predict(0) == pytest.approx(0.1 + 4e-3 + 4 * 3 * 0.1 + 0.01, rel=1e-15)
    assert s.speedup == (1.0, 1.6)
    # on the cores the workers had (1.9 for two): the solves stretched by 2 / 1.9
    assert s.parts(1, had=True)["solves"] == pytest.approx(2 * 3 * 0.1 * 2 / 1.9, rel=1e-15)
    assert s.predict(0, had=True) == s.predict(0)          # one worker, one whole core
    assert math.isclose(s.predict(-1), s.predict(1))


def test_the_figure_draws_the_model_and_the_measurement():
    s = _scaling()
    parts = {k: [s.parts(i)[k] for i in range(2)] for k in s.parts(0)}
    fig = plotting.sweep_scaling(s.workers, s.wall, parts)
    ax, sp = fig.axes
    heights = np.array([b.get_height() for b in ax.patches]).reshape(4, 2).sum(axis=0)
    np.testing.assert_allclose(heights, [s.predict(0), s.predict(1)], rtol=1e-12)
    np.testing.assert_allclose(sp.lines[0].get_ydata(), s.speedup, rtol=1e-15)


@pytest.mark.parametrize("call, error, match", [
    (lambda: parallel_scaling.measure(PAPER, [1e3], SMALL, kind="threads"), ValueError,
     r"kind must be one of \('process', 'dask'\), got 'threads'"),
    (lambda: parallel_scaling.measure(PAPER, [1e3], SMALL, workers=[1, 0]), ValueError,
     r"workers\[1\] must be an integer >= 1, got 0"),
    (lambda: parallel_scaling.measure(PAPER, [1e3], SMALL, workers=2), TypeError,
     r"workers must be an iterable of worker counts, got int 2"),
    (lambda: parallel_scaling.measure(PAPER, [1e3], SMALL, workers=[]), ValueError,
     r"workers must hold at least one worker count"),
    (lambda: parallel_scaling.measure(PAPER, [1e3], SMALL, n_empty=0), ValueError,
     r"n_empty must be an integer >= 1, got 0"),
    (lambda: parallel_scaling.measure(PAPER, [], SMALL), ValueError,
     r"frequencies must hold at least one frequency"),
    (lambda: parallel_scaling.measure("model", [1e3], SMALL), TypeError,
     r"model must be a BoxModel"),
    (lambda: parallel_scaling.serial_overhead(PAPER, [-1.0], SMALL), ValueError,
     r"frequencies\[0\] must be finite and > 0 Hz"),
    (lambda: _scaling().parts(2), ValueError, r"i must be an integer in \[-2, 1\], got 2"),
    (lambda: _scaling().parts(0, had=1), TypeError, r"had must be True or False, got 1"),
    (lambda: plotting.sweep_scaling([1, 2], [1.0, 1.0], {"a": [1, 1]}, had=[1.0, 0.0]),
     ValueError, r"had must be > 0 s"),
    (lambda: plotting.sweep_scaling([2, 1], [1.0, 1.0], {"a": [1, 1]}), ValueError,
     r"workers must be increasing integers >= 1, got \[2\.0, 1\.0\]"),
    (lambda: plotting.sweep_scaling([1, 2], [1.0, 0.0], {"a": [1, 1]}), ValueError,
     r"wall must be > 0 s"),
    (lambda: plotting.sweep_scaling([1, 2], [1.0, 1.0], {}), TypeError,
     r"parts must be a non-empty dict"),
    (lambda: plotting.sweep_scaling([1, 2], [1.0, 1.0], {"a": [1, -1]}), ValueError,
     r"parts\['a'\] must be >= 0 s"),
    (lambda: plotting.sweep_scaling([1, 2], [1.0, 1.0], {3: [1, 1]}), TypeError,
     r"parts' names must be strings, got 3"),
])
def test_bad_input_names_the_argument(call, error, match):
    with pytest.raises(error, match=match):
        call()
