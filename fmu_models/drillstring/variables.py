"""The DrillString FMU's variables: the single source of truth.

Both the C side (value references, names, causalities, start values, in the
generated header ``model_variables.h``) and ``modelDescription.xml`` are generated
from :data:`VARIABLES` by :mod:`fmu_models.generate`, so the two cannot drift apart.

Start values here are valid placeholders (one vertical 1000 m steel section, no mud,
no applied force), not a drilling case: the case an FMU starts from is given by
whoever builds it (``fmu_models.build.build_fmu(start_values=...)``; the project's
default FMU takes the paper's case from its default scenario). Table slots a case
does not use keep these placeholders. Units are SI; ``display_unit`` only changes how
a tool shows a value.

Value references as every model's (:mod:`fmu_models.variable_table`), in the order below.
Arrays (``section[i].length``, ``survey[j].md``) are contiguous.
"""

from __future__ import annotations

import math

from fmu_models.variable_table import Variable

MODEL_IDENTIFIER = "DrillString"
#: The sizes of the tables (section[1..MAX_SECTIONS], survey[1..MAX_SURVEY_POINTS]) and the most
#: grid cells; the C code and every Python check read them from here (the generated header's DS_MAX_*).
MAX_SECTIONS = 8
MAX_SURVEY_POINTS = 64
MAX_CELLS = 200_000
#: A section whose Courant number c dt/dx is below this is reported at initialization (a warning:
#: its waves are diffused; the generated header's DS_CFL_WARNING).
CFL_WARNING = 0.9
#: Placeholder start values of every section slot: length m, E Pa, rho kg/m3, A m2, k 1/s.
_PLACEHOLDER_SECTION = (1000.0, 2.0e11, 8000.0, 3.5e-3, 0.0)
#: Placeholder survey: vertical, points 100 m apart (only the first n_survey are used).
_PLACEHOLDER_SURVEY_SPACING = 100.0

#: Units used by the variables: name -> (base-unit exponents, optional display unit (name, factor)).
UNITS: dict[str, tuple[dict[str, int], tuple[str, float] | None]] = {
    "N": ({"kg": 1, "m": 1, "s": -2}, None),
    "Pa": ({"kg": 1, "m": -1, "s": -2}, ("MPa", 1e-6)),
    "J": ({"kg": 1, "m": 2, "s": -2}, None),
    "m": ({"m": 1}, None),
    "m/s": ({"m": 1, "s": -1}, None),
    "m/s2": ({"m": 1, "s": -2}, None),
    "m2": ({"m": 2}, None),
    "kg": ({"kg": 1}, None),
    "kg/m3": ({"kg": 1, "m": -3}, None),
    "1/s": ({"s": -1}, None),
    "s": ({"s": 1}, None),
    "rad": ({"rad": 1}, ("deg", 57.29577951308232)),
    "rad/s": ({"rad": 1, "s": -1}, None),
    "m/rad": ({"m": 1, "rad": -1}, None),
    "m4": ({"m": 4}, None),
    "N.m": ({"kg": 1, "m": 2, "s": -2}, None),
    "kg.m2": ({"kg": 1, "m": 2}, None),
    "N.m.s/rad": ({"kg": 1, "m": 2, "s": -1, "rad": -1}, None),
    "N.m/rad": ({"kg": 1, "m": 2, "s": -2, "rad": -1}, None),
    "N/m": ({"kg": 1, "s": -2}, None),
    "W": ({"kg": 1, "m": 2, "s": -3}, None),
    "1": ({}, None),
}

