"""How the FMU's C sources are laid out: the model in one file per concern, compiled as one
translation unit, every file it needs shipped in the FMU's sources/; the state arrays
addressed by name; the FMU states apart from the slave's state machine; the limits defined
once, in the variable table."""

from __future__ import annotations

import re

import pytest

from fmu_models import build, variable_table
from fmu_models.build import HEADER_NAME, PACKAGE_DIR, VARIANT_HEADER_NAME
from fmu_models.drillstring import variables
from fmu_models.drillstring.spec import SPEC
from fmu_models.generate import LAYER_FILES, SOURCE_FILES, c_header, included_files
from fmu_models.observer.spec import SPEC as OBSERVER

ROOT = PACKAGE_DIR.parent
MODEL_FILES = SPEC.model_files
INCLUDED_FILES = included_files(SPEC)
#: The generated headers: the variable table includes the variant data (the sources include the table only).
GENERATED = {HEADER_NAME, VARIANT_HEADER_NAME}
MODEL_DIR = PACKAGE_DIR / "drillstring"
#: The limits of the variable table, by the name of their C macro in the generated header.
LIMITS = {
    "DS_MAX_SECTIONS": variables.MAX_SECTIONS,
    "DS_MAX_SURVEY_POINTS": variables.MAX_SURVEY_POINTS,
    "DS_MAX_CELLS": variables.MAX_CELLS,
    "DS_CFL_WARNING": variables.CFL_WARNING,
    "FMU_MAX_INPUT_ORDER": variable_table.MAX_INPUT_ORDER,
    "FMU_MAX_STEPS": variable_table.MAX_INTERNAL_STEPS,
}
#: Their names in the variable table, in its order.
PYTHON_LIMITS = (
    "MAX_SECTIONS",
    "MAX_SURVEY_POINTS",
    "MAX_CELLS",
    "CFL_WARNING",
    "MAX_INPUT_ORDER",
    "MAX_INTERNAL_STEPS",
)


def local_includes(name: str) -> list[str]:
    """The files `#include "..."` names in the source `name` (fmpy's FMI headers left out)."""
    text = build.source_paths()[name].read_text()
    return [n for n in re.findall(r'^#include "([^"]+)"', text, re.MULTILINE) if not n.startswith("fmi")]


def included_closure(fmi_version: int) -> set[str]:
    """Every file the compiled file of an FMI version includes, directly or not."""
    seen, todo = set(), list(SOURCE_FILES[fmi_version])
    while todo:
        name = todo.pop()
        for included in [] if name in GENERATED else local_includes(name):
            if included not in seen:
                seen.add(included)
                todo.append(included)
    return seen


@pytest.mark.parametrize("fmi_version", (2, 3))
def test_the_fmu_ships_exactly_the_files_its_one_compiled_file_includes(fmi_version):
    shipped = {name.removeprefix("sources/") for name in build.fmu_files(fmi_version) if name.startswith("sources/")}
    assert included_closure(fmi_version) == set(INCLUDED_FILES) | {HEADER_NAME}
    assert shipped == set(SOURCE_FILES[fmi_version]) | set(INCLUDED_FILES) | GENERATED | (
        {"buildDescription.xml"} if fmi_version == 3 else set()
    )


def test_every_c_file_of_the_package_is_a_source_of_the_fmu():
    on_disk = {p.name for p in MODEL_DIR.glob("*.[ch]")} | {p.name for p in PACKAGE_DIR.glob("*.[ch]")}
    assert on_disk == set(MODEL_FILES) | set(LAYER_FILES) | set(SOURCE_FILES[2]) | set(SOURCE_FILES[3])


def test_every_c_file_of_the_observer_is_a_source_of_its_fmu():
    assert {p.name for p in OBSERVER.directory.glob("*.[ch]")} == set(OBSERVER.model_files)
    shipped = {
        name.removeprefix("sources/") for name in build.fmu_files(2, model=OBSERVER, resources={"observer.bin": b""})
    }
    assert set(OBSERVER.model_files) <= shipped


@pytest.mark.parametrize("name", [n for n in MODEL_FILES if n not in ("model.c", "model.h")])
def test_each_concern_file_says_what_it_holds_and_is_included_once(name):
    text = (MODEL_DIR / name).read_text()
    comment = " ".join(text.split("*/")[0].replace(" * ", " ").split())
    assert text.startswith("/* ") and "part of model.c's translation unit" in comment
    assert local_includes("model.c").count(name) == 1
    assert local_includes(name) == []


@pytest.mark.parametrize("name", MODEL_FILES)
def test_the_model_addresses_its_state_arrays_by_name(name):
    text = (MODEL_DIR / name).read_text()
    assert re.findall(r"\b(?:arrays|scratch|lengths|dissipated)\[\d+\]", text) == []


def test_the_fmu_states_are_apart_from_the_state_machine():
    defined = re.compile(r"^static \w+ \**(sl_state_\w+)\(", re.MULTILINE)
    assert defined.findall((PACKAGE_DIR / "slave.c").read_text()) == []
    assert set(defined.findall((PACKAGE_DIR / "slave_state.c").read_text())) == {
        "sl_state_get",
        "sl_state_set",
        "sl_state_free",
        "sl_state_size",
        "sl_state_serialize",
        "sl_state_deserialize",
    }


def test_the_limits_are_defined_in_the_variable_table_only():
    header = c_header(SPEC)
    for macro, value in LIMITS.items():
        assert re.search(rf"^#define {macro} ([0-9.e+]+)\b", header, re.MULTILINE).group(1) in (
            str(value),
            repr(float(value)),
        )
    sources = (*MODEL_DIR.glob("*.[ch]"), *PACKAGE_DIR.glob("*.[ch]"), *OBSERVER.directory.glob("*.[ch]"))
    defines = {p.name: re.findall(r"^#define \w*(?:MAX|CFL)\w* ", p.read_text(), re.MULTILINE) for p in sources}
    assert {name: found for name, found in defines.items() if found} == {}
    python = [p for part in ("fmu_models", "estimators", "cosim", "benchmarks") for p in (ROOT / part).rglob("*.py")]
    assignment = re.compile(rf"^({'|'.join(PYTHON_LIMITS)})\s*=", re.MULTILINE)
    where = {p.relative_to(ROOT).as_posix(): assignment.findall(p.read_text()) for p in python}
    assert {path: names for path, names in where.items() if names} == {
        "fmu_models/drillstring/variables.py": list(PYTHON_LIMITS[:4]),
        "fmu_models/variable_table.py": list(PYTHON_LIMITS[4:]),
    }
