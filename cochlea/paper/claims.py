"""Every statement of the paper that the book checks, and its verdict, in one registry.

Three layers:

* A :class:`Sentence` is one statement of the paper, quoted, with the **interval** of values
  that reproduce it. The interval follows from the sentence's wording alone, by one policy
  (:func:`interval`), never from this book's value; every claim quoting a sentence shares
  its interval.
* A :class:`Claim` is one *meaning* of a sentence (a sentence such as "about x = 22 mm" can
  mean several quantities) computed under one :class:`~cochlea.paper.readings.Reading`. Claims
  are declared next to their compute functions with the :func:`claim` decorator.
* An :class:`Outcome` is a claim checked: the value, and its **status**: ``"reproduced"``
  (inside the interval, computed with Table 1 read literally), ``"reading"`` (inside the
  interval under another reading, named on the claim) or ``"not reproduced"``.
* A sentence about a model the paper does not build (its outlook, Sec. V) is a
  **prediction**: its claims compute it with Table 1 read literally plus the model the
  claim names (``beyond``), and their status is ``"prediction holds"`` or
  ``"prediction fails"`` — never "reproduced", which the paper's own results keep.

:func:`check` raises :class:`ReproductionDrift` when the status is not the one the book
states (in either direction), :class:`ClaimError` when the value is not finite, and
:class:`ClaimError` when the computation used another reading than the claim declares
(the study records every case it is asked for).

**The interval policy** (:func:`interval`). Let ``u`` be the unit of a stated number's
last significant digit, counting at least two significant figures (so "22" has ``u = 1``,
"0.14" ``u = 0.01``, "0.1" ``u = 0.01``, "100" ``u = 10``). Then

* a bare number ``X`` is reproduced by what rounds to it: ``[X - u/2, X + u/2]``;
* "about X" by one unit either way: ``[X - u, X + u]``;
* "of order X" by the same order of magnitude: ``[X / sqrt(10), X sqrt(10)]``;
* "A to B" by ``[A, B]``; "at least X" by ``[X - u/2, inf)``; an exact count by ``[X, X]``;
* a qualitative statement by a criterion written once for its wording
  (:data:`CRITERIA`), shared by every claim using that wording.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from decimal import Decimal

import numpy as np

from ..discretisation.segments import PlateWarning
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from ..solvers import wfe
from ..solvers.added_mass import added_mass
from ..solvers.dispersion import wavenumber_high_frequency
from . import quantities as q
from .readings import FIG2, FIGURES, LITERAL, Reading
from .study import Study

__all__ = ["Sentence", "Claim", "Outcome", "Outcomes", "ReproductionDrift", "ClaimError",
           "SENTENCES", "CRITERIA", "CLAIMS", "interval", "claim", "check", "check_all",
           "show", "counts", "reading_only", "STATUSES", "PREDICTION_STATUSES",
           "OUTLOOK_FREQUENCIES", "OUTLOOK_RATIOS"]

MM = 1e-3
STATUSES = ("reproduced", "reading", "not reproduced", "prediction holds", "prediction fails")
#: The statuses of a prediction's claims (a :class:`Sentence` with ``prediction=True``).
PREDICTION_STATUSES = STATUSES[3:]


class ReproductionDrift(AssertionError):
    """A claim's outcome is not the one the book states."""


class ClaimError(ValueError):
    """A claim could not be judged: a non-finite value, or a reading it does not declare."""


# ---- the interval policy ----------------------------------------------------------------
def _unit(number: str) -> float:
    """The unit of the last significant digit of ``number``, at least two significant figures."""
    d = Decimal(number.lstrip("+-−"))
    if d == 0:
        raise ValueError(f"cannot take the precision of {number!r}")
    last = d.as_tuple().exponent                       # place of the last written digit
    digits = d.normalize().as_tuple()
    lead = digits.exponent + len(digits.digits) - 1    # place of the leading digit
    last_sig = digits.exponent                         # last non-zero digit
    place = min(int(last) if "." in number else last_sig, lead - 1)
    return float(Decimal(10) ** place)


def interval(wording: str, number: str = "", upper: str = "") -> tuple[float, float]:
    """The interval of values that reproduce a stated number (the policy above).

    Parameters
    ----------
    wording : {"bare", "about", "of order", "range", "at least", "exact"}
    number : str
        The number as the paper writes it (a minus sign may be ``-`` or ``−``).
    upper : str
        The upper end, for ``"range"``.
    """
    try:
        x = float(number.replace("−", "-"))
    except ValueError:
        raise ValueError(f"number must be a number as the paper writes it, got {number!r}") \
            from None
    if wording == "exact":
        return (x, x)
    if wording == "range":
        return (x, float(upper))
    if wording == "of order":
        lo, hi = sorted((x / math.sqrt(10), x * math.sqrt(10)))
        return (lo, hi)
    u = _unit(number)
    if wording == "bare":
        return (x - u / 2, x + u / 2)
    if wording == "about":
        return (x - u, x + u)
    if wording == "at least":
        return (x - u / 2, math.inf)
    raise ValueError(f"unknown wording {wording!r}")


