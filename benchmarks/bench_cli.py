"""Start-up time of the command line: ``drillcosim --help`` and each subcommand's ``--help``; and of a run
without estimators: what a sweep's worker imports for it, and ``drillcosim simulate`` of a short one.

Each is a fresh process (what a user's shell, or a pool or Dask cluster for its workers, starts), timed
wall-clock, the median of ``--repeat`` runs; printed beside the bare interpreter's start-up (``python -c
pass``) in the same run, as a ratio. Targets: ``drillcosim --help`` <= 0.3 s; a run without estimators
imports none of the estimators' libraries (scipy, scikit-learn: their import is printed last, for scale).
The run: the paper's case without estimators, 0.5 s on 50 cells, its FMU built before the timing.

    python benchmarks/bench_cli.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cosim.run.plant import default_fmu
from cosim.scenarios.loader import paper_case
from cosim.scenarios.toml_writer import dumps

COMMANDS = ([], ["run"], ["simulate"], ["sweep"], ["reconstruct"], ["estimate"], ["train-ml"], ["study"], ["fmu"])


def startup(arguments: list[str], repeat: int) -> float:
    """Median wall time (s) of ``repeat`` fresh processes ``python arguments``."""
    times = []
    for _ in range(repeat):
        began = time.perf_counter()
        subprocess.run([sys.executable, *arguments], check=True, stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - began)
    return statistics.median(times)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    bare = startup(["-c", "pass"], args.repeat)

    def show(label: str, seconds: float) -> None:
        print(f"{label:40s} {seconds:7.3f} s  ({seconds / bare:5.1f} x python)")

    print(f"{'python -c pass':40s} {bare:7.3f} s")
    for words in COMMANDS:
        show(" ".join(["drillcosim", *words, "--help"]), startup(["-m", "cosim", *words, "--help"], args.repeat))
    scenario = paper_case().with_overrides({"simulation.duration": 0.5, "simulation.cells": 50})
    default_fmu()  # the plant every run starts from, built (or found in the cache) before the timing
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run.toml"
        path.write_text(dumps(scenario.document))
        show("import cosim.run.simulation", startup(["-c", "import cosim.run.simulation"], args.repeat))
        simulate = ["-m", "cosim", "simulate", str(path), "-o", str(Path(tmp) / "m.csv"), "--overwrite"]
        show("drillcosim simulate (no estimators)", startup(simulate, args.repeat))
    show("import scipy.signal, sklearn.base", startup(["-c", "import scipy.signal, sklearn.base"], args.repeat))


if __name__ == "__main__":
    main()
