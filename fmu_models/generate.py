"""Generate the C variable headers and ``modelDescription.xml`` of a model from its variable table.

Both follow from the model's table (``model.variables`` of a :class:`fmu_models.spec.ModelSpec`,
e.g. :data:`fmu_models.drillstring.spec.SPEC`); nothing about the variables is written by hand
anywhere else. The start values of parameters and inputs are the table's placeholders unless the
caller gives its own (``start_values``: name -> value), which then go into both the variant data
header (``model_variant_data.h``, beside the GUID and the state fingerprint) and the model description;
the variable header (``model_variables.h``) is the same for every build of the model's sources.
"""

from __future__ import annotations

import hashlib
import math
import uuid
from collections.abc import Mapping
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

from fmu_models.metadata import fmu_metadata
from fmu_models.spec import ModelSpec
from fmu_models.variable_table import (
    MAX_INPUT_ORDER,
    MAX_INTERNAL_STEPS,
    TIME_VALUE_REFERENCE,
    TYPE_BASE,
    Variable,
    value_references,
)

#: The C file each FMI version compiles: one translation unit, which includes the model
#: and the slave (INCLUDED_FILES) so that every internal function is static.
SOURCE_FILES = {2: ("fmi2_functions.c",), 3: ("fmi3_functions.c",)}
#: The generated headers: the variable table every build of the sources shares, and the variant data
#: of one build (GUID, state fingerprint, start values), which the first includes or declares.
HEADER_NAME = "model_variables.h"
VARIANT_HEADER_NAME = "model_variant_data.h"
#: The FMI layer's files (``fmu_models/``) that the compiled file includes: the interface a model
#: implements, the slave's state machine, its FMU states and their serialization, the portable math.
LAYER_FILES = ("model_interface.h", "slave.c", "slave.h", "slave_state.c", "fmu_math.h")


def included_files(model: ModelSpec) -> tuple[str, ...]:
    """The files the compiled file includes, beside it in ``sources/`` (with the generated
    model_variables.h): the model's and the layer's."""
    return model.model_files + LAYER_FILES


FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}

_CAUSALITY_C = {
    "parameter": "FMU_PARAMETER",
    "calculatedParameter": "FMU_CALCULATED_PARAMETER",
    "input": "FMU_INPUT",
    "output": "FMU_OUTPUT",
}
_TYPE_PREFIX = {"Real": "R", "Integer": "I", "Boolean": "B"}
#: The C type of each type's start values.
_START_TYPES = {"Real": "double", "Integer": "int", "Boolean": "int"}
#: The characters of a GUID as model_guid writes it (braces, 32 hex digits, 4 hyphens) and its NUL.
GUID_SIZE = 39
#: The hex digits of a state fingerprint (state_fingerprint).
FINGERPRINT_DIGITS = 16
#: The variant data as model_variables.h declares them (without the storage class).
_VARIANT_DECLARATIONS = (
    "char FMU_GUID[FMU_GUID_SIZE]",
    "char FMU_STATE_FINGERPRINT[FMU_STATE_FINGERPRINT_SIZE]",
    *[f"{c_type} FMU_{kind.upper()}_START[FMU_N_{kind.upper()}]" for kind, c_type in _START_TYPES.items()],
)

StartValue = float | int | bool
StartValues = Mapping[str, StartValue]


def resolve_start_values(model: ModelSpec, start_values: StartValues | None = None) -> dict[str, StartValue]:
    """The start value of every parameter and input: the table's placeholders, replaced by
    ``start_values`` (Reals finite numbers, Integers ints, Booleans bools). Names that are
    not parameters or inputs and values of the wrong type are errors naming the variable."""
    variables = {v.name: v for v in model.variables}
    out = {v.name: v.start for v in model.variables if v.causality in ("parameter", "input")}
    for name, value in (start_values or {}).items():
        v = variables.get(name)
        if v is None:
            raise ValueError(f"start value of '{name}': the {model.identifier} FMU has no such variable")
        if name not in out:
            raise ValueError(
                f"start value of '{name}': its causality is {v.causality}; only parameters and inputs have one"
            )
        if v.type == "Boolean":
            ok = isinstance(value, bool)
        elif v.type == "Integer":
            ok = isinstance(value, int) and not isinstance(value, bool)
        else:
            ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
        if not ok:
            allowed = {"Real": "a finite number", "Integer": "an integer", "Boolean": "true or false"}[v.type]
            raise ValueError(f"start value of '{name}' = {value!r} (allowed: {allowed})")
        out[name] = float(value) if v.type == "Real" else value
    return out


