"""The in-vacuo orthotropic BM strip: WFE against the closed form, converging."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cochlea import elements, plate_strip

D, M, B = 1e-9, 0.2, 0.3e-3                                # N m, kg/m², m
CUT_ON = (math.pi / B) ** 2 * math.sqrt(D / M) / (2 * math.pi)   # Hz, first radial mode


def strip(ratio):
    return plate_strip.PlateStrip(ratio, B, M, D)


@pytest.mark.parametrize("ratio", [0.1, 1.0])
@pytest.mark.parametrize("multiple", [0.5, 2.0])           # evanescent / propagating
def test_wfe_strip_converges_to_the_closed_form(ratio, multiple):
    f = multiple * CUT_ON
    exact = plate_strip.closed_form(strip(ratio), f)[0]
    errors = []
    for ny in (4, 8, 16):
        k = plate_strip.wavenumbers(strip(ratio), f, n_elements=ny, length=B / (2 * ny))
        errors.append(np.abs(k / exact - 1).min())
    # observed 0.8e-3 to 1.4e-3 at 16 elements, each halving of the elements dividing the
    # error by 3.4 to 3.9 (the non-conforming ACM plate's second order): bounds 2e-3, 3x
    assert errors[-1] < 2e-3, errors
    assert all(a > 3 * b for a, b in zip(errors, errors[1:], strict=False)), errors


def test_propagating_wave_is_forward_and_real():
    k = plate_strip.wavenumbers(strip(1.0), 2 * CUT_ON)
    exact = plate_strip.closed_form(strip(1.0), 2 * CUT_ON)[0]
    nearest = k[np.argmin(np.abs(k - exact))]
    assert nearest.real > 0 and abs(nearest.imag) < 1e-6 * abs(nearest)   # undamped


def test_isotropic_limit_is_the_package_plate():
    k, m = plate_strip.orthotropic_plate(1e-4, 0.75e-4, 1.0)
    k0, m0 = elements.acm_plate(1e-4, 0.75e-4)
    np.testing.assert_allclose(k, k0, rtol=1e-12, atol=1e-12 * np.abs(k0).max())
    np.testing.assert_allclose(m, m0, rtol=1e-12)


@pytest.mark.parametrize("ratio, err", [(-0.1, ValueError), (math.nan, ValueError),
                                        (math.inf, ValueError), ("1", TypeError)])
def test_bad_ratio(ratio, err):
    with pytest.raises(err, match="ratio"):
        strip(ratio)
    with pytest.raises(err, match="ratio"):
        plate_strip.orthotropic_plate(1e-4, 1e-4, ratio)


@pytest.mark.parametrize("field", ["ratio", "bm_width", "mass", "bending"])
@pytest.mark.parametrize("value, err", [(0.0, ValueError), (-1.0, ValueError),
                                        (math.nan, ValueError), (None, TypeError)])
def test_bad_strip_field_raises_naming_it(field, value, err):
    fields = {"ratio": 1.0, "bm_width": B, "mass": M, "bending": D} | {field: value}
    with pytest.raises(err, match=rf"^{field} must be"):
        plate_strip.PlateStrip(**fields)


def test_the_strip_is_the_model_argument():
    with pytest.raises(TypeError, match="strip must be a PlateStrip"):
        plate_strip.wavenumbers(1.0, 1e3)
    with pytest.raises(TypeError, match="strip must be a PlateStrip"):
        plate_strip.closed_form(1.0, 1e3)
    assert strip(1.0).cut_on == pytest.approx(CUT_ON, rel=1e-15)
