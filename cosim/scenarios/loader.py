"""Scenario files (TOML, docs/scenarios.md): schema, validation and the objects built from them.

Sections: ``[string]`` with ``[[string.sections]]``, ``[survey]``, ``[bha]``,
``[bit]``, ``[rock]`` (optional ``[[rock.changes]]``: the rock's intrinsic energy
from a given time on), ``[input]`` (the top force; kinds constant, sine, sines,
chirp, prbs, steps, csv), ``[simulation]``, optional ``[sensors]`` (a signal has a sensor when any of
its keys is given: its snr, offset or resolution; without its snr it adds no noise); the paper's
section 7, optional: ``[torsion]``, ``[top_drive]`` (its speed a number or a signal of the same kinds, in rad/s) and
``[friction]``; optional ``[top]``: the hook speed imposed instead of the top force (a number or a
signal, m/s). ``[bit]`` chooses the bit law (linear or regenerative). SI units; force positive in
compression.

The loader builds the one well description, :class:`estimators.well.Well`; the
FMU's start values come from it (:mod:`cosim.run.plant`). ``Scenario.data``
is the validated document with defaults filled in (and the CSV path made
absolute): written back with :func:`scenario_toml`, it reloads to the same scenario.
``Scenario.document`` is the document as given (before defaults and catalogue look-ups):
:meth:`Scenario.with_overrides` sets its values there and parses it again, from the same folder,
so an override gives the scenario the same value written into the file gives (``rock.name =
"sand"`` takes sand's eps, vp, vs and density from the catalogue, an unknown name is refused).
"""

from __future__ import annotations

import copy
import math
import tomllib
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from itertools import pairwise
from pathlib import Path

import numpy as np

from cosim.engine import sources
from cosim.engine.sensor import Sensor
from cosim.io.measurements import read_record
from cosim.io.signals import TOP_AXIAL, TOP_TORSION, units
from cosim.scenarios.estimators import EstimatorSettings, check_bit_law, estimator_settings, validate_estimators
from cosim.scenarios.schema import Key, SchemaError, number, validate
from cosim.scenarios.toml_writer import dumps
from estimators.well import (
    BIT_LAWS,
    LINEAR_LAW_FITS,
    MAX_SECTIONS,
    MAX_SURVEY_POINTS,
    Bha,
    Bit,
    Rock,
    Section,
    SideFriction,
    Survey,
    Well,
)

#: Name of the embedded default scenario.
DEFAULT = "default"
#: The embedded scenarios by name (cosim/scenarios/NAME.toml): the paper's case, and its well in
#: torsional stick-slip (section 7), and off bottom (to estimate the wall friction).
EMBEDDED = (DEFAULT, "stick_slip", "off_bottom")

_FORCE = number("N", -1e9, 1e9)
_FREQUENCY = number("Hz", high=1e3, positive=True)
#: The top drive when the scenario does not say (docs/decisions.md): 2000 kg m^2 and a stiff speed
#: controller, kp about 30 times the paper's drill pipe's torsional impedance (300 N m s/rad), an
#: integral time kp/ki of 1 s.
TOP_DRIVE_DEFAULTS = {"inertia": 2000.0, "kp": 10_000.0, "ki": 10_000.0}

SECTION = {
    "name": Key("string"),
    "length": number("m", high=1e5, positive=True),
    "youngs_modulus": number("Pa", high=1e13, positive=True),
    "density": number("kg/m^3", high=1e5, positive=True),
    "area": number("m^2", high=10.0, positive=True),
    "damping": number("1/s", 0.0, 1e3),
    # Torsion (section 7.2); the defaults are estimators.well.Section's.
    "shear_modulus": number("Pa", high=1e13, positive=True, required=False),
    "polar_moment": number("m^4", high=10.0, positive=True, required=False),
    "torsional_damping": number("1/s", 0.0, 1e3, required=False),
    "outer_radius": number("m", high=10.0, positive=True, required=False),
}
#: eps of a rock: given, or taken from the catalogue rock the table names.
_ROCK_ENERGY = Key(
    "number", "Pa", 0.0, 1e10, open_low=True, hint="or name a rock of the catalogue (sand, sandstone, granite)"
)
_VELOCITY = number("m/s", high=1e5, positive=True, required=False)
_DENSITY = number("kg/m^3", high=1e5, positive=True, required=False)
CHANGE = {
    "time": number("s"),
    "name": Key("string", required=False),
    "intrinsic_energy": _ROCK_ENERGY,
    "vp": _VELOCITY,
    "vs": _VELOCITY,
    "density": _DENSITY,
}

