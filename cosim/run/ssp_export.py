"""``drillcosim export-ssp``: a scenario as an SSP 1.0 package any FMI master runs (docs/ssp.md).

The package (:mod:`cosim.io.ssp`) holds the plant, the project's DrillString FMU (FMI 2.0:
:func:`cosim.run.plant.default_fmu`) with the scenario's start values as its parameter set
(``resources/drillstring.ssv``: the well, the rock, the bit, the top drive, the grid, the input
levels; :func:`cosim.run.plant.scenario_start_values`); one SignalTable FMU per input the scenario
drives (:func:`cosim.run.plant.input_sources`: the top force, the rock's changes, the top drive's
speed, the hook speed), named after the input it feeds, playing the input as the master gives it to
the plant with held inputs: the source's value at every communication point t_n = t0 + n h,
held over the step for a piecewise-constant source (the rows where it changes only), linear between
the points otherwise (:func:`signal_table`); with ``[estimators.streaming]`` the scenario's Observer
FMU (:func:`cosim.run.observer.observer_fmu`) fed by the plant's top signals (:func:`observer_links`).
The default experiment is the scenario's start, stop and step.

The package is exactly ``drillcosim run`` of a scenario with ``[simulation] input_derivatives = false`` (the
plant's inputs held over each step in both); a scenario that interpolates a sloped input is still exported,
with a one-line warning (:func:`held_input_warning`; docs/decisions.md).

What an SSP cannot carry is refused with one line naming the scenario key (:func:`check_exportable`):
the sensors' noise (another tool adds its own: docs/ssp.md), the estimators other than the streaming
reconstruction (they run in our master only), and an input whose value at the start differs from the
level the plant's steady state is for (an importer sets the plant's input from its source during
initialization, so the plant would start from another state).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from cosim.engine.sources import Source
from cosim.io import ssp
from cosim.io.output_dir import output_file
from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_AXIAL, TOP_TORSION, fmu_variables
from cosim.run.plant import default_fmu, input_sources, scenario_start_values
from cosim.run.simulation import recorded_outputs
from cosim.scenarios.estimators import SCHEMA as ESTIMATOR_TABLES
from cosim.scenarios.loader import Scenario
from fmu_models.drillstring.variables import VARIABLES as PLANT_VARIABLES
from fmu_models.signal_table.table import build_signal_table
from fmu_models.variable_table import Variable

PLANT = "drillstring"
#: The plant FMU's and its parameter set's paths in the package.
PLANT_FMU = "resources/DrillString.fmu"
PLANT_PARAMETERS = "resources/drillstring.ssv"
#: The Observer FMU's instance and its path (a scenario with [estimators.streaming]).
OBSERVER = "observer"
OBSERVER_FMU = "resources/Observer.fmu"
#: The scenario key of the signal each plant input is driven by (for the refusals).
INPUT_KEYS = {
    "top_force": "[input]",
    "rock_intrinsic_energy": "[rock] changes",
    "top_drive_speed": "[top_drive] speed",
    "top_velocity_setpoint": "[top] velocity",
}
_PLANT = {v.name: v for v in PLANT_VARIABLES}


def check_exportable(scenario: Scenario) -> None:
    """A ValueError of one line naming the scenario key of the first feature the SSP cannot carry."""
    where = scenario.source
    if scenario.sensors:
        raise ValueError(
            f"{where}: [sensors] ({', '.join(scenario.sensors)}): an SSP package carries no sensor noise; export "
            "the scenario without [sensors] and add the noise in the tool that runs the package (docs/ssp.md)"
        )
    given = [f"[estimators.{name}]" for name in _estimator_tables(scenario) if name != "streaming"]
    if given:
        raise ValueError(
            f"{where}: {', '.join(given)}: these estimators run in drillcosim's own master only; an SSP package "
            "carries [estimators.streaming] (as the Observer FMU): export the scenario without the others"
        )
    for source, name in input_sources(scenario):
        start = source.value(scenario.start_time)
        if start != source.steady_level:
            raise ValueError(
                f"{where}: {INPUT_KEYS[name]}: the signal starts at {start:.17g} but the plant's steady state is "
                f"for its level {source.steady_level:.17g}; an SSP importer sets the plant's {name} from the "
                "signal during initialization, so the plant would start from another state: use a signal that "
                "starts at its level (a sine's phase 0, a step's initial value)"
            )


def _estimator_tables(scenario: Scenario) -> list[str]:
    """The ``[estimators.*]`` tables the scenario has."""
    return [name for name in ESTIMATOR_TABLES if getattr(scenario.estimators, name) is not None]


def observer_links(scenario: Scenario) -> list[tuple[str, str]]:
    """(plant output, observer input) of the Observer FMU: the top signals as the plant gives them (the
    measured ones of a run without sensor noise), with torsion the top's rotation too."""
    names = (*TOP_AXIAL, *TOP_TORSION) if scenario.torsion else TOP_AXIAL
    return [(fmu_variables([name])[name], name) for name in names]


