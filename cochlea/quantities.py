"""The quantities the verdicts rest on, computed for any case of a :class:`~cochlea.study.Study`.

Each function takes a study and a case (``"fe_reading"``, a
:class:`~cochlea.readings.Reading`, ...) and returns one number in the unit its docstring
names (millimetres and dB, as the paper states them). :mod:`cochlea.claims` compares them
with the paper; :func:`readings_matrix` tabulates them for every reading.

Two conventions are fixed here once:

* **The stapes' near field.** The stapes launches every forward wave; all but the slow wave
  decay within ``1/|Im k_2|`` (about 0.3 mm at the base on the paper's grid).
  :data:`NEAR_FIELD` = 1 mm, beyond which they are below ``exp(-3)`` of their launch level
  (:func:`near_field_decay` computes it), is where comparisons "from the base" start.
* **Agreement of two responses** is judged on ``20 log10 |v_a / v_b|``; the place where two
  responses "depart" is where that first exceeds a tolerance beyond the near field, by
  linear interpolation between segments (:func:`departure`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import fe
from .dispersion import added_mass_exact
from .mesh import Mesh
from .parameters import BoxModel
from .readings import READINGS, Reading

__all__ = ["NEAR_FIELD", "MM", "near_field_decay", "departure", "peak_place", "peak_level",
           "wkb_departure", "wave2_takeover", "takeover_below_peak", "damping_threshold",
           "added_mass_grid", "added_mass_eq8", "added_mass_exact_3d", "largest_re_k",
           "elements_per_wavelength", "backward_level", "ReadingsMatrix", "readings_matrix"]

MM = 1e-3
#: Where comparisons "from the base" start, m (see the module docstring).
NEAR_FIELD = 1e-3


def near_field_decay(study, case="fe_reading") -> float:
    """Level of the least attenuated non-slow wave at :data:`NEAR_FIELD`, dB re its launch.

    ``20 log10 exp(-|Im k_2| x)`` at ``x = NEAR_FIELD`` with wave 2's basal ``Im k``.
    """
    k2 = study.waves(case).k[0, 1]
    return float(20 * np.log10(np.exp(-abs(k2.imag) * NEAR_FIELD)))


def departure(x, v_a, v_b, tol_db: float, start: float = NEAR_FIELD) -> float:
    """First place beyond ``start`` where ``|20 log10 |v_a / v_b||`` exceeds ``tol_db``, m.

    Linear interpolation between the samples that straddle the tolerance. ``nan`` if the
    two already differ by more than ``tol_db`` at the first sample beyond ``start`` (they
    never agree there); ``x[-1]`` if they never depart.

    Raises
    ------
    ValueError
        For ``tol_db <= 0``, mismatched shapes, or no sample beyond ``start``.
    """
    x = np.asarray(x, dtype=float)
    v_a, v_b = np.asarray(v_a), np.asarray(v_b)
    if not (np.isfinite(tol_db) and tol_db > 0):
        raise ValueError(f"tol_db must be finite and > 0 dB, got {tol_db!r}")
    if not (x.shape == v_a.shape == v_b.shape) or x.ndim != 1:
        raise ValueError(f"x, v_a and v_b must be 1D of one shape, got {x.shape}, "
                         f"{v_a.shape}, {v_b.shape}")
    idx = np.nonzero(x > start)[0]
    if len(idx) == 0:
        raise ValueError(f"no sample of x lies beyond start={start!r} m")
    diff = np.abs(20 * np.log10(np.abs(v_a[idx]) / np.abs(v_b[idx])))
    bad = np.nonzero(diff > tol_db)[0]
    if len(bad) == 0:
        return float(x[-1])
    j = bad[0]
    if j == 0:
        return float("nan")
    x0, x1, d0, d1 = x[idx[j - 1]], x[idx[j]], diff[j - 1], diff[j]
    return float(x0 + (tol_db - d0) / (d1 - d0) * (x1 - x0))


def peak_place(study, case="fe_reading", mesh: Mesh | None = None) -> float:
    """Place of the FE response peak, mm (parabolic in dB, :func:`cochlea.fe.peak`)."""
    r = study.fe(case, mesh=mesh)
    return fe.peak(r.x, r.v_bm)[0] / MM


def peak_level(study, case="fe_reading", mesh: Mesh | None = None) -> float:
    """Level of the FE response peak, dB re the stapes velocity."""
    r = study.fe(case, mesh=mesh)
    return fe.peak(r.x, r.v_bm)[1]


def wkb_departure(study, case="fe_reading", tol_db: float = 6.0,
                  normalised: bool = False) -> float:
    """Where the WKB slow wave (Fig. 3) departs from the FE response by ``tol_db``, mm.

    ``normalised``: the WKB response is first scaled (complex factor) to equal the FE
    response at :data:`NEAR_FIELD`, which removes the launch amplitude from the comparison
    and leaves the slope. ``nan`` if they differ by more than ``tol_db`` from the start.
    """
    r = study.fe(case)
    v = study.wkb(case)
    if normalised:
        n = int(np.searchsorted(r.x, NEAR_FIELD))
        v = v * (r.v_bm[n] / v[n])
    return departure(r.x, r.v_bm, v, tol_db) / MM


def wave2_takeover(study, case="fe_reading") -> float:
    """First place beyond the near field where wave 2's contribution exceeds wave 1's, mm.

    ``nan`` if it never does.
    """
    d = study.decomposition(case)
    over = np.nonzero((d.x > NEAR_FIELD) & (np.abs(d.forward[:, 1]) > np.abs(d.forward[:, 0])))[0]
    return float(d.x[over[0]] / MM) if len(over) else float("nan")


def takeover_below_peak(study, case="fe_reading") -> float:
    """How far the FE response is below its peak where wave 2 takes over, dB."""
    r = study.fe(case)
    x = wave2_takeover(study, case) * MM
    level = 20 * np.log10(np.abs(r.v_bm))
    return float(fe.peak(r.x, r.v_bm)[1] - np.interp(x, r.x, level))


def damping_threshold(study, case="fe_reading", mesh: Mesh | None = None) -> float:
    """The damping ratio above which wave 1's apical Im k is less negative than wave 2's.

    Where the slow wave and wave 2 merge (:meth:`cochlea.study.Study.exceptional_point`):
    the tracked waves swap partners there. It equals the bisection on the tracked waves'
    apical gap (:meth:`cochlea.study.Study.damping_threshold`) within that bisection's
    bracket (a test, and the WFE chapter, check it).
    """
    return study.exceptional_point(case, mesh).damping_ratio


def added_mass_grid(study, chambers: int = 2, mesh: Mesh | None = None) -> float:
    """The FE grid's long-wave added mass, kg/m² (:func:`cochlea.segments.added_mass`)."""
    return study.fe_added_mass(mesh, chambers)


