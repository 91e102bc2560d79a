"""System Structure and Parameterization (SSP) 1.0 packages: the XML of a system and its zip.

An SSP package is a zip: SystemStructure.ssd at its root (the System Structure Description: the
components, their connectors, the connections, the default experiment) and the files it refers to
(here every file under ``resources/``: the FMUs and their parameter sets, ``.ssv`` files). A
:class:`System` holds what an SSD says; :func:`system_structure` writes its XML,
:func:`parameter_set` the XML of one ``.ssv`` (``ssv:ParameterSet``), :func:`write_package` the zip.

The default experiment carries the communication step as the Open Simulation Platform's annotation
(``com.opensimulationplatform``: ``osp:FixedStepAlgorithm baseStepSize``), which libcosim reads as its
step; SSP 1.0 itself has no step size. Numbers are written as Python's ``repr`` of the float, the
shortest text that reads back as the same double.
"""

from __future__ import annotations

import math
import os
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

SSD_NAMESPACE = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NAMESPACE = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NAMESPACE = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP_NAMESPACE = "http://opensimulationplatform.com/SSP/OSPAnnotations"
#: The annotation type libcosim reads its algorithm and step from.
OSP_ANNOTATION = "com.opensimulationplatform"
SSD_NAME = "SystemStructure.ssd"
VERSION = "1.0"
#: The SSP types of the values this module writes (``ssc:Real`` ... in connectors, ``ssv:Real`` ... in sets).
TYPES = ("Real", "Integer", "Boolean")
KINDS = ("input", "output", "parameter", "calculatedParameter")

ParameterValue = float | int | bool


@dataclass(frozen=True)
class Connector:
    """A variable of a component the system shows: its ``name``, ``kind`` (:data:`KINDS`), ``type``
    (:data:`TYPES`) and a ``description`` (its meaning and unit, in words)."""

    name: str
    kind: str
    type: str
    description: str = ""


@dataclass(frozen=True)
class Component:
    """An FMU of the system: its instance ``name``, its ``source`` (its path in the package), its
    connectors and its parameter set's path in the package (``parameters``; None: the FMU's own start
    values)."""

    name: str
    source: str
    connectors: Sequence[Connector] = ()
    parameters: str | None = None


@dataclass(frozen=True)
class Connection:
    """``start_element.start_connector`` (an output) feeds ``end_element.end_connector`` (an input)."""

    start_element: str
    start_connector: str
    end_element: str
    end_connector: str


@dataclass(frozen=True)
class System:
    """What an SSD says: the system's ``name`` and ``description``, its components and connections,
    and the default experiment: ``start`` and ``stop`` times and the communication ``step`` (s)."""

    name: str
    description: str
    components: Sequence[Component]
    connections: Sequence[Connection]
    start: float
    stop: float
    step: float
    files: Mapping[str, bytes] = field(default_factory=dict)


def value_type(value: ParameterValue) -> str:
    """The SSP type of a parameter value: Boolean for a bool, Integer for an int, Real for a float."""
    if isinstance(value, bool):
        return "Boolean"
    if isinstance(value, int):
        return "Integer"
    return "Real"


def _number(value: ParameterValue) -> str:
    """A value as the SSP's XML Schema types spell it (``true``/``false``, integers, doubles)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if not math.isfinite(value):
        raise ValueError(f"SSP value {value!r}: allowed a finite number")
    return repr(float(value))


def _check(system: System) -> None:
    """ValueError naming the first connection whose ends are not a component's connectors, or a bad time."""
    if not (math.isfinite(system.step) and system.step > 0.0):
        raise ValueError(f"SSP default experiment: step = {system.step!r} s (allowed: finite, > 0)")
    if not (math.isfinite(system.start) and math.isfinite(system.stop) and system.stop > system.start):
        raise ValueError(
            f"SSP default experiment: start = {system.start!r} s, stop = {system.stop!r} s (allowed: finite, "
            "stop > start)"
        )
    kinds = {(c.name, k.name): k.kind for c in system.components for k in c.connectors}
    for link in system.connections:
        start = kinds.get((link.start_element, link.start_connector))
        end = kinds.get((link.end_element, link.end_connector))
        if start not in ("output", "calculatedParameter") or end not in ("input", "parameter"):
            raise ValueError(
                f"SSP connection {link.start_element}.{link.start_connector} -> {link.end_element}."
                f"{link.end_connector}: allowed from an output connector to an input connector of the components"
            )


