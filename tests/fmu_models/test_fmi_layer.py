"""The FMI layer is model-independent: the slave and the fmi2/fmi3 entry points name no
model variable (they see only the generic variable table and the interface of model.h),
and the states each entry point allows are written once, as STATES_<function> macros."""

from __future__ import annotations

import re

import pytest

from fmu_models.build import PACKAGE_DIR

LAYER = ("slave.c", "slave.h", "slave_state.c", "fmi2_functions.c", "fmi3_functions.c")


@pytest.mark.parametrize("name", LAYER)
def test_fmi_layer_names_no_model_variable(name):
    text = (PACKAGE_DIR / name).read_text()
    assert re.findall(r"\bDS_\w+", text) == []
    assert re.findall(r"\bds_\w+", text) == []


@pytest.mark.parametrize("name", ("fmi2_functions.c", "fmi3_functions.c"))
def test_allowed_states_come_from_the_one_table(name):
    lines = (PACKAGE_DIR / name).read_text().splitlines()
    states = re.compile(r"\b(ST_[A-Z_]+|SL_ANY_STATE|SL_READABLE|SL_SETTABLE|SL_STEPPED)\b")
    inline = [line for line in lines if states.search(line) and not line.startswith("#define STATES_")]
    assert inline == []
    table = {m.group(1) for line in lines if (m := re.match(r"#define STATES_(\w+) ", line))}
    checked = set(re.findall(r"SL_ALLOWED\(\w+, (\w+)\)", "\n".join(lines)))
    assert checked and checked <= table
