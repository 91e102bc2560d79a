"""An override (``--set``, ``Scenario.with_overrides``) gives the scenario the same value written into the file gives.

The property is checked for every key of the scenario schema (so every key docs/scenarios.md documents: a key the
schema lacks is refused in a file too), a few values each, from bases that hold the key: each key's override and
its file give the same validated document, well and rocks, or the same error.
"""

from __future__ import annotations

import copy
import re
import tomllib
from collections.abc import Iterator

import pytest
from repo_paths import ROOT

from cosim.scenarios import estimators as estimator_schema
from cosim.scenarios.loader import (
    CHANGE,
    INPUT_KINDS,
    SCHEMA,
    SECTION,
    SPEED_KINDS,
    TORSION_SENSED,
    embedded_scenario_text,
    load_scenario,
    paper_rocks,
)
from cosim.scenarios.schema import Key, SchemaError
from cosim.scenarios.toml_writer import dumps

#: A valid table of every [input] kind (N, Hz, s); the csv kind's path is the test's record.
INPUTS = {
    "constant": {"value": -855e3},
    "sine": {"mean": -855e3, "amplitude": 4e3, "frequency": 1.0, "phase": 0.0},
    "sines": {"mean": -855e3, "amplitudes": [4e3], "frequencies": [1.0], "phases": [0.0]},
    "chirp": {"mean": -855e3, "amplitude": 4e3, "f0": 0.5, "f1": 2.0, "sweep_time": 10.0},
    "prbs": {"mean": -855e3, "amplitude": 2.5e3, "clock": 0.02, "register": 9, "ramp": 0.01},
    "steps": {"initial": -855e3, "times": [1.0], "values": [-850e3]},
    "csv": {"path": "record.csv", "column": "top_force"},
}
#: The same for the top drive's speed (rad/s).
SPEEDS = {
    "constant": {"value": 5.0},
    "sine": {"mean": 5.0, "amplitude": 1.0, "frequency": 0.5, "phase": 0.0},
    "sines": {"mean": 5.0, "amplitudes": [1.0], "frequencies": [0.5], "phases": [0.0]},
    "chirp": {"mean": 5.0, "amplitude": 1.0, "f0": 0.1, "f1": 1.0, "sweep_time": 10.0},
    "prbs": {"mean": 5.0, "amplitude": 1.0, "clock": 0.5, "register": 5, "ramp": 0.1},
    "steps": {"initial": 5.0, "times": [1.0], "values": [6.0]},
    "csv": {"path": "record.csv", "column": "top_drive_speed"},
}
#: The estimator tables.
ESTIMATOR_TABLES = tuple(estimator_schema.SCHEMA)
#: Estimator tables the default lacks, so that each of their keys has a base.
ESTIMATORS = {"network": {"model": "model.joblib"}, "swd": {"snr": 10.0}, "calibration": {"settle": 10.0}}
#: Values of the keys whose values the schema cannot suggest (strings without choices).
NAMES = {
    "name": ["granite", "sandstone", "sand", "basalt"],
    "path": ["record.csv", "other.csv"],
    "column": ["top_force", "top_drive_speed"],
    "model": ["model.joblib"],
}


def default_document() -> dict:
    return tomllib.loads(embedded_scenario_text())


def torsion_document() -> dict:
    """The stick-slip scenario: torsion on, side friction, no estimators (the top's rotation may have sensors)."""
    return tomllib.loads(embedded_scenario_text("stick_slip"))


def with_input(kind: str) -> dict:
    document = default_document()
    document["input"] = {"kind": kind, **INPUTS[kind]}
    return document


def with_speed(kind: str) -> dict:
    document = default_document()
    document["top_drive"]["speed"] = {"kind": kind, **SPEEDS[kind]}
    return document


def with_estimators() -> dict:
    document = default_document()
    document["estimators"].update(copy.deepcopy(ESTIMATORS))
    return document


def schema_keys() -> Iterator[tuple[str, Key, dict]]:
    """Every key of the scenario schema: (dotted path, its Key, a base document that holds its table)."""
    tables = {"string.sections.1": SECTION, "rock.changes.1": CHANGE}
    for section, keys in SCHEMA.items():
        if section in ("input", "estimators", "top_drive"):
            continue
        for name, key in keys.items():
            torsional = section == "friction" or any(signal in name for signal in TORSION_SENSED)
            yield f"{section}.{name}", key, torsion_document() if torsional else default_document()
    for prefix, keys in tables.items():
        for name, key in keys.items():
            yield f"{prefix}.{name}", key, default_document()
    yield "input.kind", SCHEMA["input"]["kind"], default_document()
    for kind, keys in INPUT_KINDS.items():
        for name, key in keys.items():
            yield f"input.{name}", key, with_input(kind)
    for name, key in SCHEMA["top_drive"].items():
        yield f"top_drive.{name}", key, default_document()
    for kind, keys in SPEED_KINDS.items():
        for name, key in keys.items():
            yield f"top_drive.speed.{name}", key, with_speed(kind)
    for table, keys in estimator_schema.SCHEMA.items():
        for name, key in keys.items():
            yield f"estimators.{table}.{name}", key, with_estimators()


def value_at(document: dict, path: str) -> object:
    node: object = document
    for part in path.split("."):
        if isinstance(node, list):
            node = node[int(part) - 1]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            return None
    return node


