"""``drillcosim simulate --swd-out`` and ``drillcosim estimate direct|swd``, with bad inputs.

In process (``cosim.cli.main``, as the console script calls it) to keep the file fast;
the reconstruction runs on a 100-cell kernel grid (``--kernel-cells 100``).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_harness import in_process as drillcosim

from estimators.swd import SwdRecord
from scenario_helpers import small_data, write_scenario

CELLS = ("--kernel-cells", "100")


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A 10 s noise-free run of the default case (100 cells) with its SWD record at SNR 5."""
    out = tmp_path_factory.mktemp("estimate")
    data = small_data(duration=10.0, cells=100)  # the SWD record's default window: 10 s
    del data["sensors"]
    scenario = write_scenario(out / "scenario.toml", data)
    result = drillcosim(
        "simulate", str(scenario), "-o", str(out / "m.csv"), "--swd-out", str(out / "swd.npz"), "--swd-snr", "5"
    )
    assert result.returncode == 0, result.stderr
    return scenario, out / "m.csv", out / "swd.npz"


def test_swd_record_file_holds_the_documented_arrays(files):
    record = SwdRecord.load(files[2])
    assert record.data.shape == (2, 100, 3000)  # 2 components x the paper's 100 receivers x 3 s at 1 kHz
    assert record.bit.inclination == pytest.approx(np.radians(60.0))


def test_estimate_direct_json(files):
    scenario, measurements, _ = files
    result = drillcosim("estimate", "direct", str(scenario), str(measurements), "--json", *CELLS)
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    assert out["intrinsic_energy_mpa"] == pytest.approx(57.0, rel=0.05)
    assert {"wall_time_s", "friction_weight"} <= set(out)


def test_estimate_swd_json_and_fused_start(files):
    scenario, measurements, record = files
    for start in ("xcorr", "direct"):
        result = drillcosim(
            "estimate", "swd", str(scenario), str(measurements), str(record), "--json", "--vp-init-from", start, *CELLS
        )
        assert result.returncode == 0, result.stderr
        out = json.loads(result.stdout)
        assert out["vp"] == pytest.approx(2710.0, rel=0.01) and out["vs"] == pytest.approx(1500.0, rel=0.01)
        assert {"intrinsic_energy_mpa", "wall_time_s", "vp_init"} <= set(out)


def _fails(*args: str, match: str) -> None:
    result = drillcosim(*args)
    assert result.returncode == 1, result.stdout
    assert result.stderr.count("\n") == 1 and match in result.stderr, result.stderr


def test_too_few_receivers(files, tmp_path):
    scenario, measurements, record = files
    with np.load(record) as archive:
        arrays = dict(archive)
    arrays.update(data=arrays["data"][:, :2], receiver_x=arrays["receiver_x"][:2])
    np.savez(tmp_path / "two.npz", **arrays)
    _fails("estimate", "swd", str(scenario), str(measurements), str(tmp_path / "two.npz"), match=">= 3 receivers")


def test_record_too_short_for_the_arrivals(files, tmp_path):
    scenario, measurements, record = files
    with np.load(record) as archive:
        arrays = dict(archive)
    arrays["data"] = arrays["data"][:, :, :500]
    np.savez(tmp_path / "short.npz", **arrays)
    _fails(
        "estimate",
        "swd",
        str(scenario),
        str(measurements),
        str(tmp_path / "short.npz"),
        *CELLS,
        match="record duration = '0.5 s' is out of range: allowed > 0.507 s from t0, for the S arrivals",
    )


def test_nan_samples_in_the_record(files, tmp_path):
    scenario, measurements, record = files
    with np.load(record) as archive:
        arrays = dict(archive)
    arrays["data"][0, 5, 17] = np.nan
    np.savez(tmp_path / "nan.npz", **arrays)
    _fails(
        "estimate",
        "swd",
        str(scenario),
        str(measurements),
        str(tmp_path / "nan.npz"),
        match="record.data[0, 5, 17] = nan",
    )


def test_nan_samples_in_the_measurements(files, tmp_path):
    scenario, measurements, _ = files
    lines = measurements.read_text().splitlines()
    fields = lines[100].split(",")
    fields[1] = "nan"
    lines[100] = ",".join(fields)
    (tmp_path / "nan.csv").write_text("\n".join(lines) + "\n")
    _fails("estimate", "direct", str(scenario), str(tmp_path / "nan.csv"), match="nan.csv")


def test_window_shorter_than_the_reconstruction_needs(files, tmp_path):
    scenario, measurements, _ = files
    lines = measurements.read_text().splitlines()
    (tmp_path / "short.csv").write_text("\n".join(lines[:501]) + "\n")  # 0.5 s < twice the 0.4 s travel time
    _fails("estimate", "direct", str(scenario), str(tmp_path / "short.csv"), *CELLS, match="allowed at least")


def test_missing_record_file_and_ml_start(files):
    scenario, measurements, _ = files
    _fails("estimate", "swd", str(scenario), str(measurements), "missing.npz", match="missing.npz")
    _fails(
        "estimate",
        "swd",
        str(scenario),
        str(measurements),
        str(files[2]),
        "--vp-init-from",
        "ml",
        match="--vp-init-from ml and --ml-model MODEL go together",
    )


def test_a_file_that_is_no_swd_record_is_named(files, tmp_path):
    """A truncated .npz, a CSV, a single .npy array, a record missing an array: one line naming the file, no
    traceback, no allow_pickle advice."""
    scenario, measurements, record = files
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(record.read_bytes()[:20000])
    np.save(tmp_path / "one.npy", np.zeros(3))
    with np.load(record) as archive:
        arrays = {k: v for k, v in archive.items() if k != "dt"}
    np.savez(tmp_path / "no_dt.npz", **arrays)
    cases = (
        (truncated, "not a .npz archive, or a truncated one"),
        (measurements, "not a .npz archive"),
        (tmp_path / "one.npy", "a single array (.npy)"),
        (tmp_path / "no_dt.npz", "no array dt"),
    )
    for path, message in cases:
        result = drillcosim("estimate", "swd", str(scenario), str(measurements), str(path), *CELLS)
        assert result.returncode == 1 and result.stderr.count("\n") == 1, result.stderr
        assert f"{path}: not an SWD record" in result.stderr and message in result.stderr, result.stderr
        assert "pickle" not in result.stderr


def test_an_swd_record_with_dt_in_milliseconds_is_refused(files, tmp_path):
    scenario, measurements, record = files
    with np.load(record) as archive:
        arrays = dict(archive)
    arrays["dt"] = arrays["dt"] * 1e3
    np.savez(tmp_path / "ms.npz", **arrays)
    _fails(
        "estimate",
        "swd",
        str(scenario),
        str(measurements),
        str(tmp_path / "ms.npz"),
        match="ms.npz: dt: sample interval 1 s is implausible for the well",
    )


def test_geophones_need_the_rocks_velocities(tmp_path):
    data = small_data(duration=1.0, cells=50)
    data["rock"] = {"name": "my shale", "intrinsic_energy": 57e6, "vs": 1500.0}  # no catalogue rock: no vp
    scenario = write_scenario(tmp_path / "novp.toml", data)
    _fails(
        "simulate",
        str(scenario),
        "-o",
        str(tmp_path / "m.csv"),
        "--swd-out",
        str(tmp_path / "r.npz"),
        match="[rock] has no vp",
    )
