"""The estimators' one API (estimators/__init__.py): what outside code may import, the scikit-learn conventions
every estimator follows, and the one reset()/update() protocol of the online estimators and their blocks."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest
from repo_paths import ROOT
from sklearn.base import BaseEstimator, clone

import estimators
from cosim.run.blocks.reconstruction import ReconstructionBlock
from cosim.run.blocks.rock_tracking import IntrinsicEnergyTracker
from estimators.online import OnlineEstimator
from estimators.reconstruction.noise import TopNoise
from scenario_helpers import paper_well


def _is_module(name: str) -> bool:
    """Whether the dotted ``name`` is a module or package of this repository (not an attribute)."""
    path = ROOT.joinpath(*name.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def _private_estimator_imports(path: Path) -> list[str]:
    """The imports in ``path`` of an ``estimators`` module whose name starts with an underscore."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            modules = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            modules = [
                node.module,
                *(f"{node.module}.{alias.name}" for alias in node.names if _is_module(f"{node.module}.{alias.name}")),
            ]
        else:
            continue
        for module in modules:
            parts = module.split(".")
            if parts[0] == "estimators" and any(p.startswith("_") and p != "__init__" for p in parts[1:]):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno} {module}")
    return found


def test_no_private_estimators_module_is_imported_from_outside() -> None:
    outside = [
        p for p in ROOT.rglob("*.py") if not {".venv", ".git", "estimators", "build"} & set(p.relative_to(ROOT).parts)
    ]
    assert outside
    assert [hit for p in outside for hit in _private_estimator_imports(p)] == []


# ----------------------------------------------------------------------------- the scikit-learn conventions

DT = 1e-3
WELL = paper_well()
#: Every estimator class the package exports, with the arguments of a small instance.
INSTANCES = {
    "BitReconstructor": lambda: estimators.BitReconstructor(WELL, kernel_cells=20),
    "StreamingReconstructor": lambda: estimators.StreamingReconstructor(WELL, DT, kernel_cells=20),
    "DirectEstimator": lambda: estimators.DirectEstimator(WELL),
    "OnlineDirectEstimator": lambda: estimators.OnlineDirectEstimator(WELL, DT, window=1.0),
    "JointDirectEstimator": lambda: estimators.JointDirectEstimator(WELL),
    "OnlineJointDirectEstimator": lambda: estimators.OnlineJointDirectEstimator(WELL, DT, window=1.0),
    "FrictionEstimator": lambda: estimators.FrictionEstimator(WELL),
    "SwdEstimator": lambda: estimators.SwdEstimator(),
    "SpectralModel": lambda: estimators.SpectralModel(WELL, 20.0),
    "SlidingSpectralEstimator": lambda: estimators.SlidingSpectralEstimator(estimators.SpectralModel(WELL, 20.0), DT),
    "WellCalibrator": lambda: estimators.WellCalibrator(WELL),
}


def test_every_exported_estimator_is_listed_here() -> None:
    exported = {
        name for name in estimators.__all__ if name.endswith(("Estimator", "Reconstructor", "Model", "Calibrator"))
    }
    assert exported - {"OnlineEstimator"} == set(INSTANCES)  # the online protocol itself is no estimator


@pytest.mark.parametrize("name", sorted(INSTANCES))
def test_the_constructor_stores_its_arguments_and_clone_copies_them(name: str) -> None:
    """scikit-learn's contract: every constructor argument is a parameter stored as given (clone checks it)."""
    estimator = INSTANCES[name]()
    assert isinstance(estimator, BaseEstimator)
    copy = clone(estimator)
    assert type(copy) is type(estimator) and copy.get_params().keys() == estimator.get_params().keys()
    if "well" in estimator.get_params():
        assert estimator.get_params()["well"] is WELL
    assert not [a for a in vars(estimator) if a.endswith("_") and not a.startswith("_")]  # nothing learned yet


def _signals(n: int = 3000) -> tuple[np.ndarray, ...]:
    """t (s) and bit force (N), velocity (m/s), torque (N m), angular velocity (rad/s) that vary."""
    t = DT * np.arange(n)
    sine = np.sin(2 * np.pi * 1.3 * t)
    return t, 1e5 + 1e4 * sine, 0.02 + 0.005 * np.cos(2 * np.pi * 0.9 * t), 4e3 + 500 * sine, 10.0 + 0.5 * sine


