"""The claims registry: one interval policy, declared readings, and one source for the
chapters' check cells and the report."""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
from pathlib import Path

import pytest

from cochlea import Study, claims
from cochlea.paper.readings import FIGURES, LITERAL

BOOK = Path(__file__).resolve().parents[1] / "book"
KEY = r"""["']([a-z0-9_]+(?:@[a-z0-9-]+)?)["']"""

# Every number the paper states in Secs. II-IV (the report must list at least these).
REQUIRED = ["h", "added_mass", "wave2_base", "order_1_attenuation", "n_waves", "n_forward",
            "re_k_peak", "lambda_min", "per_wavelength", "peak", "wkb_22", "zeta",
            "nx256_place", "nx256_level", "backward_level", "backward_level_wkb"]


def _keys_in(chapter: str) -> set[str]:
    text = (BOOK / f"{chapter}.md").read_text()
    found = set()
    for block in re.findall(r"```\{code-cell\}.*?```", text, flags=re.S):
        if "claims.show" in block or "claims.check" in block:
            found |= set(re.findall(KEY, block)) & set(claims.CLAIMS)
    return found


def test_required_claims_are_registered():
    assert not set(REQUIRED) - set(claims.CLAIMS)


@pytest.mark.parametrize("key", list(claims.CLAIMS))
def test_each_claim_is_checked_in_its_chapter(key):
    c = claims.CLAIMS[key]
    assert c.chapter, f"{key} names no chapter"
    assert key in _keys_in(c.chapter), f"{key} is not checked in {c.chapter}.md"


def test_chapters_check_only_registered_claims():
    for chapter in {c.chapter for c in claims.CLAIMS.values()}:
        text = (BOOK / f"{chapter}.md").read_text()
        for call in re.findall(r"claims\.(?:show|check)\((.*?)\)", text, flags=re.S):
            for key in re.findall(KEY, call):
                assert key in claims.CLAIMS, f"{chapter}.md checks unknown claim {key!r}"



def test_the_registry_lists_the_claims_section_by_section():
    """The report keeps the registry's order: the claim modules' as cochlea.paper.claims
    imports them (Secs. II, III a, III b and IV, V), and so the chapters'."""
    def runs(names):
        return [name for name, _ in itertools.groupby(names)]

    found = list(claims.CLAIMS.values())
    assert runs(c.compute.__module__ for c in found) == [
        f"cochlea.paper.{m}" for m in ("claims_analytic", "claims_fe", "claims_waves",
                                       "claims_outlook")]
    assert runs(c.chapter for c in found) == ["wavenumbers", "full_fe", "wfe", "decomposition",
                                              "beyond"]

# ---- the interval policy -------------------------------------------------------------
@pytest.mark.parametrize("wording, number, expected", [
    ("about", "22", (21.0, 23.0)),        # "about 22 mm": one unit of the last digit
    ("about", "0.14", (0.13, 0.15)),
    ("about", "2.9", (2.8, 3.0)),
    ("about", "0.1", (0.09, 0.11)),       # one significant figure: the next place
    ("about", "100", (90.0, 110.0)),      # a round number: two significant figures
    ("about", "20", (19.0, 21.0)),
    ("bare", "4.1", (4.05, 4.15)),        # as stated: what rounds to it
    ("at least", "32", (31.5, math.inf)),
    ("exact", "90", (90.0, 90.0)),
])
def test_interval_policy(wording, number, expected):
    assert claims.interval(wording, number=number) == pytest.approx(expected)


def test_interval_policy_order_and_range():
    lo, hi = claims.interval("of order", number="−1")
    assert lo == pytest.approx(-math.sqrt(10)) and hi == pytest.approx(-1 / math.sqrt(10))
    assert claims.interval("range", number="10", upper="20") == (10.0, 20.0)
    with pytest.raises(ValueError, match="unknown wording"):
        claims.interval("roughly", number="3")


def test_claims_quoting_one_sentence_share_its_interval():
    by_sentence = {}
    for c in claims.CLAIMS.values():
        by_sentence.setdefault(c.sentence.key, set()).add(c.sentence.accept)
    assert all(len(v) == 1 for v in by_sentence.values())
    # the same "about 22 mm" for every meaning
    assert claims.SENTENCES["peak_22"].accept == claims.SENTENCES["wkb_22"].accept == (21, 23)