def _of_type(model: ModelSpec, kind: str) -> list[Variable]:
    return [v for v in model.variables if v.type == kind]


def model_guid(model: ModelSpec, sources: dict[str, bytes], start_values: StartValues | None = None) -> str:
    """A GUID that changes whenever the variable table, a start value or a source (a C file, a
    resource) changes."""
    digest = hashlib.sha256()
    for v in model.variables:
        digest.update(repr(v).encode())
    for name, value in sorted(resolve_start_values(model, start_values).items()):
        digest.update(f"{name}={value!r}".encode())
    for name in sorted(sources):
        digest.update(name.encode())
        digest.update(sources[name])
    return "{" + str(uuid.UUID(bytes=digest.digest()[:16])) + "}"


def state_fingerprint(model: ModelSpec, sources: dict[str, bytes]) -> str:
    """16 hex digits that change whenever the variable table or a source (a C file, a resource)
    changes, but not with the start values: the serialized FMU states of two builds are
    interchangeable exactly when their fingerprints are equal (the layout and meaning of a state
    follow from the table, the code and the resources only)."""
    digest = hashlib.sha256()
    for v in model.variables:
        digest.update(repr(v).encode())
    for name in sorted(sources):
        digest.update(name.encode())
        digest.update(sources[name])
    return digest.hexdigest()[:FINGERPRINT_DIGITS]


def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _c_start(v: Variable, starts: Mapping[str, StartValue]) -> str:
    start = starts.get(v.name)
    if start is None:
        return "0"
    if v.type == "Real":
        return repr(float(start))
    if v.type == "Boolean":
        return "1" if start else "0"
    return str(int(start))