SCHEMA: dict[str, dict[str, Key]] = {
    "string": {
        "mud_density": number("kg/m^3", 0.0, 1e4),
        "gravity": number("m/s^2", 0.0, 100.0, required=False, default=9.81),
        "sections": Key("tables", length=(1, MAX_SECTIONS), table=SECTION),
    },
    "survey": {
        "md": Key("numbers", "m", 0.0, 1e5, length=(1, MAX_SURVEY_POINTS)),
        "inclination_deg": Key("numbers", "deg", 0.0, 180.0, length=(1, MAX_SURVEY_POINTS)),
    },
    "bha": {
        "mass": number("kg", high=1e7, positive=True),
        "inertia": number("kg m^2", high=1e7, positive=True, required=False),
        "wall_contact": Key("bool", required=False),
    },
    "bit": {
        "radius": number("m", high=10.0, positive=True),
        "zeta": number("", high=100.0, positive=True),
        "friction_weight": number("N", 0.0, 1e9),
        "omega": number("rad/s", high=1e3, positive=True),
        "mu_gamma": number("", 0.0, 100.0, required=False),
        # The regenerative law (docs/model.md, "The regenerative bit law"): the law and blades are the well's Bit's
        # (its defaults), the wear flats' constants the simulator's (BIT_LAW_DEFAULTS).
        "law": Key("string", required=False, choices=BIT_LAWS),
        "blades": Key("integer", low=1, high=64, required=False),
        "contact_stress": number("Pa", 0.0, 1e10, required=False),
        "wear_flat_length": number("m", 0.0, 1.0, required=False),
        "friction_coefficient": number("", 0.0, 100.0, required=False),
        "geometry": number("", 0.0, 100.0, required=False),
    },
    "rock": {
        "name": Key("string", required=False),
        "intrinsic_energy": _ROCK_ENERGY,
        "vp": _VELOCITY,
        "vs": _VELOCITY,
        "density": _DENSITY,
        "changes": Key("tables", required=False, table=CHANGE),
    },
    "input": {"kind": Key("string", choices=("constant", "sine", "sines", "chirp", "prbs", "steps", "csv"))},
    "simulation": {
        "duration": number("s", high=1e6, positive=True),
        "cells": Key("integer", low=10, high=100_000),
        "step": number("s", high=1.0, positive=True),
        "start_time": number("s", required=False, default=0.0),
        "start_at_rest": Key("bool", required=False, default=False),
        "input_derivatives": Key("bool", required=False, default=True),
    },
    "sensors": {
        "snr_top_force": number("", high=1e12, positive=True, required=False),
        "snr_top_velocity": number("", high=1e12, positive=True, required=False),
        "seed": Key("integer", low=0, required=False, default=0),
        "offset_top_force": number("N", required=False, default=0.0),
        "offset_top_velocity": number("m/s", required=False, default=0.0),
        "quantization_top_force": number("N", 0.0, required=False, default=0.0),
        "quantization_top_velocity": number("m/s", 0.0, required=False, default=0.0),
        "snr_top_torque": number("", high=1e12, positive=True, required=False),
        "snr_top_angular_velocity": number("", high=1e12, positive=True, required=False),
        "offset_top_torque": number("N.m", required=False, default=0.0),
        "offset_top_angular_velocity": number("rad/s", required=False, default=0.0),
        "quantization_top_torque": number("N.m", 0.0, required=False, default=0.0),
        "quantization_top_angular_velocity": number("rad/s", 0.0, required=False, default=0.0),
    },
    "estimators": {},  # sub-tables validated by cosim.scenarios.estimators
    # Section 7: the torsion of the string, the top drive that turns it, the wall's friction.
    "torsion": {"enabled": Key("bool", required=False, default=False)},
    "top_drive": {
        "speed": Key("signal", "rad/s"),  # a number, or a table of one of SPEED_KINDS
        "inertia": number("kg m^2", high=1e7, positive=True, required=False, default=TOP_DRIVE_DEFAULTS["inertia"]),
        "kp": number("N.m.s/rad", 0.0, 1e9, required=False, default=TOP_DRIVE_DEFAULTS["kp"]),
        "ki": number("N.m/rad", 0.0, 1e9, required=False, default=TOP_DRIVE_DEFAULTS["ki"]),
        "mode": Key("string", required=False, choices=("pi", "imposed")),
        "torque_max": number("N.m", 0.0, 1e9, required=False),
        "power_max": number("W", 0.0, 1e10, required=False),
    },
    # The axial top: the imposed force ([input]) or an imposed hook speed.
    "top": {
        "boundary": Key("string", required=False, choices=("force", "velocity")),
        "velocity": Key("signal", "m/s", required=False),  # a number, or a table of one of VELOCITY_KINDS
        "drawworks_stiffness": number("N/m", 0.0, 1e12, required=False),
        "drawworks_mass": number("kg", 0.0, 1e7, required=False),
    },
    "friction": {
        "static": number("", 0.0, 10.0, required=False, default=SideFriction.static),
        "kinetic": number("", 0.0, 10.0, required=False, default=SideFriction.kinetic),
        "velocity": number("m/s", 0.0, 100.0, required=False, default=SideFriction.velocity),
    },
}
OPTIONAL_SECTIONS = ("sensors", "estimators", "torsion", "top_drive", "friction", "top")
#: The sections that describe the well (what :func:`load_well` reads); [friction] too when present.
WELL_SECTIONS = ("string", "survey", "bha", "bit")


def _signal_kinds(level: Key, unit: str, high: float, column: str) -> dict[str, dict[str, Key]]:
    """The kinds of a signal of time (their keys): levels as ``level``, amplitudes in ``unit`` up to
    ``high``; ``column`` the CSV column read by default."""
    amplitude = number(unit, 0.0, high)
    return {
        "constant": {"value": level},
        "sine": {
            "mean": level,
            "amplitude": amplitude,
            "frequency": _FREQUENCY,
            "phase": number("rad", required=False, default=0.0),
        },
        "sines": {
            "mean": level,
            "amplitudes": Key("numbers", unit, 0.0, high, length=(1, 100)),
            "frequencies": Key("numbers", "Hz", 0.0, 1e3, open_low=True, length=(1, 100)),
            "phases": Key("numbers", "rad", required=False, length=(1, 100)),
        },
        "chirp": {
            "mean": level,
            "amplitude": amplitude,
            "f0": _FREQUENCY,
            "f1": _FREQUENCY,
            "sweep_time": number("s", high=1e6, positive=True),
        },
        "prbs": {
            "mean": level,
            "amplitude": amplitude,
            "clock": number("s", high=1e3, positive=True),
            "register": Key("integer", low=2, high=24),
            "ramp": number("s", 0.0, 1e3, required=False, default=0.0),
        },
        "steps": {
            "initial": level,
            "times": Key("numbers", "s"),
            "values": Key("numbers", unit, level.low, level.high),
        },
        "csv": {"path": Key("string"), "column": Key("string", required=False, default=column)},
    }


