"""The two predictions of the paper's outlook (Sec. V), as numbers the verdicts rest on.

The paper closes with two sentences about models it does not build:

* *"Although the properties of the slow wave will be modified by the active components of
  Z_BM in this case, the other wave would still largely be determined by the evanescent
  higher order fluid mode"* — an active but locally reacting BM, with Eq. (8)'s fluid
  coupling, so that Eq. (9) still holds. :func:`active_change` solves Eq. (9) with an
  active impedance (:class:`cochlea.model.partition.Zweig`) beside the passive one, and measures
  how much each wave changes where the two waves can be told apart: where the passive
  wave 2 is the rigid-BM fluid mode ``k = -i / sqrt(b)`` (Sec. II identifies it so "near the
  base", and the two waves as "a coupled slow wave" and "an evanescent fluid wave" basal of
  their near-crossing).
* *"It is only when additional forms of longitudinal coupling are included in the model,
  that multiple propagating modes might be expected"* — :func:`propagating_counts` counts
  the waves that propagate together at each place
  (:func:`cochlea.extensions.coupled_plate.section.propagating`: less than a neper lost per
  wavelength) in the cross-section with the BM joined along x
  (:mod:`cochlea.extensions.coupled_plate`; ratio ``e = 0`` is the paper's locally reacting BM).

Examples
--------
>>> from cochlea import BoxModel, predictions
>>> c = predictions.active_change(BoxModel(), 1000.0, 0.1)
>>> bool(c.largest_change(0) > c.largest_change(1))      # the slow wave changes more
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.validation import (
    _check_shapes,
    _freeze,
    _seal,
    check_frequency,
    check_instance,
    check_positions,
    check_real,
)
from ..extensions import coupled_plate
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from ..model.partition import Passive, Zweig
from ..solvers import dispersion

__all__ = ["IDENTIFIED", "ActiveChange", "active_change", "Propagation", "propagating_counts"]

#: The two waves of Eq. (9) count as identified (a slow wave and the evanescent fluid mode)
#: where the passive wave 2 is within 10% of the rigid-BM fluid mode ``-i / sqrt(b)``: the
#: "good agreement" criterion of :data:`cochlea.paper.sentences.CRITERIA` (a test checks they
#: agree).
IDENTIFIED = 0.10


@dataclass(frozen=True)
class ActiveChange:
    """Eq. (9)'s two forward waves with a passive and with an active BM (read-only arrays).

    Attributes
    ----------
    x : ndarray, shape (n,)
        Positions, m.
    passive, active : ndarray, shape (n, 2)
        The forward roots of Eq. (9), followed along x (wave 1, the slow wave; wave 2),
        rad/m, with the passive BM and with the active one.
    fluid_mode : complex
        The rigid-BM fluid mode of Eq. (8), ``-i / sqrt(b)``, rad/m.
    gain : float
        The active BM's gain (:class:`~cochlea.model.partition.Zweig`).
    tolerance : float
        How close (relative) the passive wave 2 must be to ``fluid_mode`` for the two waves
        to count as identified.
    """

    x: np.ndarray
    passive: np.ndarray
    active: np.ndarray
    fluid_mode: complex
    gain: float
    tolerance: float

    def __post_init__(self) -> None:
        _freeze(self, ("x", "passive", "active"))
        n = len(self.x)
        _check_shapes(self, (("passive", (n, 2)), ("active", (n, 2))), " (n = len(x))")

    @property
    def change(self) -> np.ndarray:
        """``|k_active / k_passive - 1|`` of each wave, shape ``(n, 2)``."""
        return np.abs(self.active / self.passive - 1)

    @property
    def identified(self) -> np.ndarray:
        """Where the passive wave 2 is within ``tolerance`` of the rigid-BM fluid mode."""
        return np.abs(self.passive[:, 1] / self.fluid_mode - 1) <= self.tolerance

    @property
    def extent(self) -> float:
        """The most apical position of :attr:`identified` counting from the base, m."""
        ok = self.identified
        run = np.argmin(ok) if not ok.all() else len(ok)
        return float(self.x[run - 1]) if run else math.nan

    def largest_change(self, wave: int) -> float:
        """The largest :attr:`change` of wave ``0`` (slow) or ``1`` where identified."""
        if wave not in (0, 1):
            raise ValueError(f"wave must be 0 (the slow wave) or 1 (wave 2), got {wave!r}")
        ok = self.identified
        return float(self.change[ok, wave].max()) if ok.any() else math.nan


def active_change(model: BoxModel, frequency: float, gain: float, x=None, *,
                  tolerance: float = IDENTIFIED) -> ActiveChange:
    """Eq. (9)'s waves with Zweig's active BM of ``gain`` beside the passive BM of ``model``.

    Parameters
    ----------
    model : BoxModel
        A passive model (its ``partition`` ``None`` or :class:`~cochlea.model.partition.Passive`).
    frequency : float
        Hz.
    gain : float
        :class:`~cochlea.model.partition.Zweig`'s gain, ``>= 0``. Gains above the BM's passive
        range warn (:class:`~cochlea.model.partition.UnstableWarning`); the caller decides
        whether the gain is stable (:func:`cochlea.extensions.statespace.stable_gain`).
    x : array_like, optional
        Positions, m (default 801 points from the base to the apex).
    tolerance : float, optional
        Relative distance ``> 0`` of the passive wave 2 from ``-i / sqrt(b)`` within which
        the two waves count as identified (:attr:`ActiveChange.identified`; default
        :data:`IDENTIFIED`).

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> c = active_change(BoxModel(), 1000.0, 0.0, [0.0, 5e-3])
    >>> bool(c.change.max() < 1e-12)                           # gain 0: the passive BM
    True
    >>> active_change(BoxModel(), 1000.0, -1.0)
    Traceback (most recent call last):
    ...
    ValueError: gain must be >= 0.0, got -1.0
    """
    check_instance("model", model, BoxModel)
    if model.partition is not None and not isinstance(model.partition, Passive):
        raise ValueError(f"model must be passive (partition None or Passive), got "
                         f"{model.partition!r}")
    frequency = check_frequency(frequency)
    gain = check_real("gain", gain, 0.0)
    tolerance = check_real("tolerance", tolerance, 0.0, open_low=True)
    x = (np.linspace(0.0, model.length, 801) if x is None
         else check_positions(x, model.length))
    passive = dispersion.wavenumbers_3d(model, frequency, x)
    active = dispersion.wavenumbers_3d(model.replace(partition=Zweig(gain)), frequency, x)
    return ActiveChange(_seal(x), _seal(passive), _seal(active), -1j / math.sqrt(model.b),
                        gain, tolerance)


@dataclass(frozen=True)
class Propagation:
    """How many waves propagate together at each place (read-only arrays).

    Attributes
    ----------
    frequencies : ndarray, shape (n_f,)
        Hz.
    ratios : ndarray, shape (n_e,)
        The BM's longitudinal over radial bending stiffness ``e`` (0: locally reacting).
    x : ndarray, shape (n_x,)
        Positions, m.
    places : ndarray, shape (n_f,)
        The characteristic place of each frequency (Eq. 11's map), m.
    counts : ndarray of int, shape (n_f, n_e, n_x)
        The number of propagating waves
        (:func:`cochlea.extensions.coupled_plate.section.propagating`).
    """

    frequencies: np.ndarray
    ratios: np.ndarray
    x: np.ndarray
    places: np.ndarray
    counts: np.ndarray

    def __post_init__(self) -> None:
        _freeze(self, ("frequencies", "ratios", "x", "places", "counts"))
        nf, ne, nx = len(self.frequencies), len(self.ratios), len(self.x)
        _check_shapes(self, (("places", (nf,)), ("counts", (nf, ne, nx))))

    def most(self, where: str = "anywhere") -> int:
        """The most waves propagating together at one place, over every frequency and ratio.

        ``where``: ``"anywhere"`` along the cochlea, or ``"basal"`` of each frequency's
        characteristic place (where the slow wave carries the response).
        """
        if where not in ("anywhere", "basal"):
            raise ValueError(f"where must be 'anywhere' or 'basal', got {where!r}")
        mask = (np.ones((len(self.frequencies), 1, len(self.x)), bool) if where == "anywhere"
                else (self.x[None, None, :] <= self.places[:, None, None]))
        return int(np.where(mask, self.counts, 0).max())

    def first(self, n: int) -> np.ndarray:
        """The most basal place where at least ``n`` waves propagate together, m (NaN: none),
        shape ``(n_f, n_e)``."""
        ok = self.counts >= n
        first = np.where(ok.any(axis=2), self.x[np.argmax(ok, axis=2)], np.nan)
        return first


def propagating_counts(model: BoxModel, frequencies, ratios, x=None, *,
                       mesh: Mesh | None = None) -> Propagation:
    """Count the propagating waves of the cross-section with the BM joined along x.

    Parameters
    ----------
    model : BoxModel
    frequencies : array_like
        Hz, each > 0.
    ratios : array_like
        ``e = D_x / D_y``, each finite and ``>= 0``
        (:func:`cochlea.extensions.coupled_plate.section.wavenumbers`).
    x : array_like, optional
        Positions, m (default every 2 mm from 1 mm).
    mesh : Mesh, optional
        The cross-section's grid (default the paper's).

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> p = propagating_counts(BoxModel(bm_mass=0.2, stiffness_mass=0.644), [1e3], [0.0],
    ...                        [5e-3, 30e-3])
    >>> p.counts.tolist()                       # locally reacting: the slow wave, basally
    [[[1, 0]]]
    """
    check_instance("model", model, BoxModel)
    freqs = np.array([check_frequency(f) for f in np.atleast_1d(frequencies)])
    ratios = np.array([check_real("ratios", e, 0.0) for e in np.atleast_1d(ratios)])
    x = (np.arange(1e-3, model.length, 2e-3) if x is None
         else check_positions(x, model.length))
    counts = np.array([[[int(coupled_plate.propagating(
        coupled_plate.wavenumbers(model, f, float(xi), e, mesh=mesh)).sum()) for xi in x]
        for e in ratios] for f in freqs])
    places = np.array([model.characteristic_place(f) for f in freqs])
    return Propagation(_seal(freqs), _seal(ratios), _seal(x), _seal(places), _seal(counts))