def c_header(model: ModelSpec) -> str:
    """The text of ``model_variables.h``: what every build of the model's sources has in common.

    Two parts: the table every FMU of this layout has (``FMU_*``: identity, the limits of
    the FMI layer, whether the model reads resources, counts, name and causality of each
    variable, the Real inputs, and the declarations of the variant data), which is all the FMI
    layer (slave.c, slave_state.c, fmi2/fmi3_functions.c) reads; and the model's own names
    (``<prefix>_*``: the index of each variable and the model's constants), which only the model
    uses. Every limit is a variable table's (:mod:`fmu_models.variable_table`, ``model.c_constants``).

    The variant data (the GUID, the state fingerprint, the start values: :func:`variant_data_header`)
    are defined in ``model_variant_data.h``. Compiled as one translation unit (the FMU's
    ``sources/``), this header includes it, as static data. With ``FMU_VARIANT_DATA_EXTERN`` (the
    project's binary build, :mod:`fmu_models.build`) it only declares them, hidden (not exported
    from the shared library), so that the unit's object serves every variant and the variant data
    are a unit of their own.
    """
    real_inputs = [i for i, v in enumerate(_of_type(model, "Real")) if v.causality == "input"]
    package = model.directory.name
    lines = [
        f"/* Generated by fmu_models.generate from fmu_models/{package}/variables.py. Do not edit. */",
        "#ifndef MODEL_VARIABLES_H",
        "#define MODEL_VARIABLES_H",
        "",
        "/* ---- The variable table, as the FMI layer sees it. */",
        f"#define FMU_MODEL_IDENTIFIER {_c_string(model.identifier)}",
        f"#define FMU_GUID_SIZE {GUID_SIZE}  /* the GUID's characters and the NUL */",
        f"#define FMU_STATE_FINGERPRINT_SIZE {FINGERPRINT_DIGITS + 1}  /* the fingerprint's digits and the NUL */",
        f"#define FMU_VR_TIME {TIME_VALUE_REFERENCE}  /* FMI 3.0: the independent variable */",
        f"#define FMU_MAX_INPUT_ORDER {MAX_INPUT_ORDER}  /* FMI 2 input derivatives: orders 1 to this */",
        f"#define FMU_MAX_STEPS {float(MAX_INTERNAL_STEPS)!r}  /* internal steps from the start time, at most */",
        f"#define FMU_NEEDS_RESOURCES {1 if model.resources else 0}  /* the model reads files of resources/ */",
        f"#define FMU_INPUT_DERIVATIVES {1 if model.interpolates_inputs else 0}  /* FMI 2 canInterpolateInputs */",
        f"#define FMU_STEPS_ON_GRID {1 if model.steps_on_grid else 0}  /* steps end on start + k dt only */",
        "#define FMU_N_BOOLEAN_OUTPUTS "
        + str(sum(v.type == "Boolean" and v.causality == "output" for v in model.variables)),
        "",
        "typedef enum { FMU_PARAMETER, FMU_CALCULATED_PARAMETER, FMU_INPUT, FMU_OUTPUT } FmuCausality;",
        "typedef struct { const char *name; FmuCausality causality; } FmuVariableInfo;",
        "",
    ]
    for kind in ("Real", "Integer", "Boolean"):
        variables = _of_type(model, kind)
        lines.append(f"#define FMU_N_{kind.upper()} {len(variables)}")
        lines.append(f"#define FMU_{kind.upper()}_BASE {TYPE_BASE[kind]}")
        lines.append(f"static const FmuVariableInfo FMU_{kind.upper()}_INFO[FMU_N_{kind.upper()}] = {{")
        for v in variables:
            lines.append(f"    {{{_c_string(v.name)}, {_CAUSALITY_C[v.causality]}}},")
        lines.append("};")
        lines.append("")
    lines += [
        "/* The Real inputs: their indices among the Reals (the FMI 2 input derivatives apply to them). */",
        f"#define FMU_N_REAL_INPUTS {len(real_inputs)}",
        "static const int FMU_REAL_INPUTS[FMU_N_REAL_INPUTS > 0 ? FMU_N_REAL_INPUTS : 1] = {"
        + (", ".join(map(str, real_inputs)) or "-1")
        + "};",
        "",
        f"/* The variant data, what differs between builds of these sources ({VARIANT_HEADER_NAME}):",
        " * FMU_GUID, FMU_STATE_FINGERPRINT (serialized states: the table, the sources and the resources)",
        " * and the start value of each variable by type (0 for those without one). One translation",
        " * unit includes them here as static data; with FMU_VARIANT_DATA_EXTERN they are declared",
        f" * only, hidden, and defined by {VARIANT_HEADER_NAME} compiled as a unit of its own. */",
        "#ifdef FMU_VARIANT_DATA_EXTERN",
        '#define FMU_VARIANT_DATA __attribute__((visibility("hidden"))) const',
        *[f"extern FMU_VARIANT_DATA {declaration};" for declaration in _VARIANT_DECLARATIONS],
        "#else",
        "#define FMU_VARIANT_DATA static const",
        f'#include "{VARIANT_HEADER_NAME}"',
        "#endif",
        "",
        "/* ---- The model's names: its constants, the index of each variable among those of its type. */",
    ]
    for name, value, comment in model.c_constants:
        shown = _c_string(value) if isinstance(value, str) else repr(value)
        lines.append(f"#define {model.c_prefix}_{name} {shown}" + (f"  /* {comment} */" if comment else ""))
    for kind in ("Real", "Integer", "Boolean"):
        prefix = _TYPE_PREFIX[kind]
        seen: set[str] = set()
        for index, v in enumerate(_of_type(model, kind)):
            if v.c_name not in seen:
                seen.add(v.c_name)
                lines.append(f"#define {model.c_prefix}_{prefix}_{v.c_name} {index}  /* {v.name} */")
    lines += ["", "#endif"]
    return "\n".join(lines) + "\n"