def test_reproduced_means_literal():
    for c in claims.CLAIMS.values():
        if c.expected == "reproduced":
            assert c.reading.literal, c.key
        if c.expected == "reading":
            assert not c.reading.literal, c.key
    s = claims.SENTENCES["h"]
    with pytest.raises(ValueError, match="'reproduced' is for Table 1 read literally"):
        claims.Claim("x", s, "m", FIGURES, "reproduced", "", lambda st, r: 4.1)
    with pytest.raises(ValueError, match="expected must be one of"):
        claims.Claim("x", s, "m", LITERAL, "maybe", "", lambda st, r: 4.1)


# ---- checking ---------------------------------------------------------------------------
def _fake(compute, **changes) -> claims.Claim:
    base = claims.Claim("fake", claims.SENTENCES["h"], "a fake meaning", LITERAL,
                        "reproduced", "", compute)
    return dataclasses.replace(base, **changes)


@pytest.fixture
def study():
    return Study()


def test_outcome_status_and_drift(monkeypatch, study):
    monkeypatch.setitem(claims.CLAIMS, "fake", _fake(lambda s, r: 4.1))
    assert claims.check(study, "fake").status == "reproduced"
    monkeypatch.setitem(claims.CLAIMS, "fake", _fake(lambda s, r: 5.0))
    with pytest.raises(claims.ReproductionDrift, match="expected: REPRODUCED"):
        claims.check(study, "fake")
    # a claim stated as not reproduced drifts if it starts to hold
    monkeypatch.setitem(claims.CLAIMS, "fake",
                        _fake(lambda s, r: 4.1, expected="not reproduced"))
    with pytest.raises(claims.ReproductionDrift, match="expected: NOT REPRODUCED"):
        claims.check(study, "fake")


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_value_raises(monkeypatch, study, value):
    monkeypatch.setitem(claims.CLAIMS, "fake", _fake(lambda s, r: value,
                                                     expected="not reproduced"))
    with pytest.raises(claims.ClaimError, match="non-finite value"):
        claims.check(study, "fake")


def test_the_registry_checks_the_reading_actually_used(monkeypatch, study):
    # declared literal, computed on the figures' reading
    monkeypatch.setitem(claims.CLAIMS, "fake", _fake(
        lambda s, r: s.model(FIGURES).effective_height / 1e-3))
    with pytest.raises(claims.ClaimError, match="declares the reading"):
        claims.check(study, "fake")
    # declared the figures' reading, computed literally
    monkeypatch.setitem(claims.CLAIMS, "fake", _fake(
        lambda s, r: s.model(("analytic", LITERAL)).effective_height / 1e-3,
        reading=FIGURES, expected="reading"))
    with pytest.raises(claims.ClaimError, match="declares the reading"):
        claims.check(study, "fake")
    # declared and used alike
    monkeypatch.setitem(claims.CLAIMS, "fake", _fake(
        lambda s, r: s.model(r).effective_height / 1e-3, reading=FIGURES, expected="reading"))
    assert claims.check(study, "fake").status == "reading"


def test_a_key_is_declared_once():
    with pytest.raises(ValueError, match="declared twice"):
        claims.claim(sentence="h", meaning="again", chapter="wavenumbers",
                     expect={"h": "reproduced"})(lambda s, r: 4.1)


def test_key_suffix_names_the_reading():
    assert claims.CLAIMS["peak"].reading == LITERAL
    assert claims.CLAIMS["peak@figures"].reading == FIGURES
    r = claims.CLAIMS["peak@1ch-added"].reading
    assert (r.chambers, r.stiffness) == (1, "added")


def test_unknown_claim(study):
    with pytest.raises(KeyError, match="no claim"):
        claims.check(study, "no_such_claim")


