"""What the figures of every chapter share: their colours and units, levels in dB, the frame
of a schematic drawing, and the checks of the arguments they have in common.

Positions are drawn in mm (:data:`cochlea.paper.plotting.style.MM` metres each), wavenumbers
in 1/mm, velocities in dB re 1 (per unit stapes velocity) and phases in cycles. Colours: the
Okabe-Ito palette, :data:`cochlea.paper.plotting.style.PALETTE` (colour-blind safe). The
checks raise the errors the figures' functions document, naming their arguments.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ...base.validation import check_array, check_instance, check_real

__all__ = ["PALETTE", "MM"]


#: Okabe-Ito colours: black, orange, sky blue, bluish green, vermillion, blue, reddish
#: purple, yellow.
PALETTE = ["#000000", "#E69F00", "#56B4E9", "#009E73", "#D55E00", "#0072B2", "#CC79A7",
           "#F0E442"]
#: One millimetre in metres, the unit positions are drawn in (``x / MM``).
MM = 1e-3


def _db(v) -> np.ndarray:
    with np.errstate(divide="ignore"):  # an exact zero (e.g. p = 0 at the apex) -> -inf
        return 20 * np.log10(np.abs(v))


def _drawing(size, xlim, ylim):
    """A figure with one frameless, equal-aspect axes for a schematic drawing."""
    fig = Figure(figsize=size)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.axis("off")
    return fig, ax


# ---- The checks of the arguments that the figures share ---------------------------------
def _positions(name: str, x) -> np.ndarray:
    x = check_array(name, x, ndim=1)
    if len(x) == 0:
        raise ValueError(f"{name} must hold at least one value, got an empty array")
    return x


def _curve(name: str, v, n: int) -> np.ndarray:
    """A drawn curve: ``n`` numbers (NaN allowed: a gap in the line)."""
    return check_array(name, v, (n,), dtype=complex, finite=False)


def _labels(name: str, labels, n: int | None = None) -> list[str]:
    if isinstance(labels, str) or not isinstance(labels, list | tuple) \
            or not all(isinstance(s, str) for s in labels):
        raise TypeError(f"{name} must be a list or tuple of strings, got {labels!r}")
    if n is not None and len(labels) != n:
        raise ValueError(f"{name} must hold {n} labels, got {len(labels)}: {labels!r}")
    return list(labels)


def _floor(floor_db) -> float:
    return check_real("floor_db", floor_db)


def _instances(name: str, items, cls, what: str) -> None:
    """``TypeError`` unless ``items`` is a non-empty list or tuple of ``cls``."""
    if not isinstance(items, list | tuple) or not items:
        raise TypeError(f"{name} must be a non-empty list of {cls.__name__}, got "
                        f"{items!r}"[:300])
    for i, item in enumerate(items):
        check_instance(f"{name}[{i}]", item, cls, what)
