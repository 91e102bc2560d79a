"""The SSP 1.0 writer: its SSD and parameter sets follow the standard's schemas, values read back exactly."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
import zipfile

import pytest
from ssp_harness import schema_errors

from cosim.io import ssp


def assert_valid(schema: str, text: str) -> None:
    errors = schema_errors(schema, text)
    assert errors == "", errors


def two_components(**changes) -> ssp.System:
    source = ssp.Component("source", "resources/source.fmu", [ssp.Connector("value", "output", "Real", "N")])
    sink = ssp.Component(
        "sink",
        "resources/sink.fmu",
        [ssp.Connector("u", "input", "Real"), ssp.Connector("y", "output", "Real")],
        "resources/sink.ssv",
    )
    fields = {
        "name": "demo",
        "description": "a source feeding a sink",
        "components": [source, sink],
        "connections": [ssp.Connection("source", "value", "sink", "u")],
        "start": 0.0,
        "stop": 2.0,
        "step": 1e-3,
        **changes,
    }
    return ssp.System(**fields)


def test_the_system_structure_follows_the_ssp_1_0_schema():
    assert_valid("SystemStructureDescription", ssp.system_structure(two_components()))


def test_a_parameter_set_follows_the_schema_and_reads_back_exactly():
    values = {"x": 0.1, "third": 1 / 3, "tiny": 5e-324, "big": -1.7976931348623157e308, "n": 7, "on": True}
    text = ssp.parameter_set("set", values)
    assert_valid("SystemStructureParameterValues", text)
    read = {}
    for p in ET.fromstring(text).iter(f"{{{ssp.SSV_NAMESPACE}}}Parameter"):
        (typed,) = list(p)
        kind, value = typed.tag.split("}")[1], typed.get("value")
        read[p.get("name")] = {"Real": float, "Integer": int, "Boolean": lambda s: s == "true"}[kind](value)
        assert kind == ssp.value_type(values[p.get("name")])
    assert read == values


def test_the_default_experiment_carries_the_step_as_libcosim_reads_it():
    root = ET.fromstring(ssp.system_structure(two_components(start=1.5, stop=3.5, step=0.1)))
    experiment = root.find(f"{{{ssp.SSD_NAMESPACE}}}DefaultExperiment")
    assert (experiment.get("startTime"), experiment.get("stopTime")) == ("1.5", "3.5")
    (annotation,) = experiment.iter(f"{{{ssp.SSC_NAMESPACE}}}Annotation")
    assert annotation.get("type") == ssp.OSP_ANNOTATION
    (algorithm,) = annotation.iter(f"{{{ssp.OSP_NAMESPACE}}}FixedStepAlgorithm")
    assert algorithm.get("baseStepSize") == "0.1"


@pytest.mark.parametrize(
    "connection",
    [
        ssp.Connection("source", "value", "sink", "v"),
        ssp.Connection("source", "value", "nowhere", "u"),
        ssp.Connection("sink", "u", "source", "value"),
    ],
    ids=["no such input", "no such component", "input to output"],
)
def test_a_connection_between_other_than_an_output_and_an_input_is_refused_naming_it(connection):
    with pytest.raises(ValueError, match=f"SSP connection {connection.start_element}.{connection.start_connector} ->"):
        ssp.system_structure(two_components(connections=[connection]))


@pytest.mark.parametrize(
    "changes, message",
    [({"step": 0.0}, "step = 0.0 s"), ({"stop": 0.0}, "stop = 0.0 s"), ({"step": math.nan}, "step = nan s")],
)
def test_a_bad_default_experiment_is_refused_naming_the_value(changes, message):
    with pytest.raises(ValueError, match=message):
        ssp.system_structure(two_components(**changes))


def test_the_package_has_the_ssd_at_its_root_and_the_files_by_their_paths(tmp_path):
    system = two_components(files={"resources/sink.ssv": b"set", "resources/sink.fmu": b"fmu"})
    path = ssp.write_package(tmp_path / "demo.ssp", system)
    with zipfile.ZipFile(path) as package:
        assert sorted(package.namelist()) == ["SystemStructure.ssd", "resources/sink.fmu", "resources/sink.ssv"]
        assert package.read("SystemStructure.ssd").decode() == ssp.system_structure(system)
    assert [p.name for p in tmp_path.iterdir()] == ["demo.ssp"]  # no partial file left
