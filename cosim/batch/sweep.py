"""Parameter sweeps: many runs of one base scenario, in parallel, written as they finish.

In Python::

    from cosim.batch.executor import Executor
    from cosim.scenarios.loader import load_scenario
    from cosim.batch.sweep import Parameter, Sweep, run_sweep

    sweep = Sweep(load_scenario(), [Parameter("rock.intrinsic_energy", values=(11e6, 57e6, 175e6))])
    results = run_sweep(sweep, "out/rocks", Executor(workers=2))    # the path of results.parquet

A sweep file (TOML) describes the same object; :func:`load_sweep` builds it::

    base = "default"          # a scenario file (relative to the sweep file) or "default"
    set = {"rock.changes" = []}   # optional: values replaced in the base for every run (as --set)
    method = "grid"           # grid | random | lhs (Latin hypercube, scipy.stats.qmc)
    samples = 20              # random and lhs: number of runs
    seed = 0                  # random and lhs
    store = ["top_force"]     # optional: signals kept per run (list columns)
    row_function = "cosim.batch.network_training:drive_feature_row"   # optional, see below
    derived = "cosim.batch.network_training:drilling_load_held"  # optional, see below

    [[parameters]]
    name = "rock.intrinsic_energy"   # dotted path into the scenario
    values = [11e6, 57e6, 175e6]     # grid
    # low = 10e6, high = 200e6, scale = "linear" | "log", integer = false   (random, lhs)

Every planned run's scenario is validated when the :class:`Sweep` is made, so a
misspelled or out-of-range parameter is an error before any run starts; so are a key the method does not
use (:data:`METHOD_KEYS`) and a stored signal the registry does not know (:data:`STORABLE`). A parameter of the rock
the run starts in (``rock.intrinsic_energy``, ``rock.vp``, ...) is refused when the base has
``[[rock.changes]]``: from the first change on every run drills the same rocks, so its figures would
not be those of the value it is labelled with (docs/decisions.md, "Sweeps over the rock").
``row_function`` ("module:function") is called in the worker with each run's
:class:`~cosim.run.simulation.SimulationResult` and returns a dict of scalars added to the
run's row: figures computed where the time series is (e.g. spectral features), so the
series need not be stored. A row function may carry a ``version`` attribute (changed
whenever what it computes changes); it is then part of the fingerprint, so rows of the
old computation are never resumed into the new.
``derived`` ("module:function") is called when the plan is made
with the base scenario and each run's values and returns more values for that run (dotted
paths too): values that follow from the drawn ones (e.g. the top force that keeps a drawn
well drilling as the nominal one); they are part of the plan, hence of the fingerprint.

Execution (:mod:`cosim.batch.executor`): workers receive a :class:`RunTask` (the base
scenario's document as given and its folder, the run's values, the FMU's path; never FMU objects)
and keep the parsed base scenario and the extracted FMU per process.

Output directory: ``sweep.json`` (what determines the runs: the base scenario's
document, the plan, the stored signals, the row function, the FMU's GUID, and their
fingerprint), ``runs/run-NNNNNN.parquet`` (one row per finished run, written
atomically by the driver as results arrive, so an interrupted sweep loses only the
runs in flight), ``results.parquet`` (all rows, by run id, written at the end). A
directory holding a sweep is refused unless ``resume`` (the same sweep: skip the runs
with a part file) or ``overwrite`` (start again). A failing run is a row with
``status = "error"`` and its message; the sweep goes on. A run whose bit pulls on the rock
(the axial model's linear bit law has no lift-off: :meth:`SimulationResult.lift_off`) keeps
its figures, with ``status = "lift_off"`` and the warning in ``error``; else ``"ok"``.
"""

from __future__ import annotations

import hashlib
import importlib
import itertools
import json
import math
import shutil
import time
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from cosim.batch.executor import Executor
from cosim.io.output_dir import OutputError, output_dir, write_atomically
from cosim.io.signals import SIGNALS, TOP_AXIAL, TOP_TORSION
from cosim.run.plant import default_fmu
from cosim.run.simulation import SimulationResult, simulate
from cosim.scenarios.loader import DEFAULT, Scenario, load_scenario, parse_scenario
from cosim.scenarios.schema import Key, SchemaError, number, validate