#: The top force's kinds ([input], N).
INPUT_KINDS = _signal_kinds(_FORCE, "N", 1e9, "top_force")
#: The top drive's speed setpoint's kinds ([top_drive] speed, rad/s: never negative).
SPEED_KINDS = _signal_kinds(number("rad/s", 0.0, 1e3), "rad/s", 1e3, "top_drive_speed")

#: The hook speed's kinds ([top] velocity, m/s, positive downward).
VELOCITY_KINDS = _signal_kinds(number("m/s", -100.0, 100.0), "m/s", 100.0, "top_velocity")

#: The regenerative law's wear-flat constants when [bit] does not give them: those of Aarsnes and van de Wouw's
#: case (their Coupled/parameters.m). The law itself and its blades are the well's Bit's (law, blades).
BIT_LAW_DEFAULTS = {
    "contact_stress": 60e6,
    "wear_flat_length": 11e-3,
    "friction_coefficient": 0.6,
    "geometry": 1.0,
}
#: The keys of [bit] that are the regenerative law's constants, for the simulator only, not the well's Bit.
BIT_LAW_KEYS = tuple(BIT_LAW_DEFAULTS)

#: The measured top signals and their units (:mod:`cosim.io.signals`).
TOP_SIGNALS = units(TOP_AXIAL)
#: The top's rotation (section 7), measured with torsion on; its sensors draw the seeds [seed, 3 + index] (2 is
#: the geophones').
TORSION_SENSED = units(TOP_TORSION)


@dataclass(frozen=True)
class TopDrive:
    """The rig's top drive (section 7.2): a rotary inertia (kg m^2) turned by a PI speed controller
    of gains kp (N m s/rad) and ki (N m/rad) towards the scenario's speed setpoint; ``imposed``: the
    setpoint is the top's speed itself (an ideal motor); the motor's torque_max (N m) and power_max
    (W), 0 for none."""

    inertia: float
    kp: float
    ki: float
    imposed: bool = False
    torque_max: float = 0.0
    power_max: float = 0.0


@dataclass(frozen=True)
class BitLaw:
    """The regenerative law's wear flats (docs/model.md; the law and its blades are the well's
    :class:`estimators.well.Bit`'s): contact stress sigma (Pa) and length l (m), friction coefficient mu and
    geometry number gamma."""

    contact_stress: float = BIT_LAW_DEFAULTS["contact_stress"]
    wear_flat_length: float = BIT_LAW_DEFAULTS["wear_flat_length"]
    friction_coefficient: float = BIT_LAW_DEFAULTS["friction_coefficient"]
    geometry: float = BIT_LAW_DEFAULTS["geometry"]


