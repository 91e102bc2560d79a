"""Our FMU against the JSV 2019 code on their Coupled/ model: limit cycles at 20 and 60 rpm.

    python benchmarks/bench_jsv2019.py [--cells 500 2000 8000] [--window 20]

Prints, for each top-drive speed and for two windows (the kick's first torsional oscillation, 2 to
12 s, and the last --window s), the figures of the stored runs of their code (tests/data/jsv2019/, at
1000, 2000 and 4000 of their cells; README there) and of our FMU on the same case, the same duration,
at each of --cells: the dominant period (s), the amplitude (max - min)/2 and its growth rate (1/s; 0 on
a limit cycle, negative while the vibration decays) of the bit velocity (m/s) and of the bit angular
velocity (rad/s), and the share of the time the bit is stuck (below 0.1 rad/s, their stick test).
The case and the figures are those of tests/jsv2019.py; our FMU needs the regenerative bit law, the
velocity top and the imposed top-drive speed, and the script says so if the built FMU lacks them.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fmpy import extract

# the tests' helpers, and the repository before them: tests/ holds folders named like its packages
sys.path[:0] = [str(Path(__file__).resolve().parents[1]), str(Path(__file__).resolve().parents[1] / "tests")]

import jsv2019  # noqa: E402

from cosim.run.plant import default_fmu  # noqa: E402

HEADER = (
    f"{'run':<22}{'v_b period s':>13}{'v_b ampl. m/s':>15}{'v_b growth 1/s':>16}{'Om_b period s':>15}"
    f"{'Om_b ampl. rad/s':>18}{'Om_b growth 1/s':>17}{'stuck':>7}"
)
#: The windows (start, stop, s) compared: the kick's first torsional oscillation, then the end of the run.
FIRST = (2.0, 12.0)


def row(name: str, run: dict, start: float, stop: float) -> str:
    """One table line: the figures of a run over start <= t < stop (s)."""
    axial = jsv2019.cycle(run["t"], run["bit_velocity"], start, stop)
    torsional = jsv2019.cycle(run["t"], run["bit_angular_velocity"], start, stop)
    keep = run["t"] < stop
    stuck = jsv2019.stuck_share(run["t"][keep], run["bit_angular_velocity"][keep], start)
    return (
        f"{name:<22}{axial.period:>13.4f}{axial.amplitude:>15.3e}{axial.growth_rate:>16.4f}"
        f"{torsional.period:>15.4f}{torsional.amplitude:>18.4f}{torsional.growth_rate:>17.4f}{stuck:>7.0%}"
    )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, nargs="+", default=[500, 2000, 8000], help="our FMU's cells")
    parser.add_argument("--window", type=float, default=20.0, help="the last s of each run compared")
    args = parser.parse_args(argv)
    records = jsv2019.load_records()
    fmu_dir = Path(extract(str(default_fmu())))
    missing = jsv2019.missing_variables(fmu_dir)
    for rpm in sorted({rpm for rpm, _ in records}):
        theirs = {f"JSV 2019, {cells} cells": run for (r, cells), run in sorted(records.items()) if r == rpm}
        duration = float(next(iter(theirs.values()))["t"][-1])
        if missing:
            print(f"our FMU: not run, the built FMU lacks {', '.join(missing)}")
        ours = (
            {}
            if missing
            else {f"our FMU, {cells} cells": jsv2019.simulate(fmu_dir, rpm, cells, duration) for cells in args.cells}
        )
        for start, stop in (FIRST, (duration - args.window, duration + 1.0)):
            print(f"{rpm} rpm, V0 = 30 m/h, figures over t = {start:g} to {min(stop, duration):g} s")
            print(HEADER)
            for name, run in (theirs | ours).items():
                print(row(name, run, start, stop))


if __name__ == "__main__":
    main()