PARAMETER = {
    "name": Key("string"),
    "values": Key("numbers", required=False, length=(1, 100_000)),
    "low": number(required=False),
    "high": number(required=False),
    "scale": Key("string", required=False, default="linear", choices=("linear", "log")),
    "integer": Key("bool", required=False, default=False),
}
SWEEP = {
    "base": Key("string"),
    "method": Key("string", choices=("grid", "random", "lhs")),
    "samples": Key("integer", low=1, high=10_000_000, required=False),
    "seed": Key("integer", low=0, required=False, default=0),
    "store": Key("strings", required=False, default=[]),
    "row_function": Key("string", required=False, default=""),
    "derived": Key("string", required=False, default=""),
    "parameters": Key("tables", length=(1, 100), table=PARAMETER),
}
#: The keys each method uses, of the sweep and of each of its parameters (besides name), with the values that mean
#: "not given" (a key given another value that its method does not use is refused).
METHOD_KEYS = {
    "grid": ((), ("values",)),
    "random": (("samples", "seed"), ("low", "high", "scale", "integer")),
    "lhs": (("samples", "seed"), ("low", "high", "scale", "integer")),
}
_NOT_GIVEN = {
    "samples": None,
    "seed": 0,
    "values": None,
    "low": None,
    "high": None,
    "scale": "linear",
    "integer": False,
}
#: The signals a run's row may store (``store``): the registry's (:mod:`cosim.io.signals`; what a run records of
#: them depends on its scenario, checked in the run) and the true top signals beside the measured ones.
STORABLE = (*SIGNALS, *(f"{name}_true" for name in (*TOP_AXIAL, *TOP_TORSION)))
#: Summary figures not copied into a sweep row (the scenario name; wall time is ``elapsed``).
_SKIPPED = ("scenario", "wall_time")
#: What a sweep writes in its directory.
SWEEP_FILES = ("sweep.json", "runs", "results.parquet")


@dataclass(frozen=True)
class Parameter:
    """One varied scenario value: ``name`` a dotted path (``rock.intrinsic_energy``, ``string.sections.2.damping``,
    list elements numbered from 1); ``values`` for a grid; ``low``, ``high``, ``scale`` ("linear" or "log") and
    ``integer`` (round to integers) for random and Latin-hypercube plans."""

    name: str
    values: tuple[float, ...] | None = None
    low: float | None = None
    high: float | None = None
    scale: str = "linear"
    integer: bool = False

    def __post_init__(self) -> None:
        given = {k: (list(v) if k == "values" else v) for k, v in self.__dict__.items() if v is not None}
        checked = validate(given, PARAMETER, f"parameter {self.name!r}:")
        if "values" in checked:
            object.__setattr__(self, "values", tuple(checked["values"]))

    def scaled(self, x: float) -> float | int:
        """The value at ``x`` in [0, 1] of the range (log-uniform for scale "log")."""
        lo, hi = self.low, self.high
        if self.scale == "log":
            value = math.exp(math.log(lo) + x * (math.log(hi) - math.log(lo)))
        else:
            value = lo + x * (hi - lo)
        return int(round(value)) if self.integer else value