#: Qualitative wordings and the criterion each stands for: (interval, why). One per wording.
CRITERIA = {
    "similar": ((0.0, 0.10), "relative difference of the wavenumbers within 10%"),
    "good agreement": ((0.9, 1.1), "ratio within 10% of 1"),
    "reasonable agreement": ((0.0, 6.0), "levels within 6 dB (a factor 2 in amplitude)"),
    "much more negative": ((2.0, math.inf), "at least twice as negative"),
    "somewhat smaller": ((0.5, 1.0), "a ratio below 1, by less than half"),
    "very similar (place)": ((0.0, 1.0), "within 1 mm, the precision of the paper's places "
                             "('about 22 mm')"),
    "very similar (level)": ((0.0, 1.0), "within 1 dB"),
    "very similar (phase)": ((0.8, 1.2), "phase slopes along x within 20% of each other "
                             "(a genuine backward wave would give a ratio of -1)"),
    "not significantly different": ((0.0, 0.01), "within 1%"),
    "hardly affect": ((0.0, 1.0), "within 1 dB"),
    "round-off": ((0.0, 1e-10), "exact up to the round-off of the double-precision solution"),
    "in phase": ((-0.05, 1.0), "no sign change: the least real pressure above -5% of the "
                 "largest"),
    "both signs": ((3.0, 3.0), "all three waves with pressure of both signs (beyond 5% of "
                   "the largest) in the chamber"),
    "second bending mode": ((0.5, 1.0), "more than half of the radial shape in sin(2πy/B) "
                            "where Re k is largest"),
    "less rapid fall-off": ((0.0, math.inf), "over the first 1 mm apical of the FE peak (the "
                            "precision of 'about 22 mm') the WKB falls by more dB than the FE"),
    "converges": ((1.0, 1.0), "1 = the iteration converged"),
    "modified": ((0.01, math.inf), "changed by more than 1% (beyond 'not significantly "
                 "different')"),
    "still largely": ((0.0, 0.5), "wave 2 changed by at most half as much as the slow wave "
                      "(the contrast of 'modified' and 'still largely')"),
    "not multiple": ((0.0, 1.0), "at most one wave propagates at any one place"),
    "multiple": ((2.0, math.inf), "at least two waves propagate together at one place"),
}


@dataclass(frozen=True)
class Sentence:
    """One statement of the paper and the interval that reproduces it.

    Attributes
    ----------
    key : str
    where : str
        Section, equation or figure.
    quote : str
        The paper's words (shortened with "…" only).
    stated : str
        The value as the paper states it.
    unit : str
        The unit of the interval (and of every claim's value).
    accept : tuple of float
        The interval, from :func:`interval` or :data:`CRITERIA`.
    why : str
        How the interval follows from the wording.
    prediction : bool
        A statement about a model the paper does not build (its outlook, Sec. V).
    """

    key: str
    where: str
    quote: str
    stated: str
    unit: str
    accept: tuple[float, float]
    why: str
    prediction: bool = False


def _s(*, key, where, quote, stated, unit, wording, number="", upper="", why=None,
       prediction=False):
    if wording in CRITERIA:
        accept, reason = CRITERIA[wording]
        why = why or f"'{wording}': {reason}"
    else:
        accept = interval(wording, number, upper)
        why = why or {"bare": "as stated: what rounds to it (±½ unit of its last digit)",
                      "about": "'about': ±1 unit of its last significant digit",
                      "of order": "'of order': the same order of magnitude (×/÷ √10)",
                      "range": "the stated range",
                      "at least": "'at least': the stated bound, less rounding",
                      "exact": "an exact count"}[wording]
    return Sentence(key, where, quote, stated, unit, accept, why, prediction)