@dataclass(frozen=True)
class RockChange:
    """From ``time`` (s) on, the rock at the bit has intrinsic energy ``intrinsic_energy`` (Pa) and, where
    given, P and S velocities ``vp``, ``vs`` (m/s) and ``density`` (kg/m^3)."""

    time: float
    intrinsic_energy: float
    name: str | None = None
    vp: float | None = None
    vs: float | None = None
    density: float | None = None


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. ``sensors`` maps top signal names to their sensors (absent = noise-free)."""

    well: Well
    intrinsic_energy: float
    rock_changes: tuple[RockChange, ...]
    duration: float
    cells: int
    step: float
    start_time: float
    start_at_rest: bool
    sensors: dict[str, Sensor]
    estimators: EstimatorSettings
    data: dict
    source: str
    _playback: tuple[np.ndarray, np.ndarray] | None = None
    #: Section 7: the torsion on (the top drive then turns the string), and the top drive.
    torsion: bool = False
    top_drive: TopDrive | None = None
    _speed_playback: tuple[np.ndarray, np.ndarray] | None = None
    #: The bit law; the velocity top (the hook speed imposed: [top] boundary = "velocity") and its record;
    #: the BHA's own wall contact.
    bit_law: BitLaw = field(default_factory=BitLaw)
    velocity_top: bool = False
    _velocity_playback: tuple[np.ndarray, np.ndarray] | None = None
    bha_wall_contact: bool = False
    #: The velocity top's drawworks line: stiffness (N/m, 0: rigid) and the hook block's mass (kg).
    drawworks: tuple[float, float] = (0.0, 0.0)
    #: The plant gets its inputs' time derivatives over each step (FMI 2 input interpolation) where its FMU takes
    #: them; False: each input held over the step, as a master without input derivatives gives it.
    input_derivatives: bool = True
    #: The document as given (before defaults and catalogue look-ups) and the folder its relative paths start from.
    document: dict = field(default_factory=dict)
    base_dir: Path = field(default_factory=Path.cwd)

    def top_force_source(self, name: str = "top_force") -> sources.Source:
        """A fresh source block for the top force input (N), output ``value``."""
        return _signal_source(name, self.data["input"], "N", self._playback)

    def top_drive_speed_source(self, name: str = "top_drive_speed") -> sources.Source:
        """A fresh source block for the top drive's speed setpoint (rad/s), output ``value`` (torsion only)."""
        if not self.torsion:
            raise ValueError(f"{self.source}: the torsion is off ([torsion] enabled = false): no top-drive speed")
        return _signal_source(name, self.data["top_drive"]["speed"], "rad/s", self._speed_playback)

    def well_at_bit_speed(self, fit: str) -> Well:
        """The well for ``fit`` (a key of :data:`estimators.well.LINEAR_LAW_FITS`: the tracker, the calibration),
        which takes the bit's angular velocity in the law (8) as a constant omega: ``bit.omega`` in the axial
        model; with torsion the bit turns with the string, on average at the top drive's speed, so the setpoint,
        which must be constant (:func:`_check_bit_speed` refuses a varying one when the file is read). As the
        batch fit takes the mean of the reconstructed one (:func:`estimators.pipelines.at_bit_speed`). With
        ``bit.omega`` 5 rad/s and the top drive at 10, the tracker ended at -52 % of the rock's eps."""
        if not self.torsion:
            return self.well
        speed = self.data["top_drive"]["speed"]
        if speed["kind"] != "constant":
            raise ValueError(
                f"{self.source}: [top_drive] speed of kind '{speed['kind']}' is out of range for "
                f"{LINEAR_LAW_FITS[fit]}: allowed a constant speed ({BIT_SPEED_RULE})"
            )
        return self.well.at_bit_speed(speed["value"])

    def top_velocity_source(self, name: str = "top_velocity") -> sources.Source:
        """A fresh source block for the imposed hook speed (m/s), output ``value`` (the velocity top only)."""
        if not self.velocity_top:
            raise ValueError(f'{self.source}: the top is force-driven ([top] boundary = "force"): no hook speed')
        return _signal_source(name, self.data["top"]["velocity"], "m/s", self._velocity_playback)

    def rock_source(self, name: str = "rock") -> sources.Steps:
        """The rock's intrinsic energy (Pa) over time, output ``value``."""
        return sources.Steps(
            name,
            self.intrinsic_energy,
            [c.time for c in self.rock_changes],
            [c.intrinsic_energy for c in self.rock_changes],
            "Pa",
        )

    def with_overrides(self, overrides: Mapping[str, object]) -> Scenario:
        """A new scenario with values replaced at dotted paths (``rock.intrinsic_energy``,
        ``string.sections.2.damping``: list elements numbered from 1, as the FMU's ``section[2].damping``): the
        values are set in the document as given and it is parsed again (module docstring), so the result is the
        scenario the file with those values gives."""
        return parse_scenario(apply_overrides(self.document, overrides), self.source, self.base_dir)


def _signal_source(name: str, p: Mapping, unit: str, playback: tuple[np.ndarray, np.ndarray] | None) -> sources.Source:
    """The source block of a validated signal table (``[input]``, ``[top_drive] speed``)."""
    make = {
        "constant": lambda: sources.Constant(name, p["value"], unit),
        "sine": lambda: sources.Sine(name, p["mean"], p["amplitude"], p["frequency"], p["phase"], unit),
        "sines": lambda: sources.SumOfSines(name, p["mean"], p["amplitudes"], p["frequencies"], p.get("phases"), unit),
        "chirp": lambda: sources.Chirp(name, p["mean"], p["amplitude"], p["f0"], p["f1"], p["sweep_time"], unit),
        "prbs": lambda: sources.Prbs(name, p["mean"], p["amplitude"], p["clock"], p["register"], p["ramp"], unit),
        "steps": lambda: sources.Steps(name, p["initial"], p["times"], p["values"], unit),
        "csv": lambda: sources.Playback(name, *playback, unit),
    }
    return make[p["kind"]]()


def apply_overrides(data: Mapping, overrides: Mapping[str, object]) -> dict:
    """A copy of a scenario document with values set at dotted paths; list elements are numbered
    from 1 (section 1 is the top section); missing tables are created (the result is validated
    when parsed)."""
    result = copy.deepcopy(dict(data))
    for path, value in overrides.items():
        *parents, last = path.split(".")
        node = result
        for k, part in enumerate(parents):
            where = ".".join(parents[:k]) or "the scenario"
            if isinstance(node, list):
                node = node[_list_index(path, node, part, where)]
            elif isinstance(node, dict):
                node = node.setdefault(part, {})
            else:
                raise SchemaError(f"parameter '{path}': '{where}' is a value, not a table")
        if isinstance(node, list):
            node[_list_index(path, node, last, ".".join(parents))] = value
        elif isinstance(node, dict):
            node[last] = value
        else:
            raise SchemaError(f"parameter '{path}': '{'.'.join(parents)}' is a value, not a table")
    return result


def _list_index(path: str, items: list, part: str, where: str) -> int:
    """The 0-based index of element ``part`` (numbered from 1) of the list at ``where``."""
    if not (part.isdigit() and 1 <= int(part) <= len(items)):
        raise SchemaError(
            f"parameter '{path}': no element '{part}' in '{where}': allowed 1 to {len(items)} "
            "(elements are numbered from 1)"
        )
    return int(part) - 1


def embedded_scenario_text(name: str = DEFAULT) -> str:
    """The text of an embedded scenario (one of EMBEDDED)."""
    return resources.files("cosim.scenarios").joinpath(f"{name}.toml").read_text()


