"""benchmarks/bench_held_inputs.py runs and prints the held-minus-interpolated figures of each signal."""

from __future__ import annotations

import subprocess
import sys

from repo_paths import ROOT


def test_bench_held_inputs_prints_a_line_per_signal():
    done = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "bench_held_inputs.py"), "--duration", "1"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    header, *figures = done.stdout.splitlines()
    assert "held minus interpolated" in header
    assert [line.split(":")[0] for line in figures] == ["bit_force", "bit_velocity", "top_force", "top_velocity"]
    assert all("rms / std" in line for line in figures), done.stdout