_ADDED = interval("about", "0.27")
SENTENCES: dict[str, Sentence] = {s.key: s for s in [
    _s(
        key="h",
        where="Table 1",
        quote="Effective height of fluid chamber h 4.1 mm",
        stated="4.1 mm",
        unit="mm",
        wording="bare",
        number="4.1"),
    _s(
        key="added_mass",
        where="Sec. II",
        quote="This is equal to 2ρ(a−b)/h, or about 0.27 kg/m²",
        stated="about 0.27 kg/m²",
        unit="kg/m²",
        wording="about",
        number="0.27"),
    _s(
        key="mass_1d",
        where="Sec. II",
        quote="in the 1D case, where this additional mass must be included … m₀ is taken as 0.3 "
              "kg/m²",
        stated="0.03 + about 0.27 = 0.3 kg/m²",
        unit="kg/m²",
        wording="about",
        number="0.30",
        why="0.03 kg/m² plus the interval of 'about 0.27 kg/m²'"),
    _s(
        key="similar_20",
        where="Sec. II, Fig. 2",
        quote="For x less than about 20 mm … [wave 1] is similar to that calculated using Eq. (7)",
        stated="about 20 mm",
        unit="mm",
        wording="about",
        number="20",
        why="'about': ±1 unit; the place up to which the roots are 'similar' (within 10%)"),
    _s(
        key="order_1",
        where="Sec. II, Fig. 2",
        quote="Beyond this position the imaginary part of the wavenumber is negative, with an "
              "almost constant value of order −1 mm⁻¹",
        stated="of order −1 mm⁻¹",
        unit="1/mm",
        wording="of order",
        number="-1"),
    _s(
        key="decay_1mm",
        where="Sec. II",
        quote="decaying exponentially with an exponential decay length of about 1 mm",
        stated="about 1 mm",
        unit="mm",
        wording="about",
        number="1"),
    _s(
        key="high_freq",
        where="Sec. II",
        quote="in good agreement with the result obtained from Eq. (7) if the high frequency limit "
              "for Z_BM(x) is taken",
        stated="good agreement",
        unit="ratio",
        wording="good agreement"),
    _s(
        key="wave2_base",
        where="Sec. II",
        quote="[wave 2] has a significant imaginary component even at the base, with a value of "
              "about (0.1 mm)⁻¹",
        stated="about 0.1 mm (decay length)",
        unit="mm",
        wording="about",
        number="0.1"),
    _s(
        key="fe_added_mass",
        where="Sec. III b",
        quote="[the added mass] is somewhat smaller for the FE grid used here than it was for the "
              "analytic model in Sec. II",
        stated="somewhat smaller",
        unit="ratio",
        wording="somewhat smaller"),
    _s(
        key="n_waves",
        where="Sec. III b",
        quote="There are thus 90 eigenvalues of the transfer matrix T",
        stated="90",
        unit="",
        wording="exact",
        number="90"),
    _s(
        key="n_forward",
        where="Sec. III b",
        quote="Only half of these will be propagating in the forward direction",
        stated="45",
        unit="",
        wording="exact",
        number="45"),
    _s(
        key="only_wave1",
        where="Sec. III b",
        quote="only the wave labelled 1 in Fig. 5 (a) has a small imaginary part to its wavenumber "
              "at the base",
        stated="1 wave",
        unit="waves",
        wording="exact",
        number="1",
        why="an exact count; 'small': |Im k| below 1 mm⁻¹, the scale of Fig. 5(b)"),
    _s(
        key="wave1_phase",
        where="Sec. III b, Fig. 6",
        quote="a pressure distribution which is in phase across each fluid chamber",
        stated="in phase",
        unit="min/max",
        wording="in phase"),
    _s(
        key="waves234",
        where="Sec. III b, Fig. 6",
        quote="waves 2 to 4 correspond to higher-order fluid modes, whose pressure distributions "
              "have both positive and negative components in each chamber",
        stated="3 of 3",
        unit="waves",
        wording="both signs"),
    _s(
        key="wave5",
        where="Sec. III b, Fig. 5c",
        quote="Wave 5 is due to the second bending mode of the BM",
        stated="second bending mode",
        unit="fraction",
        wording="second bending mode"),
    _s(
        key="apical_order",
        where="Sec. III b",
        quote="the imaginary part of the wavenumber [of wave 1] at apical positions is much more "
              "negative than for wave 2",
        stated="much more negative",
        unit="ratio",
        wording="much more negative"),
    _s(
        key="zeta",
        where="Sec. III b",
        quote="if the effective damping ratio were greater than about 0.14 … wave 1 had a less "
              "negative imaginary part than wave 2 at apical locations",
        stated="about 0.14",
        unit="",
        wording="about",
        number="0.14"),
    _s(
        key="lambda_min",
        where="Sec. III b",
        quote="The minimum wavelength of the slow wave is about 2.2 mm",
        stated="about 2.2 mm",
        unit="mm",
        wording="about",
        number="2.2"),
    _s(
        key="re_k_peak",
        where="Sec. III b",
        quote="the peak real wavenumber is about 2.9 mm⁻¹",
        stated="about 2.9 mm⁻¹",
        unit="1/mm",
        wording="about",
        number="2.9"),
    _s(
        key="per_wavelength",
        where="Sec. III b",
        quote="there are at least 32 elements per wavelength",
        stated="at least 32",
        unit="elements",
        wording="at least",
        number="32"),
    _s(
        key="nx256_place",
        where="Sec. III b",
        quote="256 longitudinal elements … gives results that are very similar to those shown here",
        stated="very similar",
        unit="mm",
        wording="very similar (place)"),
    _s(
        key="nx256_level",
        where="Sec. III b",
        quote="256 longitudinal elements … gives results that are very similar to those shown here",
        stated="very similar",
        unit="dB",
        wording="very similar (level)"),
    _s(
        key="wkb_22",
        where="Sec. III b, Fig. 3",
        quote="The results of the full finite element model are thus in reasonable agreement with "
              "those predicted using only the slow wave up to about x=22 mm",
        stated="about 22 mm",
        unit="mm",
        wording="about",
        number="22"),
    _s(
        key="falls_less",
        where="Sec. III b, Fig. 3",
        quote="The less rapid fall off in the results of the full finite element model just apical "
              "of the peak, compared those using the WKB method",
        stated="less rapid fall-off",
        unit="dB",
        wording="less rapid fall-off"),
    _s(
        key="completeness",
        where="Sec. IV, Eq. (33)",
        quote="[the waves' contributions make up] the overall modal BM velocity",
        stated="exact",
        unit="relative",
        wording="round-off"),
    _s(
        key="wave1_wkb",
        where="Sec. IV, Fig. 7",
        quote="The WKB result for wave 1 is seen to be in reasonable agreement with the calculated "
              "contribution of this wave",
        stated="reasonable agreement",
        unit="dB",
        wording="reasonable agreement"),
    _s(
        key="peak_22",
        where="Sec. IV, Fig. 7",
        quote="beyond the peak response at this frequency, at about 22 mm along the cochlea, where "
              "the contribution of wave 2 begins to dominate",
        stated="about 22 mm",
        unit="mm",
        wording="about",
        number="22"),
    _s(
        key="backward_10_20",
        where="Sec. IV",
        quote="The amplitude of the backwards travelling slow wave … is only 10 dB to 20 dB below "
              "that of the forward travelling wave",
        stated="10 dB to 20 dB",
        unit="dB",
        wording="range",
        number="10",
        upper="20"),
    _s(
        key="backward_phase",
        where="Sec. IV",
        quote="its phase, tellingly, is also very similar to that of the forward travelling wave",
        stated="very similar",
        unit="slope ratio",
        wording="very similar (phase)"),
    _s(
        key="k_unchanged",
        where="Sec. IV",
        quote="the wavenumber distributions calculated from the eigenvalues of the transfer matrix "
              "for c(n) and d(n) are not significantly different",
        stated="not significantly different",
        unit="relative",
        wording="not significantly different"),
    _s(
        key="iteration",
        where="Sec. IV",
        quote="This new transfer matrix must be calculated for each individual mode using an "
              "iterative procedure",
        stated="converges (implied)",
        unit="converged",
        wording="converges"),
    _s(
        key="forward_hardly",
        where="Sec. IV",
        quote="The changes to these new eigenvectors hardly affect the estimated amplitudes of the "
              "forward going waves",
        stated="hardly affected",
        unit="dB",
        wording="hardly affect"),
    _s(
        key="backward_100",
        where="Sec. IV",
        quote="so that its amplitude [is] now about 100 dB less than that of the forward going "
              "waves",
        stated="about 100 dB",
        unit="dB",
        wording="about",
        number="100"),
    _s(
        key="active_slow",
        where="Sec. V",
        quote="If the BM dynamics were active, but still locally reacting … the properties of "
              "the slow wave will be modified by the active components of Z_BM",
        stated="modified",
        unit="relative change",
        wording="modified",
        prediction=True),
    _s(
        key="active_fluid",
        where="Sec. V",
        quote="… the other wave would still largely be determined by the evanescent higher "
              "order fluid mode",
        stated="still largely the fluid mode",
        unit="ratio",
        wording="still largely",
        prediction=True),
    _s(
        key="coupling_only",
        where="Sec. V",
        quote="It is only when additional forms of longitudinal coupling are included in the "
              "model, that multiple propagating modes might be expected",
        stated="not multiple without longitudinal coupling",
        unit="waves",
        wording="not multiple"),
    _s(
        key="coupling_multiple",
        where="Sec. V",
        quote="It is only when additional forms of longitudinal coupling are included in the "
              "model, that multiple propagating modes might be expected",
        stated="multiple with longitudinal coupling",
        unit="waves",
        wording="multiple",
        prediction=True),
]}
_MASS_1D = (0.03 + _ADDED[0], 0.03 + _ADDED[1])
SENTENCES["mass_1d"] = Sentence(**{**SENTENCES["mass_1d"].__dict__, "accept": _MASS_1D})


