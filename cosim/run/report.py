"""Files of one run: results (Parquet, CSV), the scenario as run, a summary, plots, the geophones' SWD record.

``results.csv`` is a measurement file (``t,top_force,top_velocity`` as measured, ``bit_force,
bit_velocity`` true, SI) with more columns after them (the other true signals, ``*_true`` top
signals, the streamed estimates), so ``drillcosim reconstruct`` and ``estimate`` take it as
they take field data. Plots are drawn for a drilling engineer: forces in kN, the hook load as
a tension, velocities in mm/s, eps in MPa, time in s. They are drawn on matplotlib ``Figure``
objects (Agg canvas), without pyplot: no display, no global figure state.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from cosim.io.output_dir import output_dir
from cosim.io.tables import VALUE_DIGITS, write_csv, write_parquet
from cosim.run.geophones import SWD_SEED_STREAM, GeophoneArray, scenario_record
from cosim.run.simulation import SimulationResult
from cosim.run.summary import ONLINE_EPS, SETTLED
from cosim.scenarios.loader import scenario_toml

#: Files written by :func:`write_run` for every run; ``rock.png`` too when an online eps estimator ran,
#: ``rotation.png`` with torsion.
RUN_FILES = ("results.parquet", "results.csv", "scenario.toml", "summary.json", "top.png", "bit.png")
TRACKER_FILES = ("rock.png",)
ROTATION_FILES = ("rotation.png",)
#: Display scales: SI value x factor = the plotted value in the label's unit.
KN, MM_S, MPA = 1e-3, 1e3, 1e-6


def check_run_directory(out_dir: str | Path, overwrite: bool = False) -> Path:
    """The run's output directory, created and checked writable before the run; refused if it holds an
    earlier run's files unless ``overwrite`` (:func:`cosim.io.output_dir.output_dir`)."""
    return output_dir(out_dir, (*RUN_FILES, *TRACKER_FILES, *ROTATION_FILES), overwrite)


def describe_run(result: SimulationResult) -> list[str]:
    """A few lines for the terminal: the drilling, and each estimate against the truth."""
    f = {name: value for name, (value, _) in result.summary().items()}
    lines = [
        f"{result.scenario.source}: {f['duration']:g} s simulated in {result.wall_time:.2f} s; rate of "
        f"penetration {3600.0 * f['rate_of_penetration']:.1f} m/h, bit velocity {1e3 * f['bit_velocity_min']:.2f} "
        f"to {1e3 * f['bit_velocity_max']:.2f} mm/s"
    ]
    if "bit_force_q_ac" in f:
        by = ", the observer FMU" if result.scenario.estimators.streaming.component == "fmu" else ""
        lines.append(
            f"streamed bit force Q_ac {f['bit_force_q_ac']:.1f} dB, bit velocity Q_ac "
            f"{f['bit_velocity_q_ac']:.1f} dB (latency {f['reconstruction_latency']:.3f} s{by})"
        )
    if "record_bit_force_q_ac" in f:
        lines.append(
            f"record bit force Q_ac {f['record_bit_force_q_ac']:.1f} dB, bit velocity Q_ac "
            f"{f['record_bit_velocity_q_ac']:.1f} dB"
        )
    if "intrinsic_energy_estimate" in f:
        before = ", ".join(
            f"{_mpa(e)} (true {MPA * tr:.0f})"
            for e, tr in zip(
                f["intrinsic_energy_estimate_before_changes"], f["intrinsic_energy_true_before_changes"], strict=True
            )
        )
        at_end = (
            f"tracker eps {MPA * f['intrinsic_energy_estimate']:.1f} MPa at the end (true "
            f"{MPA * f['intrinsic_energy_true']:.0f}, {f['intrinsic_energy_estimate_error']:+.1f} %)"
            if np.isfinite(f["intrinsic_energy_estimate"])
            else _no_tracker_estimate(result)
        )
        lines.append(at_end + (f"; before the changes {before} MPa" if before else ""))
    calibration = result.record.get("calibration")
    if calibration is not None:
        from estimators.calibration.report import report_lines

        lines += report_lines(calibration, result.scenario.well)
    if "network_intrinsic_energy_estimate" in f:
        latency = f["network_intrinsic_energy_estimate_latency_after_changes"]
        at_end = (
            f"network eps {MPA * f['network_intrinsic_energy_estimate']:.1f} MPa at the end (true "
            f"{MPA * f['intrinsic_energy_true']:.0f}, {f['network_intrinsic_energy_estimate_error']:+.1f} %)"
            if np.isfinite(f["network_intrinsic_energy_estimate"])
            else "network eps: no estimate at the end of the run (its window was not full yet, or the network "
            "refused the last window as unlike its training records)"
        )
        lines.append(
            at_end
            + (
                f"; within {100 * SETTLED:g} % of the new rock {', '.join(f'{v:.1f}' for v in latency)} "
                "s after the changes"
                if latency
                else ""
            )
        )
    if "swd_intrinsic_energy" in f:
        lines.append(f"SWD eps {MPA * f['swd_intrinsic_energy']:.1f} MPa")
    return lines


