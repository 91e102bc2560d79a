"""Exit time of a stopped sweep: seconds from the signal to the driver and all its workers gone.

The sweep, its plan and the moments the signal comes at: ``tests/sweep_signals.py`` (the
sweep that ``tests/cosim/batch/test_sweep_interrupt.py`` stops). Prints one line per case: who got
which signals, when, the exit code and the seconds. Target: under 5 s in every case (a
sweep that waited for its running tasks would take about a minute).

    python benchmarks/bench_sweep_interrupt.py
"""

from __future__ import annotations

import argparse
import signal
import sys
import tempfile
from pathlib import Path

# the tests' helpers, and the repository before them: tests/ holds folders named like its packages
sys.path[:0] = [str(Path(__file__).resolve().parents[1]), str(Path(__file__).resolve().parents[1] / "tests")]

from sweep_signals import stop_sweep  # noqa: E402

from cosim.run.plant import default_fmu  # noqa: E402

CASES = [
    ((signal.SIGINT,), "group", "pool starting"),
    ((signal.SIGINT,), "group", "workers importing"),
    ((signal.SIGINT, signal.SIGINT, signal.SIGINT), "group", "runs in flight"),
    ((signal.SIGINT,), "driver", "runs in flight"),
    ((signal.SIGTERM,), "group", "runs in flight"),
]


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    default_fmu()  # built before the first sweep, so that no case times the build
    for signals, target, moment in CASES:
        with tempfile.TemporaryDirectory() as tmp:
            stopped = stop_sweep(Path(tmp), signals, target, moment)
        names = "+".join(signal.Signals(s).name for s in signals)
        print(f"{target} {names} while {moment}: exit {stopped.returncode} after {stopped.elapsed:.2f} s")


if __name__ == "__main__":
    main()