# ---- claims -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Claim:
    """One meaning of a :class:`Sentence`, computed under one reading.

    Attributes
    ----------
    key : str
    sentence : Sentence
    meaning : str
        Which quantity this claim takes the sentence to state.
    reading : Reading
        The reading its computation uses (checked when it runs).
    expected : str
        The status the book states, one of :data:`STATUSES`.
    chapter : str
        The chapter that checks and explains it.
    compute : callable
        ``compute(study, reading) -> float`` in ``sentence.unit``.
    beyond : str
        For a prediction: the model the computation adds to Table 1 read literally (the
        paper does not build it); empty otherwise.
    """

    key: str
    sentence: Sentence
    meaning: str
    reading: Reading
    expected: str
    chapter: str
    compute: Callable[[Study, Reading], float] = field(repr=False)
    beyond: str = ""

    def __post_init__(self) -> None:
        allowed = PREDICTION_STATUSES if self.sentence.prediction else STATUSES[:3]
        if self.expected not in allowed:
            raise ValueError(f"claim {self.key!r}: expected must be one of {allowed}, got "
                             f"{self.expected!r}")
        if self.sentence.prediction and not (self.beyond and self.reading.literal):
            raise ValueError(f"claim {self.key!r}: a prediction is computed with Table 1 "
                             "read literally plus a model beyond the paper, named in beyond")
        if self.beyond and not self.sentence.prediction:
            raise ValueError(f"claim {self.key!r}: beyond is for predictions only")
        if self.expected == "reproduced" and not self.reading.literal:
            raise ValueError(f"claim {self.key!r}: 'reproduced' is for Table 1 read literally, "
                             f"but its reading is {self.reading.label}")
        if self.expected == "reading" and self.reading.literal:
            raise ValueError(f"claim {self.key!r}: 'reading' needs a non-literal reading")


CLAIMS: dict[str, Claim] = {}


def claim(*, sentence: str, meaning: str, chapter: str, expect: dict[str, str],
          beyond: str = ""):
    """Declare the claims of a compute function ``f(study, reading) -> float``.

    ``sentence``: the key of the paper's :class:`Sentence` in :data:`SENTENCES`;
    ``meaning``: the quantity the claims take it to state; ``chapter``: where they are
    checked and explained. ``expect`` maps each claim's key to its expected status; the
    key's suffix names its reading: ``key`` alone is Table 1 read literally,
    ``key@figures`` the FE figures' reading (:data:`~cochlea.paper.readings.FIGURES`),
    ``key@fig2`` Fig. 2's (:data:`~cochlea.paper.readings.FIG2`), ``key@1ch-added`` etc. any
    other. ``beyond``: for a prediction, the model beyond the paper its computation adds.
    """
    def register(f):
        for key, status in expect.items():
            reading = _reading_of(key)
            if key in CLAIMS:
                raise ValueError(f"claim {key!r} is declared twice")
            CLAIMS[key] = Claim(key, SENTENCES[sentence], meaning, reading, status, chapter, f,
                                beyond)
        return f
    return register


def _reading_of(key: str) -> Reading:
    if "@" not in key:
        return LITERAL
    tag = key.split("@", 1)[1]
    named = {"figures": FIGURES, "fig2": FIG2}
    if tag in named:
        return named[tag]
    ch, stiffness = tag.split("-", 1)
    return Reading(int(ch.rstrip("ch")), stiffness)


# ---- Sec. II ------------------------------------------------------------------------------
def _x_fine(study: Study) -> np.ndarray:
    return np.linspace(0.0, study.model(("analytic", LITERAL)).length, 3501)


@claim(sentence="h", chapter="wavenumbers",
       meaning="h = π²WH/(8B) from Table 1's W, H, B",
       expect={"h": "reproduced"})
def _h(study, reading):
    return study.model(("analytic", reading)).effective_height / MM


@claim(sentence="added_mass", chapter="wavenumbers",
       meaning="the k → 0 limit of Eq. (8)",
       expect={"added_mass": "reproduced"})
def _added_mass(study, reading):
    return study.model(("analytic", reading)).added_mass


@claim(sentence="mass_1d", chapter="wavenumbers",
       meaning="0.03 kg/m² + the k → 0 limit of Eq. (8)",
       expect={"mass_1d": "reproduced"})
def _mass_1d(study, reading):
    m = study.model(("analytic", reading))
    return m.bm_mass + m.added_mass


@claim(sentence="similar_20", chapter="wavenumbers",
       meaning="the place up to which wave 1 (Eq. 9, followed continuously) is within 10% of the "
               "1D root (Eq. 7)",
       expect={"similar_20": "not reproduced", "similar_20@fig2": "reading"})
def _similar_to_1d_until(study, reading):
    x = _x_fine(study)
    k3 = study.analytic_roots(reading, x)[:, 0]
    k1 = study.one_d_root(x)
    bad = np.nonzero(np.abs(k3 - k1) > 0.1 * np.abs(k1))[0]
    return float(x[bad[0]] / MM) if len(bad) else float(x[-1] / MM)


def _apical_wave1(study, reading, order):
    k = study.analytic_roots(reading, np.array([study.model(("analytic", reading)).length]))[0]
    if order == "attenuation":
        k = k[np.argsort(-k.imag)]
    return k[0]