def variant_data_header(model: ModelSpec, guid: str, fingerprint: str, start_values: StartValues | None = None) -> str:
    """The text of ``model_variant_data.h``: the definitions of the variant data that
    ``model_variables.h`` (:func:`c_header`) declares, the GUID, the state fingerprint and the
    start values, each declared ``FMU_VARIANT_DATA`` (static const in one translation unit,
    hidden, external and const with ``FMU_VARIANT_DATA_EXTERN``)."""
    starts = resolve_start_values(model, start_values)
    values = [
        _c_string(guid),
        _c_string(fingerprint),
        *[
            "{\n" + "".join(f"    {_c_start(v, starts)},  /* {v.name} */\n" for v in _of_type(model, kind)) + "}"
            for kind in _START_TYPES
        ],
    ]
    lines = [
        f"/* Generated by fmu_models.generate from fmu_models/{model.directory.name}/variables.py: the variant data",
        " * of this build (GUID, state fingerprint, start values). Do not edit. Included by model_variables.h,",
        " * or compiled as a unit of its own with FMU_VARIANT_DATA_EXTERN (its declarations there). */",
        "#ifndef MODEL_VARIANT_DATA_H",
        "#define MODEL_VARIANT_DATA_H",
        f'#include "{HEADER_NAME}"',
        "",
        *[f"FMU_VARIANT_DATA {d} = {value};" for d, value in zip(_VARIANT_DECLARATIONS, values, strict=True)],
        "",
        "#endif",
    ]
    return "\n".join(lines) + "\n"


def _attributes(**items: object) -> str:
    return "".join(f" {key}={quoteattr(str(value))}" for key, value in items.items() if value is not None)


def _xml_number(value: float | int | bool) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    return repr(float(value))


def _xml_time(seconds: float) -> str:
    """A time (s) as a model description writes it: whole seconds without a decimal point."""
    return str(int(seconds)) if float(seconds).is_integer() else repr(float(seconds))


def _log_categories_and_experiment(model: ModelSpec) -> list[str]:
    start, stop, step = (_xml_time(t) for t in model.default_experiment)
    return [
        "  <LogCategories>",
        '    <Category name="logEvents" description="Initialization and grid information"/>',
        '    <Category name="logStatusWarning" description="Warnings"/>',
        '    <Category name="logStatusError" description="Errors"/>',
        "  </LogCategories>",
        f"  <DefaultExperiment{_attributes(startTime=start, stopTime=stop, stepSize=step)}/>",
    ]


def _identity() -> dict[str, str | None]:
    """The model-description attributes of :func:`fmu_models.metadata.fmu_metadata` (FMI 2 and 3 name them alike)."""
    info = fmu_metadata()
    return {
        "author": info.author,
        "version": info.version,
        "copyright": info.copyright,
        "license": info.license,
        "generationTool": info.generation_tool,
        "generationDateAndTime": info.generation_time,
    }


def _unit_definitions(model: ModelSpec) -> list[str]:
    out = ["  <UnitDefinitions>"]
    for name in sorted({v.unit for v in model.variables if v.unit}):
        exponents, display = model.units[name]
        out.append(f"    <Unit{_attributes(name=name)}>")
        out.append(f"      <BaseUnit{''.join(f' {k}={quoteattr(str(e))}' for k, e in exponents.items())}/>")
        if display:
            out.append(f"      <DisplayUnit{_attributes(name=display[0], factor=repr(display[1]))}/>")
        out.append("    </Unit>")
    return out + ["  </UnitDefinitions>"]


def _variable_attributes(v: Variable, references: Mapping[str, int]) -> dict[str, object]:
    """The attributes every FMI version writes of a variable: name, value reference (from ``references``, the
    table's :func:`~fmu_models.variable_table.value_references`), description, causality, variability, initial."""
    return {
        "name": v.name,
        "valueReference": references[v.name],
        "description": v.description,
        "causality": v.causality,
        "variability": v.variability,
        "initial": v.initial,
    }


