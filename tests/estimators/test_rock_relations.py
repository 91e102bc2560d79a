"""Rock relations (29)-(31) and Gardner's density, in SI."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.scenarios.loader import paper_rocks
from estimators.rock_relations import (
    formation_density,
    intrinsic_energy_from_vp,
    ucs_from_vp,
    vp_from_intrinsic_energy,
)


def test_ucs_and_intrinsic_energy_in_pascal() -> None:
    assert ucs_from_vp(2000.0) == pytest.approx((0.0642 * 2000.0 - 117.99) * 1e6)
    # (31) written out: eps = 0.0642 Vp - 117.99 MPa at Vp = 2710 m/s, 173.982 - 117.99 = 55.992 MPa
    assert intrinsic_energy_from_vp(2710.0) == pytest.approx(55.992e6, rel=1e-12)
    assert intrinsic_energy_from_vp(1838.0) == pytest.approx((0.0642 * 1838.0 - 117.99) * 1e6)


@pytest.mark.parametrize("rock, expected_mpa", [("sand", 10.41), ("sandstone", 55.992), ("granite", 177.972)])
def test_paper_rocks(rock: str, expected_mpa: float) -> None:
    """(31) at the paper's Vp; the paper quotes 11, 57, 175 MPa (the fit's own scatter)."""
    eps = float(intrinsic_energy_from_vp(paper_rocks()[rock].vp))
    assert eps == pytest.approx(expected_mpa * 1e6, abs=1.0)
    assert abs(eps - paper_rocks()[rock].intrinsic_energy) < 0.06 * paper_rocks()[rock].intrinsic_energy


def test_inverse() -> None:
    vp = np.array([1900.0, 2710.0, 6000.0])
    np.testing.assert_allclose(vp_from_intrinsic_energy(intrinsic_energy_from_vp(vp)), vp, rtol=1e-14)
    assert vp_from_intrinsic_energy(0.0) == pytest.approx(117.99 / 0.0642)


def test_gardner_density_with_vp_in_km_per_s() -> None:
    for rock in paper_rocks().values():
        assert formation_density(rock.vp) == pytest.approx(1740.0 * (rock.vp / 1000.0) ** 0.25)
        assert abs(formation_density(rock.vp) - rock.density) < 0.06 * rock.density