def added_mass_eq8(chambers: int = 2) -> float:
    """The ``k -> 0`` limit of Eq. (8), ``c rho (a - b) / h``, kg/m² (c chambers)."""
    return BoxModel(chambers=chambers).added_mass


def added_mass_exact_3d(chambers: int = 2) -> float:
    """The exact 3D potential-flow added mass of the chamber, kg/m² (duct-mode series)."""
    return added_mass_exact(BoxModel(chambers=chambers))


def largest_re_k(study, case="fe_reading", mesh: Mesh | None = None) -> float:
    """The tracked slow wave's largest ``Re k`` along the cochlea, 1/mm."""
    return float(study.waves(case, mesh=mesh).k[:, 0].real.max() * MM)


def elements_per_wavelength(study, case="fe_reading") -> float:
    """Segments per slow-wave wavelength where the slow wave is shortest."""
    w = study.waves(case)
    return float(2 * np.pi / w.k[:, 0].real.max() / w.delta)


def backward_level(study, case="fe_reading") -> float:
    """Median level of the forward slow wave above the backward one, 5 mm to the peak, dB.

    The plain WFE eigenvectors (Eq. 37). From 5 mm: past the base, where the WKB parameter
    exceeds 1 and the split is not meaningful.
    """
    d = study.decomposition(case)
    return d.backward_level((5 * MM, peak_place(study, case) * MM))


# ---- the readings matrix --------------------------------------------------------------
@dataclass(frozen=True)
class ReadingsMatrix:
    """The quantities of the verdicts (rows) under every reading (columns).

    Attributes
    ----------
    rows : tuple of (label, unit, paper, sentence)
        What each row is, its unit, the paper's value as the paper states it, and the key
        of the paper's sentence in :data:`cochlea.claims.SENTENCES` (``None`` if the paper
        states no value).
    readings : tuple of Reading
    values : ndarray (n_rows, n_readings)
        ``nan`` where a quantity does not exist under a reading (e.g. the WKB never within
        the tolerance of the FE).
    """

    rows: tuple
    readings: tuple
    values: np.ndarray

    def _row(self, label: str) -> int:
        labels = [r[0] for r in self.rows]
        if label not in labels:
            raise ValueError(f"label must be one of {labels}, got {label!r}")
        return labels.index(label)

    def value(self, label: str, reading: Reading) -> float:
        """The entry of row ``label`` under ``reading``."""
        return float(self.values[self._row(label), list(self.readings).index(reading)])

    def closest(self, label: str, accept: tuple[float, float]) -> tuple[Reading, float, float]:
        """The reading whose row-``label`` value lies nearest the interval ``accept``.

        Returns ``(reading, value, distance)``, the distance 0 inside the interval.
        """
        vals = self.values[self._row(label)]
        lo, hi = accept
        dist = np.where(np.isnan(vals), np.inf, np.maximum(0.0, np.maximum(lo - vals,
                                                                           vals - hi)))
        j = int(np.argmin(dist))
        return self.readings[j], float(vals[j]), float(dist[j])

    def to_markdown(self, intervals: dict | None = None) -> str:
        """A Markdown table: one row per quantity, one column per reading, then the paper's.

        ``intervals``: sentence key -> accepted interval; entries inside their row's
        interval are set in bold, and a last column names the readings inside it, or the
        closest reading and how far outside it lies.
        """
        head = ["quantity"] + [r.short for r in self.readings] + ["paper"]
        if intervals:
            head.append("closest")
        out = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
        for (label, unit, paper, sentence), vals in zip(self.rows, self.values, strict=True):
            acc = intervals.get(sentence) if intervals and sentence else None
            cells = [f"{label} ({unit})" if unit else label]
            for v in vals:
                text = "never within" if np.isnan(v) else f"{v:.3g}"
                inside = acc is not None and not np.isnan(v) and acc[0] <= v <= acc[1]
                cells.append(f"**{text}**" if inside else text)
            cells.append(paper)
            if intervals:
                if acc is None:
                    cells.append("")
                else:
                    inside = [r.short for r, v in zip(self.readings, vals, strict=True)
                              if acc[0] <= v <= acc[1]]
                    r, _, d = self.closest(label, acc)
                    cells.append("inside: " + "; ".join(inside) if inside
                                 else f"{r.short}, {d:.2g} {unit} outside".replace("  ", " "))
            out.append("| " + " | ".join(cells) + " |")
        return "\n".join(out)