_SECTION_FIELDS = (
    ("length", "LENGTH", "m", "length of the section along the string (> 0)"),
    ("youngs_modulus", "YOUNGS_MODULUS", "Pa", "Young's modulus E (> 0)"),
    ("density", "DENSITY", "kg/m3", "density of the pipe steel rho (> 0)"),
    ("area", "AREA", "m2", "cross-section area A of the steel (> 0)"),
    ("damping", "DAMPING", "1/s", "viscous damping k (term -k v in eq. 4)"),
)
#: Placeholders of the torsion fields: G = E/(2 (1 + 0.3)) Pa, J m4 and r_o m of a 5 in pipe of the
#: placeholder's area, k_t 1/s.
_PLACEHOLDER_TORSION_SECTION = (2.0e11 / 2.6, 1.21632e-5, 0.0, 0.0635)
_TORSION_SECTION_FIELDS = (
    ("shear_modulus", "SHEAR_MODULUS", "Pa", "shear modulus G (torsion; 0 < G <= E)"),
    ("polar_moment", "POLAR_MOMENT", "m4", "polar moment of area J of the steel (torsion; > 0)"),
    ("torsional_damping", "TORSIONAL_DAMPING", "1/s", "viscous torsional damping k_t (term -k_t Omega)"),
    ("outer_radius", "OUTER_RADIUS", "m", "outer radius r_o (> 0): where the string touches the borehole wall"),
)


def _section_variables(fields, placeholders) -> list[Variable]:
    out = []
    for (field, c_stem, unit, text), placeholder in zip(fields, placeholders, strict=True):
        for i in range(MAX_SECTIONS):
            out.append(
                Variable(
                    f"section[{i + 1}].{field}",
                    "Real",
                    "parameter",
                    "fixed",
                    placeholder,
                    f"Section {i + 1} (from the top): {text}",
                    f"SECTION_{c_stem}",
                    unit=unit,
                    minimum=0.0,
                    array_description=f"Section i (from the top): {text}",
                )
            )
    return out


def _survey_variables() -> list[Variable]:
    md, inc = [], []
    for j in range(MAX_SURVEY_POINTS):
        md.append(
            Variable(
                f"survey[{j + 1}].md",
                "Real",
                "parameter",
                "fixed",
                _PLACEHOLDER_SURVEY_SPACING * j,
                f"Survey point {j + 1}: measured depth (strictly increasing over the first n_survey points)",
                "SURVEY_MD",
                unit="m",
                minimum=0.0,
                array_description="Survey point j: measured depth (strictly increasing over the first n_survey points)",
            )
        )
        inc.append(
            Variable(
                f"survey[{j + 1}].inclination",
                "Real",
                "parameter",
                "fixed",
                0.0,
                f"Survey point {j + 1}: inclination from vertical (linear in md between points)",
                "SURVEY_INCLINATION",
                unit="rad",
                display_unit="deg",
                minimum=0.0,
                maximum=math.pi,
                array_description="Survey point j: inclination from vertical (linear in md between points)",
            )
        )
    return md + inc