def _value_attributes(v: Variable, starts: Mapping[str, StartValue]) -> dict[str, object]:
    """unit, displayUnit, min, max, start of a variable, as model-description attributes."""
    attributes: dict[str, object] = {}
    if v.type == "Real":
        attributes.update(unit=v.unit, displayUnit=v.display_unit)
    if v.minimum is not None:
        attributes["min"] = _xml_number(v.minimum)
    if v.maximum is not None:
        attributes["max"] = _xml_number(v.maximum)
    if starts.get(v.name) is not None:
        attributes["start"] = _xml_number(starts[v.name])
    return attributes


def model_description_fmi3(model: ModelSpec, guid: str, start_values: StartValues | None = None) -> str:
    """The text of ``modelDescription.xml`` for FMI 3.0 Co-Simulation (same variables, same references)."""
    starts = resolve_start_values(model, start_values)
    references = value_references(model.variables)
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        "<fmiModelDescription"
        + _attributes(
            fmiVersion="3.0",
            modelName=model.identifier,
            instantiationToken=guid,
            description=model.description,
            **_identity(),
            variableNamingConvention="structured",
        )
        + ">",
        "  <CoSimulation"
        + _attributes(
            modelIdentifier=model.identifier,
            canHandleVariableCommunicationStepSize="true",
            canGetAndSetFMUState="true",
            canSerializeFMUState="true",
            canBeInstantiatedOnlyOncePerProcess="false",
            hasEventMode="false",
            providesIntermediateUpdate="false",
            maxOutputDerivativeOrder="0",
        )
        + "/>",
        *_unit_definitions(model),
        *_log_categories_and_experiment(model),
        "  <ModelVariables>",
        f'    <Float64 name="time" valueReference="{TIME_VALUE_REFERENCE}" causality="independent" '
        'variability="continuous" description="Simulation time" unit="s"/>',
    ]
    for v in model.variables:
        out.append(
            f"    <{FMI3_TYPES[v.type]}"
            + _attributes(
                **_variable_attributes(v, references),
                **_value_attributes(v, starts),
            )
            + "/>"
        )
    out += ["  </ModelVariables>", "  <ModelStructure>"]
    out += [f'    <Output valueReference="{references[v.name]}"/>' for v in model.variables if v.causality == "output"]
    out += [
        f'    <InitialUnknown valueReference="{references[v.name]}"/>'
        for v in model.variables
        if v.causality in ("output", "calculatedParameter")
    ]
    out += ["  </ModelStructure>", "</fmiModelDescription>"]
    return "\n".join(out) + "\n"


def build_description_fmi3(model: ModelSpec) -> str:
    """``sources/buildDescription.xml`` of the FMI 3.0 source FMU: one C99 file, no library."""
    files = "".join(f'\n      <SourceFile name="{name}"/>' for name in SOURCE_FILES[3])
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n<fmiBuildDescription fmiVersion="3.0">\n'
        f'  <BuildConfiguration modelIdentifier="{model.identifier}" description="One translation unit '
        'that includes the other files of sources/; needs the C library only (no libm)">\n'
        f'    <SourceFileSet language="C99">{files}\n    </SourceFileSet>\n'
        "  </BuildConfiguration>\n</fmiBuildDescription>\n"
    )


