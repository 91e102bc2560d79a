"""Start-up time of the command line: ``drillcosim --help`` and each subcommand's ``--help``.

Each is a fresh ``python -m cosim`` process (what a user's shell starts), timed wall-clock,
the median of ``--repeat`` runs; printed beside the bare interpreter's start-up
(``python -c pass``) in the same run, as a ratio. Target: ``drillcosim --help`` <= 0.3 s.

    python benchmarks/bench_cli.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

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
    print(f"{'python -c pass':32s} {bare:7.3f} s")
    for words in COMMANDS:
        seconds = startup(["-m", "cosim", *words, "--help"], args.repeat)
        print(f"{' '.join(['drillcosim', *words, '--help']):32s} {seconds:7.3f} s  ({seconds / bare:5.1f} x python)")


if __name__ == "__main__":
    main()