@dataclass(frozen=True)
class Sweep:
    """Runs of ``base`` (a :class:`~cosim.scenarios.loader.Scenario`) with ``parameters`` varied: ``method``
    "grid" (every combination of the values), "random" or "lhs" (``samples`` runs, ``seed``); ``store``
    the signals kept per run, ``row_function`` ("module:function") figures added to each row, ``derived``
    ("module:function" of the base scenario and a run's values) more values for each run.

    Made, it is checked: the fields, and every planned run's scenario (SchemaError naming the run).
    """

    base: Scenario
    parameters: Sequence[Parameter]
    method: str = "grid"
    samples: int | None = None
    seed: int = 0
    store: Sequence[str] = ()
    row_function: str = ""
    derived: str = ""
    _plan: tuple[dict[str, float | int], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.base, Scenario):
            raise TypeError(f"sweep: base = {self.base!r}: allowed a Scenario (e.g. load_scenario(path))")
        object.__setattr__(self, "parameters", tuple(self.parameters))
        object.__setattr__(self, "store", tuple(self.store))
        document = {
            "base": "",
            "method": self.method,
            "seed": self.seed,
            "store": list(self.store),
            "row_function": self.row_function,
            "derived": self.derived,
            "parameters": [{"name": p.name} for p in self.parameters],
        }
        if self.samples is not None:
            document["samples"] = self.samples
        validate(document, SWEEP, "sweep:")
        names = [p.name for p in self.parameters]
        for name in names:
            if names.count(name) > 1:
                raise SchemaError(f"sweep: parameter {name!r} is given {names.count(name)} times: allowed once")
        if self.method != "grid" and self.samples is None:
            raise SchemaError(f"sweep: missing key 'samples' (integer >= 1, needed by method \"{self.method}\")")
        _check_unused("sweep:", {"samples": self.samples, "seed": self.seed}, self.method, 0)
        unknown = [name for name in self.store if name not in STORABLE]
        if unknown:
            raise SchemaError(f"sweep: store = {unknown[0]!r}: no such signal: allowed {', '.join(STORABLE)}")
        for p in self.parameters:
            _check_parameter(p, self.method)
        if self.row_function:
            _row_function(self.row_function)
        plan = self._make_plan()
        if self.derived:
            derive = _named_function(self.derived, "derived")
            plan = [{**row, **derive(self.base, row)} for row in plan]
        object.__setattr__(self, "_plan", tuple(plan))
        for run_id, overrides in enumerate(self._plan):
            try:
                self.base.with_overrides(overrides)
            except SchemaError as e:
                values = ", ".join(f"{k} = {v!r}" for k, v in overrides.items())
                raise SchemaError(f"sweep: run {run_id} ({values}): {e}") from None
        for p in self.parameters:
            _check_rock_parameter(p.name, self.base)

    def plan(self) -> list[dict[str, float | int]]:
        """Parameter values of every run, in run-id order."""
        return [dict(row) for row in self._plan]

    def _make_plan(self) -> list[dict[str, float | int]]:
        names = [p.name for p in self.parameters]
        if self.method == "grid":
            rows = itertools.product(*[p.values for p in self.parameters])
            return [dict(zip(names, r, strict=True)) for r in rows]
        d, n = len(names), self.samples
        if self.method == "random":
            unit = np.random.default_rng(self.seed).random((n, d))
        else:
            from scipy.stats import qmc  # here, so that workers (which only run tasks) skip importing scipy

            unit = qmc.LatinHypercube(d=d, rng=self.seed).random(n)
        return [{p.name: p.scaled(float(x)) for p, x in zip(self.parameters, row, strict=True)} for row in unit]


def _check_unused(where: str, given: dict[str, object], method: str, level: int) -> None:
    """SchemaError naming the first key of ``given`` (of the sweep: ``level`` 0, of a parameter: 1) that has a value
    other than its "not given" one (:data:`_NOT_GIVEN`) and that ``method`` does not use (:data:`METHOD_KEYS`)."""
    used = METHOD_KEYS[method][level]
    for key, value in given.items():
        if key not in used and value != _NOT_GIVEN[key]:
            others = " or ".join(f'"{m}"' for m, keys in METHOD_KEYS.items() if key in keys[level])
            shown = list(value) if isinstance(value, tuple) else value
            raise SchemaError(
                f'{where} {key} = {shown!r} is not used by method "{method}": allowed with method {others}; '
                "leave it out"
            )


