"""One run to files: the library behind ``drillcosim run`` and ``drillcosim simulate``.

    from cosim import run_scenario, simulate_file
    run_scenario("default", "out", overwrite=True).paths      # results, scenario.toml, summary.json, plots
    simulate_file("default", "meas.csv", swd_out="swd.npz").measurements

``scenario`` is a :class:`~cosim.scenarios.loader.Scenario` or what :func:`~cosim.scenarios.loader.load_scenario`
takes (a TOML file or an embedded name); an output is never one of the inputs and replaces an existing file only
with ``overwrite``; ``max_memory`` (bytes; None: half the machine's) refuses a run too large before it starts
(:func:`cosim.run.simulation.check_memory`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from cosim.io.output_dir import output_file
from cosim.io.tables import write_csv
from cosim.run.simulation import SimulationResult, simulate
from cosim.scenarios.loader import Scenario, load_scenario


@dataclass(frozen=True)
class RunFiles:
    """A run and its files: the ``result``, the ``paths`` written, the ``lines`` describing it
    (:func:`cosim.run.report.describe_run`) and its lift-off ``warning`` (None: none)."""

    result: SimulationResult
    paths: list[Path]
    lines: list[str]
    warning: str | None


@dataclass(frozen=True)
class SimulatedFiles:
    """A run and its measurement file (t, the top signals as measured, the bit's true), its SWD record (None:
    not asked for) and its lift-off ``warning`` (None: none)."""

    result: SimulationResult
    measurements: Path
    swd_record: Path | None
    warning: str | None


def _scenario(scenario: Scenario | str | Path, inputs: Sequence[str | Path]) -> tuple[Scenario, tuple]:
    """The scenario, and the inputs an output must not replace (its file included when it is one)."""
    if isinstance(scenario, Scenario):
        return scenario, tuple(inputs)
    return load_scenario(scenario), (*inputs, scenario)


def run_scenario(
    scenario: Scenario | str | Path,
    out_dir: str | Path = "out",
    overwrite: bool = False,
    progress: bool = False,
    max_memory: float | None = None,
) -> RunFiles:
    """Run ``scenario`` and write its results, the scenario as run, its summary and plots into ``out_dir``
    (:func:`cosim.run.report.write_run`); an earlier run's files there only with ``overwrite``, checked before
    the run."""
    from cosim.run.report import check_run_directory, describe_run, write_run  # matplotlib: for the plots only

    scenario, _ = _scenario(scenario, ())
    check_run_directory(out_dir, overwrite)
    result = simulate(scenario, progress=progress, max_memory=max_memory)
    paths = write_run(result, out_dir)
    return RunFiles(result, paths, describe_run(result), result.lift_off_warning())


def simulate_file(
    scenario: Scenario | str | Path,
    output: str | Path,
    swd_out: str | Path | None = None,
    swd_snr: float | None = None,
    overwrite: bool = False,
    inputs: Sequence[str | Path] = (),
    progress: bool = False,
    max_memory: float | None = None,
) -> SimulatedFiles:
    """Run ``scenario`` and write its measurement file ``output`` (CSV); with ``swd_out`` also the SWD record
    (.npz) of the true bit force of its last ``[estimators.swd]`` window, at a per-channel ``swd_snr`` (None:
    noise-free). ``inputs``: more files the outputs must not replace. The outputs and the SWD record's rock are
    checked before the run."""
    scenario, inputs = _scenario(scenario, inputs)
    out = output_file(output, overwrite, inputs=inputs)
    if swd_out is not None:  # the geophones (CasADi, scipy) and the record's writer only for an SWD record
        from cosim.run.geophones import recorded_rock, swd_window
        from cosim.run.report import write_scenario_record

        swd_out = output_file(swd_out, overwrite, inputs=(*inputs, output))
        if swd_out.resolve() == out.resolve():
            raise ValueError(f"--swd-out {swd_out}: the same file as -o; give it its own")
        recorded_rock(scenario, swd_window(scenario))  # its window within the run, its rock: fail now, not after
        if swd_snr is not None and not swd_snr > 0.0:
            raise ValueError(f"--swd-snr = {swd_snr}: allowed > 0 (or leave it out: noise-free)")
    result = simulate(scenario, progress=progress, max_memory=max_memory)
    write_csv(out, result.measurements())
    record = None
    if swd_out is not None:
        record = write_scenario_record(result, swd_out, swd_snr)
    return SimulatedFiles(result, out, record, result.lift_off_warning())
