"""What the DrillString model models, what it does not, where it is valid, and what its grid
does: the "Capabilities" and "Limits" parts of the FMU's ``documentation/index.html`` (plain
text; the variables' own ranges come from the variable table). Keep it beside the model: it
changes with it.

The optional physics follows from the variable table: each :class:`Capability` names the
variables that carry it, and is stated as modelled when the table has all of them, as a limit
("does not model") otherwise (:func:`capabilities`, :func:`limits`), so that the page cannot
deny what the FMU has, nor claim what it lacks.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from fmu_models.drillstring.variables import (
    CFL_WARNING,
    MAX_CELLS,
    MAX_SECTIONS,
    MAX_SURVEY_POINTS,
    VARIABLES,
)
from fmu_models.variable_table import MAX_INPUT_ORDER, MAX_INTERNAL_STEPS


@dataclass(frozen=True)
class Capability:
    """An optional part of the physics (docs/model.md, section 7), present when the variable
    table has every one of ``variables``. ``keyword`` is the word a one-line description of the
    FMU must carry when it is present (``pyproject.toml``'s, the model description's)."""

    keyword: str
    variables: tuple[str, ...]
    modelled: str  # what the FMU does, when present
    absent: str  # the limit, when the table lacks it


CAPABILITIES: tuple[Capability, ...] = (
    Capability(
        "torsion",
        (
            "torsion",
            "top_drive_speed",
            "top_drive_inertia",
            "top_drive_kp",
            "top_drive_ki",
            "bha_inertia",
            "section[1].shear_modulus",
            "section[1].polar_moment",
            "top_torque",
            "bit_torque",
            "torque_on_bit",
        ),
        "Torsion (torsion = true, paper section 7.2): torsional waves on a characteristic grid of their own "
        "with the same time step (section[i].shear_modulus, polar_moment, torsional_damping; "
        "section[i].torsional_cells), a rotary top drive turned by a PI speed controller towards "
        "top_drive_speed, the BHA's rotary inertia, and the torque on bit of Detournay and Defourny (1992). "
        "With torsion = false the FMU is the paper's axial model, the bit turning at bit_omega.",
        "No torsion: the bit turns at the input bit_omega.",
    ),
    Capability(
        "friction",
        (
            "side_friction_static",
            "side_friction_kinetic",
            "side_friction_velocity",
            "section[1].outer_radius",
            "side_friction_dissipation",
        ),
        "Coulomb side friction of the string on the borehole wall (paper section 7.1, eqs. 44-45): the "
        "soft-string contact force of the node's own weight and tension in the survey's plane, kinetic above "
        "side_friction_velocity, static (the node sticks) at and below it; axial, and rotary with torsion.",
        "No friction or side force between the string and the wellbore (the survey enters through the axial "
        "weight only).",
    ),
    Capability(
        "lift-off",
        ("bit_on_bottom", "torsion"),
        "With torsion, the bit sticks (weight and torque held by the rock, set-valued) and lifts off the hole "
        "bottom when the string pulls harder than the BHA weighs (bit_on_bottom = 0), landing where the hole "
        "ends. Without torsion the bit law is linear (eq. 8) and has no lift-off: if the bit velocity turns "
        "negative the bit pulls on the rock; keep the bit drilling (bit_velocity > 0) or turn the torsion on.",
        "No lift-off: the bit law is linear (eq. 8); if the bit velocity turns negative the bit pulls on the "
        "rock and the weight on bit falls below the friction weight, even below zero.",
    ),
    Capability(
        "regenerative",
        (
            "bit_law",
            "bit_blades",
            "bit_contact_stress",
            "bit_wear_flat_length",
            "bit_friction_coefficient",
            "bit_geometry",
        ),
        "With torsion, the regenerative bit law (bit_law = 1; Aarsnes and van de Wouw 2019): each of bit_blades "
        "blades cuts the depth the bit advanced since the previous blade passed (a delay of one blade angle), "
        "with the wear flats' contact (bit_contact_stress, bit_wear_flat_length) full while drilling and partial "
        "at rest, and their friction (bit_friction_coefficient, bit_geometry); the bit bounces off the surface "
        "it cut, sticks, and does not cut while turning backward.",
        "No regenerative (delayed) depth of cut: the bit law is rate-independent.",
    ),
    Capability(
        "hook speed",
        (
            "top_boundary",
            "top_velocity_setpoint",
            "hook_force",
            "top_drive_mode",
            "top_drive_torque_max",
            "top_drive_power_max",
        ),
        "The axial top takes the imposed force top_force or, with top_boundary = 1, the imposed hook speed "
        "top_velocity_setpoint (hook_force is then the reaction); with top_drive_mode = 1 the top drive's speed "
        "is imposed too, else its PI motor is limited by top_drive_torque_max and top_drive_power_max.",
        "The axial top is force-driven (top_force); the top drive's motor has no torque limit.",
    ),
)

#: Real limits whatever the table has (docs/model.md, "Left out").
_NOT_MODELLED = (
    "No lateral vibration; the BHA's wall contact (bha_wall_contact) has the soft-string force of its "
    "weight at the bit's inclination only (no BHA length, no curvature under it).",
    "The bit cuts only while turning forward (turning backward it only rubs); the regenerative bit law needs torsion.",
    "An imposed hook speed acts on the string top rigidly or through a drawworks line and block "
    "(drawworks_stiffness, drawworks_mass): no drawworks motor or brake; the steady start ignores the top "
    "drive's torque and power limits.",
    "The string length is fixed during a run: the hole depth the bit drills is not added to the string, "
    "and the survey does not move with the bit.",
    "The mud acts through buoyancy only (no hydraulic drag, no pressure pulses); each section is linear "
    "elastic with viscous damping k v.",
)

_VALID_RANGES = (
    f"1 to {MAX_SECTIONS} sections, 1 to {MAX_SURVEY_POINTS} survey points with strictly increasing "
    f"measured depth and inclinations from 0 to pi rad, cells from n_sections to {MAX_CELLS} (and enough "
    "that every section has a cell at the common time step: initialization says when they are too few); "
    "lengths, Young's moduli, densities, areas, the BHA mass, the bit radius and zeta strictly positive; damping, "
    "mud density (below every section's density), gravity and the friction weight at least 0; bit_omega "
    "> 0 and rock_intrinsic_energy >= 0 at every internal step.",
    "Values each in range can still combine beyond the range of a double (a travel time, an impedance, "
    "a weight): initialization then fails with a message naming the quantity, and an output that is not "
    "finite is an error, never a returned number. A bad value or call returns fmi2Error / fmi3Error with "
    "a logged message naming the variable or the call.",
    "The steady state the FMU starts from (unless start_at_rest) needs something to resist the motion: "
    "rock_intrinsic_energy > 0 or some damping; initialization refuses a start with neither.",
)

_GRID = (
    "The state lives on a characteristic grid: one internal time step dt (the calculated parameter "
    "time_step) for all sections, with Courant number CFL = c dt / dx = 1 in one section (exact "
    "transport) and the largest CFL <= 1 the section lengths and wave speeds allow in the others "
    "(section[i].cfl, section[i].cells). Where CFL < 1 the foot of a characteristic is interpolated linearly "
    "between the two nodes around it (first-order upwind, adding a numerical diffusion c dx (1 - CFL) / 2 in "
    "that section); on the torsional grid by the quadratic through its node and the node's two neighbours "
    "(Lax-Wendroff, second order; linearly at and next to the top, the junctions and the bit); a "
    f"warning is logged below CFL {CFL_WARNING:g}. Damping and the bit balance are integrated by the trapezoidal rule "
    "(second order in dt); steady states are kept to round-off.",
    "doStep computes every internal step up to the communication point (its cost grows with cells times "
    f"the step size over dt; at most 2^{MAX_INTERNAL_STEPS.bit_length() - 1} internal steps from the start "
    "time), each with the inputs at its end: held over the communication step, or extrapolated with the "
    f"FMI 2 input derivatives (orders 1 to {MAX_INPUT_ORDER}); FMI 3 inputs are held. Outputs between "
    "internal steps are interpolated linearly between the last step and the next.",
    "A serialized FMU state restores only into a build with the same state fingerprint (the sources and "
    "the variable table; the start values may differ) on a machine with the same byte order.",
)


def present(capability: Capability, names: Iterable[str] | None = None) -> bool:
    """Whether the variable table (or the variable ``names`` given) has every variable of ``capability``."""
    have = {v.name for v in VARIABLES} if names is None else set(names)
    return set(capability.variables) <= have


def capabilities(names: Iterable[str] | None = None) -> tuple[str, ...]:
    """The paragraphs of what the model does beyond the paper's axial model, one per capability the
    variable table (or ``names``) has."""
    names = None if names is None else tuple(names)
    return tuple(c.modelled for c in CAPABILITIES if present(c, names))


def limits(names: Iterable[str] | None = None) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """(heading, paragraphs) of the limits, in the order shown: what the model does not model (the
    capabilities the table, or ``names``, lacks, then the real limits), its valid ranges, its grid."""
    names = None if names is None else tuple(names)
    missing = tuple(c.absent for c in CAPABILITIES if not present(c, names))
    return (
        ("What it does not model", missing + _NOT_MODELLED),
        ("Valid ranges", _VALID_RANGES),
        ("Grid and time step", _GRID),
    )