def _check_parameter(p: Parameter, method: str) -> None:
    where = f"sweep: parameter {p.name!r}"
    if method == "grid" and p.values is None:
        raise SchemaError(f"{where} missing key 'values' (needed by method \"grid\")")
    _check_unused(where, {k: getattr(p, k) for k in ("values", "low", "high", "scale", "integer")}, method, 1)
    if method == "grid":
        return
    if p.low is None or p.high is None:
        raise SchemaError(f"{where} missing key 'low' or 'high' (needed by method \"{method}\")")
    if not p.high > p.low or (p.scale == "log" and p.low <= 0.0):
        raise SchemaError(
            f'{where} low = {p.low!r}, high = {p.high!r}: allowed low < high (and low > 0 for scale "log")'
        )


def _check_rock_parameter(name: str, base: Scenario) -> None:
    """SchemaError when ``name`` varies the rock a run starts in and ``base`` changes it later (module docstring)."""
    if not (base.rock_changes and name.startswith("rock.") and not name.startswith("rock.changes")):
        return
    first = base.rock_changes[0]
    rock = first.name or f"eps = {first.intrinsic_energy:g} Pa"
    raise SchemaError(
        f"sweep: parameter {name!r} varies the rock the runs start in, but the base scenario changes it "
        f"([[rock.changes]]: {len(base.rock_changes)}, the first at {first.time:g} s to {rock}), so "
        "every run would end in the same rock: leave them out of the base (in a sweep file "
        'set = {"rock.changes" = []}, in Python base.with_overrides({"rock.changes": []})) or vary '
        "rock.changes.N values"
    )


def load_sweep(path: str | Path) -> Sweep:
    """The sweep a file describes, checked; errors name the file and the key. Its ``set`` table (dotted paths,
    optional) replaces values of the base scenario for every run, as ``--set`` does."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text())
    except OSError as e:
        raise SchemaError(f"{p}: cannot read sweep file ({e.strerror})") from None
    except tomllib.TOMLDecodeError as e:
        raise SchemaError(f"{p}: not valid TOML ({e})") from None
    overrides = data.pop("set", {})
    if not isinstance(overrides, dict):
        raise SchemaError(f"{p}: set = {overrides!r} must be a table of dotted paths and values (as --set)")
    doc = validate(data, SWEEP, f"{p}:")
    base = doc.pop("base")
    try:
        scenario = load_scenario(base if base == DEFAULT else p.resolve().parent / base).with_overrides(overrides)
        return Sweep(scenario, [Parameter(**par) for par in doc.pop("parameters")], **doc)
    except SchemaError as e:
        raise SchemaError(f"{p}: {e}") from None


def canonical_json(value: object) -> str:
    """``value`` as JSON with sorted keys and no spaces: equal documents give equal text (floats exact)."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def fmu_guid(fmu: str | Path) -> str:
    """The GUID of the FMU file (it changes with the FMU's sources)."""
    from fmpy import read_model_description

    return read_model_description(str(fmu)).guid


def sweep_record(sweep: Sweep, fmu: str | Path) -> dict:
    """What determines the sweep's runs (the base scenario's document, the plan, the stored signals, the
    row function, the FMU's GUID), its ``fingerprint`` (SHA-256 of them) and, for the reader, how it was made."""
    determining = {
        "base": sweep.base.data,
        "plan": sweep.plan(),
        "store": list(sweep.store),
        "row_function": sweep.row_function,
        "fmu_guid": fmu_guid(fmu),
    }
    version = getattr(_row_function(sweep.row_function), "version", None) if sweep.row_function else None
    if version is not None:
        determining["row_function_version"] = version
    fingerprint = hashlib.sha256(canonical_json(determining).encode()).hexdigest()
    made = {
        "source": sweep.base.source,
        "method": sweep.method,
        "samples": sweep.samples,
        "seed": sweep.seed,
        "derived": sweep.derived,
        "parameters": [{k: v for k, v in p.__dict__.items() if v is not None} for p in sweep.parameters],
    }
    return {"fingerprint": fingerprint, **made, **determining}


@dataclass(frozen=True)
class RunTask:
    """One run: the base scenario's document as given (canonical JSON, also the worker's cache key: the overrides
    are set there, :meth:`~cosim.scenarios.loader.Scenario.with_overrides`), source name and folder (relative paths
    start there), parameter values, FMU path, signals to keep, row function ("module:function" or "")."""

    run_id: int
    base: str
    source: str
    overrides: dict[str, float]
    fmu: str
    store: tuple[str, ...] = ()
    row_function: str = ""
    base_dir: str = "."


