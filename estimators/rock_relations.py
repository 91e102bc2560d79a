"""Empirical rock relations of the paper's Algorithm 1 (section 5.1.1), in SI at the API.

* (29) Richard and Dagrain: eps ~ UCS (eps expressed as a stress; J/cm^3 = MPa).
* (30) Sharma and Singh: UCS = 0.0642 Vp - 117.99, UCS in MPa, Vp in m/s.
* (31) = (29) + (30): eps = 0.0642 Vp - 117.99 (MPa, Vp in m/s).
* Gardner: rho_f = 1.74 Vp^0.25, rho_f in g/cm^3 **with Vp in km/s** (the paper
  prints it with Vp in m/s, which gives 11.6 g/cm^3 for sand; with km/s it gives
  2.07, 2.23 and 2.56 g/cm^3 for the paper's sand, sandstone and granite, against the
  quoted 2.0, 2.2 and 2.7).

Everything here takes and returns SI: eps and UCS in Pa, Vp in m/s, rho in kg/m^3.
(31) is an empirical fit: at the paper's own Vp it gives 10.4, 56.0 and 178.0 MPa
where the paper quotes 11, 57 and 175 MPa, and it is negative below
Vp = 117.99/0.0642 = 1838 m/s.
"""

from __future__ import annotations

import numpy as np

#: Slope of (30), Pa per (m/s).
UCS_SLOPE = 0.0642e6
#: Intercept of (30), Pa.
UCS_INTERCEPT = -117.99e6
#: Gardner's coefficient: rho = 1740 kg/m^3 * (Vp / 1000 m/s)^0.25.
GARDNER_COEFFICIENT = 1740.0
GARDNER_EXPONENT = 0.25
GARDNER_REFERENCE_VP = 1000.0


def ucs_from_vp(vp: float | np.ndarray) -> np.ndarray:
    """Uniaxial compressive strength (Pa) from the P-wave velocity Vp (m/s), eq. (30)."""
    return UCS_SLOPE * np.asarray(vp, dtype=float) + UCS_INTERCEPT


def intrinsic_energy_from_vp(vp: float | np.ndarray) -> np.ndarray:
    """Intrinsic specific energy eps (Pa) from Vp (m/s), eq. (31): eps = UCS (29) of (30)."""
    return ucs_from_vp(vp)


def vp_from_intrinsic_energy(intrinsic_energy: float | np.ndarray) -> np.ndarray:
    """Vp (m/s) from eps (Pa): the inverse of (31)."""
    return (np.asarray(intrinsic_energy, dtype=float) - UCS_INTERCEPT) / UCS_SLOPE


def formation_density(vp: float | np.ndarray) -> float | np.ndarray:
    """Formation density rho_f (kg/m^3) from Vp (m/s): Gardner, 1.74 (Vp/(km/s))^0.25 g/cm^3.

    Works on floats, numpy arrays and CasADi expressions (the SWD fit differentiates it).
    """
    return GARDNER_COEFFICIENT * (vp / GARDNER_REFERENCE_VP) ** GARDNER_EXPONENT
