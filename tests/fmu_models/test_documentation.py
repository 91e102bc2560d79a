"""The FMU's documentation and the package's description follow from what the model has: the
capabilities and limits the FMU's ``documentation/index.html`` states are those of the variable
table, and the one-line descriptions (``pyproject.toml``, ``modelDescription.xml``) name every
capability and FMI version the FMU has."""

from __future__ import annotations

import re
import tomllib
from html import unescape

import pytest
from repo_paths import ROOT

from fmu_harness import open_slave
from fmu_models.build import FMI_VERSIONS
from fmu_models.documentation import index_html
from fmu_models.drillstring.limits import CAPABILITIES, capabilities, limits, present
from fmu_models.drillstring.spec import SPEC
from fmu_models.drillstring.variables import CFL_WARNING, VARIABLES

NAMES = {v.name for v in VARIABLES}


def _denials(text: str) -> list[str]:
    """The sentences of ``text`` that deny a capability ("No torsion", "no lift-off", "axial only")."""
    sentences = re.split(r"(?<=[.:;])\s+", text)
    return [
        s
        for s in sentences
        for c in CAPABILITIES
        if re.search(rf"\bno {re.escape(c.keyword)}\b|axial (dynamics )?only", s, re.IGNORECASE)
    ]


def test_every_capability_names_variables_of_the_table():
    """The FMU has all of them today: each is stated as modelled, none as a limit."""
    for c in CAPABILITIES:
        assert present(c), f"{c.keyword}: {sorted(set(c.variables) - NAMES)} not in the variable table"
    assert capabilities() == tuple(c.modelled for c in CAPABILITIES)
    not_modelled = " ".join(dict(limits())["What it does not model"])
    assert not _denials(not_modelled), _denials(not_modelled)


@pytest.mark.parametrize("capability", CAPABILITIES, ids=lambda c: c.keyword)
def test_a_table_without_a_capability_states_it_as_a_limit(capability):
    names = NAMES - {capability.variables[0]}
    assert capability.modelled not in capabilities(names)
    assert capability.absent in dict(limits(names))["What it does not model"]


@pytest.mark.parametrize("fmi_version", FMI_VERSIONS)
def test_the_fmu_page_states_what_the_model_has(fmi_version):
    page = unescape(index_html(SPEC, fmi_version, "{guid}"))
    shown = re.split(r"<h2>Limits</h2>", page)[1]
    for c in CAPABILITIES:
        assert c.modelled in page
        assert c.absent not in page
    assert not _denials(re.sub(r"<[^>]+>", " ", shown))


def _summaries() -> dict[str, str]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return {"pyproject.toml description": project["description"], "modelDescription.xml description": SPEC.description}


@pytest.mark.parametrize("where", list(_summaries()))
def test_one_line_descriptions_name_every_capability(where):
    text = _summaries()[where]
    missing = [c.keyword for c in CAPABILITIES if present(c) and c.keyword not in text.lower()]
    assert not missing, f"{where} does not mention {missing}: {text!r}"
    assert not _denials(text), f"{where} denies what the FMU has: {_denials(text)}"


def test_the_package_description_names_every_fmi_version():
    text = _summaries()["pyproject.toml description"]
    versions = " and ".join(f"{v}.0" for v in FMI_VERSIONS)
    assert f"FMI {versions}" in text, text


@pytest.mark.parametrize("cells", (10, 12))
def test_the_fmu_warns_of_a_section_below_the_documented_cfl(fmu_dir, cells):
    """The paper's case at a few cells: a section below the table's CFL_WARNING is reported (a
    warning naming it and its CFL), one above is not; the FMU's page states that threshold."""
    slave = open_slave(fmu_dir, {"cells": cells}, logging_on=True)
    cfl = slave.get("section[1].cfl", "section[2].cfl")
    slave.fmu.freeInstance()
    warned = [text for status, text in slave.messages if status == 1]
    expected = [f"section[{i + 1}] runs at CFL = {c:.3f}" for i, c in enumerate(cfl) if c < CFL_WARNING]
    assert [text.split(":")[0] for text in warned] == expected
    assert f"below CFL {CFL_WARNING:g}." in " ".join(dict(limits())["Grid and time step"])