def _row_function(name: str) -> Callable[[SimulationResult], dict]:
    return _named_function(name, "row_function")


@lru_cache(maxsize=8)
def _named_function(name: str, key: str) -> Callable:
    module, _, function = name.partition(":")
    try:
        return getattr(importlib.import_module(module), function)
    except (ImportError, AttributeError):
        raise SchemaError(f'{key} = {name!r}: no such function (allowed "module:function")') from None


@lru_cache(maxsize=8)
def _base_scenario(document: str, source: str, base_dir: str) -> Scenario:
    return parse_scenario(json.loads(document), source, Path(base_dir))


def run_task(task: RunTask) -> dict:
    """Run one task and return its row; never raises (an error becomes the row's ``error``)."""
    row: dict = {"run_id": task.run_id, **task.overrides, "status": "ok", "error": ""}
    began = time.perf_counter()
    try:
        scenario = _base_scenario(task.base, task.source, task.base_dir).with_overrides(task.overrides)
        result = simulate(scenario, task.fmu, progress=False)
        row.update({k: v for k, (v, _) in result.summary().items() if k not in _SKIPPED})
        if result.lift_off() is not None:
            row.update(status="lift_off", error=result.lift_off_warning())
        columns = result.columns()
        for name in task.store:
            if name not in columns:
                raise ValueError(f"store: no signal '{name}': allowed {', '.join(columns)}")
            row[name] = columns[name].tolist()
        if task.row_function:
            row.update(_row_function(task.row_function)(result))
    except Exception as e:  # a failing run is recorded, the sweep goes on
        row.update(status="error", error=f"{type(e).__name__}: {e}")
    row["elapsed"] = time.perf_counter() - began
    return row


def _part_path(out: Path, run_id: int) -> Path:
    return out / "runs" / f"run-{run_id:06d}.parquet"


def _write_part(out: Path, row: dict) -> None:
    path = _part_path(out, row["run_id"])
    tmp = path.with_suffix(".tmp")
    pq.write_table(pa.Table.from_pylist([row]), tmp)
    tmp.replace(path)


def _finished_runs(out: Path) -> set[int]:
    return {int(p.stem.split("-")[1]) for p in (out / "runs").glob("run-*.parquet")}


def _differences(old: object, new: object, path: str = "") -> list[str]:
    """Dotted paths (list elements numbered from 1, as overrides) where two documents differ, with the values."""
    if isinstance(old, dict) and isinstance(new, dict):
        return [
            d
            for key in dict.fromkeys([*old, *new])
            for d in _differences(old.get(key), new.get(key), f"{path}.{key}" if path else key)
        ]
    if (
        isinstance(old, list)
        and isinstance(new, list)
        and len(old) == len(new)
        and all(isinstance(x, dict) for x in old + new)
    ):
        return [d for i, (a, b) in enumerate(zip(old, new), start=1) for d in _differences(a, b, f"{path}.{i}")]
    return [] if old == new else [f"{path} {old!r} -> {new!r}"]


def _changes(old: dict, new: dict) -> str:
    """What differs between two sweep records, briefly."""
    changes = [f"base scenario: {d}" for d in _differences(old.get("base"), new["base"])]
    if old.get("plan") != new["plan"]:
        before = old.get("plan") or []
        if len(before) != len(new["plan"]):
            changes.append(f"the runs: {len(new['plan'])} planned, {len(before)} before")
        else:
            run = next(i for i, (a, b) in enumerate(zip(before, new["plan"])) if a != b)
            changes.append(f"the runs: run {run} was {before[run]}, now {new['plan'][run]}")
    for key, what in (("store", "stored signals"), ("row_function", "row function"), ("fmu_guid", "the FMU's GUID")):
        if old.get(key) != new[key]:
            changes.append(f"{what} {old.get(key)!r} -> {new[key]!r}")
    shown = changes[:3] + ([f"and {len(changes) - 3} more"] if len(changes) > 3 else [])
    return "; ".join(shown) or "its record"


