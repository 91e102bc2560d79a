"""The registry of signals: every signal a run records, a file holds or a block passes, by one name.

Each :class:`Signal` has its name (as in files, Python, the CLI and the scenario keys), the FMU variable
it is read from (None for the signals the FMU does not give: time, the estimates), its unit in FMI
spelling (``N.m``, ``m/s``, ``rad/s``, ``m/s2``: dots between factors, exponents as digits) and its
meaning. An FMU signal's unit is the one the variable table gives
(:data:`fmu_models.drillstring.variables.VARIABLES`), never written a second time here.

The master, the recorder (through the blocks' ports), the run, the measurement files, the scenario
loader's sensors, the CLI and the studies' plots (:func:`plot_unit`) read names and units from here;
units are compared through :func:`same_unit`, so ``N m`` written by hand still matches ``N.m``.

Names that look alike but are two concepts: ``bit_angular_velocity`` (rad/s) is the bit's angular
velocity, a state of the torsional model; the FMU input ``bit_omega`` and the scenario key
``[bit] omega`` (rad/s) are the rotation speed imposed on the bit by the axial model (no torsion), a
parameter of the cut. ``intrinsic_energy`` (Pa) is the rock's intrinsic specific energy, eps in the
equations; the FMU's input for it is ``rock_intrinsic_energy``.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass

from fmu_models.drillstring.variables import VARIABLES


@dataclass(frozen=True)
class Signal:
    """One signal: ``name`` (files, Python), ``unit`` (FMI spelling), ``meaning``, ``fmu_variable`` (or None)."""

    name: str
    unit: str
    meaning: str
    fmu_variable: str | None = None


_FMU_UNITS = {v.name: v.unit for v in VARIABLES}


def _fmu(name: str, meaning: str, variable: str | None = None) -> Signal:
    """The signal ``name`` read from the FMU variable ``variable`` (default: ``name``), in that variable's unit."""
    variable = variable or name
    return Signal(name, _FMU_UNITS[variable], meaning, variable)


def _estimate(of: Signal, prefix: str = "", meaning: str = "") -> Signal:
    """The online estimate of the signal ``of``: ``<prefix><name>_estimate``, in ``of``'s unit."""
    return Signal(f"{prefix}{of.name}_estimate", of.unit, meaning or f"online estimate of {of.meaning}")


_TRUE = (
    Signal("t", "s", "time"),
    _fmu(
        "top_force",
        "axial force applied at the top of the string (the input as the FMU applied it)",
        "top_force_applied",
    ),
    _fmu("top_velocity", "axial velocity of the top of the string"),
    _fmu("bit_force", "axial force at the bit, w(t, L)"),
    _fmu("bit_velocity", "axial velocity of the bit, v(t, L)"),
    _fmu("weight_on_bit", "weight on bit, the rock's reaction"),
    _fmu("depth_of_cut", "depth of cut per revolution"),
    _fmu("kinetic_energy", "kinetic energy of the string", "string_kinetic_energy"),
    _fmu("strain_energy", "strain energy of the string", "string_strain_energy"),
    _fmu("top_torque", "torque at the top of the string"),
    _fmu("top_angular_velocity", "angular velocity of the top of the string"),
    _fmu("bit_torque", "torque at the bit, tau(t, L)"),
    _fmu("bit_angular_velocity", "angular velocity of the bit, Omega(t, L) (a state of the torsional model)"),
    _fmu("torque_on_bit", "torque on bit, the rock's reaction"),
    _fmu("bit_on_bottom", "1 while the bit is on bottom, 0 off bottom"),
    _fmu("damping_dissipation", "energy dissipated by the string's damping since the start"),
    _fmu("side_friction_dissipation", "energy dissipated by the side friction since the start"),
    _fmu("bit_dissipation", "energy dissipated at the bit since the start"),
    _fmu("intrinsic_energy", "intrinsic specific energy eps of the rock being cut", "rock_intrinsic_energy"),
)
_BY_NAME = {s.name: s for s in _TRUE}
_FRICTION_WEIGHT = Signal("friction_weight", "N", "friction weight w_f of the bit")
_ESTIMATES = (
    *(
        _estimate(_BY_NAME[n])
        for n in ("bit_force", "bit_velocity", "bit_torque", "bit_angular_velocity", "intrinsic_energy")
    ),
    _estimate(_FRICTION_WEIGHT),
    _estimate(_BY_NAME["intrinsic_energy"], "network_", "the network's online estimate of eps"),
    _estimate(_FRICTION_WEIGHT, "network_", "the network's online estimate of w_f"),
)

