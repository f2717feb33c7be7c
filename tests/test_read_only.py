"""What the package hands out cannot be changed under it, and a frequency no place is
characteristic for is said."""

from __future__ import annotations

import dataclasses
import inspect
import warnings

import numpy as np
import pytest

from cochlea import BoxModel, Mesh, Study, fe, sweeps, wfe
from cochlea.model.parameters import AboveBaseWarning

COARSE = Mesh(nx=128, ny_bm=2, ny_rest=2, nz=2)
X = np.linspace(1e-3, 30e-3, 5)

#: Every public accessor of Study, called cheaply (a new one must be added here).
ACCESSORS = {
    "case": lambda s: s.case("fe"),
    "recording": None,                       # a context manager, not a result
    "model": lambda s: s.model("fe"),
    "holds": lambda s: s.holds("fe"),
    "fe_added_mass": lambda s: s.fe_added_mass(),
    "segments": lambda s: s.segments("fe"),
    "fe": lambda s: s.fe("fe"),
    "waves": lambda s: s.waves("fe"),
    "decomposition": lambda s: s.decomposition("fe"),
    "decomposition_wkb": lambda s: s.decomposition_wkb("fe"),
    "wkb": lambda s: s.wkb("fe"),
    "damping_threshold": lambda s: s.damping_threshold("fe", method="analytic"),
    "exceptional_point": lambda s: s.exceptional_point("fe"),
    "analytic_roots": lambda s: s.analytic_roots("analytic", X),
    "one_d_root": lambda s: s.one_d_root(X),
    "stable_gain": lambda s: s.stable_gain(),
    "active_change": lambda s: s.active_change(),
    "propagation": lambda s: s.propagation("fe", frequencies=(1e3,)),
    "place": lambda s: s.place(),
}


def writable_arrays(value, path="result", seen=None):
    """Paths of the writable numpy arrays reachable from ``value``."""
    seen = set() if seen is None else seen
    if id(value) in seen:
        return []
    seen.add(id(value))
    if isinstance(value, np.ndarray):
        return [path] if value.flags.writeable else []
    if isinstance(value, tuple | list):
        return [p for i, v in enumerate(value) for p in writable_arrays(v, f"{path}[{i}]", seen)]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return [p for f in dataclasses.fields(value)
                for p in writable_arrays(getattr(value, f.name), f"{path}.{f.name}", seen)]
    return []


@pytest.fixture(scope="module")
def study():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # the coarse mesh's plate and aliasing
        s = Study(mesh=COARSE)
        yield s


def test_every_accessor_is_listed():
    public = {n for n, v in inspect.getmembers(Study) if not n.startswith("_") and callable(v)}
    assert public == set(ACCESSORS)


@pytest.mark.parametrize("name", sorted(n for n, f in ACCESSORS.items() if f is not None))
def test_every_accessor_hands_out_read_only_data(study, name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        first = ACCESSORS[name](study)
        again = ACCESSORS[name](study)
    assert writable_arrays(first) == [], f"Study.{name}"
    assert writable_arrays(again) == []


def test_a_cached_array_cannot_be_changed(study):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        v = study.wkb("fe")
    with pytest.raises(ValueError, match="read-only"):
        v[0] = 0


@pytest.mark.parametrize("call", [
    lambda m: fe.solve(m, 30e3, COARSE),
    lambda m: wfe.analyse(m, 30e3, COARSE),
    lambda m: fe.solve(fe.solve(m, 30e3, COARSE).segments),
    lambda m: sweeps.sweep(m, [1e3, 30e3], COARSE),
], ids=["fe.solve", "wfe.analyse", "fe.solve(segments)", "sweeps.sweep"])
def test_above_the_base_a_named_warning(call):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        call(BoxModel(bm_mass=0.2))
    named = [w for w in caught if w.category is AboveBaseWarning]
    assert named and "above the natural frequency of the BM's base, 20000 Hz" in str(
        named[0].message)
    assert named[0].filename == __file__          # points at the caller's line


def test_within_the_map_no_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error", AboveBaseWarning)
        fe.solve(BoxModel(bm_mass=0.2), 20e3, Mesh(nx=512, ny_bm=2, ny_rest=2, nz=2))