def _connector(connector: Connector) -> str:
    if connector.kind not in KINDS or connector.type not in TYPES:
        raise ValueError(
            f"SSP connector {connector.name}: kind {connector.kind!r}, type {connector.type!r} (allowed: kind one of "
            f"{', '.join(KINDS)}; type one of {', '.join(TYPES)})"
        )
    description = f" description={quoteattr(connector.description)}" if connector.description else ""
    return (
        f"<ssd:Connector name={quoteattr(connector.name)} kind={quoteattr(connector.kind)}{description}>"
        f"<ssc:{connector.type}/></ssd:Connector>"
    )


def _component(component: Component) -> list[str]:
    lines = [f"<ssd:Component name={quoteattr(component.name)} source={quoteattr(component.source)}>"]
    if component.connectors:
        lines += ["  <ssd:Connectors>", *[f"    {_connector(c)}" for c in component.connectors], "  </ssd:Connectors>"]
    if component.parameters is not None:
        lines += [
            "  <ssd:ParameterBindings>",
            f"    <ssd:ParameterBinding source={quoteattr(component.parameters)}/>",
            "  </ssd:ParameterBindings>",
        ]
    return [*lines, "</ssd:Component>"]


def system_structure(system: System) -> str:
    """The text of SystemStructure.ssd (SSP 1.0) of ``system``."""
    _check(system)
    elements = [f"      {line}" for c in system.components for line in _component(c)]
    connections = [
        f"      <ssd:Connection startElement={quoteattr(c.start_element)} "
        f"startConnector={quoteattr(c.start_connector)} "
        f"endElement={quoteattr(c.end_element)} endConnector={quoteattr(c.end_connector)}/>"
        for c in system.connections
    ]
    return "\n".join(
        [
            '<?xml version="1.0" encoding="UTF-8"?>',
            f'<ssd:SystemStructureDescription version="{VERSION}" name={quoteattr(system.name)}',
            f'  xmlns:ssd="{SSD_NAMESPACE}"',
            f'  xmlns:ssc="{SSC_NAMESPACE}"',
            f'  xmlns:osp="{OSP_NAMESPACE}">',
            f"  <ssd:System name={quoteattr(system.name)} description={quoteattr(system.description)}>",
            "    <ssd:Elements>",
            *elements,
            "    </ssd:Elements>",
            *(["    <ssd:Connections>", *connections, "    </ssd:Connections>"] if connections else []),
            "  </ssd:System>",
            f'  <ssd:DefaultExperiment startTime="{_number(float(system.start))}" '
            f'stopTime="{_number(float(system.stop))}">',
            "    <ssd:Annotations>",
            f'      <ssc:Annotation type="{OSP_ANNOTATION}">',
            "        <osp:Algorithm>",
            f'          <osp:FixedStepAlgorithm baseStepSize="{_number(float(system.step))}"/>',
            "        </osp:Algorithm>",
            "      </ssc:Annotation>",
            "    </ssd:Annotations>",
            "  </ssd:DefaultExperiment>",
            "</ssd:SystemStructureDescription>",
            "",
        ]
    )


def parameter_set(name: str, values: Mapping[str, ParameterValue]) -> str:
    """The text of an ``.ssv`` file (SSP 1.0 ``ssv:ParameterSet``) named ``name``: each value under its
    variable's name, typed by :func:`value_type`."""
    parameters = [
        f'    <ssv:Parameter name={quoteattr(key)}><ssv:{value_type(v)} value="{_number(v)}"/></ssv:Parameter>'
        for key, v in values.items()
    ]
    return "\n".join(
        [
            '<?xml version="1.0" encoding="UTF-8"?>',
            f'<ssv:ParameterSet version="{VERSION}" name={quoteattr(name)} xmlns:ssv="{SSV_NAMESPACE}">',
            "  <ssv:Parameters>",
            *parameters,
            "  </ssv:Parameters>",
            "</ssv:ParameterSet>",
            "",
        ]
    )


def write_package(path: str | os.PathLike, system: System) -> Path:
    """The SSP package of ``system`` written to ``path`` (a zip: the SSD at its root, then ``system.files``
    by their paths in the package), atomically: a reader never sees half a package."""
    target = Path(path)
    ssd = system_structure(system)
    partial = target.with_name(f".{target.name}.{os.getpid()}.partial")
    try:
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as package:
            package.writestr(SSD_NAME, ssd)
            for name, data in sorted(system.files.items()):
                package.writestr(name, data)
        os.replace(partial, target)
    finally:
        partial.unlink(missing_ok=True)
    return target