def model_description(model: ModelSpec, guid: str, start_values: StartValues | None = None) -> str:
    """The text of ``modelDescription.xml`` (FMI 2.0 Co-Simulation)."""
    starts = resolve_start_values(model, start_values)
    references = value_references(model.variables)
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        "<fmiModelDescription"
        + _attributes(
            fmiVersion="2.0",
            modelName=model.identifier,
            guid=guid,
            description=model.description,
            **_identity(),
            variableNamingConvention="structured",
            numberOfEventIndicators="0",
        )
        + ">",
        "  <CoSimulation"
        + _attributes(
            modelIdentifier=model.identifier,
            canHandleVariableCommunicationStepSize="true",
            canGetAndSetFMUstate="true",
            canSerializeFMUstate="true",
            canBeInstantiatedOnlyOncePerProcess="false",
            canNotUseMemoryManagementFunctions="true",
            canInterpolateInputs="true" if model.interpolates_inputs else "false",
            maxOutputDerivativeOrder="0",
        )
        + ">",
        "    <SourceFiles>",
        *[f"      <File{_attributes(name=name)}/>" for name in SOURCE_FILES[2]],
        "    </SourceFiles>",
        "  </CoSimulation>",
        *_unit_definitions(model),
        *_log_categories_and_experiment(model),
        "  <ModelVariables>",
    ]
    for v in model.variables:
        out.append(
            "    <ScalarVariable"
            + _attributes(
                **_variable_attributes(v, references),
            )
            + ">"
        )
        out.append(f"      <{v.type}{_attributes(**_value_attributes(v, starts))}/>")
        out.append("    </ScalarVariable>")
    out.append("  </ModelVariables>")
    indices = {v.name: i + 1 for i, v in enumerate(model.variables)}
    outputs = [indices[v.name] for v in model.variables if v.causality == "output"]
    initial = [indices[v.name] for v in model.variables if v.causality in ("output", "calculatedParameter")]
    out += [
        "  <ModelStructure>",
        "    <Outputs>",
        *[f'      <Unknown index="{i}"/>' for i in outputs],
        "    </Outputs>",
        "    <InitialUnknowns>",
        *[f'      <Unknown index="{i}"/>' for i in sorted(initial)],
        "    </InitialUnknowns>",
        "  </ModelStructure>",
        "</fmiModelDescription>",
    ]
    return "\n".join(out) + "\n"


def _shown(value: StartValue) -> str:
    """A start value as the Markdown table shows it (10 significant digits)."""
    return _xml_number(value) if isinstance(value, bool | int) else format(value, ".10g")


@dataclass(frozen=True)
class TableRow:
    """One row of the variables table shown to people: a scalar, or an array shown once."""

    name: str  # e.g. ``section[1..8].length`` for an array
    causality: str
    type: str
    unit: str  # with the display unit, e.g. "Pa (shown in MPa)"
    start: str  # the FMU's start value(s), "" for none
    range: str  # "min to max", "" for none
    description: str


def table_rows(model: ModelSpec, start_values: StartValues | None = None) -> list[TableRow]:
    """The FMU's variables for a table (arrays shown once, with their index range).

    The start column shows the start values of an FMU built with ``start_values``: of an
    array, the elements given there ("placeholder" for the others).
    """
    starts = resolve_start_values(model, start_values)
    given = dict(start_values or {})
    by_c_name: dict[str, list[Variable]] = {}
    for v in model.variables:
        by_c_name.setdefault(v.c_name, []).append(v)
    rows: list[TableRow] = []
    shown: set[str] = set()
    for v in model.variables:
        name = v.name
        if "[" in name:
            stem, rest = name.split("[", 1)
            field = rest.split("]", 1)[1]
            elements = by_c_name[v.c_name]
            name = f"{stem}[1..{len(elements)}]{field}"
            if name in shown:
                continue
            shown.add(name)
            start = ""
            if v.name in starts:
                values = [_shown(starts[u.name]) for u in elements if u.name in given]
                start = ", ".join(values) + (", then placeholders" if len(values) < len(elements) else "")
                start = start if values else "placeholder"
            description = v.array_description or v.description
        else:
            start = "" if starts.get(v.name) is None else _shown(starts[v.name])
            description = v.description
        unit = v.unit or ""
        if v.display_unit:
            unit += f" (shown in {v.display_unit})"
        bounds = ("" if v.minimum is None else _shown(v.minimum), "" if v.maximum is None else _shown(v.maximum))
        value_range = f"{bounds[0] or '-inf'} to {bounds[1] or 'inf'}" if any(bounds) else ""
        rows.append(TableRow(name, v.causality, v.type, unit, start, value_range, description))
    return rows


def markdown_table(model: ModelSpec, start_values: StartValues | None = None) -> str:
    """A Markdown table of the FMU's variables (see :func:`table_rows`)."""
    rows = ["| name | causality | type | unit | start | description |", "|---|---|---|---|---|---|"]
    rows += [
        f"| `{r.name}` | {r.causality} | {r.type} | {r.unit} | {r.start} | {r.description} |"
        for r in table_rows(model, start_values)
    ]
    return "\n".join(rows) + "\n"
