"""Fuzzing the FMU (tests/fmu_fuzz.py) in a subprocess, so that a crash fails the test:
thousands of corrupted serialized states and of random call sequences with extreme
parameters and inputs. Every one must end in fmi2OK or in fmi2Error with a logged
message, and no output may come back with fmi2OK unless it is finite. Fixed seeds: a
failure names its case, and reruns reproduce it. The slow versions try more seeds."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from figures import report
from repo_paths import TESTS

WORKER = TESTS / "fmu_fuzz.py"
STATE_CASES, CALL_CASES = 4000, 3000
TIMEOUT = 900  # s; the normal cases take seconds (a hang is a failure too)


def fuzz(mode: str, fmu_dir: Path, seed: int, cases: int) -> dict:
    result = subprocess.run(
        [sys.executable, str(WORKER), mode, str(fmu_dir), str(seed), str(cases)],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert result.returncode == 0, f"the FMU process died (status {result.returncode}):\n{result.stderr[-3000:]}"
    return json.loads(result.stdout)


def check_states(fmu_dir: Path, seed: int, cases: int) -> None:
    outcome = fuzz("states", fmu_dir, seed, cases)
    report(f"seed {seed}: {outcome['counts']}")
    assert outcome["violations"] == []
    counts = outcome["counts"]
    assert sum(counts.values()) == cases
    # both branches were exercised: corrupted states refused, and valid ones restored and stepped
    assert counts.get("refused", 0) > cases / 2 and counts.get("accepted and stepped", 0) > 0


def check_calls(fmu_dir: Path, seed: int, cases: int) -> None:
    outcome = fuzz("calls", fmu_dir, seed, cases)
    report(f"seed {seed}: {outcome['counts']}")
    assert outcome["violations"] == []
    counts = outcome["counts"]
    assert counts.get("op_step ok", 0) > cases / 20 and counts.get("op_step refused", 0) > 0


def test_corrupted_serialized_states_are_refused_or_run_without_crashing(fmu_dir):
    check_states(fmu_dir, seed=1, cases=STATE_CASES)


def test_random_calls_with_extreme_values_never_crash_nor_return_non_finite_outputs(fmu_dir):
    check_calls(fmu_dir, seed=1, cases=CALL_CASES)


@pytest.fixture(scope="module")
def observer_dir(tmp_path_factory) -> Path:
    """The Observer FMU of the default scenario with torsion and the rock tracker, unzipped."""
    from fmpy import extract

    from cosim.run.observer import observer_fmu
    from cosim.scenarios.loader import load_scenario

    fmu = observer_fmu(load_scenario().with_overrides({"torsion.enabled": True}), rock_tracker=True)
    return Path(extract(str(fmu), str(tmp_path_factory.mktemp("observer"))))


def test_random_calls_on_the_observer_never_crash_nor_return_non_finite_outputs(observer_dir):
    check_calls(observer_dir, seed=1, cases=CALL_CASES // 3)  # each case reads and checks its resource file


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(2, 7))
def test_fuzz_more_seeds(fmu_dir, seed):
    check_states(fmu_dir, seed, 10 * STATE_CASES)
    check_calls(fmu_dir, seed, 10 * CALL_CASES)
