"""What ``drillcosim estimate`` and ``reconstruct`` print: an estimate (one JSON object or one line) and
warnings (one ``drillcosim: warning: ...`` line each, on stderr)."""

from __future__ import annotations

import json
import sys

from cosim.cli.registry import PROG


def print_estimate(result: dict[str, object], as_json: bool) -> None:
    """One JSON object, or one human line, on stdout; the ``warnings`` a result carries, in the object or as
    ``drillcosim: warning: ...`` lines on stderr."""
    if as_json:
        print(json.dumps(result))
        return
    result = dict(result)
    warnings = result.pop("warnings", [])
    units = {
        "intrinsic_energy_mpa": "MPa",
        "friction_weight": "N",
        "vp": "m/s",
        "vs": "m/s",
        "vp_init": "m/s",
        "wall_time_s": "s",
        "reconstruction_time_s": "s",
        "viscous_coefficient": "N.m.s/rad",
        "torque_offset": "N.m",
        "contact_integral": "N.m",
        "bit_force": "N",
        "residual_rms": "N.m",
    }
    print(
        ", ".join(
            f"{key.removesuffix('_mpa').removesuffix('_s')} = {value:.6g} {units.get(key, '')}".rstrip()
            for key, value in result.items()
        )
    )
    print_warnings(warnings)


def print_warnings(warnings: list[str]) -> None:
    """Each warning as one ``drillcosim: warning: ...`` line on stderr."""
    for warning in warnings:
        print(f"{PROG}: warning: {warning}", file=sys.stderr)