def communication_times(scenario: Scenario) -> np.ndarray:
    """The run's communication points t_n = t0 + n h (s), n = 0 .. duration / h, as the master computes them."""
    n = round(scenario.duration / scenario.step)
    return scenario.start_time + np.arange(n + 1) * scenario.step


def piecewise_constant(source: Source, times: np.ndarray) -> bool:
    """The source has no slope at any of ``times`` (s): a held input and an interpolated one are the same there."""
    return all(source.derivatives(float(t)) == (0.0, 0.0) for t in times)


def held_input_warning(scenario: Scenario) -> str | None:
    """One line when the package is not exactly ``drillcosim run`` of ``scenario``: the scenario gives the plant
    its inputs' time derivatives (``[simulation] input_derivatives``, default true) and one of its inputs has a
    slope, which the package's players hold over each communication step (an SSP carries no input derivatives);
    None when the run holds its inputs too, or they are piecewise constant."""
    if not scenario.input_derivatives:
        return None
    times = communication_times(scenario)
    sloped = [INPUT_KEYS[name] for source, name in input_sources(scenario) if not piecewise_constant(source, times)]
    if not sloped:
        return None
    return (
        f"{scenario.source}: the package holds {', '.join(sloped)} over each communication step of "
        f"{scenario.step:g} s where drillcosim run interpolates it; set [simulation] input_derivatives = false "
        "for a run the package matches exactly (docs/ssp.md)"
    )


def signal_table(source: Source, scenario: Scenario) -> tuple[np.ndarray, np.ndarray, bool]:
    """(times, s; values; held) of the SignalTable that plays ``source`` over the run: its
    value at every communication point (:func:`communication_times`). Held when the source is piecewise
    constant (no slope at any point: constants, steps, a PRBS without ramps), keeping only the rows where
    the value changes; linear between the points otherwise."""
    times = communication_times(scenario)
    values = source.values(times)
    held = piecewise_constant(source, times)
    if held:
        changes = np.concatenate(([True], values[1:] != values[:-1]))
        times, values = times[changes], values[changes]
    return times, values, held


def _connector(v: Variable) -> ssp.Connector:
    """The connector of an FMU variable: its name, causality and type, its description with its unit."""
    unit = f" ({v.unit})" if v.unit else ""
    return ssp.Connector(v.name, v.causality, v.type, f"{v.description}{unit}")


def _observer(scenario: Scenario, files: dict[str, bytes]) -> ssp.Component:
    """The Observer FMU's component (its file added to ``files``): the scenario's streaming reconstruction."""
    from cosim.run.observer import observer_fmu
    from fmu_models.observer.variables import VARIABLES

    files[OBSERVER_FMU] = Path(observer_fmu(scenario)).read_bytes()
    wanted = {name for _, name in observer_links(scenario)} | {*BIT_AXIAL, "estimate_time", "valid"}
    if scenario.torsion:
        wanted |= set(BIT_TORSION)
    return ssp.Component(OBSERVER, OBSERVER_FMU, [_connector(v) for v in VARIABLES if v.name in wanted])


def ssp_system(scenario: Scenario) -> ssp.System:
    """The SSP system of ``scenario`` (checked by :func:`check_exportable`), with its files: the FMUs built
    (and cached) and the plant's parameter set."""
    check_exportable(scenario)
    sources = input_sources(scenario)
    outputs = list(dict.fromkeys(recorded_outputs(scenario).values()))
    components = [
        ssp.Component(
            PLANT,
            PLANT_FMU,
            [_connector(_PLANT[name]) for name in (*(name for _, name in sources), *outputs)],
            PLANT_PARAMETERS,
        )
    ]
    files = {
        PLANT_FMU: Path(default_fmu()).read_bytes(),
        PLANT_PARAMETERS: ssp.parameter_set(PLANT, scenario_start_values(scenario)).encode(),
    }
    connections = []
    for source, name in sources:
        times, values, held = signal_table(source, scenario)
        fmu = f"resources/{name}.fmu"
        files[fmu] = Path(build_signal_table(times, values, held)).read_bytes()
        unit = _PLANT[name].unit
        components.append(
            ssp.Component(name, fmu, [ssp.Connector("value", "output", "Real", f"{INPUT_KEYS[name]} ({unit})")])
        )
        connections.append(ssp.Connection(name, "value", PLANT, name))
    if scenario.estimators.streaming:
        components.append(_observer(scenario, files))
        connections += [ssp.Connection(PLANT, out, OBSERVER, name) for out, name in observer_links(scenario)]
    return ssp.System(
        name=Path(scenario.source).stem or "scenario",
        description=f"drillcosim scenario {scenario.source}",
        components=components,
        connections=connections,
        start=scenario.start_time,
        stop=scenario.start_time + scenario.duration,
        step=scenario.step,
        files=files,
    )


def export_ssp(scenario: Scenario, output: str | os.PathLike, overwrite: bool = False) -> Path:
    """``drillcosim export-ssp``: the SSP package of ``scenario`` written to ``output`` (an existing file only
    with ``overwrite``, into a directory that exists: checked before the build); returns its path."""
    target = output_file(output, overwrite)
    return ssp.write_package(target, ssp_system(scenario))
