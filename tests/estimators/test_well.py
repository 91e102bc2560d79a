"""estimators.well: the wave properties of a section, the survey's depth integral, the steady balance, the checks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from estimators.well import Section, Survey
from scenario_helpers import paper_well


def test_a_sections_waves_follow_from_its_modulus_density_and_area():
    """c = sqrt(E / rho), Z = A sqrt(E rho) = A E / c, travel time L / c (steel: c about 5 km/s)."""
    section = Section("pipe", length=1000.0, youngs_modulus=2.0e11, density=8000.0, area=3.0e-3, damping=0.1)
    assert section.wave_speed == pytest.approx(5000.0)
    assert section.impedance == pytest.approx(section.area * section.youngs_modulus / section.wave_speed)
    assert section.travel_time == pytest.approx(0.2)
    assert section.mass_per_length == pytest.approx(24.0)


def test_the_surveys_cos_integral_is_the_quadrature_of_its_inclination():
    """I(x) = integral_0^x cos(theta(s)) ds, theta linear between points and constant outside them."""
    survey = Survey.from_degrees([100.0, 800.0, 1500.0], [0.0, 40.0, 85.0])
    for x in (50.0, 100.0, 450.0, 1200.0, 2000.0):
        expected, _ = quad(
            lambda s: math.cos(float(survey.inclination_at(s))), 0.0, x, points=[100.0, 800.0, 1500.0], limit=200
        )
        assert float(survey.cos_integral(x)) == pytest.approx(expected, rel=1e-10)


def test_steady_top_force_inverts_steady_velocity():
    well = paper_well()
    for velocity in (0.001, 0.01, 0.05):
        top_force = well.steady_top_force(velocity, 57e6)
        assert well.steady_velocity(top_force, 57e6) == pytest.approx(velocity, rel=1e-12)


def test_the_steady_force_at_the_top_is_the_top_force():
    well = paper_well()
    assert np.ravel(well.steady_force(0.0, 5e4, 57e6))[0] == pytest.approx(5e4)


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Section("pipe", -1.0, 2e11, 8000.0, 3e-3, 0.1), "section 'pipe'.length"),
        (lambda: Section("pipe", 10.0, 2e11, 8000.0, 3e-3, 0.1, shear_modulus=3e11), "section 'pipe'.shear_modulus"),
        (lambda: Survey((0.0, 0.0), (0.0, 0.1)), "survey.md[1]"),
        (lambda: Survey((0.0,), (4.0,)), "survey.inclination[0]"),
    ],
)
def test_a_bad_field_is_named_with_its_value_and_range(build, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace(".", r"\.")) as error:
        build()
    assert len(str(error.value).splitlines()) == 1
