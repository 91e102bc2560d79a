"""``drillcosim fmu validate --fmi-version N``: the FMU must be of the FMI version asked for."""

from __future__ import annotations

import pytest
from cli_harness import in_process

from cosim.run.plant import default_fmu


@pytest.mark.parametrize("built, asked", [(3, 2), (2, 3)])
def test_an_fmu_of_another_fmi_version_is_one_line_and_exit_1(built, asked):
    path = default_fmu(fmi_version=built)
    code, out, err = in_process("fmu", "validate", str(path), "--fmi-version", str(asked))
    assert code == 1 and out == ""
    assert err.strip().splitlines() == [
        f"{path}: an FMI {built}.0 FMU (fmiVersion in its modelDescription.xml), not FMI {asked}.0 as requested"
    ]


@pytest.mark.parametrize("built", [2, 3])
@pytest.mark.parametrize("asked", [(), ("--fmi-version", "{built}")])
def test_an_fmu_of_the_asked_or_its_own_version_is_ok(built, asked):
    path = default_fmu(fmi_version=built)
    code, out, err = in_process("fmu", "validate", str(path), *(a.format(built=built) for a in asked))
    assert (code, out, err) == (0, f"{path}: ok\n", "")