@claim(sentence="order_1", chapter="wavenumbers",
       meaning="wave 1's Im k at the apex, roots followed continuously",
       expect={"order_1_continuous": "not reproduced", "order_1_continuous@fig2": "not reproduced"})
def _order_continuous(study, reading):
    return float(_apical_wave1(study, reading, "continuous").imag * MM)


@claim(sentence="order_1", chapter="wavenumbers",
       meaning="wave 1's Im k at the apex, roots labelled by attenuation (wave 1 = the least "
               "attenuated at each x)",
       expect={"order_1_attenuation": "reproduced", "order_1_attenuation@fig2": "reading"})
def _order_attenuation(study, reading):
    return float(_apical_wave1(study, reading, "attenuation").imag * MM)


@claim(sentence="decay_1mm", chapter="wavenumbers",
       meaning="1/|Im k| of wave 1 at the apex, roots labelled by attenuation",
       expect={"decay_1mm": "not reproduced", "decay_1mm@fig2": "not reproduced"})
def _decay_length(study, reading):
    return float(-1 / _apical_wave1(study, reading, "attenuation").imag / MM)


@claim(sentence="high_freq", chapter="wavenumbers",
       meaning="wave 1's apical Im k (labelled by attenuation) over Eq. (7)'s limit Z_BM → iωm₀ "
               "with the 1D mass 0.3 kg/m²",
       expect={"high_freq": "reproduced", "high_freq@fig2": "reading"})
def _high_freq(study, reading):
    limit = wavenumber_high_frequency(study.model(("one_d", LITERAL)))
    return float(_apical_wave1(study, reading, "attenuation").imag / limit.imag)


@claim(sentence="wave2_base", chapter="wavenumbers",
       meaning="1/|Im k| of wave 2 at the base",
       expect={"wave2_base": "reproduced"})
def _wave2_base(study, reading):
    return float(-1 / study.analytic_roots(reading, np.array([0.0]))[0, 1].imag / MM)


# ---- Sec. III a --------------------------------------------------------------------------
@claim(sentence="fe_added_mass", chapter="full_fe",
       meaning="the grid's added mass over Sec. II's (Eq. 8)",
       expect={"fe_added_mass_eq8": "not reproduced"})
def _fe_added_vs_eq8(study, reading):
    return (study.fe_added_mass(chambers=reading.chambers)
            / added_mass(BoxModel(chambers=reading.chambers), method="eq8"))


@claim(sentence="fe_added_mass", chapter="full_fe",
       meaning="the grid's added mass over the exact 3D potential-flow value (the analytic model "
               "taken as exact, not Eq. 8)",
       expect={"fe_added_mass_exact": "reproduced"})
def _fe_added_vs_exact(study, reading):
    return (study.fe_added_mass(chambers=reading.chambers)
            / added_mass(BoxModel(chambers=reading.chambers), method="series"))


@claim(sentence="peak_22", chapter="full_fe",
       meaning="the place of the FE response peak",
       expect={"peak": "not reproduced",
               "peak@figures": "not reproduced",
               "peak@1ch-added": "not reproduced"})
def _peak(study, reading):
    return q.peak_place(study, case=reading)