def _previous(out: Path) -> dict | None:
    try:
        return json.loads((out / "sweep.json").read_text())
    except (OSError, ValueError):
        return None


def _prepare(out: Path, record: dict, resume: bool, overwrite: bool) -> set[int]:
    """Create and check the output directory against what it holds; returns the finished run ids to skip."""
    output_dir(out)
    earlier = [name for name in SWEEP_FILES if (out / name).exists()]
    if earlier:
        previous = _previous(out)
        same = previous is not None and previous.get("fingerprint") == record["fingerprint"]
        if not (same and resume):
            if not overwrite:
                if same:
                    raise OutputError(
                        f"{out}: holds this sweep ({len(_finished_runs(out))} of {len(record['plan'])} "
                        "runs done); use --resume to continue it, --overwrite to start again, or "
                        "another directory"
                    )
                what = (
                    f"another sweep ({_changes(previous, record)})"
                    if previous is not None
                    else f"earlier results without a readable sweep.json ({', '.join(earlier)})"
                )
                raise OutputError(f"{out}: holds {what}; use another directory, or --overwrite to replace it")
            shutil.rmtree(out / "runs", ignore_errors=True)
            for name in ("results.parquet", "sweep.json"):
                (out / name).unlink(missing_ok=True)
    (out / "runs").mkdir(exist_ok=True)
    for partial in (out / "runs").glob("*.tmp"):  # left by an interrupted write
        partial.unlink()
    write_atomically(out / "sweep.json", json.dumps(record, indent=1))
    return _finished_runs(out)


def combine(out: str | Path) -> Path:
    """Gather the part files into ``results.parquet`` (rows by run id)."""
    out = Path(out)
    parts = sorted((out / "runs").glob("run-*.parquet"))
    table = pa.concat_tables([pq.read_table(p) for p in parts], promote_options="permissive")
    table = table.sort_by("run_id")
    path = out / "results.parquet"
    pq.write_table(table, path)
    return path


@dataclass(frozen=True)
class SweepStatus:
    """The runs of a sweep's results file: how many, how many failed (``status = "error"``) and how many lifted
    off (``"lift_off"``: not physical)."""

    runs: int
    failed: int
    lifting_off: int


def sweep_status(path: str | Path) -> SweepStatus:
    """The status counts of the results file ``path`` that :func:`run_sweep` wrote."""
    status = pq.read_table(path, columns=["status"]).column("status").to_pylist()
    return SweepStatus(len(status), status.count("error"), status.count("lift_off"))


def run_sweep(
    sweep: Sweep,
    out_dir: str | Path,
    executor: Executor | None = None,
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = False,
    fmu: str | Path | None = None,
    on_row: Callable[[dict], None] | None = None,
) -> Path:
    """Run a sweep; returns the path of ``results.parquet``.

    executor: where the runs go (default: a local pool, one process per CPU);
    resume: continue the same sweep in ``out_dir``, skipping the runs with a part file
    (failed runs too: delete a part file to run it again); overwrite: replace what
    ``out_dir`` holds (with ``resume``: only if it is another sweep); fmu: the FMU file
    (default: the built DrillString FMU); on_row: called with each new row once written.
    OutputError, before any run, when ``out_dir`` cannot take the sweep.
    """
    fmu_path = Path(fmu).resolve() if fmu else default_fmu()
    record = sweep_record(sweep, fmu_path)
    out = Path(out_dir)
    done = _prepare(out, record, resume, overwrite)
    base, base_dir = canonical_json(sweep.base.document), sweep.base.base_dir
    tasks = [
        RunTask(i, base, sweep.base.source, o, str(fmu_path), sweep.store, sweep.row_function, str(base_dir))
        for i, o in enumerate(record["plan"])
        if i not in done
    ]
    executor = executor or Executor()
    with executor:
        for row in executor.map(run_task, tasks, progress=progress, unit="run", initial=len(done)):
            _write_part(out, row)
            if on_row:
                on_row(row)
    return combine(out)
