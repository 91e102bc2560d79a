"""The registry of signals (cosim.io.signals): names, FMU variables, units in FMI spelling, one spelling compared."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from repo_paths import ROOT

from cosim.engine.block import Block, Port
from cosim.engine.master import Master, connect
from cosim.engine.sources import Constant
from cosim.io import measurements
from cosim.io.signals import (
    BIT_AXIAL,
    BIT_TORSION,
    SIGNALS,
    TOP_AXIAL,
    TOP_TORSION,
    fmi_unit,
    plot_unit,
    same_unit,
    signal,
    unit,
)
from cosim.run.plant import default_fmu
from cosim.run.simulation import build_master, simulate
from fmu_models.drillstring.variables import UNITS, VARIABLES
from scenario_helpers import small_scenario

FMU_VARIABLES = {v.name: v for v in VARIABLES}


class Torque(Block):
    """y = u, a torque."""

    def __init__(self, name: str, spelling: str) -> None:
        super().__init__(name, [Port("u", spelling)], [Port("y", spelling)])

    def step(self, t: float, h: float) -> None:
        self.y[0] = self.u[0]


def test_every_signal_has_a_unit_of_the_variable_table_in_fmi_spelling():
    for s in SIGNALS.values():
        assert s.unit in UNITS and fmi_unit(s.unit) == s.unit, s


def test_an_fmu_signal_reads_its_variable_and_takes_its_unit():
    fmu_signals = [s for s in SIGNALS.values() if s.fmu_variable is not None]
    assert {s.name for s in fmu_signals} >= {"top_force", "bit_angular_velocity", "intrinsic_energy"}
    for s in fmu_signals:
        assert s.unit == FMU_VARIABLES[s.fmu_variable].unit, s


@pytest.mark.parametrize(
    ("text", "fmi"),
    [("N m", "N.m"), ("N*m", "N.m"), ("N m s/rad", "N.m.s/rad"), ("m/s^2", "m/s2"), ("N.m", "N.m"), ("rad/s", "rad/s")],
)
def test_fmi_spelling(text, fmi):
    assert fmi_unit(text) == fmi


def test_an_unknown_signal_is_an_error_naming_it():
    with pytest.raises(ValueError, match="signal 'bit_omega' is not registered: allowed t, top_force"):
        signal("bit_omega")


def test_the_master_connects_two_spellings_of_one_unit_and_refuses_two_units():
    Master([Constant("c", 1.0, "N.m"), Torque("g", "N m")], connect(("c.value", "g.u")), step=0.1)
    assert not same_unit("N.m", "N")
    with pytest.raises(ValueError, match="unit 'N.m' does not match 'N'"):
        Master([Constant("c", 1.0, "N.m"), Torque("g", "N")], connect(("c.value", "g.u")), step=0.1)


def test_the_measurement_files_columns_are_registered_signals():
    for name in (*measurements.REQUIRED, *sum(measurements.PAIRS, ())):
        assert signal(name).name == name


def test_every_port_of_a_run_with_estimators_and_torsion_is_in_the_registrys_unit():
    scenario = small_scenario(
        2.0, 60, {"torsion": {"enabled": True}, "top_drive": {"speed": 6.0}, "estimators": {"streaming": {}}}
    )
    master, recorder, _ = build_master(scenario, default_fmu())
    for block in master.blocks.values():
        for port in (*block.inputs, *block.outputs):
            if port.name in SIGNALS:
                assert port.unit == unit(port.name), (block.name, port)
    for name, spelling in recorder.units().items():
        assert spelling == unit(name.removesuffix("_measured")), name


def test_a_torsion_runs_figures_and_columns_are_in_fmi_spelling():
    result = simulate(small_scenario(0.2, 60, {"torsion": {"enabled": True}, "top_drive": {"speed": 6.0}}))
    assert result.summary()["top_torque_mean"][1] == "N.m"
    columns, units = result.columns(), result.column_units()
    assert "intrinsic_energy" in columns and "rock_intrinsic_energy" not in columns
    assert units["intrinsic_energy"] == "Pa" and units["bit_torque"] == "N.m"


def _literal_groups(path: Path) -> list[tuple[int, tuple[str, ...]]]:
    """(line, names) of every tuple, list or set literal in ``path`` made of registered signal names only."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, (ast.Tuple, ast.List, ast.Set)) and len(node.elts) >= 2:
            names = tuple(e.value for e in node.elts if isinstance(e, ast.Constant) and isinstance(e.value, str))
            if len(names) == len(node.elts) and all(name in SIGNALS for name in names):
                found.append((node.lineno, names))
    return found


def test_the_signal_groups_are_spelled_only_in_the_registry():
    groups = {frozenset(g) for g in (TOP_AXIAL, TOP_TORSION, BIT_AXIAL, BIT_TORSION)}
    groups |= {a | b for a in groups for b in groups}
    spelled = [
        (str(path.relative_to(ROOT)), line, names)
        for path in sorted((ROOT / "cosim").rglob("*.py"))
        if path != ROOT / "cosim" / "io" / "signals.py"
        for line, names in _literal_groups(path)
        if frozenset(names) in groups
    ]
    assert spelled == []


@pytest.mark.parametrize(
    ("name", "shown"),
    [
        ("bit_force", (1e-3, "kN")),
        ("bit_torque", (1e-3, "kN m")),
        ("intrinsic_energy", (1e-6, "MPa")),
        ("bit_velocity", (1.0, "m/s")),
        ("bit_angular_velocity", (1.0, "rad/s")),
    ],
)
def test_plots_show_forces_in_kn_torques_in_kn_m_and_eps_in_mpa(name, shown):
    assert plot_unit(name) == shown