#: Paper section 7 (docs/model.md): torsion, Coulomb side friction, top drive, bit torque, lift-off.
#: Appended after the axial variables so that those keep their value references.
_SECTION_7 = (
    Variable(
        "top_drive_speed",
        "Real",
        "input",
        "continuous",
        6.0,
        "Top-drive speed setpoint of the PI controller (torsion only)",
        "TOP_DRIVE_SPEED",
        unit="rad/s",
        minimum=0.0,
    ),
    Variable(
        "top_torque",
        "Real",
        "output",
        "continuous",
        None,
        "Torque tau(t,0) the top drive applies to the string, positive in the drilling direction (0 without torsion)",
        "TOP_TORQUE",
        unit="N.m",
    ),
    Variable(
        "top_angular_velocity",
        "Real",
        "output",
        "continuous",
        None,
        "Angular velocity Omega(t,0) of the top drive and the string top (0 without torsion)",
        "TOP_ANGULAR_VELOCITY",
        unit="rad/s",
    ),
    Variable(
        "bit_torque",
        "Real",
        "output",
        "continuous",
        None,
        "String torque at the bit end tau(t,L), the torque the string transmits to the BHA (not the "
        "torque on bit; 0 without torsion)",
        "BIT_TORQUE",
        unit="N.m",
    ),
    Variable(
        "bit_angular_velocity",
        "Real",
        "output",
        "continuous",
        None,
        "Bit (BHA) angular velocity Omega(t,L); without torsion the input bit_omega",
        "BIT_ANGULAR_VELOCITY",
        unit="rad/s",
    ),
    Variable(
        "torque_on_bit",
        "Real",
        "output",
        "continuous",
        None,
        "Torque on bit T_b = a^2 eps d/2 + bit_mu_gamma a w_f/2 (Detournay and Defourny 1992) while "
        "drilling; the holding torque while the bit sticks; 0 off bottom. Without torsion the law's torque "
        "at the imposed bit_omega, which acts on nothing",
        "TORQUE_ON_BIT",
        unit="N.m",
    ),
    Variable(
        "bit_on_bottom",
        "Real",
        "output",
        "discrete",
        None,
        "1 while the bit is on the hole bottom, 0 while it is lifted off (torsion only; always 1 without torsion)",
        "BIT_ON_BOTTOM",
        unit="1",
    ),
    Variable(
        "damping_dissipation",
        "Real",
        "output",
        "continuous",
        None,
        "Energy dissipated by the viscous damping of the string (axial and torsional) since the start",
        "DAMPING_DISSIPATION",
        unit="J",
    ),
    Variable(
        "side_friction_dissipation",
        "Real",
        "output",
        "continuous",
        None,
        "Energy dissipated by the Coulomb side friction against the borehole wall since the start, with the "
        "strain energy the kept force of a motion the wall holds still changes (of either sign: while motions "
        "are held it can fall in a step; docs: Side friction)",
        "SIDE_FRICTION_DISSIPATION",
        unit="J",
    ),
    Variable(
        "bit_dissipation",
        "Real",
        "output",
        "continuous",
        None,
        "Work done by the bit on the rock since the start: weight on bit times axial velocity, and with "
        "torsion torque on bit times angular velocity (without torsion the bit's rotation at bit_omega is "
        "imposed and its torque does no work in the model)",
        "BIT_DISSIPATION",
        unit="J",
    ),
    *_section_variables(_TORSION_SECTION_FIELDS, _PLACEHOLDER_TORSION_SECTION),
    Variable(
        "side_friction_static",
        "Real",
        "parameter",
        "fixed",
        0.0,
        "Static side-friction coefficient mu_s: radius mu_s F_N of the static disk (eq. 45)",
        "SIDE_FRICTION_STATIC",
        unit="1",
        minimum=0.0,
    ),
    Variable(
        "side_friction_kinetic",
        "Real",
        "parameter",
        "fixed",
        0.0,
        "Kinetic side-friction coefficient mu_k (eq. 44), at most side_friction_static",
        "SIDE_FRICTION_KINETIC",
        unit="1",
        minimum=0.0,
    ),
    Variable(
        "side_friction_velocity",
        "Real",
        "parameter",
        "fixed",
        0.25,
        "Sliding speed v_c at and below which the static coefficient applies (eq. 44)",
        "SIDE_FRICTION_VELOCITY",
        unit="m/s",
        minimum=0.0,
    ),
    Variable(
        "top_drive_inertia",
        "Real",
        "parameter",
        "fixed",
        1000.0,
        "Rotary inertia of the top drive (torsion only; > 0)",
        "TOP_DRIVE_INERTIA",
        unit="kg.m2",
        minimum=0.0,
    ),
    Variable(
        "top_drive_kp",
        "Real",
        "parameter",
        "fixed",
        2000.0,
        "Proportional gain of the top-drive speed controller (torsion only)",
        "TOP_DRIVE_KP",
        unit="N.m.s/rad",
        minimum=0.0,
    ),
    Variable(
        "top_drive_ki",
        "Real",
        "parameter",
        "fixed",
        1000.0,
        "Integral gain of the top-drive speed controller (torsion only)",
        "TOP_DRIVE_KI",
        unit="N.m/rad",
        minimum=0.0,
    ),
    Variable(
        "bha_inertia",
        "Real",
        "parameter",
        "fixed",
        10.0,
        "Rotary inertia I_b of the lumped BHA about the string axis (torsion only; > 0)",
        "BHA_INERTIA",
        unit="kg.m2",
        minimum=0.0,
    ),
    Variable(
        "bit_mu_gamma",
        "Real",
        "parameter",
        "fixed",
        0.6,
        "Bit friction number mu gamma of the torque on bit (Detournay and Defourny 1992; torsion only)",
        "BIT_MU_GAMMA",
        unit="1",
        minimum=0.0,
    ),
    Variable(
        "torsional_travel_time",
        "Real",
        "calculatedParameter",
        "fixed",
        None,
        "One-way torsional travel time sum(length_i/sqrt(G_i/rho_i)) from top to bit (0 without torsion)",
        "TORSIONAL_TRAVEL_TIME",
        unit="s",
        initial="calculated",
    ),
    *[
        Variable(
            f"section[{i + 1}].torsional_cfl",
            "Real",
            "calculatedParameter",
            "fixed",
            None,
            f"Torsional Courant number sqrt(G/rho) dt/dx_t of section {i + 1} on its torsional grid (0 without "
            "torsion or for an unused section)",
            "SECTION_TORSIONAL_CFL",
            unit="1",
            initial="calculated",
            array_description="Torsional Courant number sqrt(G/rho) dt/dx_t of section i on its "
            "torsional grid (0 without torsion or for an unused section)",
        )
        for i in range(MAX_SECTIONS)
    ],
    Variable(
        "torsion",
        "Boolean",
        "parameter",
        "fixed",
        False,
        "Simulate the torsion (paper section 7.2): the bit speed is then the string's, the top drive a "
        "PI-controlled inertia, the bit sticks and lifts off; false: the axial model with the bit speed "
        "bit_omega",
        "TORSION",
    ),
)

