"""Subcommand export-ssp of ``drillcosim``: a scenario as an SSP 1.0 package (docs/ssp.md)."""

from __future__ import annotations

import argparse

from cosim.cli.estimate_output import print_warnings
from cosim.cli.execution_options import add_overwrite_argument
from cosim.cli.registry import command
from cosim.cli.run_commands import add_set_argument, scenario_from_args


def _export_ssp_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "scenario",
        help="scenario file (TOML), or the name of an embedded one (stick_slip, off_bottom); without [sensors], "
        "and of [estimators] only [estimators.streaming] (the Observer FMU): an SSP package carries no other",
    )
    p.add_argument(
        "-o",
        "--output",
        default="scenario.ssp",
        help="the package to write (default: scenario.ssp); its directory must exist",
    )
    add_overwrite_argument(p, "an existing file of that name")
    add_set_argument(p)


@command(
    "export-ssp",
    "write a scenario as an SSP 1.0 package: the DrillString FMU with the scenario's parameter set, its inputs as "
    "table-player FMUs, the connections and the default experiment, for any FMI master (libcosim, OMSimulator); "
    "the players hold each input over the step: the package is exactly drillcosim run of the scenario with "
    "[simulation] input_derivatives = false (one that interpolates a sloped input gets a warning on stderr)",
    _export_ssp_args,
)
def export_ssp(args: argparse.Namespace) -> int:
    from cosim.run.ssp_export import export_ssp as export  # here: the FMU builder is not --help's
    from cosim.run.ssp_export import held_input_warning

    scenario = scenario_from_args(args)
    print(export(scenario, args.output, args.overwrite))
    print_warnings([warning] if (warning := held_input_warning(scenario)) else [])
    return 0