def paper_case() -> Scenario:
    """The paper's case with one rock and no estimators: the embedded default scenario without its
    ``[estimators]`` and ``[[rock.changes]]`` (the base of the studies, which set their rocks)."""
    data = copy.deepcopy(load_scenario().document)
    data.pop("estimators", None)
    data["rock"].pop("changes", None)
    return parse_scenario(data, "the paper's case")


def load_scenario(path: str | Path | None = None) -> Scenario:
    """Load and validate a scenario file; None or ``"default"`` gives the embedded default, the name
    of another embedded scenario (EMBEDDED: ``"stick_slip"``, ``"off_bottom"``) that one."""
    data, source, base = _read_document(path)
    return parse_scenario(data, source, base)


def load_well(path: str | Path | None = None) -> Well:
    """The well of a scenario file (None or ``"default"``: the embedded default's): only the sections that
    describe it (:data:`WELL_SECTIONS`) are required and validated, so a well-only file serves the commands
    that need nothing else (reconstruct, estimate)."""
    data, source, _ = _read_document(path)
    unknown = [k for k in data if k not in SCHEMA]
    if unknown:
        raise SchemaError(f"{source}: unknown section [{unknown[0]}]: allowed sections are {', '.join(SCHEMA)}")
    doc = {}
    for name in WELL_SECTIONS:
        if name not in data:
            raise SchemaError(f"{source}: missing section [{name}] (the well needs {', '.join(WELL_SECTIONS)})")
        doc[name] = validate(data[name], SCHEMA[name], f"{source}: [{name}]")
    if "friction" in data:
        doc["friction"] = validate(data["friction"], SCHEMA["friction"], f"{source}: [friction]")
    return _well(doc, f"{source}: ")


def _read_document(path: str | Path | None) -> tuple[dict, str, Path]:
    """The TOML document of a scenario file (or the embedded default), its name for messages, its folder."""
    if path is None or str(path) in EMBEDDED:
        name = DEFAULT if path is None else str(path)
        text, source, base = embedded_scenario_text(name), f"{name} scenario".replace("_", "-"), Path.cwd()
    else:
        p = Path(path)
        try:
            text = p.read_text()
        except OSError as e:
            raise SchemaError(f"{p}: cannot read scenario ({e.strerror})") from None
        source, base = str(p), p.resolve().parent
    try:
        return tomllib.loads(text), source, base
    except tomllib.TOMLDecodeError as e:
        raise SchemaError(f"{source}: not valid TOML ({e})") from None


def parse_scenario(data: Mapping, source: str = "scenario", base_dir: Path | None = None) -> Scenario:
    """Validate a scenario document; relative paths (CSV records, models) are taken from ``base_dir`` (default: the
    current directory, kept in the scenario so that its overrides are parsed from the same folder)."""
    base_dir = (base_dir or Path.cwd()).resolve()
    unknown = [k for k in data if k not in SCHEMA]
    if unknown:
        raise SchemaError(f"{source}: unknown section [{unknown[0]}]: allowed sections are {', '.join(SCHEMA)}")
    doc: dict[str, dict] = {}
    for name, schema in SCHEMA.items():
        if name not in data:
            if name in OPTIONAL_SECTIONS:
                continue
            raise SchemaError(f"{source}: missing section [{name}]")
        if name == "input":
            doc[name] = _validate_signal(data[name], f"{source}: [input]", INPUT_KINDS, base_dir)
        elif name == "top_drive":
            doc[name] = _validate_with_signal(
                data[name], f"{source}: [top_drive]", "top_drive", "speed", SPEED_KINDS, "rad/s", base_dir
            )
        elif name == "top":
            doc[name] = _validate_with_signal(
                data[name], f"{source}: [top]", "top", "velocity", VELOCITY_KINDS, "m/s", base_dir
            )
        elif name == "estimators":
            doc[name] = validate_estimators(data[name], f"{source}: [estimators]", base_dir)
        elif name == "rock":
            doc[name] = validate(_rock_from_catalogue(data[name], f"{source}: "), schema, f"{source}: [{name}]")
        else:
            doc[name] = validate(data[name], schema, f"{source}: [{name}]")
    return _build(doc, source, copy.deepcopy(dict(data)), base_dir)


@lru_cache(maxsize=1)
def paper_rocks() -> dict[str, Rock]:
    """The rock catalogue (``rocks.toml``): the paper's sand, sandstone and granite (section 6.2), SI."""
    table = tomllib.loads(resources.files("cosim.scenarios").joinpath("rocks.toml").read_text())
    return {name: Rock(name, **values) for name, values in table.items()}


def _rock_from_catalogue(table: object, where: str) -> object:
    """``[rock]`` (and each ``[[rock.changes]]``) with the values of a catalogue rock filled in where
    the table names one (``name = "granite"``) and does not give them itself; SchemaError for a name
    the catalogue does not hold in a table that gives no ``intrinsic_energy`` (nothing to drill)."""
    if not isinstance(table, Mapping):
        return table

    def filled(entry: object, location: str) -> object:
        if not isinstance(entry, Mapping) or "name" not in entry:
            return entry
        if entry["name"] not in paper_rocks():
            if "intrinsic_energy" not in entry:
                raise SchemaError(
                    f"{where}{location} name = {entry['name']!r} is not a rock of the catalogue: allowed "
                    f"{', '.join(map(repr, paper_rocks()))} (cosim/scenarios/rocks.toml), or give the "
                    "rock's intrinsic_energy (Pa)"
                )
            return entry
        rock = paper_rocks()[entry["name"]]
        return {**{k: getattr(rock, k) for k in ("intrinsic_energy", "vp", "vs", "density")}, **entry}

    result = dict(filled(table, "[rock]"))
    if isinstance(result.get("changes"), list):
        result["changes"] = [filled(c, f"[[rock.changes]] #{i}") for i, c in enumerate(result["changes"], start=1)]
    return result


