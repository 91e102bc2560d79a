"""The README's Python sweep, run as a user runs it: a script whose two spawned workers import it."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pyarrow.parquet as pq
from repo_paths import ROOT

#: The snippet's figures -> shorter ones (the same code, a fast run).
SHORTER = {'"simulation.duration": 5.0': '"simulation.duration": 0.1', "samples=20": "samples=2"}


def sweep_snippet() -> str:
    """The fenced Python block of the README's Sweeps section."""
    section = (ROOT / "README.md").read_text().split("\n## Sweeps\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 1, "the README's Sweeps section should hold one Python block"
    return blocks[0]


def test_the_readme_sweep_runs_as_a_script_with_two_workers(tmp_path):
    code = sweep_snippet()
    assert "Executor(workers=2)" in code
    for figure, shorter in SHORTER.items():
        assert figure in code, figure
        code = code.replace(figure, shorter)
    script = tmp_path / "sweep_script.py"
    script.write_text(code)
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    results = tmp_path / "out" / "sweep" / "results.parquet"
    assert done.stdout.strip() == str(Path("out/sweep/results.parquet"))
    table = pq.read_table(results).to_pydict()
    assert table["status"] == ["ok", "ok"]
    assert 11e6 <= min(table["rock.intrinsic_energy"]) < max(table["rock.intrinsic_energy"]) <= 175e6
