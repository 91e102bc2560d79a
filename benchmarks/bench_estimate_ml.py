"""Wall time of ``drillcosim estimate ml``: a record's features and the network's prediction, in this process.

A small network (``train-ml``: --runs runs of the paper's case in sandstone, 8 s at 200
cells, the "quick" grid, 2 folds, ``--force``) and one 8 s record of the same well
(``simulate``), in a temporary directory; prints the median of --repeat estimates of the
JSON's ``wall_time_s`` and of the whole command. Target: under 1 s a record.

    python benchmarks/bench_estimate_ml.py [--runs 16] [--repeat 5]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

from sklearn.exceptions import ConvergenceWarning

# the tests' helpers, and the repository before them: tests/ holds folders named like its packages
sys.path[:0] = [str(Path(__file__).resolve().parents[1]), str(Path(__file__).resolve().parents[1] / "tests")]

from cosim.cli import main as drillcosim  # noqa: E402
from scenario_helpers import small_data, write_scenario  # noqa: E402


def quiet(*args: str) -> str:
    """``drillcosim ARGS`` in this process; its stdout (it must succeed)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        code = drillcosim(list(args))
    if code != 0:
        raise SystemExit(f"drillcosim {' '.join(args)} failed ({code})")
    return out.getvalue()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=16)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        scenario = str(write_scenario(Path(tmp) / "small.toml", small_data(8.0, 200)))
        model, record = str(Path(tmp) / "small.joblib"), str(Path(tmp) / "m.csv")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            quiet(
                "train-ml",
                scenario,
                "-n",
                str(args.runs),
                "-o",
                model,
                "--workers",
                "1",
                "--grid",
                "quick",
                "--cv",
                "2",
                "--force",
            )
        quiet("simulate", scenario, "-o", record)
        reported, whole = [], []
        for _ in range(args.repeat):
            began = time.perf_counter()
            reported.append(json.loads(quiet("estimate", "ml", model, record, "--json"))["wall_time_s"])
            whole.append(time.perf_counter() - began)
    print(
        f"estimate ml, median of {args.repeat}: wall_time_s {statistics.median(reported):.3f} s, "
        f"the command {statistics.median(whole):.3f} s"
    )


if __name__ == "__main__":
    main()