#: The regenerative bit law (Aarsnes and van de Wouw 2019), the velocity-imposed top, the top
#: drive's imposed speed and torque limit (docs/model.md, "The regenerative bit law", "The top").
#: Appended after section 7 so that every earlier variable keeps its value reference.
_BIT_LAW_AND_TOPS = (
    Variable(
        "top_velocity_setpoint",
        "Real",
        "input",
        "continuous",
        0.0,
        "Hook speed v(t,0) imposed at the top when top_boundary = 1 (velocity), positive downward; "
        "ignored with the force top",
        "TOP_VELOCITY_SETPOINT",
        unit="m/s",
    ),
    Variable(
        "hook_force",
        "Real",
        "output",
        "continuous",
        None,
        "String force w(t,0) at the top, positive in compression (the hook load in tension is "
        "-hook_force): top_force with the force top, the reaction to the imposed hook speed with the "
        "velocity top",
        "HOOK_FORCE",
        unit="N",
    ),
    Variable(
        "bit_contact_stress",
        "Real",
        "parameter",
        "fixed",
        60e6,
        "Contact stress sigma under the bit's wear flats (regenerative bit law): full contact force "
        "W_f = bit_radius bit_wear_flat_length sigma",
        "BIT_CONTACT_STRESS",
        unit="Pa",
        display_unit="MPa",
        minimum=0.0,
    ),
    Variable(
        "bit_wear_flat_length",
        "Real",
        "parameter",
        "fixed",
        11e-3,
        "Total length l of the bit's wear flats (regenerative bit law)",
        "BIT_WEAR_FLAT_LENGTH",
        unit="m",
        minimum=0.0,
    ),
    Variable(
        "bit_friction_coefficient",
        "Real",
        "parameter",
        "fixed",
        0.6,
        "Friction coefficient mu of the wear flats on the rock (regenerative bit law): contact torque "
        "mu bit_geometry bit_radius W_f g / 2",
        "BIT_FRICTION_COEFFICIENT",
        unit="1",
        minimum=0.0,
    ),
    Variable(
        "bit_geometry",
        "Real",
        "parameter",
        "fixed",
        1.0,
        "Bit geometry number gamma of the contact torque (regenerative bit law)",
        "BIT_GEOMETRY",
        unit="1",
        minimum=0.0,
    ),
    Variable(
        "top_drive_torque_max",
        "Real",
        "parameter",
        "fixed",
        0.0,
        "Largest torque of the top drive's motor (PI mode; 0: no limit)",
        "TOP_DRIVE_TORQUE_MAX",
        unit="N.m",
        minimum=0.0,
    ),
    Variable(
        "top_drive_power_max",
        "Real",
        "parameter",
        "fixed",
        0.0,
        "Largest power of the top drive's motor: its torque is at most top_drive_power_max/|Omega(t,0)| "
        "(PI mode; 0: no limit)",
        "TOP_DRIVE_POWER_MAX",
        unit="W",
        minimum=0.0,
    ),
    Variable(
        "drawworks_stiffness",
        "Real",
        "parameter",
        "fixed",
        0.0,
        "Stiffness k_d of the drawworks line between the hook-speed setpoint and the hook block (velocity top; "
        "0: rigid, the string top moves at the setpoint)",
        "DRAWWORKS_STIFFNESS",
        unit="N/m",
        minimum=0.0,
    ),
    Variable(
        "drawworks_mass",
        "Real",
        "parameter",
        "fixed",
        0.0,
        "Mass m_d of the hook block and top drive moving with the string top on the drawworks line (velocity "
        "top with drawworks_stiffness > 0)",
        "DRAWWORKS_MASS",
        unit="kg",
        minimum=0.0,
    ),
    Variable(
        "bit_law",
        "Integer",
        "parameter",
        "fixed",
        0,
        "Bit-rock law: 0 linear (eq. 8; with torsion Detournay and Defourny 1992, depth of cut v/Omega), "
        "1 regenerative (Aarsnes and van de Wouw 2019: the depth of cut from the bit's own trajectory one "
        "blade passage back; needs torsion)",
        "BIT_LAW",
        minimum=0,
        maximum=1,
    ),
    Variable(
        "bit_blades",
        "Integer",
        "parameter",
        "fixed",
        4,
        "Number N of blades of the PDC bit (regenerative bit law: the delay is the time the bit takes to turn 2 pi/N)",
        "BIT_BLADES",
        minimum=1,
        maximum=64,
    ),
    Variable(
        "top_boundary",
        "Integer",
        "parameter",
        "fixed",
        0,
        "Axial top boundary: 0 force (the input top_force), 1 velocity (the input top_velocity_setpoint; "
        "hook_force is then the reaction)",
        "TOP_BOUNDARY",
        minimum=0,
        maximum=1,
    ),
    Variable(
        "bha_wall_contact",
        "Boolean",
        "parameter",
        "fixed",
        False,
        "The BHA touches the wall (with side friction): the soft-string normal force of its buoyed weight "
        "at the bit's inclination, with the side-friction coefficients, on its axial and rotary motion",
        "BHA_WALL_CONTACT",
    ),
    Variable(
        "top_drive_mode",
        "Integer",
        "parameter",
        "fixed",
        0,
        "Top drive (torsion): 0 PI speed controller driving top_drive_inertia, 1 imposed speed "
        "Omega(t,0) = top_drive_speed (an ideal motor; the torque limit does not apply)",
        "TOP_DRIVE_MODE",
        minimum=0,
        maximum=1,
    ),
)