def _rows():
    """(label, unit, the paper's words, the paper's sentence key or None, compute)."""
    return [
        ("peak place", "mm", "about 22 mm", "peak_22", peak_place),
        ("peak level", "dB", "—", None, peak_level),
        ("WKB departs from FE by 3 dB", "mm", "about 22 mm", "wkb_22",
         lambda s, r: wkb_departure(s, r, 3.0)),
        ("WKB departs from FE by 6 dB", "mm", "about 22 mm", "wkb_22",
         lambda s, r: wkb_departure(s, r, 6.0)),
        ("WKB departs by 3 dB, normalised at 1 mm", "mm", "about 22 mm", "wkb_22",
         lambda s, r: wkb_departure(s, r, 3.0, normalised=True)),
        ("WKB departs by 6 dB, normalised at 1 mm", "mm", "about 22 mm", "wkb_22",
         lambda s, r: wkb_departure(s, r, 6.0, normalised=True)),
        ("wave 2 first exceeds wave 1", "mm", "about 22 mm", "peak_22", wave2_takeover),
        ("FE level there below the peak", "dB", "—", None, takeover_below_peak),
        ("damping threshold", "", "about 0.14", "zeta", damping_threshold),
        ("grid added mass", "kg/m²", "—", None, lambda s, r: added_mass_grid(s, r.chambers)),
        ("Eq. (8) added mass", "kg/m²", "about 0.27 kg/m²", "added_mass",
         lambda s, r: added_mass_eq8(r.chambers)),
        ("exact 3D added mass", "kg/m²", "—", None,
         lambda s, r: added_mass_exact_3d(r.chambers)),
        ("slow wave's largest Re k", "1/mm", "about 2.9 mm⁻¹", "re_k_peak", largest_re_k),
        ("backward slow wave below forward", "dB", "10 dB to 20 dB", "backward_10_20",
         backward_level),
    ]


def _column(study, reading) -> list[float]:
    return [row[4](study, reading) for row in _rows()]


def _remote_column(frequency, mesh, reading) -> list[float]:
    from .study import Study

    return _column(Study(frequency, mesh), reading)


def readings_matrix(study, readings=READINGS, executor=None,
                    progress: bool = False) -> ReadingsMatrix:
    """Every quantity the verdicts rest on, under every reading (the report's table).

    Parameters
    ----------
    study : Study
    readings : sequence of Reading
        Default: chambers in (2, 1) x stiffness in ("moving", "1d", "added").
    executor : concurrent.futures.Executor, optional
        Readings whose WFE waves ``study`` does not hold yet are computed there (each in a
        fresh :class:`~cochlea.study.Study` of the same frequency and mesh); the others,
        and all of them without an executor, in ``study`` itself.
    progress : bool
        A progress bar (tqdm) over the readings.

    Examples
    --------
    >>> from cochlea import Study
    >>> from cochlea.readings import Reading
    >>> m = readings_matrix(Study(), readings=[Reading(1, "added")])  # doctest: +SKIP
    """
    readings = tuple(readings)
    rows = _rows()
    futures = {}
    if executor is not None:
        for j, r in enumerate(readings):
            if not study.holds(("fe", r)):
                futures[j] = executor.submit(_remote_column, study.frequency, study.mesh, r)
    cols = range(len(readings))
    if progress:
        from tqdm.auto import tqdm

        cols = tqdm(cols, desc="readings")
    values = np.full((len(rows), len(readings)), np.nan)
    for j in cols:
        if j not in futures:
            values[:, j] = _column(study, readings[j])
    for j, fut in futures.items():
        values[:, j] = fut.result()
    return ReadingsMatrix(tuple(r[:4] for r in rows), readings, values)
