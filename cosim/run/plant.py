"""The plant: the DrillString FMU, its start values from the one well description
(:class:`estimators.well.Well`), and the source blocks that drive it in a scenario.

The default FMU's own start values (what it runs with no settings) are those of the
default scenario, the one definition of the paper's case (:func:`default_fmu`).

The names are the DrillString FMU's (fmu_models): 1-based ``section[i].*`` and
``survey[j].*`` tables, SI units, inclination in rad from the vertical. The FMU's
tables have fixed sizes; :mod:`estimators.well` enforces the same limits.
"""

from __future__ import annotations

from pathlib import Path

from cosim.engine.block import Block
from cosim.engine.fmu_block import FMUBlock, FmuImage
from cosim.engine.sources import Source
from cosim.scenarios.loader import BitLaw, Scenario, TopDrive, load_scenario
from estimators.well import BIT_LAWS, Bit, Well

StartValue = float | int | bool


def well_parameters(well: Well) -> dict[str, StartValue]:
    """Parameters describing ``well``: sections (their torsion fields where given), survey, BHA, bit
    law, mud density, gravity, side friction."""
    values: dict[str, StartValue] = {"n_sections": len(well.sections), "n_survey": len(well.survey.md)}
    for i, s in enumerate(well.sections, start=1):
        values.update(
            {
                f"section[{i}].length": s.length,
                f"section[{i}].youngs_modulus": s.youngs_modulus,
                f"section[{i}].density": s.density,
                f"section[{i}].area": s.area,
                f"section[{i}].damping": s.damping,
                f"section[{i}].shear_modulus": s.shear_modulus,
                f"section[{i}].torsional_damping": s.torsional_damping,
            }
        )
        if s.has_torsion:
            values.update({f"section[{i}].polar_moment": s.polar_moment, f"section[{i}].outer_radius": s.outer_radius})
    for j, (md, inclination) in enumerate(zip(well.survey.md, well.survey.inclination, strict=True), start=1):
        values[f"survey[{j}].md"] = md
        values[f"survey[{j}].inclination"] = inclination
    values.update(
        {
            "mud_density": well.mud_density,
            "gravity": well.gravity,
            "bha_mass": well.bha.mass,
            "bit_radius": well.bit.radius,
            "bit_zeta": well.bit.zeta,
            "bit_friction_weight": well.bit.friction_weight,
            "bit_mu_gamma": well.bit.mu_gamma,
            "side_friction_static": well.friction.static,
            "side_friction_kinetic": well.friction.kinetic,
            "side_friction_velocity": well.friction.velocity,
        }
    )
    if well.bha.inertia is not None:
        values["bha_inertia"] = well.bha.inertia
    return values


def fmu_start_values(
    well: Well,
    *,
    cells: int,
    top_force: float,
    intrinsic_energy: float,
    start_at_rest: bool = False,
    top_drive: TopDrive | None = None,
    top_drive_speed: float | None = None,
) -> dict[str, StartValue]:
    """All start values of one run.

    cells: grid cells of the FMU; top_force (N, compression positive): the level the
    FMU initializes its steady state for; intrinsic_energy: rock eps at t0 (Pa);
    start_at_rest: start from rest instead of the steady state. The bit's angular
    velocity ``bit_omega`` (rad/s) is an input of the FMU, constant here. With a
    ``top_drive`` the torsion is on (the well must have its torsion fields) and
    ``top_drive_speed`` (rad/s) is the setpoint level the steady state is for.
    """
    values = {
        **well_parameters(well),
        "cells": int(cells),
        "start_at_rest": bool(start_at_rest),
        "top_force": float(top_force),
        "bit_omega": well.bit.omega,
        "rock_intrinsic_energy": float(intrinsic_energy),
        "torsion": top_drive is not None,
    }
    if top_drive is not None:
        well.check_torsion()
        if top_drive_speed is None:
            raise ValueError("top_drive_speed: a setpoint level (rad/s) is needed with a top drive")
        values.update(
            {
                "top_drive_inertia": top_drive.inertia,
                "top_drive_kp": top_drive.kp,
                "top_drive_ki": top_drive.ki,
                "top_drive_speed": float(top_drive_speed),
                "top_drive_mode": int(top_drive.imposed),
                "top_drive_torque_max": top_drive.torque_max,
                "top_drive_power_max": top_drive.power_max,
            }
        )
    return values


def bit_law_values(bit: Bit, law: BitLaw) -> dict[str, StartValue]:
    """The FMU's bit-law parameters: ``bit_law`` 0 linear, 1 regenerative and its blades (the well's ``bit``), the
    regenerative law's wear-flat constants (``law``)."""
    return {
        "bit_law": BIT_LAWS.index(bit.law),
        "bit_blades": bit.blades,
        "bit_contact_stress": law.contact_stress,
        "bit_wear_flat_length": law.wear_flat_length,
        "bit_friction_coefficient": law.friction_coefficient,
        "bit_geometry": law.geometry,
    }