@pytest.mark.parametrize("name", ["DirectEstimator", "JointDirectEstimator", "FrictionEstimator"])
def test_fit_takes_the_records_times_first_and_returns_the_estimator(name: str) -> None:
    """fit(t, signals...): the record's time axis first, checked as a record's (uniform), and the estimator back
    with what it learned ending in _; a time axis of another length is refused, naming the field."""
    t, force, velocity, torque, omega = _signals()
    signals = {
        "DirectEstimator": (force, velocity),
        "JointDirectEstimator": (force, velocity, torque, omega),
        "FrictionEstimator": (torque, omega, -8.55e5 + 0 * t, 0.01 + 0 * t),
    }[name]
    estimator = INSTANCES[name]()
    assert estimator.fit(t, *signals) is estimator and estimator.samples_ > 0
    with pytest.raises(ValueError, match=r"len\(\w+\).*one per time"):
        INSTANCES[name]().fit(t[:-1], *signals)
    jittered = t.copy()
    jittered[10] += 0.5 * DT
    with pytest.raises(ValueError, match="t is not uniformly sampled"):
        INSTANCES[name]().fit(jittered, *signals)


def test_the_reconstructor_fits_to_the_records_step() -> None:
    t, force, velocity, _, _ = _signals()
    reconstructor = INSTANCES["BitReconstructor"]()
    assert reconstructor.fit(t) is reconstructor and reconstructor.dt_ == pytest.approx(DT)
    estimate = reconstructor.reconstruct(t, force, velocity)
    assert estimate.t.size and estimate.bit_force.shape == estimate.t.shape


@pytest.mark.parametrize(
    ("name", "use"),
    [
        ("BitReconstructor", lambda e: e.reconstruct(*_signals()[:3])),
        ("SpectralModel", lambda e: e.predict(np.zeros((1, 5)))),
        ("StreamingReconstructor", lambda e: e.noise(TopNoise(1.0, 1.0))),
    ],
)
def test_use_before_fit_or_reset_is_an_error(name: str, use) -> None:
    with pytest.raises(ValueError, match=r"not fitted|call fit|call reset\(\)"):
        use(INSTANCES[name]())


# ----------------------------------------------------------------------------- the online protocol


def _online(name: str) -> tuple[object, list[tuple[float, ...]]]:
    """An online estimator (or block) and a stream of its samples."""
    t, force, velocity, torque, omega = _signals(2500)
    axial = list(zip(force, velocity, strict=True))
    return {
        "StreamingReconstructor": lambda: (INSTANCES[name](), axial),
        "OnlineDirectEstimator": lambda: (INSTANCES[name](), axial),
        "OnlineJointDirectEstimator": lambda: (
            INSTANCES[name](),
            list(zip(force, velocity, torque, omega, strict=True)),
        ),
        "ReconstructionBlock": lambda: (ReconstructionBlock("b", WELL, DT, kernel_cells=20), axial),
        "IntrinsicEnergyTracker": lambda: (IntrinsicEnergyTracker("b", WELL, DT, window=1.0), axial),
    }[name]()


ONLINE = [
    "StreamingReconstructor",
    "OnlineDirectEstimator",
    "OnlineJointDirectEstimator",
    "ReconstructionBlock",
    "IntrinsicEnergyTracker",
]


@pytest.mark.parametrize("name", ONLINE)
def test_online_estimators_and_blocks_share_reset_and_update(name: str) -> None:
    """reset() returns the estimator and starts a new stream (the same samples give the same estimates again);
    the first update of an estimator never reset starts the stream itself."""
    estimator, stream = _online(name)
    assert isinstance(estimator, OnlineEstimator)
    first = np.array([estimator.update(*sample) for sample in stream], dtype=float)
    assert estimator.reset() is estimator
    again = np.array([estimator.update(*sample) for sample in stream], dtype=float)
    np.testing.assert_array_equal(again, first)
    assert np.isfinite(first[-1]).all()


@pytest.mark.parametrize("name", ["OnlineDirectEstimator", "OnlineJointDirectEstimator"])
def test_track_reads_a_record_of_the_estimators_step(name: str) -> None:
    """track(t, signals...): a record as everywhere, its step the dt the online estimator was made for."""
    t, force, velocity, torque, omega = _signals()
    signals = (force, velocity) if name == "OnlineDirectEstimator" else (force, velocity, torque, omega)
    tracked = INSTANCES[name]().track(t, *signals)
    assert len(tracked) == t.size
    with pytest.raises(ValueError, match=r"t has step 0\.002 s: allowed the estimator's dt = 0\.001 s"):
        INSTANCES[name]().track(2 * t, *signals)
