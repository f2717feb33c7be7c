"""Tests of cochlea.model.parameters: Table 1 of the paper and the BM distributions (Eqs. 10-13)."""

import dataclasses
import math

import numpy as np
import pytest

from cochlea.base import validation
from cochlea.model.parameters import BoxModel

# Round-off of a handful of float operations on O(1) quantities.
ROUNDOFF = 1e-12


def test_table_1_in_si_units():
    m = BoxModel()
    # Exact: the dataclass defaults are the paper's Table 1, converted to SI.
    assert m.length == 35e-3
    assert m.width == 1e-3
    assert m.height == 1e-3
    assert m.bm_width == 0.3e-3
    assert m.length_scale == 7e-3
    assert m.omega_base == 2 * math.pi * 20e3
    assert m.bm_mass == 0.03
    assert m.stiffness_mass is None
    assert m.damping_ratio == 0.1
    assert m.a == 5.5e-7
    assert m.b == 1e-8
    assert m.rho == 1000.0
    assert m.sound_speed == 1500.0


def test_effective_height():
    m = BoxModel()
    h = math.pi**2 * m.width * m.height / (8 * m.bm_width)
    # Same formula evaluated twice: round-off.
    assert m.effective_height == pytest.approx(h, rel=ROUNDOFF)
    assert m.effective_height == pytest.approx(4.1123e-3, rel=1e-4)  # 4 significant figures
    # Paper's Table 1 gives h = 4.1 mm, i.e. rounded to 0.1 mm: |h - 4.1 mm| <= 0.05 mm.
    assert abs(m.effective_height - 4.1e-3) <= 0.05e-3


def test_added_mass():
    m = BoxModel()
    expected = 2 * m.rho * (m.a - m.b) / m.effective_height
    assert m.added_mass == pytest.approx(expected, rel=ROUNDOFF)  # round-off
    assert m.added_mass == pytest.approx(0.2626, rel=1e-3)  # 4 significant figures
    # Paper: "about 0.27 kg/m^2". With its own Table 1 the formula gives 0.263 (h = 4.11 mm);
    # 0.27 is recovered with h rounded to 4.0 mm. "About" = within 5 %.
    assert m.added_mass == pytest.approx(0.27, rel=0.05)
    # ... and the paper's 1D mass 0.3 = 0.03 + added mass, to the same 5 %.
    assert m.bm_mass + m.added_mass == pytest.approx(0.3, rel=0.05)


def test_natural_frequency_literal_reading():
    m = BoxModel()
    x = np.linspace(0, m.length, 11)
    # Eq. 11 with s from Eq. 12 and the same mass: sqrt of an exact product, round-off.
    np.testing.assert_allclose(m.natural_frequency(x), m.omega_base * np.exp(-x / m.length_scale),
                               rtol=ROUNDOFF)
    np.testing.assert_allclose(m.stiffness(x),
                               m.omega_base**2 * m.bm_mass * np.exp(-2 * x / m.length_scale),
                               rtol=ROUNDOFF)
    np.testing.assert_allclose(m.damping(x),
                               2 * m.damping_ratio * m.bm_mass * m.omega_base
                               * np.exp(-x / m.length_scale), rtol=ROUNDOFF)


def test_stiffness_and_damping_use_stiffness_mass():
    m = BoxModel(stiffness_mass=0.3)
    x = np.linspace(0, m.length, 11)
    # Eq. 12 and Eq. 13 with m_s = stiffness_mass; round-off.
    np.testing.assert_allclose(m.stiffness(x),
                               m.omega_base**2 * 0.3 * np.exp(-2 * x / m.length_scale),
                               rtol=ROUNDOFF)
    np.testing.assert_allclose(m.damping(x),
                               2 * m.damping_ratio * 0.3 * m.omega_base
                               * np.exp(-x / m.length_scale), rtol=ROUNDOFF)
    # Natural frequency is sqrt(s / m0) with the moving mass m0 = bm_mass (Eq. 11's definition).
    np.testing.assert_allclose(m.natural_frequency(x),
                               m.omega_base * math.sqrt(0.3 / 0.03) * np.exp(-x / m.length_scale),
                               rtol=ROUNDOFF)
    assert m.effective_stiffness_mass == 0.3
    assert BoxModel().effective_stiffness_mass == BoxModel().bm_mass