def _on_half_mesh(study, reading, quantity):
    m = study.mesh
    half = Mesh(nx=m.nx // 2, ny_bm=m.ny_bm, ny_rest=m.ny_rest, nz=m.nz)
    with warnings.catch_warnings():
        # On 256 segments the BM slices are longer than the plate elements are wide, and the
        # non-conforming ACM slice has a spurious mode 2% below its radial one (PlateWarning).
        # The stiffness is calibrated on the radial mode, so the FE response does not depend
        # on it (segments.radial_eigenvalue); the full FE chapter explains this in prose.
        warnings.simplefilter("ignore", PlateWarning)
        return quantity(study, case=reading, mesh=half)


@claim(sentence="nx256_place", chapter="full_fe",
       meaning="|peak place on 256 segments − on 512|",
       expect={"nx256_place": "reproduced", "nx256_place@figures": "reading"})
def _nx256_place(study, reading):
    return abs(q.peak_place(study, case=reading) - _on_half_mesh(study, reading, q.peak_place))


@claim(sentence="nx256_level", chapter="full_fe",
       meaning="|peak level on 256 segments − on 512|",
       expect={"nx256_level": "reproduced", "nx256_level@figures": "reading"})
def _nx256_level(study, reading):
    return abs(q.peak_level(study, case=reading) - _on_half_mesh(study, reading, q.peak_level))


# ---- Sec. III b --------------------------------------------------------------------------
@claim(sentence="n_waves", chapter="wfe",
       meaning="eigenvalues of T(n)",
       expect={"n_waves": "reproduced"})
def _n_waves(study, reading):
    return float(study.waves(reading).n_waves)


@claim(sentence="n_forward", chapter="wfe",
       meaning="forward waves (|λ| < 1)",
       expect={"n_forward": "reproduced"})
def _n_forward(study, reading):
    return float(study.waves(reading).k.shape[1])


@claim(sentence="only_wave1", chapter="wfe",
       meaning="forward waves with |Im k| < 1 mm⁻¹ at the base",
       expect={"only_wave1": "reproduced", "only_wave1@figures": "reading"})
def _count_small_imk_at_base(study, reading):
    k = study.waves(reading).k[0]
    return float(np.sum(np.abs(k.imag) < 1.0 / MM))


def _real_pressure(w, j, x=20 * MM):
    n = int(np.searchsorted(w.x, x))
    p = w.phi[n, :, j]
    return (p * np.exp(-1j * np.angle(p[np.abs(p).argmax()]))).real


@claim(sentence="wave1_phase", chapter="wfe",
       meaning="least over largest real pressure of wave 1 at 20 mm (Fig. 6)",
       expect={"wave1_phase": "not reproduced", "wave1_phase@figures": "reading"})
def _wave1_in_phase(study, reading):
    p = _real_pressure(study.waves(reading), 0)
    return float(p.min() / np.abs(p).max())


@claim(sentence="waves234", chapter="wfe",
       meaning="how many of waves 2-4 have pressure of both signs in the chamber at 20 mm (Fig. 6)",
       expect={"waves234": "reproduced", "waves234@figures": "reading"})
def _fluid_sign_changes(study, reading):
    w = study.waves(reading)
    count = 0
    for j in (1, 2, 3):
        p = _real_pressure(w, j)
        count += int(p.max() > 0.05 * np.abs(p).max() and p.min() < -0.05 * np.abs(p).max())
    return float(count)


@claim(sentence="wave5", chapter="wfe",
       meaning="share of sin(2πy/B) in wave 5's radial shape where its Re k is largest",
       expect={"wave5": "reproduced", "wave5@figures": "reading"})
def _wave5_bending(study, reading):
    w = study.waves(reading)
    col = wfe.select_waves(w)[4]
    frac = wfe.radial_bending_fraction(w, 2)[:, col]
    return float(frac[int(np.argmax(w.k[:, col].real))])


@claim(sentence="apical_order", chapter="wfe",
       meaning="Im k₁ / Im k₂ in the last segment",
       expect={"apical_order": "reproduced", "apical_order@figures": "reading"})
def _apical_ratio(study, reading):
    k = study.waves(reading).k[-1]
    return float(k[0].imag / k[1].imag)


@claim(sentence="zeta", chapter="wfe",
       meaning="the damping ratio at which the WFE slow wave and wave 2 merge, so that the tracked "
               "wave 1's apical Im k crosses wave 2's",
       expect={"zeta": "not reproduced",
               "zeta@figures": "not reproduced",
               "zeta@1ch-added": "reading"})
def _damping_threshold(study, reading):
    return q.damping_threshold(study, reading)


@claim(sentence="re_k_peak", chapter="wfe",
       meaning="the tracked slow wave's largest Re k",
       expect={"re_k_peak": "not reproduced", "re_k_peak@figures": "not reproduced"})
def _peak_re_k1(study, reading):
    return q.largest_re_k(study, case=reading)


@claim(sentence="lambda_min", chapter="wfe",
       meaning="2π / (the slow wave's largest Re k)",
       expect={"lambda_min": "not reproduced", "lambda_min@figures": "not reproduced"})
def _min_wavelength(study, reading):
    return float(2 * np.pi / q.largest_re_k(study, case=reading))


@claim(sentence="per_wavelength", chapter="wfe",
       meaning="segments per slow-wave wavelength where it is shortest",
       expect={"per_wavelength": "not reproduced", "per_wavelength@figures": "not reproduced"})
def _elements_per_wavelength(study, reading):
    return q.elements_per_wavelength(study, case=reading)


@claim(sentence="wkb_22", chapter="wfe",
       meaning="where the WKB slow wave departs from the FE by 6 dB ('reasonable agreement')",
       expect={"wkb_22": "not reproduced",
               "wkb_22@figures": "not reproduced",
               "wkb_22@1ch-added": "reading"})
def _wkb_agreement(study, reading):
    return q.wkb_departure(study, case=reading, tol_db=6.0)


@claim(sentence="wkb_22", chapter="wfe",
       meaning="where the WKB slow wave, scaled to the FE at 1 mm, departs from it by 6 dB",
       expect={"wkb_22_normalised": "not reproduced",
               "wkb_22_normalised@figures": "not reproduced",
               "wkb_22_normalised@1ch-added": "reading"})
def _wkb_agreement_normalised(study, reading):
    return q.wkb_departure(study, case=reading, tol_db=6.0, normalised=True)


@claim(sentence="falls_less", chapter="wfe",
       meaning="WKB fall minus FE fall over the first 1 mm apical of the FE peak",
       expect={"falls_less": "reproduced", "falls_less@figures": "reading"})
def _fe_falls_less(study, reading):
    r = study.fe(reading)
    v = study.wkb(reading)
    x0 = q.peak_place(study, case=reading) * MM
    level = 20 * np.log10(np.abs(r.v_bm))
    lw = 20 * np.log10(np.abs(v))
    fe_fall = np.interp(x0, r.x, level) - np.interp(x0 + MM, r.x, level)
    wkb_fall = np.interp(x0, r.x, lw) - np.interp(x0 + MM, r.x, lw)
    return float(wkb_fall - fe_fall)


# ---- Sec. IV -----------------------------------------------------------------------------
@claim(sentence="completeness", chapter="decomposition",
       meaning="max |Σ of all 90 contributions − FE| / max |FE|",
       expect={"completeness": "reproduced", "completeness@figures": "reading"})
def _completeness(study, reading):
    return study.decomposition(reading).residual()


def _window(study, reading):
    """From 5 mm (past the base, where the WKB parameter exceeds 1) to the FE peak, m."""
    return 5 * MM, q.peak_place(study, case=reading) * MM


@claim(sentence="wave1_wkb", chapter="decomposition",
       meaning="largest |level of wave 1's contribution − WKB| from 5 mm to the FE peak",
       expect={"wave1_wkb": "reproduced", "wave1_wkb@figures": "reading"})
def _wave1_vs_wkb(study, reading):
    d = study.decomposition(reading)
    x0, x1 = _window(study, reading)
    sel = (d.x > x0) & (d.x < x1)
    v = study.wkb(reading)
    return float(np.max(np.abs(20 * np.log10(np.abs(d.forward[sel, 0]) / np.abs(v[sel])))))


@claim(sentence="peak_22", chapter="decomposition",
       meaning="where wave 2's contribution first exceeds wave 1's",
       expect={"wave2_takeover": "not reproduced",
               "wave2_takeover@figures": "not reproduced",
               "wave2_takeover@1ch-added": "reading"})
def _wave2_takes_over(study, reading):
    return q.wave2_takeover(study, case=reading)


@claim(sentence="backward_10_20", chapter="decomposition",
       meaning="median level of the forward over the backward slow wave, 5 mm to the peak (plain "
               "WFE eigenvectors)",
       expect={"backward_level": "reproduced", "backward_level@figures": "reading"})
def _backward_level(study, reading):
    return q.backward_level(study, case=reading)


@claim(sentence="backward_phase", chapter="decomposition",
       meaning="median ratio of the backward to the forward slow wave's phase slope along x, 5 mm "
               "to the peak",
       expect={"backward_phase": "reproduced", "backward_phase@figures": "reading"})
def _backward_phase(study, reading):
    d = study.decomposition(reading)
    x0, x1 = _window(study, reading)
    sel = (d.x > x0) & (d.x < x1)
    slope_f = np.gradient(np.unwrap(np.angle(d.forward[sel, 0])))
    slope_b = np.gradient(np.unwrap(np.angle(d.backward[sel, 0])))
    return float(np.median(slope_b / slope_f))


def _k_change(study, reading, iterate, cols):
    _, norm = study.decomposition_wkb(reading, iterate=iterate)
    w = study.waves(reading)
    cols = wfe.select_waves(w)[cols]
    return float(np.max(np.abs(norm.k[:, cols] - w.k[:, cols]) / np.abs(w.k[:, cols])))


@claim(sentence="k_unchanged", chapter="decomposition",
       meaning="largest relative change of waves 1-5's k, normalised with the plain WFE "
               "wavenumbers (one step)",
       expect={"k_unchanged": "not reproduced", "k_unchanged@figures": "not reproduced"})
def _k_unchanged_one_step(study, reading):
    return _k_change(study, reading, False, slice(0, 5))


@claim(sentence="k_unchanged", chapter="decomposition",
       meaning="largest relative change of waves 2-5's k, iterated to convergence (the slow wave's "
               "iteration does not converge: next claim)",
       expect={"k_unchanged_iterated": "reproduced", "k_unchanged_iterated@figures": "reading"})
def _k_unchanged_iterated(study, reading):
    return _k_change(study, reading, True, slice(1, 5))


@claim(sentence="iteration", chapter="decomposition",
       meaning="whether the slow wave's iteration converges",
       expect={"iteration": "not reproduced", "iteration@figures": "not reproduced"})
def _slow_wave_iteration(study, reading):
    _, norm = study.decomposition_wkb(reading, iterate=True)
    return float(norm.converged[0])


@claim(sentence="forward_hardly", chapter="decomposition",
       meaning="largest change of the forward slow wave's level, 5 mm to the peak, WKB-normalised "
               "(one step) against plain",
       expect={"forward_hardly": "reproduced", "forward_hardly@figures": "not reproduced"})
def _forward_unchanged_wkb(study, reading):
    d, _ = study.decomposition_wkb(reading)
    plain = study.decomposition(reading)
    x0, x1 = _window(study, reading)
    sel = (d.x > x0) & (d.x < x1)
    return float(np.max(np.abs(20 * np.log10(np.abs(d.forward[sel, 0])
                                             / np.abs(plain.forward[sel, 0])))))


@claim(sentence="backward_100", chapter="decomposition",
       meaning="median level of the forward over the backward slow wave, 5 mm to the peak, "
               "WKB-normalised eigenvectors (one step)",
       expect={"backward_level_wkb": "not reproduced",
               "backward_level_wkb@figures": "not reproduced"})
def _backward_level_wkb(study, reading):
    return study.decomposition_wkb(reading)[0].backward_level(_window(study, reading))


# ---- Sec. V: the outlook ---------------------------------------------------------------
#: The frequencies of the longitudinal-coupling claims, Hz: the paper's 1 kHz and the two
#: octaves above it (the characteristic place moves basally, leaving more of the cochlea
#: apical of it).
OUTLOOK_FREQUENCIES = (1e3, 2e3, 4e3)
#: The BM's longitudinal over radial bending stiffness of the prediction: a strongly
#: orthotropic BM and the isotropic plate (:mod:`cochlea.extensions.coupled_plate`).
OUTLOOK_RATIOS = (0.01, 1.0)
_ZWEIG = "Zweig's active BM at the 1D box's largest stable gain"
_JOINED = ("the BM joined along x (D_x/D_y = "
           + " and ".join(f"{e:g}" for e in OUTLOOK_RATIOS) + ")")
_IDENTIFIED = "where the passive wave 2 is within 10% of the fluid mode −i/√b (Eq. 9)"
_PROPAGATING = "propagating: losing less than a neper per wavelength"


@claim(sentence="active_slow", chapter="beyond", beyond=_ZWEIG,
       meaning="the slow wave's largest relative change of k, " + _IDENTIFIED,
       expect={"active_slow": "prediction holds"})
def _active_slow(study, reading):
    return study.active_change(("analytic", reading)).largest_change(0)


@claim(sentence="active_fluid", chapter="beyond", beyond=_ZWEIG,
       meaning="wave 2's largest relative change of k over the slow wave's, " + _IDENTIFIED,
       expect={"active_fluid": "prediction holds"})
def _active_fluid(study, reading):
    c = study.active_change(("analytic", reading))
    return c.largest_change(1) / c.largest_change(0)


@claim(sentence="coupling_only", chapter="beyond",
       meaning="the most waves propagating together at one place, locally reacting BM "
               f"(section eigenproblem, 1, 2 and 4 kHz; {_PROPAGATING})",
       expect={"coupling_only": "reproduced", "coupling_only@figures": "reading"})
def _coupling_only(study, reading):
    return study.propagation(("fe", reading), OUTLOOK_FREQUENCIES).most()


@claim(sentence="coupling_multiple", chapter="beyond", beyond=_JOINED,
       meaning="the most waves propagating together at one place (section eigenproblem, "
               f"1, 2 and 4 kHz; {_PROPAGATING})",
       expect={"coupling_multiple": "prediction holds"})
def _coupling_multiple(study, reading):
    return study.propagation(("fe", reading), OUTLOOK_FREQUENCIES, OUTLOOK_RATIOS).most()


@claim(sentence="coupling_multiple", chapter="beyond", beyond=_JOINED,
       meaning="the most waves propagating together at one place basal of the "
               "characteristic place of Eq. (11)'s map (1, 2 and 4 kHz)",
       expect={"coupling_multiple_basal": "prediction fails"})
def _coupling_multiple_basal(study, reading):
    return study.propagation(("fe", reading), OUTLOOK_FREQUENCIES,
                             OUTLOOK_RATIOS).most("basal")


# ---- checking --------------------------------------------------------------------------
@dataclass(frozen=True)
class Outcome:
    """The result of checking a :class:`Claim`: its value and status."""

    claim: Claim
    value: float

    @property
    def holds(self) -> bool:
        """Whether the value lies in the sentence's interval."""
        lo, hi = self.claim.sentence.accept
        return bool(lo <= self.value <= hi)

    @property
    def status(self) -> str:
        """One of :data:`STATUSES`: "reproduced", "reading", "not reproduced", or for a
        prediction "prediction holds" or "prediction fails"."""
        if self.claim.sentence.prediction:
            return PREDICTION_STATUSES[0] if self.holds else PREDICTION_STATUSES[1]
        if not self.holds:
            return "not reproduced"
        return "reproduced" if self.claim.reading.literal else "reading"

    def cells(self) -> list[str]:
        """``[claim, paper, here, accepted, reading, status]`` as text."""
        c, s = self.claim, self.claim.sentence
        lo, hi = s.accept
        return [f"{s.where}: {c.meaning}", s.stated, _fmt(self.value, s.unit),
                f"[{_num(lo)}, {_num(hi)}] ({s.why})",
                ("Table 1 literally" if c.reading.literal else c.reading.label)
                + (f" + {c.beyond}" if c.beyond else ""), self.status]

    def __str__(self) -> str:
        claim_, paper, here, accepted, reading, status = self.cells()
        return (f"[{self.claim.key}] {claim_}\n  paper: {paper}   here: {here}\n"
                f"  accepted: {accepted}\n  reading: {reading}  ->  {status.upper()}")

    def _repr_pretty_(self, p, cycle):  # IPython text display
        p.text(str(self))


def _num(v: float) -> str:
    return "∞" if v == math.inf else "−∞" if v == -math.inf else f"{v:.4g}"


def _fmt(v: float, unit: str) -> str:
    return f"{_num(v)} {unit}".strip()


class Outcomes(list):
    """Checked claims; shows itself in a notebook as a small table that wraps its text."""

    def _repr_html_(self) -> str:
        return self.to_html()

    def to_html(self, links: bool = False, numbered: bool = False) -> str:
        """The outcomes as an HTML table that wraps its text (no horizontal scrolling).

        ``links``: each status links to its chapter's page (``<chapter>.html``, for the
        book's HTML build); ``numbered``: a first column numbers the rows.
        """
        import html

        head = ["claim", "paper", "here", "accepted (why)", "reading", "status"]
        widths = [26, 10, 10, 23, 15, 16]
        if numbered:
            head, widths = ["#", *head], [4, 24, 9, 9, 22, 15, 17]
        rows = []
        for i, o in enumerate(self, 1):
            cells = o.cells()
            status = html.escape(cells[-1])
            if links and o.claim.chapter:
                status = f'<a href="{o.claim.chapter}.html">{status}</a>'
            cells[-1] = status
            rows.append([str(i), *cells] if numbered else cells)
        bold = [[j == len(r) - 1 for j in range(len(r))] for r in rows]
        return q.html_table(head, rows, widths, bold=bold, raw_last=True, css_class="claims")

    def __str__(self) -> str:
        return "\n\n".join(str(o) for o in self)

    def _repr_pretty_(self, p, cycle):
        p.text(str(self))


def check(key: str, study: Study) -> Outcome:
    """Compute a claim, compare it with the paper, and raise if the outcome drifted.

    Raises
    ------
    KeyError
        For an unknown key.
    ClaimError
        If the value is not finite, or the computation used a reading other than the
        claim's (non-literal readings are compared; the literal one may always be used for
        the model's fixed parameters).
    ReproductionDrift
        If the status differs from the claim's ``expected``.
    """
    if key not in CLAIMS:
        raise KeyError(f"no claim {key!r}; known: {', '.join(CLAIMS)}")
    if not isinstance(study, Study):
        raise TypeError(f"study must be a cochlea.Study, got {type(study).__name__}")
    c = CLAIMS[key]
    with study.recording() as used:
        value = float(c.compute(study, c.reading))
    readings = {r for _, r in used}
    others = {r for r in readings if not r.literal}
    declared = set() if c.reading.literal else {c.reading}
    if others != declared:
        raise ClaimError(f"claim {key!r} declares the reading {c.reading.label!r} but its "
                         f"computation used {sorted(r.label for r in readings)}")
    if not math.isfinite(value):
        raise ClaimError(f"claim {key!r} ({c.meaning}) computed a non-finite value {value}: "
                         "it cannot be judged")
    out = Outcome(c, value)
    if out.status != c.expected:
        raise ReproductionDrift(f"{out}\n  expected: {c.expected.upper()}")
    return out


def check_all(study: Study, keys=None) -> Outcomes:
    """:func:`check` every claim (or ``keys``), in the registry's order."""
    return Outcomes(check(k, study) for k in (keys or CLAIMS))


def show(study: Study, *keys: str) -> Outcomes:
    """:func:`check` the claims ``keys``; in a notebook the result shows as a table."""
    return check_all(study, list(keys))


def reading_only(outcomes) -> list[Outcome]:
    """The "reading" outcomes that hold *only* under another reading.

    A "reading" outcome whose literal twin (the claim of the same sentence and meaning with
    Table 1 read literally) is also among ``outcomes`` and reproduced holds under both
    readings; every other "reading" outcome holds only under its own.
    """
    twins = {(o.claim.sentence.key, o.claim.meaning): o for o in outcomes
             if o.claim.reading.literal}

    def literal_holds(o):
        twin = twins.get((o.claim.sentence.key, o.claim.meaning))
        return twin is not None and twin.status == "reproduced"

    return [o for o in outcomes if o.status == "reading" and not literal_holds(o)]


def counts(outcomes) -> dict[str, int]:
    """How many outcomes have each status."""
    return {s: sum(o.status == s for o in outcomes) for s in STATUSES}