def _validate_signal(table: object, where: str, kinds: dict[str, dict[str, Key]], base_dir: Path) -> dict:
    """A signal of time: ``kind`` and the keys of that kind (a CSV path made absolute)."""
    if not isinstance(table, Mapping):
        raise SchemaError(f"{where} must be a table")
    kind = validate({"kind": table["kind"]} if "kind" in table else {}, SCHEMA["input"], where)["kind"]
    rest = {k: v for k, v in table.items() if k != "kind"}
    result = {"kind": kind, **validate(rest, kinds[kind], f'{where} (kind "{kind}")')}
    if kind == "csv":
        result["path"] = str((base_dir / result["path"]).resolve())
    return result


#: How far the survey's last point may lie from the bit (m): one stand, the usual lag of the last survey
#: station behind the bit while drilling. Further before, the inclination of the string's end would be
#: guessed; further past, the string is shorter than the surveyed hole (a section missing?).
SURVEY_END_TOLERANCE = 30.0


def _well(doc: Mapping[str, dict], where: str) -> Well:
    well = _well_object(doc, where)
    end, length = well.survey.md[-1], well.length
    if abs(end - length) > SURVEY_END_TOLERANCE:
        side = "before" if end < length else "past"
        raise SchemaError(
            f"{where}[survey] md ends at {end:g} m, {abs(end - length):g} m {side} the bit at "
            f"{length:g} m (the sections' lengths): allowed within {SURVEY_END_TOLERANCE:g} m of the bit "
            "(one stand); give the survey as drilled, to the bit, or check [[string.sections]]"
        )
    return well


def _well_object(doc: Mapping[str, dict], where: str) -> Well:
    try:
        return Well(
            sections=tuple(Section(**s) for s in doc["string"]["sections"]),
            survey=Survey.from_degrees(doc["survey"]["md"], doc["survey"]["inclination_deg"]),
            bha=Bha(**{k: v for k, v in doc["bha"].items() if k != "wall_contact"}),
            bit=Bit(**{k: v for k, v in doc["bit"].items() if k not in BIT_LAW_KEYS}),
            mud_density=doc["string"]["mud_density"],
            gravity=doc["string"]["gravity"],
            friction=SideFriction(**doc.get("friction", {})),
        )
    except ValueError as e:
        raise SchemaError(where + str(e)) from None


def _validate_with_signal(
    table: object, where: str, section: str, key: str, kinds: dict[str, dict[str, Key]], unit: str, base_dir: Path
) -> dict:
    """``[top_drive]`` or ``[top]``: its signal ``key`` (``speed``, ``velocity``) a number (a constant) or a
    signal table of ``kinds`` (written back as a table), the rest by the schema. [top_drive] needs its speed;
    [top]'s velocity is checked where the velocity top needs it (_velocity_top)."""
    if not isinstance(table, Mapping):
        raise SchemaError(f"{where} must be a table")
    unknown = [k for k in table if k not in SCHEMA[section]]
    if unknown:
        raise SchemaError(f"{where} unknown key '{unknown[0]}': allowed keys are {', '.join(SCHEMA[section])}")
    if key not in table and SCHEMA[section][key].required:
        raise SchemaError(f"{where} missing key '{key}' (a number in {unit}, or a signal table with a 'kind')")
    rest = {k: v for k, v in SCHEMA[section].items() if k != key}
    result = validate({k: v for k, v in table.items() if k != key}, rest, where)
    if key not in table:
        return result
    signal = table[key]
    if isinstance(signal, Mapping):
        result[key] = _validate_signal(signal, f"{where} {key}", kinds, base_dir)
    else:
        result[key] = {"kind": "constant", **validate({"value": signal}, kinds["constant"], f"{where} {key}")}
    return result