@pytest.mark.parametrize("stiffness_mass", [None, 0.3])
def test_bm_impedance_eq10(stiffness_mass):
    m = BoxModel(stiffness_mass=stiffness_mass)
    x = np.linspace(0, m.length, 7)
    f = 1000.0
    w = 2 * math.pi * f
    z = 1j * w * m.bm_mass + m.stiffness(x) / (1j * w) + m.damping(x)
    np.testing.assert_allclose(m.bm_impedance(f, x), z, rtol=ROUNDOFF)  # round-off
    # At the natural-frequency place the reactance vanishes (sqrt(s/m0) = w) and Z = r.
    if stiffness_mass is None:
        xc = m.characteristic_place(f)
        zc = m.bm_impedance(f, [xc])[0]
        assert abs(zc.imag) < 1e-9 * abs(w * m.bm_mass)  # round-off in the cancellation
        assert zc.real == pytest.approx(float(m.damping(xc)), rel=ROUNDOFF)


@pytest.mark.parametrize("field, value", [
    ("length", -1e-3),
    ("width", float("nan")),
    ("height", 0.0),
    ("bm_mass", float("inf")),
    ("rho", -1.0),
    ("damping_ratio", -0.1),
    ("b", -1e-8),
    ("stiffness_mass", -0.3),
])
def test_bad_field_raises_naming_it(field, value):
    with pytest.raises(ValueError, match=rf"{field} must be "):
        BoxModel(**{field: value})


def test_bm_wider_than_chamber_raises():
    with pytest.raises(ValueError, match=r"bm_width must not exceed the chamber width"):
        BoxModel(bm_width=2e-3)


@pytest.mark.parametrize("frequency", [0.0, -1.0, float("nan")])
def test_bm_impedance_bad_frequency(frequency):
    with pytest.raises(ValueError, match=r"frequency must be finite and > 0 Hz"):
        BoxModel().bm_impedance(frequency, [0.0, 1e-3])


def test_replace_revalidates():
    with pytest.raises(ValueError, match=r"bm_mass must be > 0\.0, got -0\.2"):
        BoxModel().replace(bm_mass=-0.2)
    assert BoxModel().replace(bm_mass=0.2).bm_mass == 0.2


def test_frozen():
    m = BoxModel()
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.length = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.bm_mass = 0.2


# ---- bad input: every field, every check ------------------------------------------------
FIELDS = ["length", "width", "height", "bm_width", "length_scale", "omega_base", "bm_mass",
          "stiffness_mass", "damping_ratio", "a", "b", "rho", "sound_speed"]


# None is a valid stiffness_mass (its default: the moving mass), so it is not a bad input there
@pytest.mark.parametrize("field, bad", [(f, b) for f in FIELDS for b in (True, "1", None, 1j)
                                        if not (f == "stiffness_mass" and b is None)])
def test_field_of_wrong_type_raises_type_error(field, bad):
    with pytest.raises(TypeError, match=rf"{field} must be a finite real number, got"):
        BoxModel(**{field: bad})


@pytest.mark.parametrize("field", FIELDS)
def test_field_not_finite_raises(field):
    with pytest.raises(ValueError, match=rf"{field} must be a finite real number, got nan"):
        BoxModel(**{field: float("nan")})


