"""The mismatch study's wells (Table 4), shared by its two protocols (:mod:`cosim.studies.mismatch.paper`, the
paper's, and :mod:`cosim.studies.mismatch.user`): the paper's figures and the perturbed well run k assumes at
disturbance d.

Every assumed parameter (:data:`PERTURBED`) is multiplied by its own factor 1 + u, u ~ U[-d, d],
drawn from the generator seeded by (seed, d in %, run): run k assumes the same well in both protocols.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from estimators.well import Survey, Well

#: What is perturbed, for the record (see :func:`perturbed_well`).
PERTURBED = (
    "section length, youngs_modulus, density, area, damping",
    "bha mass",
    "bit radius, zeta, omega",
    "survey inclinations",
    "mud density",
)
#: Table 4 of the paper (sandstone, eps 57 MPa): d -> algorithm -> (mean, std), MPa.
PAPER_TABLE4 = {
    0.1: {"swd": (54.7, 2.47), "direct": (51.6, 6.0), "ml": (57.5, 7.6)},
    0.2: {"swd": (53.7, 10.7), "direct": (50.0, 12.5), "ml": (57.5, 17.0)},
    0.3: {"swd": (48.9, 11.0), "direct": (46.1, 18.0), "ml": (58.4, 21.0)},
}


def perturbed_well(well: Well, disturbance: float, rng: np.random.Generator) -> Well:
    """The well with each assumed parameter times 1 + u, u ~ U[-disturbance, disturbance], independently."""

    def factor() -> float:
        return 1.0 + rng.uniform(-disturbance, disturbance)

    sections = tuple(
        replace(
            s,
            length=s.length * factor(),
            youngs_modulus=s.youngs_modulus * factor(),
            density=s.density * factor(),
            area=s.area * factor(),
            damping=s.damping * factor(),
        )
        for s in well.sections
    )
    inclination = tuple(min(theta * factor(), np.pi) for theta in well.survey.inclination)
    bit = replace(
        well.bit, radius=well.bit.radius * factor(), zeta=well.bit.zeta * factor(), omega=well.bit.omega * factor()
    )
    return replace(
        well,
        sections=sections,
        survey=Survey(well.survey.md, inclination),
        bha=replace(well.bha, mass=well.bha.mass * factor()),
        bit=bit,
        mud_density=well.mud_density * factor(),
    )


def perturbation(well: Well, disturbance: float, seed: int, run: int) -> Well:
    """Run ``run``'s perturbed well at ``disturbance`` (the same for all three algorithms)."""
    return perturbed_well(well, disturbance, np.random.default_rng((seed, round(100 * disturbance), run)))
