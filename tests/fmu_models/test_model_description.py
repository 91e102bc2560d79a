"""The FMU as a file: fmpy validates it and the FMI XSD schemas accept its XML; it has the
public interface and metadata written out here, documents its variables, limits and
licence, builds reproducibly, simulates with no settings, and its shipped sources
compile into a binary that runs it exactly as the shipped one."""

from __future__ import annotations

import datetime
import re
import subprocess
import zipfile
from importlib import metadata
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from lxml import etree
from repo_paths import ROOT

from cosim.run.plant import default_fmu, default_start_values
from fmu_models.build import VARIANT_HEADER_NAME, fmi_headers_dir, validate_fmu_file
from fmu_models.generate import SOURCE_FILES


def test_fmpy_validation_reports_no_problems(fmu_path):
    problems = validate_fmu_file(fmu_path)
    assert problems == []


def test_default_runs_20_s_with_no_settings(fmu_path):
    result = simulate_fmu(str(fmu_path), stop_time=20.0, output_interval=1e-3)
    assert len(result) == 20001
    assert result["time"][-1] == 20.0
    for name in result.dtype.names:
        assert np.all(np.isfinite(result[name])), name


SCHEMAS = Path(fmpy.__file__).resolve().parent / "schema"


@pytest.mark.parametrize(
    "fmi_version, member, schema",
    [
        (2, "modelDescription.xml", "fmi2/fmi2ModelDescription.xsd"),
        (3, "modelDescription.xml", "fmi3/fmi3ModelDescription.xsd"),
        (3, "sources/buildDescription.xml", "fmi3/fmi3BuildDescription.xsd"),
    ],
)
def test_xml_is_valid_against_the_fmi_schema(fmi_version, member, schema):
    """The standard's XSD (as fmpy ships it), read by lxml: independent of our generator."""
    with zipfile.ZipFile(default_fmu(fmi_version=fmi_version)) as fmu:
        document = etree.fromstring(fmu.read(member))
    xsd = etree.XMLSchema(etree.parse(str(SCHEMAS / schema)))
    assert xsd.validate(document), xsd.error_log


#: The FMU's public interface (docs/model.md, the README's table): name -> (value reference,
#: causality, unit). Written out here, not read from the variable table.
INTERFACE = {
    "top_force": (0, "input", "N"),
    "bit_omega": (1, "input", "rad/s"),
    "rock_intrinsic_energy": (2, "input", "Pa"),
    "top_velocity": (3, "output", "m/s"),
    "top_force_applied": (4, "output", "N"),
    "bit_force": (5, "output", "N"),
    "bit_velocity": (6, "output", "m/s"),
    "weight_on_bit": (7, "output", "N"),
    "depth_of_cut": (8, "output", "m/rad"),
    "string_kinetic_energy": (9, "output", "J"),
    "string_strain_energy": (10, "output", "J"),
    "mud_density": (11, "parameter", "kg/m3"),
    "gravity": (12, "parameter", "m/s2"),
    "bha_mass": (13, "parameter", "kg"),
    "bit_radius": (14, "parameter", "m"),
    "bit_zeta": (15, "parameter", "1"),
    "bit_friction_weight": (16, "parameter", "N"),
    "section[1].length": (17, "parameter", "m"),
    "travel_time": (None, "calculatedParameter", "s"),
    "time_step": (None, "calculatedParameter", "s"),
    "n_sections": (1000, "parameter", None),
    "n_survey": (1001, "parameter", None),
    "cells": (1002, "parameter", None),
    "start_at_rest": (2000, "parameter", None),
}


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_model_description_has_the_interface_and_the_metadata(fmi_version):
    md = read_model_description(str(default_fmu(fmi_version=fmi_version)))
    variables = {v.name: v for v in md.modelVariables}
    for name, (vr, causality, unit) in INTERFACE.items():
        v = variables[name]
        assert (v.causality, v.unit if v.type in ("Real", "Float64") else None) == (causality, unit), name
        if vr is not None:
            assert v.valueReference == vr, name
    assert len({v.valueReference for v in md.modelVariables}) == len(md.modelVariables)
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert (md.version, md.author) == (metadata.version("drillcosim"), "the drillcosim authors")
    assert md.license.startswith("BSD-2-Clause") and md.copyright.startswith("Copyright (c) 2026")
    assert md.generationTool.startswith("drillcosim ")
    generated = datetime.datetime.fromisoformat(md.generationDateAndTime)
    assert generated <= datetime.datetime.now(datetime.UTC)


