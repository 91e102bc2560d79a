"""What the record estimators assume, and how they say the record breaks it: warnings (Algorithm 2's formation
change, a fit that explains little, mostly invalid samples, the static description off), time units, SWD record
files. Short simulations (100 cells), noise added here at SNR 5 as ``[sensors]`` does (sigma = std / sqrt(5))."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from cli_harness import in_process as drillcosim

from cosim.io.measurements import read_measurements
from cosim.io.tables import write_csv
from cosim.run.simulation import simulate
from cosim.scenarios.loader import apply_overrides, paper_case, parse_scenario
from estimators.direct import DirectEstimator
from estimators.joint_direct import white_bit_noise
from estimators.pipelines import (
    MIN_VALID_FRACTION,
    estimate_direct,
    estimate_reconstructed_joint,
    estimate_recorded_direct,
    fit_warnings,
    linear_options,
)
from estimators.reconstruction import BitReconstructor, record_step
from scenario_helpers import small_data

DURATION = 30.0
CHANGE = 10.0
CELLS = ("--kernel-cells", "100")


def _record(data: dict) -> dict[str, np.ndarray]:
    return simulate(parse_scenario(data, "test"), progress=False).measurements()


@pytest.fixture(scope="module")
def clean():
    """Noise-free 30 s records: granite, sandstone, sand, and granite entering sandstone at 10 s."""
    base = {"simulation.duration": DURATION, "simulation.cells": 100}
    records = {
        rock: _record(small_data(DURATION, 100, {"rock": {"name": rock}, "sensors": {}}))
        for rock in ("granite", "sandstone", "sand")
    }
    change = apply_overrides(paper_case().data, {**base, "rock.changes": [{"time": CHANGE, "name": "sandstone"}]})
    del change["sensors"]
    records["change"] = _record(change)
    return records


def _noisy(record: dict, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {
        **record,
        **{
            k: record[k] + rng.normal(0.0, np.std(record[k]) / np.sqrt(5.0), record[k].size)
            for k in ("top_force", "top_velocity")
        },
    }


def _direct(record: dict):
    """Algorithm 2 as ``estimate direct`` runs it (linear reconstruction, 100 kernel cells)."""
    well = paper_case().well
    options = linear_options({"kernel_cells": 100})
    bit = (
        BitReconstructor(well, **options)
        .fit(record["t"])
        .reconstruct(record["t"], record["top_force"], record["top_velocity"])
    )
    return estimate_direct(well, bit)


def _changes(estimate) -> list[str]:
    return [w for w in estimate.warnings if "formation change" in w]


def test_a_formation_change_inside_the_window_warns(clean):
    for seed in range(3):
        estimate = _direct(_noisy(clean["change"], seed))
        assert _changes(estimate), estimate.warnings
        assert estimate.explained < 0.5  # the one-rock law explains little across the change
        assert estimate.as_json()["warnings"] == list(estimate.warnings)


@pytest.mark.parametrize("rock", ["granite", "sandstone", "sand"])
def test_one_rock_does_not_warn_at_snr_5(clean, rock):
    for seed in range(4):
        estimate = _direct(_noisy(clean[rock], seed))
        assert estimate.warnings == (), estimate.warnings
        # in sand the noise is over 80 % of the bit balance's signal: the explained share is not determined
        assert estimate.explained is None if rock == "sand" else estimate.explained > 0.8


def _window(record: dict, start: float, duration: float) -> dict[str, np.ndarray]:
    """The samples of ``record`` from ``start`` (s) for ``duration`` (s)."""
    window = slice(round(start / 1e-3), round((start + duration) / 1e-3))
    return {key: values[window] for key, values in record.items()}


def _precision(estimate) -> list[str]:
    return [w for w in estimate.warnings if "rests on" in w or "Newey-West standard error" in w]


def test_a_record_too_short_for_its_standard_error_warns(clean):
    """SNR 5 in sandstone (57 MPa): 2.5 s of record (0.7 s fitted, the travel time and the filter's edges dropped)
    gave 79.5 MPa without a warning; under 4 s fitted the standard error understates the error, so it warns. 6 s
    (4.2 s fitted) does not."""
    noisy = _noisy(clean["sandstone"], 0)
    short = _direct(_window(noisy, 15.0, 2.5))
    assert abs(short.intrinsic_energy / 57e6 - 1) > 0.2  # why it must warn
    assert any("rests on 0.7 s of record (edges dropped; warned under 4 s)" in w for w in _precision(short)), (
        short.warnings
    )
    enough = _direct(_window(noisy, 15.0, 6.0))
    assert _precision(enough) == [] and enough.intrinsic_energy == pytest.approx(57e6, rel=0.15)


def test_an_eps_with_a_large_standard_error_warns(clean):
    """SNR 5 in sand (11 MPa), 10 s of the reconstruction (9 s fitted): the Newey-West standard error is 18 % of
    eps, over the 12.5 % warned; on the whole 30 s record it is 11 % (not warned: the test above)."""
    well = paper_case().well
    noisy = _noisy(clean["sand"], 0)
    bit = (
        BitReconstructor(well, **linear_options({"kernel_cells": 100}))
        .fit(noisy["t"])
        .reconstruct(noisy["t"], noisy["top_force"], noisy["top_velocity"])
    )
    part = slice(0, 10_000)
    fit = DirectEstimator(well).fit(bit.t[part], bit.bit_force[part], bit.bit_velocity[part], bit.noise)
    assert fit.span_ > 4.0 and fit.standard_error_ > 0.125 * fit.intrinsic_energy_
    warnings = fit_warnings(fit)
    assert any("Newey-West standard error" in w and "warned over 12.5%" in w for w in warnings), warnings
    whole = DirectEstimator(well).fit(bit.t, bit.bit_force, bit.bit_velocity, bit.noise)
    assert whole.standard_error_ < 0.125 * whole.intrinsic_energy_ and fit_warnings(whole) == []


def test_the_explained_share_is_a_noisy_estimate_that_can_exceed_1(clean):
    """One rock, SNR 5: ``explained`` scatters about 1 (0.91, 1.18, 1.09, 0.98, 1.05 over five seeds) and is not
    clipped at 1."""
    explained = np.array([_direct(_noisy(clean["sandstone"], seed)).explained for seed in range(5)])
    assert explained.max() > 1.1 and explained.min() < 1.0
    assert np.all((0.8 < explained) & (explained < 1.25)) and abs(explained.mean() - 1.0) < 0.1


def test_the_change_test_locates_the_change(clean):
    """Noise-free: the first segment (to about the change at 10 s) gives granite's eps, the last sandstone's."""
    well = paper_case().well
    record = clean["change"]
    fit = DirectEstimator(well).fit(record["t"], record["bit_force"], record["bit_velocity"])
    first, last = fit.segments_[0], fit.segments_[-1]
    assert first.start < CHANGE < last.start
    assert first.intrinsic_energy == pytest.approx(175e6, rel=0.1)
    assert last.intrinsic_energy == pytest.approx(57e6, rel=0.05)
    assert fit_warnings(fit)


def test_a_segment_too_noisy_to_fit_alone_is_left_out(clean):
    """A record whose bit stands still for its last 12 s, with white noise on the velocity (0.1 mm/s, in the
    noise model): the whole record is fitted, the still segment, whose regressor is all noise, is left out."""
    well = paper_case().well
    record = clean["sandstone"]
    dt = record_step(record["t"])
    velocity, force = record["bit_velocity"].copy(), record["bit_force"].copy()
    still = record["t"] > DURATION - 12.0
    velocity[still], force[still] = velocity[still][0], force[still][0]
    velocity += np.random.default_rng(0).normal(0.0, 1e-4, velocity.size)
    fit = DirectEstimator(well).fit(record["t"], force, velocity, white_bit_noise(dt, 1e-8, 0.0))
    assert len(fit.segments_) == 2 and all(s.start < DURATION - 12.0 for s in fit.segments_)
    assert np.isfinite(fit.change_p_value_)


def test_mostly_invalid_samples_warn_and_give_the_number(clean):
    """The axial fit on recorded bit signals with a valid column: fitted on the valid runs, warned under 50 %."""
    well = paper_case().well
    record = clean["sandstone"]
    valid = np.zeros(record["t"].size, bool)
    valid[: round(0.4 * valid.size)] = True
    few = estimate_recorded_direct(well, record, valid, joint=False)
    assert few.intrinsic_energy == pytest.approx(57e6, rel=0.02)
    assert few.valid_fraction == pytest.approx(0.4, abs=1e-3)
    assert any(f"under {MIN_VALID_FRACTION:.0%}" in w and "40%" in w for w in few.warnings), few.warnings
    valid[: round(0.6 * valid.size)] = True
    assert estimate_recorded_direct(well, record, valid, joint=False).warnings == ()


def test_negative_friction_weight_warns_and_keeps_eps(clean):
    """A static description off (the mud 5 times too dense: W_bha far too low) makes w_f < 0; eps, which does not
    depend on W_bha, is given with the warning instead of a refusal."""
    well = paper_case().well
    heavy = dataclasses.replace(well, mud_density=5 * well.mud_density)
    record = clean["sandstone"]
    nominal = estimate_recorded_direct(well, record, joint=False)
    off = estimate_recorded_direct(heavy, record, joint=False)
    assert off.friction_weight < 0.0 < nominal.friction_weight
    assert off.intrinsic_energy == pytest.approx(nominal.intrinsic_energy, rel=1e-9)
    assert any("static description" in w for w in off.warnings) and nominal.warnings == ()


def _write(path, record: dict, t_name: str = "t", scale: float = 1.0):
    columns = {t_name if k == "t" else k: (v * scale if k == "t" else v) for k, v in record.items()}
    write_csv(path, columns)
    return path


@pytest.mark.parametrize("header", ["t[ms]", "t [ms]", "t (ms)", "t_ms"])
def test_declared_time_units_are_converted(clean, tmp_path, header):
    record = clean["sandstone"]
    path = _write(tmp_path / "ms.csv", record, header, 1e3)
    assert np.allclose(read_measurements(path, paper_case().well)["t"], record["t"], rtol=1e-12)


def test_undeclared_milliseconds_are_refused_naming_the_unit(clean, tmp_path):
    path = _write(tmp_path / "ms.csv", clean["sandstone"], "t", 1e3)
    for command in (
        ("estimate", "direct", "default", str(path)),
        ("reconstruct", "default", str(path), "-o", str(tmp_path / "bit.csv")),
    ):
        code, out, err = drillcosim(*command, *CELLS)
        assert code == 1 and err.count("\n") == 1, err
        assert "sample interval 1 s" in err and "t[ms]" in err and "cutoff" not in err, err
    assert not (tmp_path / "bit.csv").exists()


def test_unknown_time_unit(clean, tmp_path):
    path = _write(tmp_path / "d.csv", clean["sandstone"], "t[days]")
    with pytest.raises(ValueError, match=r"unit 'days' unknown; allowed .* ms"):
        read_measurements(path)


def test_cli_prints_the_warnings_and_json_lists_them(clean, tmp_path):
    path = _write(tmp_path / "change.csv", _noisy(clean["change"], 0))
    code, out, err = drillcosim("estimate", "direct", "default", str(path), *CELLS)
    assert code == 0 and "intrinsic_energy" in out
    assert "drillcosim: warning: eps changes along the record" in err
    code, out, err = drillcosim("estimate", "direct", "default", str(path), "--json", *CELLS)
    result = json.loads(out)
    assert any("formation change" in w for w in result["warnings"]) and 0 < result["r_squared"] < 1
    clean_path = _write(tmp_path / "granite.csv", _noisy(clean["granite"], 0))
    code, out, err = drillcosim("estimate", "direct", "default", str(clean_path), "--json", *CELLS)
    assert code == 0 and json.loads(out)["warnings"] == [] and err == ""


@pytest.fixture(scope="module")
def stick_slip(tmp_path_factory):
    """20 s of the embedded stick_slip scenario: the string sticks most of the time."""
    path = tmp_path_factory.mktemp("stick") / "m.csv"
    code, _, err = drillcosim("simulate", "stick_slip", "-o", str(path), "--set", "simulation.duration=20")
    assert code == 0, err
    return path


def test_a_mostly_invalid_record_warns_in_reconstruct(stick_slip, tmp_path):
    code, out, err = drillcosim("reconstruct", "stick_slip", str(stick_slip), "-o", str(tmp_path / "b.csv"), *CELLS)
    assert code == 0 and err.count("\n") == 1, err
    assert "drillcosim: warning: only " in err and "valid (the string sliding; warned under 50%)" in err


@pytest.fixture(scope="module")
def torsion():
    """Noise-free 30 s records with torsion (10 rad/s, no side friction): granite, and granite entering sandstone
    at 10 s; the well they were simulated with."""
    base = {"simulation.duration": DURATION, "simulation.cells": 100, "torsion.enabled": True, "top_drive.speed": 10.0}
    records = {}
    for name, changes in (("change", [{"time": CHANGE, "name": "sandstone"}]), ("granite", [])):
        data = apply_overrides(paper_case().data, {**base, "rock.changes": changes})
        del data["sensors"]
        records[name] = _record(data)
    return parse_scenario(apply_overrides(paper_case().data, base), "torsion").well, records


def _joint(well, record: dict, seed: int):
    """The joint fit as ``estimate direct`` runs it on a file with the top's rotation, SNR 5 on the four."""
    rng = np.random.default_rng(seed)
    top = ("top_force", "top_velocity", "top_torque", "top_angular_velocity")
    noisy = {k: record[k] + rng.normal(0.0, np.std(record[k]) / np.sqrt(5.0), record[k].size) for k in top}
    bit = (
        BitReconstructor(well, **linear_options({"kernel_cells": 100}), torsion=True)
        .fit(record["t"])
        .reconstruct(record["t"], *(noisy[k] for k in top))
    )
    return estimate_reconstructed_joint(well, bit)


def test_the_joint_fit_warns_of_a_formation_change_on_its_axial_balance(torsion):
    well, records = torsion
    assert _changes(_joint(well, records["change"], 0))
    assert _joint(well, records["granite"], 0).warnings == ()


@pytest.mark.parametrize(("scale", "unit"), [(1e3, "ms"), (1e6, "us"), (1 / 3600, "h")])
def test_the_likely_unit_is_the_one_nearest_a_kilohertz(clean, tmp_path, scale, unit):
    path = _write(tmp_path / "m.csv", clean["sandstone"], "t", scale)
    with pytest.raises(ValueError, match=rf"in {unit}\? declare it in the header \(t\[{unit}\]"):
        read_measurements(path, paper_case().well)