def candidates(path: str, key: Key, current: object) -> list[object]:
    """A few values of a key: near its current one (numbers), its choices, or catalogue and file names."""
    last = path.rsplit(".", 1)[-1]
    if key.kind == "bool":
        return [True, False]
    if key.kind == "string":
        return list(key.choices) or NAMES[last]
    if key.kind == "integer":
        start = current if isinstance(current, int) else int(key.low or 0)
        return [start + 1, start + 2]
    if key.kind == "numbers":
        # [0.25, 2.0]: a frequency band the calibration takes (its low end at most a quarter of min(high, 2 Hz))
        return [[1.01 * v for v in current]] if isinstance(current, list) else [[1.0, 2.0], [0.25, 2.0]]
    if key.kind == "tables":
        return [copy.deepcopy(current), []] + ([[{"time": 10.0, "name": "sand"}]] if last == "changes" else [])
    if key.kind == "cutoff":
        return ["auto", 5.0, 0.0]
    if key.kind == "signal":
        return [7.0, {"kind": "steps", "initial": 5.0, "times": [2.0], "values": [8.0]}]
    if isinstance(current, int | float) and current:
        return [1.01 * current, 0.5 * current, 2.0 * current]
    low, high = key.low if key.low is not None else 0.0, key.high if key.high is not None else 2.0
    return [low + 1e-3 * (high - low), low + 0.25 * (high - low)]


def set_in(document: dict, path: str, value: object) -> dict:
    """The document with ``value`` written at ``path`` (list elements from 1), as a user edits the file."""
    result = copy.deepcopy(document)
    *parents, last = path.split(".")
    node = result
    for part in parents:
        node = node[int(part) - 1] if isinstance(node, list) else node.setdefault(part, {})
    node[last] = value
    return result


def outcome(make) -> tuple[str, object]:
    """("ok", what a scenario is) or ("error", its message without the scenario's name)."""
    try:
        scenario = make()
    except SchemaError as e:
        return "error", str(e).split(": ", 1)[1]
    return "ok", (scenario.data, scenario.well, scenario.intrinsic_energy, scenario.rock_changes)


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """A working folder with the CSV record the csv kinds play back (an embedded scenario's paths start here)."""
    monkeypatch.chdir(tmp_path)
    lines = ["t,top_force,top_drive_speed"] + [f"{0.1 * i},{-855e3 + 10.0 * i},{5.0 + 0.01 * i}" for i in range(200)]
    for name in NAMES["path"]:
        (tmp_path / name).write_text("\n".join(lines) + "\n")
    return tmp_path


def test_an_override_gives_the_scenario_its_value_in_the_file_gives(folder):
    checked: dict[str, int] = {}
    for path, key, document in schema_keys():
        (folder / "base.toml").write_text(dumps(document))
        base = load_scenario(folder / "base.toml")
        for value in candidates(path, key, value_at(document, path)):
            (folder / "edited.toml").write_text(dumps(set_in(document, path, value)))
            overridden = outcome(lambda: base.with_overrides({path: value}))  # noqa: B023 (called at once)
            assert overridden == outcome(lambda: load_scenario(folder / "edited.toml")), f"{path} = {value!r}"
            checked[path] = checked.get(path, 0) + (overridden[0] == "ok")
    assert not [path for path, n in checked.items() if n == 0], "keys no value of which loads"


def test_a_catalogue_name_set_on_the_default_takes_that_rock():
    for rock in paper_rocks().values():
        scenario = load_scenario().with_overrides({"rock.name": rock.name, "rock.changes": []})
        assert (scenario.intrinsic_energy, scenario.data["rock"]["vp"]) == (rock.intrinsic_energy, rock.vp)
    change = load_scenario().with_overrides({"rock.changes.1.name": "sand"}).rock_changes[0]
    assert (change.intrinsic_energy, change.vs) == (11e6, 1150.0)


def test_an_unknown_rock_name_is_refused_by_an_override_as_in_a_file():
    with pytest.raises(
        SchemaError,
        match=r"default scenario: \[rock\] name = 'basalt' is not a rock of the "
        "catalogue: allowed 'sand', 'sandstone', 'granite'",
    ):
        load_scenario().with_overrides({"rock.name": "basalt"})
    with pytest.raises(SchemaError, match=r"\[\[rock.changes\]\] #1 name = 'basalt' is not a rock"):
        load_scenario().with_overrides({"rock.changes.1.name": "basalt"})


def documented_names() -> set[str]:
    """The names docs/scenarios.md's tables document: keys (``bha.mass`` as ``mass``), kinds, estimator tables (not
    the default values they quote)."""
    text = (ROOT / "docs" / "scenarios.md").read_text()
    cells = [cell for line in text.splitlines() if line.startswith("| `") for cell in line.split("|")[1:3]]
    tokens = [token for cell in cells for token in re.findall(r"(?<!default )`([^`]+)`", cell)]
    return {token.strip("[]").rsplit(".", 1)[-1] for token in tokens if re.fullmatch(r"\[?[a-z_][a-z_0-9.]*\]?", token)}


def test_every_documented_key_is_one_the_property_covers():
    covered = {path.rsplit(".", 1)[-1] for path, _, _ in schema_keys()} | set(INPUT_KINDS) | set(ESTIMATOR_TABLES)
    documented = documented_names()
    assert len(documented) > 60 and documented <= covered, sorted(documented - covered)
