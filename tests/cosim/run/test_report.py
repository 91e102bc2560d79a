"""What a run reports and writes: the terminal lines say when an estimate does not exist and why."""

from __future__ import annotations

import json

from cli_harness import in_process

from scenario_helpers import small_data, write_scenario


def test_a_run_shorter_than_the_tracker_window_says_so(tmp_path):
    estimators = {"streaming": {"kernel_cells": 100}, "tracker": {"window": 4.0}}
    scenario = write_scenario(tmp_path / "s.toml", small_data(duration=1.0, overrides={"estimators": estimators}))
    code, out, err = in_process("run", str(scenario), "-o", str(tmp_path / "run"))
    assert code == 0, err
    line = next(x for x in out.splitlines() if x.startswith("tracker eps"))
    assert "nan" not in line
    assert "never got half full" in line and "needs 2 s of its [estimators.tracker] window = 4 s" in line
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["intrinsic_energy_estimate"]["value"] is None


def test_results_csv_carries_the_informative_digits_and_reads_back(tmp_path):
    """Times as the decimals of t0 + n h, values to VALUE_DIGITS digits; reconstruct takes the file as it is."""
    import numpy as np
    import pyarrow.parquet as pq

    from cosim.io.measurements import read_measurements
    from cosim.io.tables import VALUE_DIGITS

    scenario = write_scenario(tmp_path / "s.toml", small_data(duration=1.0, cells=50))
    out = tmp_path / "run"
    assert in_process("run", str(scenario), "-o", str(out)).returncode == 0
    lines = (out / "results.csv").read_text().splitlines()
    assert [line.split(",", 1)[0] for line in lines[1:4]] == ["0", "0.001", "0.002"]
    assert all(
        len(field.lstrip("-").replace(".", "").split("e")[0].lstrip("0")) <= VALUE_DIGITS
        for field in lines[500].split(",")[1:]
    )
    exact = pq.read_table(out / "results.parquet").to_pydict()
    read = read_measurements(out / "results.csv")
    for name, values in read.items():
        np.testing.assert_allclose(values, exact[name], rtol=0.5 * 10.0 ** (1 - VALUE_DIGITS), atol=0.0, err_msg=name)
    code, printed, err = in_process(
        "reconstruct", str(scenario), str(out / "results.csv"), "-o", str(tmp_path / "bit.csv")
    )
    assert code == 0 and "bit_force: Q =" in printed, err


def test_a_run_too_long_for_the_memory_is_refused_before_it_starts(tmp_path):
    code, _, err = in_process("simulate", "default", "-o", str(tmp_path / "m.csv"), "--set", "simulation.duration=1e6")
    assert code == 1 and "simulation.duration = 1e+06 s at simulation.step = 0.001 s needs about" in err
    assert not (tmp_path / "m.csv").exists()


def test_max_memory_sets_the_limit(tmp_path):
    scenario = write_scenario(tmp_path / "s.toml", small_data(duration=0.5, cells=50))
    args = ("simulate", str(scenario), "-o", str(tmp_path / "m.csv"))
    code, _, err = in_process(*args, "--max-memory", "1e-4")
    assert code == 1 and "allowed 0.0001 GB (--max-memory GB" in err
    code, _, err = in_process(*args, "--max-memory", "1")
    assert code == 0, err


def test_the_bit_plot_says_what_it_shows(fmu_path):
    """No estimator in the run: the title promises none; with the streaming reconstruction it names it."""
    from cosim.run.report import bit_figure
    from cosim.run.simulation import simulate
    from cosim.scenarios.loader import parse_scenario

    plain = simulate(parse_scenario(small_data(duration=1.0, cells=50)), fmu_path)
    title = bit_figure(plain).axes[0].get_title()
    assert "estimat" not in title.replace("no estimator", "") and "true" in title
    streamed = simulate(
        parse_scenario(
            small_data(duration=1.0, cells=50, overrides={"estimators": {"streaming": {"kernel_cells": 50}}})
        ),
        fmu_path,
    )
    figure = bit_figure(streamed)
    assert "true against the streamed estimates" in figure.axes[0].get_title()
    labels = [line.get_label() for line in figure.axes[0].get_lines()]
    assert labels[0] == "true" and labels[1].startswith("streamed")


def test_a_run_shorter_than_the_streaming_warm_up_is_refused(tmp_path):
    estimators = {"streaming": {"kernel_cells": 50}}
    scenario = write_scenario(
        tmp_path / "s.toml", small_data(duration=0.5, cells=50, overrides={"estimators": estimators})
    )
    code, _, err = in_process("run", str(scenario), "-o", str(tmp_path / "run"))
    assert code == 1 and "simulation.duration = 0.5 s is out of range with [estimators.streaming]" in err
    assert "warm-up before its first estimate" in err


def test_times_at_any_uniform_rate_read_back_uniform(tmp_path):
    """A rate whose interval has no short decimal (3 kHz, 1024 Hz) still reads back as uniformly sampled."""
    import numpy as np

    from cosim.io.measurements import read_measurements
    from cosim.io.tables import write_csv
    from estimators.checks import UNIFORM_TOLERANCE

    for rate in (3000.0, 1024.0, 976.5625):
        t = 7.0 + np.arange(180_001) / rate
        write_csv(tmp_path / "m.csv", {"t": t, "top_force": np.zeros_like(t), "top_velocity": np.zeros_like(t)})
        steps = np.diff(read_measurements(tmp_path / "m.csv")["t"])
        assert np.max(np.abs(steps * rate - 1.0)) < 1e-2 * UNIFORM_TOLERANCE, rate