def _build(doc: dict[str, dict], source: str, document: dict, base_dir: Path) -> Scenario:
    """The scenario of a validated document ``doc``; ``document`` and ``base_dir``: what it was parsed from."""
    where = f"{source}: "
    well = _well(doc, where)
    torsion = doc.get("torsion", {}).get("enabled", False)
    if torsion:
        try:
            well.check_torsion()
        except ValueError as e:
            raise SchemaError(where + str(e)) from None
    sim, rock, inp = doc["simulation"], doc["rock"], doc["input"]
    top_drive, speed_playback = _top_drive(doc, where, sim["start_at_rest"], well) if torsion else (None, None)
    n = round(sim["duration"] / sim["step"])
    if n < 1 or not math.isclose(n * sim["step"], sim["duration"], rel_tol=1e-9):
        raise SchemaError(
            f"{where}[simulation] duration = {sim['duration']!r} is out of range: "
            f"allowed a whole number of steps of {sim['step']!r} s"
        )
    changes = tuple(RockChange(**c) for c in rock.get("changes", []))
    if changes and changes[0].time <= sim["start_time"]:
        raise SchemaError(
            f"{where}[[rock.changes]] #1: time = {changes[0].time!r} is out of range: allowed > {sim['start_time']!r} "
            "s, the run's start ([simulation] start_time): the run starts in the steady state of [rock], so a "
            "change at or before the start would drill the new rock from the old one's state; set the rock the "
            "run starts in as [rock] (its name or intrinsic_energy) instead"
        )
    for a, b in pairwise(changes):
        if b.time <= a.time:
            raise SchemaError(
                f"{where}[[rock.changes]] time = {b.time!r} is out of range: "
                f"allowed > {a.time!r} s (times strictly increasing)"
            )
    _check_changes_in_run(changes, sim, where)
    playback = _signal_data(inp, f"{where}[input]", well)
    _check_torsion_sensors(doc.get("sensors"), torsion, bool(doc.get("estimators")), where)
    bit_law = _bit_law(doc["bit"], torsion, where)
    check_bit_law(doc.get("estimators", {}), well.bit, f"{where}[estimators]")
    _check_bit_speed(doc, torsion, where)
    velocity_top, velocity_playback = _velocity_top(doc.get("top", {}), where, well)
    return Scenario(
        well=well,
        intrinsic_energy=rock["intrinsic_energy"],
        rock_changes=changes,
        duration=sim["duration"],
        cells=sim["cells"],
        step=sim["step"],
        start_time=sim["start_time"],
        start_at_rest=sim["start_at_rest"],
        input_derivatives=sim["input_derivatives"],
        sensors=_sensors(doc.get("sensors"), sim["step"]),
        estimators=estimator_settings(doc.get("estimators")),
        data=doc,
        source=source,
        _playback=playback,
        torsion=torsion,
        top_drive=top_drive,
        _speed_playback=speed_playback,
        bit_law=bit_law,
        velocity_top=velocity_top,
        _velocity_playback=velocity_playback,
        bha_wall_contact=doc["bha"].get("wall_contact", False),
        drawworks=tuple(doc.get("top", {}).get(k, 0.0) for k in ("drawworks_stiffness", "drawworks_mass")),
        document=document,
        base_dir=base_dir,
    )


class UnreachedRockChangeWarning(UserWarning):
    """A formation change scheduled after the run's end: the run ends before the bit reaches it."""


def _check_changes_in_run(changes: tuple[RockChange, ...], sim: dict, where: str) -> None:
    """Warn (:class:`UnreachedRockChangeWarning`) of the formation changes after the run's end (start_time +
    duration; a change at the end, to the round-off of a whole number of steps, is reached): a run shortened
    before a change (the default scenario's first 10 s) is a legitimate run of the scenario's first part, but the
    user is told which changes it does not drill."""
    end = sim["start_time"] + sim["duration"]
    late = [(k, c) for k, c in enumerate(changes, start=1) if c.time > end + 1e-9 * sim["step"]]
    if late:
        k, change = late[0]
        more = f" (and {len(late) - 1} later)" if len(late) > 1 else ""
        warnings.warn(
            f"{where}[[rock.changes]] #{k}: time = {change.time!r} s{more} is after the run's end, {end!r} s "
            f"([simulation] start_time {sim['start_time']!r} s + duration {sim['duration']!r} s): the run does not "
            "drill it (lengthen the run to drill it; rock.changes = [] leaves the changes out)",
            UnreachedRockChangeWarning,
            stacklevel=2,
        )


#: Why the tracker and the calibration need a constant top-drive speed with torsion (their refusals' one text).
BIT_SPEED_RULE = (
    "its bit law (8) takes the bit's speed as constant: with torsion the bit turns with the string, on average at "
    "the top drive's speed"
)


def _check_bit_speed(doc: Mapping[str, dict], torsion: bool, where: str) -> None:
    """With torsion the tracker and the calibration take the bit's speed as the top drive's constant setpoint
    (:meth:`Scenario.well_at_bit_speed`): a varying one is refused when the file is read."""
    kind = doc.get("top_drive", {}).get("speed", {}).get("kind")
    for name in ("tracker", "calibration"):
        if torsion and name in doc.get("estimators", {}) and kind != "constant":
            raise SchemaError(
                f"{where}[estimators.{name}] with torsion and a [top_drive] speed of kind '{kind}': allowed a "
                f"constant speed ({BIT_SPEED_RULE})"
            )


def _bit_law(bit: dict, torsion: bool, where: str) -> BitLaw:
    """The regenerative law's constants of a validated [bit] (BIT_LAW_DEFAULTS where it gives none); the
    regenerative law needs torsion."""
    if bit.get("law") == "regenerative" and not torsion:
        raise SchemaError(
            f"{where}[bit] law = 'regenerative' is out of range with the torsion off: allowed with "
            "[torsion] enabled = true (the law needs the bit's own rotation), or law = 'linear'"
        )
    return BitLaw(**{**BIT_LAW_DEFAULTS, **{k: bit[k] for k in BIT_LAW_KEYS if k in bit}})


def _velocity_top(top: dict, where: str, well: Well) -> tuple[bool, tuple[np.ndarray, np.ndarray] | None]:
    """Whether [top] imposes the hook speed, and the record its velocity plays back (or None)."""
    if top.get("boundary", "force") == "force":
        return False, None
    if "velocity" not in top:
        raise SchemaError(
            f"{where}[top] missing key 'velocity' (a number in m/s, positive downward, or a signal "
            "table with a 'kind'): the velocity top needs the hook speed"
        )
    return True, _signal_data(top["velocity"], f"{where}[top] velocity", well)


