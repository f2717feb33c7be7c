"""One calling convention for every public function: ``f(model, frequency, where, *, options)``.

``where`` is the mesh or the positions (m); what a function acts on (a model, segments, a
result, a study, data to plot) comes first and positionally; everything with a default,
but the frequency and the where, is keyword-only. One name means one thing across the
package.
"""

from __future__ import annotations

import importlib
import inspect

import pytest

import cochlea

LAYERS = ("base", "model", "discretisation", "solvers", "extensions", "studies", "paper")
ORDER = ("model", "frequency", "frequencies", "where")
#: Positional with a default: the frequency and the where only.
MAY_DEFAULT = {"frequency", "frequencies", "mesh", "x"}
#: Names that several modules define on purpose: the same operation on another model
#: (the paper's box, both chambers, the coupled plate), each documented in its module.
PARALLEL = {"solve", "analyse", "decompose", "power_balance", "wavenumbers", "make"}
#: Results a function acts on, which may stay positional though optional.
SUBJECTS = {"waves", "norm"}


def defined_in(f, module) -> bool:
    """``f`` is ``module``'s own, or, for a package (``chambers``, ``coupled_plate``,
    ``plotting``), one of its modules' that it re-exports under its name."""
    own = f.__module__ == module.__name__
    return own or (hasattr(module, "__path__") and f.__module__.startswith(module.__name__ + "."))


def public_functions():
    for layer in LAYERS:
        package = importlib.import_module(f"cochlea.{layer}")
        for name in package.__all__:
            module = importlib.import_module(f"cochlea.{layer}.{name}")
            for fname in getattr(module, "__all__", ()):
                f = getattr(module, fname)
                if inspect.isfunction(f) and defined_in(f, module):
                    yield f"{module.__name__}.{fname}", f


FUNCTIONS = dict(public_functions())


def role(p: inspect.Parameter, names: list[str]) -> str | None:
    if p.name in ("model", "frequency", "frequencies"):
        return p.name
    if p.name == "x" or (p.name == "mesh" and "x" not in names):
        return "where"
    return None


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_the_calling_convention(name):
    params = list(inspect.signature(FUNCTIONS[name]).parameters.values())
    names = [p.name for p in params]
    problems = []
    roles = [role(p, names) for p in params if p.kind != p.KEYWORD_ONLY]
    present = [r for r in roles if r]
    if present != sorted(present, key=ORDER.index):
        problems.append(f"order {present}, not model, frequency, where")
    if "model" in names and names[0] != "model":
        problems.append("model is not first")
    for p in params:
        positional = p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)
        if positional and p.default is not p.empty and p.name not in MAY_DEFAULT | SUBJECTS:
            problems.append(f"option {p.name} is not keyword-only")
        if positional and p.name == "mesh" and "x" in names:
            problems.append("mesh is an option where x is the where: keyword-only")
    assert not problems, f"{name}{inspect.signature(FUNCTIONS[name])}: " + "; ".join(problems)


def test_one_name_one_thing():
    homes: dict[str, list[str]] = {}
    for qualified in FUNCTIONS:
        if qualified.startswith("cochlea.paper.plotting."):
            continue                # a plot is named for what it draws
        homes.setdefault(qualified.rpartition(".")[2], []).append(qualified)
    twice = {n: h for n, h in homes.items() if len(h) > 1 and n not in PARALLEL}
    assert not twice, twice


def test_internal_helpers_are_not_public():
    for qualified in FUNCTIONS:
        short = qualified.rpartition(".")[2]
        assert not short.startswith("check_") and short != "resolve", qualified
    assert "validation" not in cochlea.__all__
