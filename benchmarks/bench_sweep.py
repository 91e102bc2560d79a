"""Sweep throughput: runs per minute of the default case (20 s, 500 cells) with 1 and 2 workers.

A Latin hypercube over the rock's intrinsic energy (sand to granite), built in Python
(:class:`cosim.batch.sweep.Sweep`) and written to a temporary directory. Prints runs per
minute for each worker count and the speed-up (target >= 1.8 with 2 workers on 2 free
cores; pool start-up is included).

    python benchmarks/bench_sweep.py [--runs 40] [--workers 1 2]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import pyarrow.parquet as pq

from cosim.batch.executor import Executor
from cosim.batch.sweep import Parameter, Sweep, run_sweep
from cosim.run.plant import default_fmu
from cosim.scenarios.loader import load_scenario


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args()
    fmu = default_fmu()
    rate = {}
    base = load_scenario().with_overrides({"rock.changes": []})  # each run drills its rock throughout
    sweep = Sweep(base, [Parameter("rock.intrinsic_energy", low=11e6, high=175e6)], "lhs", samples=args.runs)
    with tempfile.TemporaryDirectory() as tmp:
        for workers in args.workers:
            began = time.perf_counter()
            result = run_sweep(sweep, Path(tmp) / f"w{workers}", Executor(workers), fmu=fmu)
            elapsed = time.perf_counter() - began
            rows = pq.read_table(result, columns=["status", "elapsed"]).to_pydict()
            assert rows["status"].count("ok") == args.runs, "some runs failed"
            rate[workers] = 60.0 * args.runs / elapsed
            print(
                f"{workers} worker(s): {args.runs} runs in {elapsed:6.2f} s = {rate[workers]:6.1f} runs/min "
                f"(mean {sum(rows['elapsed']) / args.runs:.3f} s per run in a worker)"
            )
    print(f"cores available: {len(os.sched_getaffinity(0))}, load average {os.getloadavg()[0]:.2f}")
    if 1 in rate:
        for workers in rate:
            if workers != 1:
                print(f"speed-up {workers} / 1 workers: {rate[workers] / rate[1]:.2f}")


if __name__ == "__main__":
    main()