@pytest.mark.parametrize("call, error, pattern", [
    (lambda: BoxModel().stiffness([0.0, 0.04]), ValueError, r"x must lie in \[0, 0\.035\] m"),
    (lambda: BoxModel().damping(-1e-3), ValueError, r"x must lie in \[0, 0\.035\] m"),
    (lambda: BoxModel().natural_frequency("x"), TypeError, r"x must be a real array, got str"),
    (lambda: BoxModel().bm_impedance(1e3, [np.nan]), ValueError, r"x must be finite"),
    (lambda: BoxModel().bm_impedance("1e3", [0.0]), TypeError,
     r"frequency must be a real number in Hz, got str"),
    (lambda: BoxModel().characteristic_place(30e3), ValueError,
     r"frequency must lie within the natural-frequency map, \[134\.759, 20000\] Hz"),
    (lambda: BoxModel().characteristic_place(100.0), ValueError,
     r"frequency must lie within the natural-frequency map"),
    (lambda: BoxModel().characteristic_place(True), TypeError, r"frequency must be a real"),
], ids=["stiffness-x", "damping-x", "natural_frequency-x", "bm_impedance-x",
        "bm_impedance-frequency", "place-above-base", "place-below-apex", "place-bool"])
def test_methods_reject_bad_input(call, error, pattern):
    with pytest.raises(error, match=pattern):
        call()


def test_characteristic_place_spans_the_cochlea():
    m = BoxModel()
    f_base = m.omega_base / (2 * math.pi)
    # the ends of the map: exactly 0 and L (clipped round-off)
    assert m.characteristic_place(f_base) == 0.0
    assert m.characteristic_place(f_base * math.exp(-m.length / m.length_scale)) == \
        pytest.approx(m.length, rel=1e-12)


def test_scalar_position_gives_a_scalar():
    assert np.shape(BoxModel().stiffness(0.01)) == ()
    assert BoxModel().stiffness([0.01]).shape == (1,)


@pytest.mark.parametrize("call, error, pattern", [
    (lambda: validation.check_real("tol", "1"), TypeError, r"tol must be a finite real number"),
    (lambda: validation.check_real("tol", -1.0, 0.0), ValueError, r"tol must be >= 0\.0, got"),
    (lambda: validation.check_real("p", 0.6, high=0.5), ValueError, r"p must be <= 0\.5, got"),
    (lambda: validation.check_integer("n", np.int64(-1), 0), ValueError,
     r"n must be an integer >= 0, got np\.int64\(-1\)"),
    (lambda: validation.check_integer("n", True), TypeError, r"n must be an integer, got bool"),
    (lambda: validation.check_index("n", 5, 5), ValueError, r"n must be an integer in \[0, 4\]"),
    (lambda: validation.check_instance("mesh", 3, BoxModel), TypeError,
     r"mesh must be a BoxModel, got int 3"),
    (lambda: validation.check_array("v", [[1.0], [1.0, 2.0]]), TypeError,
     r"v must be a real array, got"),
    (lambda: validation.check_array("v", [1 + 1j]), TypeError,
     r"v must be a real array, got an array of complex128"),
    (lambda: validation.check_array("v", [True]), TypeError, r"v must be a real array"),
    (lambda: validation.check_array("v", [1.0, np.inf]), ValueError, r"v must be finite"),
    (lambda: validation.check_array("v", np.ones(3), ndim=2), ValueError,
     r"v must be a 2D array, got shape \(3,\)"),
    (lambda: validation.check_frequency(float("inf")), ValueError,
     r"frequency must be finite and > 0 Hz, got inf"),
    (lambda: validation.check_positions([]), ValueError, r"x must hold at least one position"),
    (lambda: validation.check_positions(np.ones((2, 2))), ValueError,
     r"x must be a scalar or a 1D array"),
], ids=["real-type", "real-low", "real-high", "int-low", "int-bool", "index", "instance",
        "array-ragged", "array-complex", "array-bool", "array-inf", "array-ndim",
        "frequency-inf", "positions-empty", "positions-2d"])
def test_shared_checks(call, error, pattern):
    with pytest.raises(error, match=pattern):
        call()