def top_values(scenario: Scenario) -> dict[str, StartValue]:
    """The axial top (``top_boundary`` 0 force, 1 velocity; with the velocity top the hook speed's level, m/s,
    that the steady start is for; the drawworks line's stiffness and block mass) and the BHA's wall contact."""
    values: dict[str, StartValue] = {
        "top_boundary": int(scenario.velocity_top),
        "drawworks_stiffness": scenario.drawworks[0],
        "drawworks_mass": scenario.drawworks[1],
        "bha_wall_contact": scenario.bha_wall_contact,
    }
    if scenario.velocity_top:
        values["top_velocity_setpoint"] = float(scenario.top_velocity_source().steady_level)
    return values


def scenario_start_values(scenario: Scenario) -> dict[str, StartValue]:
    """The FMU's start values for a scenario: its well, cells, input levels, rock, top drive, bit law, top."""
    return {
        **fmu_start_values(
            scenario.well,
            cells=scenario.cells,
            top_force=scenario.top_force_source().steady_level,
            intrinsic_energy=scenario.intrinsic_energy,
            start_at_rest=scenario.start_at_rest,
            top_drive=scenario.top_drive,
            top_drive_speed=scenario.top_drive_speed_source().steady_level if scenario.torsion else None,
        ),
        **bit_law_values(scenario.well.bit, scenario.bit_law),
        **top_values(scenario),
    }


def default_start_values() -> dict[str, StartValue]:
    """The FMU's start values for the default scenario (the paper's case,
    :func:`cosim.scenarios.loader.load_scenario`): its well, cells, input level and rock, and its
    ``[top_drive]`` (setpoint, inertia, gains), so that every start value of the default FMU is the
    scenario's. The default's torsion is off, and stays off in the FMU (which then ignores the top
    drive); a tool that turns ``torsion`` on gets the scenario's top drive."""
    scenario = load_scenario()
    return {**scenario_start_values(scenario.with_overrides({"torsion.enabled": True})), "torsion": scenario.torsion}


def default_fmu(output: str | Path | None = None, fmi_version: int = 2) -> Path:
    """The DrillString FMU (FMI 2.0, or 3.0) built (and cached) by fmu_models with the
    default scenario's start values, so that it runs the paper's case with no settings;
    copied to ``output`` (a file or a directory) when given."""
    from fmu_models.build import build_fmu

    return build_fmu(output, fmi_version=fmi_version, start_values=default_start_values())


def build_default_fmu(output: str | Path | None = None, fmi_version: int = 2, overwrite: bool = False) -> Path:
    """``drillcosim fmu build``: :func:`default_fmu`, also copied to ``output`` (a file, or a directory that
    exists: the FMU's own name inside it), an existing file only with ``overwrite`` (checked before the
    build); returns the path of the built FMU, or of the copy."""
    from cosim.io.output_dir import output_file
    from fmu_models.build import fmu_name

    target = None
    if output is not None:
        target = Path(output)
        target = output_file(target / fmu_name(fmi_version) if target.is_dir() else target, overwrite)
    return default_fmu(target, fmi_version=fmi_version)


def validate_fmu(path: str | Path | None = None, fmi_version: int | None = None) -> tuple[Path, list[str]]:
    """``drillcosim fmu validate``: (the FMU checked, its problems: none when it is valid). ``path`` None: the
    built one (FMI ``fmi_version``, default 2.0); ``fmi_version`` None: the one the FMU declares."""
    from fmu_models.build import validate_fmu_file

    fmu = Path(path) if path is not None else default_fmu(fmi_version=fmi_version or 2)
    return fmu, validate_fmu_file(fmu, fmi_version)


def input_sources(scenario: Scenario) -> list[tuple[Source, str]]:
    """The scenario's sources and the FMU input each drives: the top force; the rock when it changes; the top
    drive's speed with torsion; the hook speed with the velocity top (blocks ``top_force``, ``rock``,
    ``top_drive``, ``hook``)."""
    pairs: list[tuple[Source, str]] = [(scenario.top_force_source("top_force"), "top_force")]
    if scenario.rock_changes:
        pairs.append((scenario.rock_source("rock"), "rock_intrinsic_energy"))
    if scenario.torsion:
        pairs.append((scenario.top_drive_speed_source("top_drive"), "top_drive_speed"))
    if scenario.velocity_top:
        pairs.append((scenario.top_velocity_source("hook"), "top_velocity_setpoint"))
    return pairs


def plant_blocks(
    scenario: Scenario, fmu: str | Path | FmuImage, outputs: list[str], input_derivatives: int | None = None
) -> tuple[list[Block], list[tuple[str, str]], FMUBlock]:
    """The scenario's sources (:func:`input_sources`), the links that feed them to the FMU, and the FMU
    block ``drillstring`` with the given outputs; all blocks.

    ``input_derivatives`` as in :class:`cosim.engine.fmu_block.FMUBlock`; default the scenario's
    ``[simulation] input_derivatives``: true gives the sources' first derivatives when the FMU can interpolate
    its inputs, false 0 (each input held over the step, as a master without input derivatives gives it)."""
    if input_derivatives is None and not scenario.input_derivatives:
        input_derivatives = 0
    pairs = input_sources(scenario)
    blocks: list[Block] = [source for source, _ in pairs]
    links = [(f"{source.name}.value", f"drillstring.{name}") for source, name in pairs]
    start = scenario_start_values(scenario)
    plant = FMUBlock(
        "drillstring",
        fmu,
        inputs=[name for _, name in pairs],
        outputs=outputs,
        start_values=start,
        input_derivatives=input_derivatives,
    )
    return [*blocks, plant], links, plant