VARIABLES: tuple[Variable, ...] = tuple(
    [
        # Inputs.
        Variable(
            "top_force",
            "Real",
            "input",
            "continuous",
            0.0,
            "Force w(t,0) imposed at the top drive, positive in compression (hook load in tension = -top_force)",
            "TOP_FORCE",
            unit="N",
        ),
        Variable(
            "bit_omega",
            "Real",
            "input",
            "continuous",
            1.0,
            "Bit angular velocity omega_bit (> 0; depth of cut d = v_b/omega_bit, eq. 8); ignored with torsion, "
            "where the bit turns with the string",
            "BIT_OMEGA",
            unit="rad/s",
            minimum=0.0,
        ),
        Variable(
            "rock_intrinsic_energy",
            "Real",
            "input",
            "continuous",
            1e6,
            "Intrinsic specific energy eps of the rock at the bit",
            "ROCK_INTRINSIC_ENERGY",
            unit="Pa",
            display_unit="MPa",
            minimum=0.0,
        ),
        # Outputs.
        Variable(
            "top_velocity",
            "Real",
            "output",
            "continuous",
            None,
            "Axial velocity v(t,0) at the top (hook speed), positive downward",
            "TOP_VELOCITY",
            unit="m/s",
        ),
        Variable(
            "top_force_applied",
            "Real",
            "output",
            "continuous",
            None,
            "Force w(t,0) acting at the top at the output time, positive in compression: the input as the "
            "FMU applies it (held over a step, or extrapolated with the FMI 2 input derivatives); with the "
            "velocity top (top_boundary = 1) the reaction, hook_force",
            "TOP_FORCE_APPLIED",
            unit="N",
        ),
        Variable(
            "bit_force",
            "Real",
            "output",
            "continuous",
            None,
            "String force at the bit end w(t,L), positive in compression (not the weight on bit)",
            "BIT_FORCE",
            unit="N",
        ),
        Variable(
            "bit_velocity",
            "Real",
            "output",
            "continuous",
            None,
            "Bit (BHA) axial velocity v(t,L), positive downward: the rate of penetration",
            "BIT_VELOCITY",
            unit="m/s",
        ),
        Variable(
            "weight_on_bit",
            "Real",
            "output",
            "continuous",
            None,
            "Weight on bit w_b = w_f + a zeta eps d (eq. 8); with torsion the contact force the bit law "
            "gives (0 off bottom)",
            "WEIGHT_ON_BIT",
            unit="N",
        ),
        Variable(
            "depth_of_cut",
            "Real",
            "output",
            "continuous",
            None,
            "Depth of cut per radian d = v_b/omega_bit (eq. 8); with torsion v_b/Omega_b while cutting, 0 otherwise",
            "DEPTH_OF_CUT",
            unit="m/rad",
        ),
        Variable(
            "string_kinetic_energy",
            "Real",
            "output",
            "continuous",
            None,
            "Kinetic energy of the string, integral of (A rho v^2 + rho J Omega^2)/2 dx (BHA excluded)",
            "STRING_KINETIC_ENERGY",
            unit="J",
        ),
        Variable(
            "string_strain_energy",
            "Real",
            "output",
            "continuous",
            None,
            "Strain energy of the string, integral of w^2/(2 A E) + tau^2/(2 G J) dx",
            "STRING_STRAIN_ENERGY",
            unit="J",
        ),
        # Scalar parameters.
        Variable(
            "mud_density",
            "Real",
            "parameter",
            "fixed",
            0.0,
            "Drilling mud density rho_mud (buoyed density rho_bar = rho - rho_mud)",
            "MUD_DENSITY",
            unit="kg/m3",
            minimum=0.0,
        ),
        Variable(
            "gravity",
            "Real",
            "parameter",
            "fixed",
            9.81,
            "Acceleration of gravity g",
            "GRAVITY",
            unit="m/s2",
            minimum=0.0,
        ),
        Variable(
            "bha_mass",
            "Real",
            "parameter",
            "fixed",
            1000.0,
            "Mass Mb of the lumped bottom-hole assembly (> 0)",
            "BHA_MASS",
            unit="kg",
            minimum=0.0,
        ),
        Variable(
            "bit_radius",
            "Real",
            "parameter",
            "fixed",
            0.1,
            "Bit radius a (eq. 8; > 0)",
            "BIT_RADIUS",
            unit="m",
            minimum=0.0,
        ),
        Variable(
            "bit_zeta",
            "Real",
            "parameter",
            "fixed",
            1.0,
            "Cutting-face characterization zeta (eq. 8; > 0)",
            "BIT_ZETA",
            unit="1",
            minimum=0.0,
        ),
        Variable(
            "bit_friction_weight",
            "Real",
            "parameter",
            "fixed",
            0.0,
            "Friction weight w_f (eq. 8)",
            "BIT_FRICTION_WEIGHT",
            unit="N",
            minimum=0.0,
        ),
        *_section_variables(_SECTION_FIELDS, _PLACEHOLDER_SECTION),
        *_survey_variables(),
        # Calculated parameters (known after initialization).
        Variable(
            "travel_time",
            "Real",
            "calculatedParameter",
            "fixed",
            None,
            "One-way axial travel time sum(length_i/c_i) from top to bit",
            "TRAVEL_TIME",
            unit="s",
            initial="calculated",
        ),
        Variable(
            "time_step",
            "Real",
            "calculatedParameter",
            "fixed",
            None,
            "Internal time step of the characteristic grid (CFL = 1 in one section, at most 1 in the others)",
            "TIME_STEP",
            unit="s",
            initial="calculated",
        ),
        *[
            Variable(
                f"section[{i + 1}].cfl",
                "Real",
                "calculatedParameter",
                "fixed",
                None,
                f"Courant number c dt/dx of section {i + 1} (1: exact transport; below 1: interpolated, "
                "diffusive; 0 for an unused section)",
                "SECTION_CFL",
                unit="1",
                initial="calculated",
                array_description="Courant number c dt/dx of section i (1: exact transport; below 1: "
                "interpolated, diffusive; 0 for an unused section)",
            )
            for i in range(MAX_SECTIONS)
        ],
        # Integers.
        Variable(
            "n_sections",
            "Integer",
            "parameter",
            "fixed",
            1,
            f"Number of sections used, from the top (1 to {MAX_SECTIONS})",
            "N_SECTIONS",
            minimum=1,
            maximum=MAX_SECTIONS,
        ),
        Variable(
            "n_survey",
            "Integer",
            "parameter",
            "fixed",
            1,
            f"Number of survey points used (1 to {MAX_SURVEY_POINTS})",
            "N_SURVEY",
            minimum=1,
            maximum=MAX_SURVEY_POINTS,
        ),
        Variable(
            "cells",
            "Integer",
            "parameter",
            "fixed",
            100,
            "Number of grid cells along the whole string (the grid has this many within cells/20 + 1: see "
            "section[i].cells)",
            "CELLS",
            minimum=1,
            maximum=MAX_CELLS,
        ),
        *[
            Variable(
                f"section[{i + 1}].cells",
                "Integer",
                "calculatedParameter",
                "fixed",
                None,
                f"Grid cells in section {i + 1} (0 for an unused section)",
                "SECTION_CELLS",
                initial="calculated",
                array_description="Grid cells in section i (0 for an unused section)",
            )
            for i in range(MAX_SECTIONS)
        ],
        *[
            Variable(
                f"section[{i + 1}].torsional_cells",
                "Integer",
                "calculatedParameter",
                "fixed",
                None,
                f"Cells of the torsional grid in section {i + 1}, each about sqrt(G/rho) dt long (0 without "
                "torsion or for an unused section)",
                "SECTION_TORSIONAL_CELLS",
                initial="calculated",
                array_description="Cells of the torsional grid in section i, each about sqrt(G/rho) dt long (0 "
                "without torsion or for an unused section)",
            )
            for i in range(MAX_SECTIONS)
        ],
        # Booleans.
        Variable(
            "start_at_rest",
            "Boolean",
            "parameter",
            "fixed",
            False,
            "Start at rest (v = 0, w = top_force + buoyed weight above x) instead of in the steady state "
            "for the top_force value at initialization",
            "START_AT_REST",
        ),
        *_SECTION_7,
        *_BIT_LAW_AND_TOPS,
    ]
)


def by_name() -> dict[str, Variable]:
    return {v.name: v for v in VARIABLES}