def test_report_and_display(monkeypatch, study):
    monkeypatch.setitem(claims.CLAIMS, "fake", _fake(lambda s, r: 4.1))
    outs = claims.show(study, "fake", "h")
    assert claims.counts(outs) == {"reproduced": 2, "reading": 0, "not reproduced": 0,
                                   "prediction holds": 0, "prediction fails": 0}
    html = outs._repr_html_()
    assert html.count("<tr>") == 1 + len(outs) and "overflow-wrap" in html
    linked = outs.to_html(links=True, numbered=True)
    assert '<a href="wavenumbers.html">' in linked and "<th" in linked and ">1</td>" in linked
    assert "Table 1 literally" in str(outs)


def test_sentences_and_claims_are_well_formed():
    for s in claims.SENTENCES.values():
        lo, hi = s.accept
        assert lo <= hi, s.key
        assert s.where and s.quote and s.stated and s.why, s.key
    for c in claims.CLAIMS.values():
        assert c.meaning and c.chapter and c.sentence is claims.SENTENCES[c.sentence.key], c.key


# ---- predictions (Sec. V) -------------------------------------------------------------
def _prediction(compute, **changes) -> claims.Claim:
    base = claims.CLAIMS["coupling_multiple"]
    return dataclasses.replace(base, key="fake", compute=compute, **changes)


def test_a_prediction_holds_or_fails_never_reproduced(monkeypatch, study):
    monkeypatch.setitem(claims.CLAIMS, "fake", _prediction(lambda s, r: 3.0))
    out = claims.check(study, "fake")
    assert out.status == "prediction holds" and "+ the BM joined along x" in str(out)
    monkeypatch.setitem(claims.CLAIMS, "fake", _prediction(lambda s, r: 1.0,
                                                           expected="prediction fails"))
    assert claims.check(study, "fake").status == "prediction fails"
    monkeypatch.setitem(claims.CLAIMS, "fake", _prediction(lambda s, r: 1.0))
    with pytest.raises(claims.ReproductionDrift, match="expected: PREDICTION HOLDS"):
        claims.check(study, "fake")


@pytest.mark.parametrize("changes, pattern", [
    ({"expected": "reproduced"}, "expected must be one of .'prediction holds'"),
    ({"beyond": ""}, "plus a model beyond the paper"),
    ({"reading": FIGURES}, "plus a model beyond the paper"),
])
def test_a_prediction_is_declared_as_one(changes, pattern):
    with pytest.raises(ValueError, match=pattern):
        _prediction(lambda s, r: 3.0, **changes)


def test_only_a_prediction_names_a_model_beyond_the_paper():
    with pytest.raises(ValueError, match="beyond is for predictions only"):
        _fake(lambda s, r: 4.1, beyond="an active BM")
    with pytest.raises(ValueError, match="expected must be one of .'reproduced'"):
        _fake(lambda s, r: 4.1, expected="prediction holds")


def test_every_prediction_claim_names_its_model():
    predictions = [c for c in claims.CLAIMS.values() if c.sentence.prediction]
    assert {c.sentence.key for c in predictions} == {"active_slow", "active_fluid",
                                                     "coupling_multiple"}
    assert all(c.beyond and c.reading.literal for c in predictions)


def test_outlook_identification_is_the_good_agreement_criterion():
    from cochlea import predictions

    lo, hi = claims.CRITERIA["good agreement"][0]
    assert predictions.IDENTIFIED == pytest.approx(hi - 1) == pytest.approx(1 - lo)


def test_reading_only_leaves_out_claims_whose_literal_twin_holds(monkeypatch, study):
    literal = _fake(lambda s, r: 4.1)
    other = _fake(lambda s, r: s.model(r).effective_height / 1e-3, key="fake@figures",
                  reading=FIGURES, expected="reading")
    monkeypatch.setitem(claims.CLAIMS, "fake", literal)
    monkeypatch.setitem(claims.CLAIMS, "fake@figures", other)
    both = claims.show(study, "fake", "fake@figures")
    assert [o.status for o in both] == ["reproduced", "reading"]
    assert claims.reading_only(both) == []                  # the literal twin holds too
    alone = claims.show(study, "fake@figures")
    assert [o.claim.key for o in claims.reading_only(alone)] == ["fake@figures"]
    monkeypatch.setitem(claims.CLAIMS, "fake", _fake(lambda s, r: 5.0,
                                                     expected="not reproduced"))
    assert len(claims.reading_only(claims.show(study, "fake", "fake@figures"))) == 1
