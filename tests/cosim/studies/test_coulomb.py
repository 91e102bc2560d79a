"""``drillcosim study coulomb`` (paper Figures 13-14): the reduced run in the normal suite, the full one slow.

Reduced: 6 s, the FMU at 500 cells and the Richardson reference with 1000; full: 30 s at 1000/2000 cells.
All four bit signals reach Q_ac >= 25 dB on the valid samples against the reference (the paper's figures are
the bit force and velocity; the bit torque met it only once the FMU's wall friction was second order).
"""

from __future__ import annotations

import numpy as np
import pytest
from cli_harness import in_process
from figures import report

from cosim.studies.coulomb import FILES, RECONSTRUCTED


def check(output, duration: float, cells: int, signals) -> None:
    code, stdout, err = in_process(
        "study", "coulomb", "-o", str(output), "--duration", str(duration), "--cells", str(cells)
    )
    assert code == 0, err
    report("\n" + stdout)
    for name in FILES:
        assert (output / name).stat().st_size > 0
    table = np.genfromtxt(output / "coulomb.csv", delimiter=",", names=True)
    valid = table["valid"] == 1.0
    assert valid.mean() >= 0.9
    for name in signals:
        truth, estimate = table[f"{name}_reference"][valid], table[f"{name}_estimate"][valid]
        q_ac = 10 * np.log10(np.sum((truth - truth.mean()) ** 2) / np.sum((truth - estimate) ** 2))
        assert q_ac >= 25.0, name
        assert f"{name}" in stdout


def test_coulomb_study_reduced(tmp_path) -> None:
    check(tmp_path, 6.0, 500, RECONSTRUCTED)
    code, _, err = in_process("study", "coulomb", "-o", str(tmp_path), "--duration", "6", "--cells", "500")
    assert code != 0 and "--overwrite" in err


@pytest.mark.slow
def test_coulomb_study(tmp_path) -> None:
    check(tmp_path, 30.0, 1000, RECONSTRUCTED)