def _top_drive(
    doc: dict, where: str, at_rest: bool, well: Well
) -> tuple[TopDrive, tuple[np.ndarray, np.ndarray] | None]:
    """The top drive of a scenario with torsion, and the record its speed plays back (or None)."""
    if "top_drive" not in doc:
        raise SchemaError(f"{where}[top_drive] is missing: the torsion needs the top drive's speed")
    table = doc["top_drive"]
    if not at_rest and table["ki"] == 0 and table.get("mode", "pi") == "pi":
        raise SchemaError(
            f"{where}[top_drive] ki = 0.0 is out of range: allowed > 0 for a start in the steady "
            "state (the integral action holds it), or [simulation] start_at_rest = true"
        )
    speed = table["speed"]
    playback = _signal_data(speed, f"{where}[top_drive] speed", well)
    lowest = {
        "sine": lambda: speed["mean"] - speed["amplitude"],
        "chirp": lambda: speed["mean"] - speed["amplitude"],
        "prbs": lambda: speed["mean"] - speed["amplitude"],
        "sines": lambda: speed["mean"] - sum(speed["amplitudes"]),
        "csv": lambda: float(np.min(playback[1])),
    }
    if speed["kind"] in lowest and lowest[speed["kind"]]() < 0:
        raise SchemaError(
            f"{where}[top_drive] speed falls to {lowest[speed['kind']]():g} rad/s: allowed >= 0 "
            "(the setpoint never turns the string backward)"
        )
    return TopDrive(
        table["inertia"],
        table["kp"],
        table["ki"],
        table.get("mode", "pi") == "imposed",
        table.get("torque_max", 0.0),
        table.get("power_max", 0.0),
    ), playback


def _signal_data(signal: dict, where: str, well: Well) -> tuple[np.ndarray, np.ndarray] | None:
    """The record a CSV signal plays back (None for the other kinds, whose list lengths are checked)."""
    if signal["kind"] == "csv":
        try:
            return _read_record(Path(signal["path"]), signal["column"], well)
        except ValueError as e:
            raise SchemaError(f"{where} path: {e}") from None
    pairs = {"sines": ("amplitudes", "frequencies", "phases"), "steps": ("times", "values")}.get(signal["kind"], ())
    lengths = {k: len(signal[k]) for k in pairs if k in signal}
    if len(set(lengths.values())) > 1:
        raise SchemaError(f"{where} {', '.join(lengths)} have lengths {list(lengths.values())}: allowed equal lengths")
    if signal["kind"] == "steps" and any(b <= a for a, b in pairwise(signal["times"])):
        raise SchemaError(f"{where} times = {signal['times']} is out of range: allowed strictly increasing")
    if signal["kind"] == "prbs" and signal["ramp"] > signal["clock"]:
        raise SchemaError(
            f"{where} ramp = {signal['ramp']!r} is out of range: allowed 0 to the clock, {signal['clock']!r} s"
        )
    return None


#: The keys of one signal's sensor in [sensors]: ``<kind>_<signal>`` for each kind.
SENSOR_KINDS = ("snr", "offset", "quantization")


def _given_sensor_keys(table: dict | None, name: str) -> list[str]:
    """The keys of a validated [sensors] that give the signal ``name`` a sensor: its SNR, a non-zero offset or
    resolution (0, their default, is no sensor)."""
    keys = [f"{kind}_{name}" for kind in SENSOR_KINDS]
    return [key for key in keys if key in (table or {}) and (key.startswith("snr") or table[key] != 0.0)]


def _read_record(path: Path, column: str, well: Well) -> tuple[np.ndarray, np.ndarray]:
    """The times (s) and ``column`` of an input record, read as a measurement file's are
    (:func:`cosim.io.measurements.read_record`: its time column ``t``, or ``t[UNIT]`` converted to s; an
    undeclared one's sample interval checked against ``well``)."""
    record = read_record(path, (column,), well)
    return record["t"], record[column]


def _sensors(table: dict | None, step: float) -> dict[str, Sensor]:
    """Sensors of the top signals, sampling at the communication step, seeds [seed, index of the signal]: one for
    each signal with any of its keys given (:func:`_given_sensor_keys`; without its SNR, no noise)."""
    if table is None:
        return {}
    seeds = {
        **{name: k for k, name in enumerate(TOP_SIGNALS)},
        **{name: 3 + k for k, name in enumerate(TORSION_SENSED)},
    }
    return {
        name: Sensor(
            snr=table.get(f"snr_{name}"),
            rate=1.0 / step,
            seed=(table["seed"], k),
            offset=table[f"offset_{name}"],
            quantization=table[f"quantization_{name}"],
        )
        for name, k in seeds.items()
        if _given_sensor_keys(table, name)
    }


def _check_torsion_sensors(table: dict | None, torsion: bool, estimators: bool, where: str) -> None:
    """The top's rotation has sensors only with the torsion on, and only in a run without [estimators] (whose
    blocks take the rotation as the FMU gives it)."""
    given = [key for name in TORSION_SENSED for key in _given_sensor_keys(table, name)]
    if given and not torsion:
        raise SchemaError(
            f"{where}[sensors] {given[0]} is out of range with the torsion off: allowed with [torsion] enabled = true"
        )
    if given and estimators:
        raise SchemaError(
            f"{where}[sensors] {given[0]} is out of range with [estimators]: their blocks take the top's "
            "rotation as the FMU gives it; allowed in a run without [estimators]"
        )


def scenario_toml(scenario: Scenario) -> str:
    """The scenario as run, as TOML (reloads to the same scenario)."""
    return dumps(scenario.data)