#: Every signal by name.
SIGNALS: dict[str, Signal] = {s.name: s for s in (*_TRUE, *_ESTIMATES)}

#: The top's axial signals the sensors measure, and its rotation's (with torsion).
TOP_AXIAL = ("top_force", "top_velocity")
TOP_TORSION = ("top_torque", "top_angular_velocity")
#: The bit's signals the reconstruction estimates (the truth columns of a measurement file).
BIT_AXIAL = ("bit_force", "bit_velocity")
BIT_TORSION = ("bit_torque", "bit_angular_velocity")
#: What a run records from the FMU: always; with torsion (the rotation at both ends and the bit law's);
#: with torsion or side friction (the energies dissipated).
RECORDED_AXIAL = (*TOP_AXIAL, *BIT_AXIAL, "weight_on_bit", "depth_of_cut", "kinetic_energy", "strain_energy")
RECORDED_TORSION = (*TOP_TORSION, *BIT_TORSION, "torque_on_bit", "bit_on_bottom")
RECORDED_DISSIPATION = ("damping_dissipation", "side_friction_dissipation", "bit_dissipation")


def signal(name: str) -> Signal:
    """The registered signal ``name``; ValueError naming it and the known names otherwise."""
    try:
        return SIGNALS[name]
    except KeyError:
        raise ValueError(f"signal {name!r} is not registered: allowed {', '.join(SIGNALS)}") from None


def unit(name: str) -> str:
    """The unit (FMI spelling) of the signal ``name``."""
    return signal(name).unit


def units(names: Iterable[str]) -> dict[str, str]:
    """Signal name -> unit (FMI spelling), for ``names`` in their order."""
    return {name: unit(name) for name in names}


def fmu_variables(names: Iterable[str]) -> dict[str, str]:
    """Signal name -> the FMU variable it is read from, for ``names`` (each an FMU signal)."""
    return {name: signal(name).fmu_variable for name in names}


#: How plots show a unit: unit -> (factor from the SI value, the unit on the axis); other units as they are.
PLOT_UNITS = {"N": (1e-3, "kN"), "N.m": (1e-3, "kN m"), "Pa": (1e-6, "MPa")}


def plot_unit(name: str) -> tuple[float, str]:
    """(factor, unit) a plot shows the signal ``name`` in: ``factor`` times its SI value, in ``unit``
    (:data:`PLOT_UNITS`; forces in kN, torques in kN m, eps in MPa)."""
    si = unit(name)
    return PLOT_UNITS.get(si, (1.0, si))


_SEPARATOR = re.compile(r"\s*[* ·]\s*")
_POWER = re.compile(r"\^")


def fmi_unit(text: str) -> str:
    """``text`` in FMI spelling: factors joined by ``.`` (``N m``, ``N*m``, ``N·m`` -> ``N.m``), exponents as
    digits (``m/s^2`` -> ``m/s2``)."""
    return _POWER.sub("", _SEPARATOR.sub(".", text.strip()))


def same_unit(a: str, b: str) -> bool:
    """Whether the units ``a`` and ``b`` are one in FMI spelling (:func:`fmi_unit`)."""
    return fmi_unit(a) == fmi_unit(b)