def test_build_is_reproducible(tmp_path, monkeypatch):
    """No build time in the FMU: two builds in two caches give the same files."""
    from fmu_models.build import fmu_files

    first = fmu_files(2, default_start_values())
    monkeypatch.setenv("DRILLCOSIM_CACHE", str(tmp_path))
    assert fmu_files(2, default_start_values()) == first


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_fmu_documents_its_variables_limits_and_licence(fmi_version):
    with zipfile.ZipFile(default_fmu(fmi_version=fmi_version)) as fmu:
        page = fmu.read("documentation/index.html").decode()
        licence = fmu.read("documentation/licenses/license.txt").decode()
    root = ROOT
    assert licence == (root / "LICENSE").read_text()
    assert "BSD 2-Clause License" in licence
    md = read_model_description(str(default_fmu(fmi_version=fmi_version)))
    shown = {re.sub(r"\[\d+\]", "[", v.name) for v in md.modelVariables if v.name != "time"}
    cells = {re.sub(r"\[1\.\.\d+\]", "[", name) for name in re.findall(r"<td><code>([^<]+)</code>", page)}
    assert cells == shown
    for text in (
        "<td>N</td>",
        "rad/s",
        "Pa (shown in MPa)",
        "-855000",
        "Capabilities",
        "What it does not model",
        "Valid ranges",
        "CFL",
        "fmi2_functions.c" if fmi_version == 2 else "fmi3_functions.c",
        "no libm",
    ):
        assert text in page, text


def test_start_values_are_checked_and_change_the_fmu(tmp_path):
    from fmu_models.build import build_fmu

    with pytest.raises(ValueError, match="start value of 'bit_force': its causality is output"):
        build_fmu(tmp_path, start_values={"bit_force": 1.0})
    with pytest.raises(ValueError, match="no such variable"):
        build_fmu(tmp_path, start_values={"section[9].length": 1.0})
    with pytest.raises(ValueError, match=r"start value of 'cells' = 2.5 \(allowed: an integer\)"):
        build_fmu(tmp_path, start_values={"cells": 2.5})
    placeholder = build_fmu()  # the table's placeholders: valid, and it runs
    result = simulate_fmu(str(placeholder), stop_time=0.1, output=["bit_velocity", "bit_force"])
    assert all(np.all(np.isfinite(result[name])) for name in ("bit_velocity", "bit_force"))
    own = build_fmu(start_values={"cells": 321})
    assert own != placeholder
    assert read_model_description(str(own)).guid != read_model_description(str(placeholder)).guid
    cells = {v.name: v.start for v in read_model_description(str(own)).modelVariables}["cells"]
    assert cells == "321"


def test_every_parameter_input_and_output_has_unit_and_description(fmu_path):
    md = read_model_description(str(fmu_path))
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit, v.name


def test_fmu_holds_binary_and_compilable_sources(fmu_path, tmp_path):
    """The shipped sources/, compiled as listed in <SourceFiles> with only the FMI headers,
    give a binary that runs the FMU exactly as the shipped one does."""
    from fmpy import extract

    md = read_model_description(str(fmu_path))
    assert md.buildConfigurations[0].sourceFileSets[0].sourceFiles == list(SOURCE_FILES[2])
    rebuilt = Path(extract(str(fmu_path), unzipdir=str(tmp_path / "fmu")))
    binary = rebuilt / "binaries" / "linux64" / "DrillString.so"
    binary.unlink()
    sources = rebuilt / "sources"
    command = [
        "cc",
        "-std=c99",
        "-O2",
        "-fPIC",
        "-shared",
        f"-I{fmi_headers_dir()}",
        f"-I{sources}",
        *[str(sources / name) for name in md.buildConfigurations[0].sourceFileSets[0].sourceFiles],
        "-o",
        str(binary),
    ]
    subprocess.run(command, check=True)
    with zipfile.ZipFile(fmu_path) as fmu:
        variant_data = fmu.read(f"sources/{VARIANT_HEADER_NAME}").decode()
    assert f'FMU_GUID[FMU_GUID_SIZE] = "{md.guid}";' in variant_data
    outputs = ["top_velocity", "bit_force", "bit_velocity", "weight_on_bit"]
    shipped = simulate_fmu(str(fmu_path), stop_time=1.0, output_interval=1e-3, output=outputs)
    own = simulate_fmu(str(rebuilt), stop_time=1.0, output_interval=1e-3, output=outputs)
    for name in outputs:
        np.testing.assert_allclose(own[name], shipped[name], rtol=1e-12, atol=0)


def test_readme_variables_table_is_current():

    from tools.readme_table import BEGIN, END, variables_table

    readme = (ROOT / "README.md").read_text()
    block = readme.split(BEGIN, 1)[1].split(END, 1)[0]
    assert block.strip() == variables_table().strip(), "regenerate with: python -m tools.readme_table README.md"
