"""Shared fixtures: the paper's case at 1 kHz, computed once per test session.

Also puts ``tools/`` on ``sys.path``: the notebook tests use the book's build script,
``tools/build_book.py``.
"""

import sys
import warnings
from pathlib import Path

import pytest
from models import PAPER, PAPER_MESH, SMALL

from cochlea import fe, segments, wfe

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))


@pytest.fixture(scope="session")
def paper_result():
    """``fe.solve(PAPER, 1 kHz, Mesh())``."""
    return fe.solve(PAPER, 1000.0, PAPER_MESH)


@pytest.fixture(scope="session")
def paper_waves(paper_result):
    """The WFE waves of the same segments."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", wfe.AliasingWarning)  # the paper's mesh resolves k
        return wfe.analyse(paper_result.segments)


@pytest.fixture(scope="session")
def small_segments():
    """Segments of ``PAPER`` at 1 kHz on the ``SMALL`` grid (for input checks)."""
    return segments.segment_stiffness(PAPER, 1000.0, SMALL)


@pytest.fixture(scope="session")
def small_result(small_segments):
    return fe.solve(small_segments)


@pytest.fixture(scope="session")
def small_waves(small_segments):
    return wfe.analyse(small_segments)