def _mpa(value: float) -> str:
    """An eps (Pa) in MPa, or "none" where the estimate does not exist (NaN)."""
    return f"{MPA * value:.1f}" if np.isfinite(value) else "none"


def _no_tracker_estimate(result: SimulationResult) -> str:
    """Why the tracker (Algorithm 2 online) has no eps at the end of the run: it gives one once its window is half
    full of streamed bit estimates (:class:`estimators.direct.OnlineDirectEstimator`) and while the noise in its
    regressor stays below half the regressor's power."""
    estimated, valid = result.streamed_window()
    streamed = float(result.signals["t"][-1] - estimated[valid][0]) if valid.any() else 0.0
    window = result.scenario.estimators.tracker.window
    if streamed < 0.5 * window:
        return (
            f"tracker eps: no estimate, its window never got half full (the run gave {streamed:.2f} s of streamed "
            f"bit estimates, Algorithm 2 needs {0.5 * window:g} s of its [estimators.tracker] window = {window:g} "
            "s): run longer or shorten the window"
        )
    return (
        "tracker eps: no estimate at the end, the sensors' noise is over half the power of the bit balance's "
        "regressor in the window (too little excitation of the bit for Algorithm 2)"
    )


def write_run(result: SimulationResult, out_dir: str | Path) -> list[Path]:
    """Write the run's files into ``out_dir`` (created if needed), replacing an earlier run's there (the run
    files this run does not write are removed); returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    columns, units = result.columns(), result.column_units()
    write_parquet(out / "results.parquet", columns, units)
    write_csv(out / "results.csv", columns, VALUE_DIGITS)  # Parquet keeps every digit
    (out / "scenario.toml").write_text(scenario_toml(result.scenario))
    summary = {k: {"value": _json_value(v), "unit": u} for k, (v, u) in result.summary().items()}
    (out / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n")
    _plot_top(result, out / "top.png")
    _save(bit_figure(result), out / "bit.png")
    names = list(RUN_FILES)
    if any(name in result.streamed for name in ONLINE_EPS):
        _plot_rock(result, out / "rock.png")
        names += TRACKER_FILES
    if result.scenario.torsion:
        _plot_rotation(result, out / "rotation.png")
        names += ROTATION_FILES
    _remove_earlier(out, names)
    return [out / f for f in names]


def _remove_earlier(out: Path, written: list[str]) -> None:
    """Remove the run files (:data:`RUN_FILES`, :data:`TRACKER_FILES`, :data:`ROTATION_FILES`) this run did not
    write, which an earlier run left in ``out``: the directory then holds only this run's results (files of
    other names are left alone)."""
    for name in (*RUN_FILES, *TRACKER_FILES, *ROTATION_FILES):
        if name not in written:
            (out / name).unlink(missing_ok=True)


def _json_value(value: object) -> object:
    """JSON has no NaN: a figure that does not exist (an estimator still in its warm-up) is null."""
    if isinstance(value, list):
        return [_json_value(v) for v in value]
    return None if isinstance(value, float) and not np.isfinite(value) else value


def _figure(rows: int) -> tuple[Figure, np.ndarray]:
    fig = Figure(figsize=(10, 2.7 * rows))
    return fig, fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]


def _finish(fig: Figure, axes: np.ndarray, title: str, path: Path) -> None:
    _label(fig, axes, title)
    _save(fig, path)


def _label(fig: Figure, axes: np.ndarray, title: str) -> None:
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize="small")
    axes[0].set_title(title)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()


def _save(fig: Figure, path: Path) -> None:
    fig.savefig(path, dpi=110)


def _plot_top(result: SimulationResult, path: Path) -> None:
    """Hook load (tension, kN) and hook speed (mm/s), as measured and true."""
    t, s, measured = result.signals["t"], result.signals, result.measured
    fig, (load, speed) = _figure(2)
    noisy = bool(result.scenario.sensors)
    if noisy:
        load.plot(t, -KN * measured["top_force"], lw=0.3, color="0.65", label="measured")
        speed.plot(t, MM_S * measured["top_velocity"], lw=0.3, color="0.65", label="measured")
    load.plot(t, -KN * s["top_force"], lw=0.9, label="true")
    speed.plot(t, MM_S * s["top_velocity"], lw=0.9, label="true")
    load.set_ylabel("hook load (kN, tension)")
    speed.set_ylabel("hook speed (mm/s, down)")
    _finish(fig, np.array([load, speed]), "Top drive: hook load and hook speed", path)


def bit_figure(result: SimulationResult) -> Figure:
    """``bit.png``: force at the bit end of the string (kN) and bit velocity (mm/s), true, and the streamed and
    record estimates where the run has them (the streamed estimate at the time it is of, outside their windows
    shaded); then the weight on bit. The title names what is plotted."""
    t, s = result.signals["t"], result.signals
    fig, axes = _figure(3)
    estimates = [
        kind
        for kind, present in (
            ("streamed", "bit_force_estimate" in result.streamed),
            ("record", result.record.get("record") is not None),
        )
        if present
    ]
    for ax, name, scale, label in (
        (axes[0], "bit_force", KN, "force at the bit w(t, L) (kN, compression)"),
        (axes[1], "bit_velocity", MM_S, "bit velocity (mm/s, down)"),
    ):
        ax.plot(t, scale * s[name], lw=1.2, color="k", label="true")
        if f"{name}_estimate" in result.streamed:
            estimated, valid = result.streamed_window()
            ax.plot(
                estimated[valid],
                scale * result.streamed[f"{name}_estimate"][valid],
                lw=0.6,
                color="C0",
                label=f"streamed (shown {result.latency:.3f} s earlier than computed)",
            )
            ax.axvspan(
                float(t[0]), float(estimated[valid][0]), color="C0", alpha=0.08, label="no streamed estimate (warm-up)"
            )
        bit = result.record.get("record")
        if bit is not None:
            ax.plot(bit.t, scale * getattr(bit, name), lw=0.8, color="C1", label="record (after the run)")
            for edge in ((float(t[0]), float(bit.t[0])), (float(bit.t[-1]), float(t[-1]))):
                ax.axvspan(*edge, color="C1", alpha=0.08)
        ax.set_ylabel(label)
    axes[2].plot(t, KN * s["weight_on_bit"], lw=0.9, label="true")
    axes[2].set_ylabel("weight on bit (kN)")
    _label(
        fig,
        axes,
        f"Bit: true against the {' and '.join(estimates)} estimates from the top signals (shaded: "
        "outside an estimate's window)"
        if estimates
        else "Bit: the true force, velocity and weight on bit (no estimator in the run)",
    )
    return fig


#: Online eps estimates: streamed name -> (colour, label).
_ONLINE_EPS_LINES = {
    "intrinsic_energy_estimate": ("C3", "Algorithm 2 (tracker)"),
    "network_intrinsic_energy_estimate": ("C2", "Algorithm 3 (network, sliding window)"),
}


def _plot_rock(result: SimulationResult, path: Path) -> None:
    """The online eps estimates (MPa) against the true eps, formation changes marked; the rate of penetration
    (m/h)."""
    t, s = result.signals["t"], result.signals
    fig, (rock, rop) = _figure(2)
    rock.plot(t, MPA * s["intrinsic_energy"], lw=1.5, color="k", label="true")
    for name, (color, label) in _ONLINE_EPS_LINES.items():
        if name in result.streamed:
            rock.plot(t, MPA * result.streamed[name], lw=0.9, color=color, label=f"{label}, online")
    rock.set_ylim(0.0, 1.6 * MPA * float(np.max(s["intrinsic_energy"])))  # the tracker's start can swing far
    for change in result.scenario.rock_changes:
        for ax in (rock, rop):
            ax.axvline(change.time, color="0.5", ls="--", lw=0.8)
        rock.annotate(change.name or "change", (change.time, rock.get_ylim()[1]), fontsize="small", ha="left", va="top")
    rock.set_ylabel("intrinsic specific energy (MPa)")
    rop.plot(t, 3600.0 * s["bit_velocity"], lw=0.6, label="bit velocity (true)")
    rop.set_ylabel("rate of penetration (m/h)")
    _finish(fig, np.array([rock, rop]), "Rock at the bit: the online estimates against the truth", path)


def _plot_rotation(result: SimulationResult, path: Path) -> None:
    """With torsion: the top drive's setpoint and the top's and the bit's angular velocity (rad/s), the top
    torque and the torque on bit (kN m), the bit velocity (mm/s): stick-slip at a glance."""
    t, s = result.signals["t"], result.signals
    fig, (speed, torque, bit) = _figure(3)
    speed.plot(t, result.scenario.top_drive_speed_source().values(t), lw=1.0, color="0.5", ls="--", label="setpoint")
    speed.plot(t, s["top_angular_velocity"], lw=0.9, label="top drive")
    speed.plot(t, s["bit_angular_velocity"], lw=0.9, label="bit")
    speed.set_ylabel("angular velocity (rad/s)")
    torque.plot(t, KN * s["top_torque"], lw=0.9, label="top torque")
    torque.plot(t, KN * s["torque_on_bit"], lw=0.9, label="torque on bit")
    torque.set_ylabel("torque (kN m)")
    bit.plot(t, MM_S * s["bit_velocity"], lw=0.9, label="bit velocity")
    bit.set_ylabel("bit velocity (mm/s, down)")
    _finish(fig, np.array([speed, torque, bit]), "Rotation: the top drive against the bit", path)


def write_scenario_record(result: SimulationResult, path: str | Path, snr: float | None) -> Path:
    """Write the SWD record of a run (:func:`cosim.run.geophones.scenario_record`) to ``path`` (.npz, see that
    module), noise seeded by the scenario's ``[sensors] seed`` (0 without sensors); returns the path."""
    scenario = result.scenario
    seed = scenario.data.get("sensors", {}).get("seed", 0)
    record = scenario_record(
        scenario,
        result.signals["t"],
        result.signals["bit_force"],
        GeophoneArray(snr=snr, seed=np.random.default_rng((seed, SWD_SEED_STREAM))),
    )
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as f:  # a file object, so numpy does not append .npz to another suffix
        record.save(f)
    return path
