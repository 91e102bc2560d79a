"""What the hook-load drive must contain for the well's calibration to be well posed (``study calibration-drive``).

For each candidate drive (:data:`DRIVES`, all of peak amplitude :data:`AMPLITUDE` about the
paper's mean top force), one noise-free FMU run of the paper's well drilling sandstone for
``duration`` seconds gives the drive's spectrum (the DFT of the applied top force over the
record, mean removed) and the bit's smallest velocity (the lift-off margin). The calibration's
Fisher information for that spectrum, with the same sensors for every drive (white noise of
the Table 3 record's variances at ``snr``: the sensors do not change with the drive), is
:func:`estimators.calibration.fit.fisher_information` on the lines up to 20 Hz (the asymptotic,
Whittle, information of a record; exact at the harmonics of a periodic drive), on every line
the drive has power at (above :data:`ROUND_OFF` of its strongest: a sine's other lines hold
round-off). From it:

* the Cramer-Rao bound of each parameter (data alone, relative; inf where the data cannot fix
  it) and the condition number of the information in the log-parameters;
* with the calibrator's prior (each of L, E, rho, A, k, Mb to ``uncertainty``, 1 sigma), the
  posterior, and what it costs Algorithm 2: sqrt(s^T C s), s the sensitivity of Algorithm 2's
  eps to each parameter (relative, by finite differences of 1 % through the reconstruction and
  Algorithm 2 on the noise-free Table 3 record), C the posterior covariance.

Files: ``calibration_drives.csv`` and ``calibration_drives.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosim.io.output_dir import output_dir
from cosim.io.signals import TOP_AXIAL
from cosim.scenarios.loader import paper_case, paper_rocks
from cosim.studies.noisy_trials import clean_run, rock_scenario
from cosim.studies.paper_tables import write_table_csv
from cosim.studies.sizes import DRIVE_DURATION as DURATION
from cosim.studies.sizes import DRIVE_SNR as SNR
from estimators.calibration.admittance import admittance, parameter_names, well_parameters
from estimators.calibration.fit import cramer_rao_bound, fisher_information
from estimators.calibration.spectra import AdmittanceData

#: Peak amplitude of every drive about the mean top force, N (the calibration PRBS's).
AMPLITUDE = 2.5e3
#: The candidates: name -> [input] table without its mean (a step: the level changes once, 1 s in).
DRIVES = {
    "sine 1 Hz (Table 3's drive)": {"kind": "sine", "amplitude": AMPLITUDE, "frequency": 1.0},
    "step (a start-up transient)": {"kind": "steps", "times": [1.0], "offset": AMPLITUDE},
    "chirp 0.2 to 20 Hz": {"kind": "chirp", "amplitude": AMPLITUDE, "f0": 0.2, "f1": 20.0},
    "PRBS, 20 ms clock": {"kind": "prbs", "amplitude": AMPLITUDE, "clock": 0.02, "register": 9, "ramp": 0.01},
    "PRBS, 100 ms clock": {"kind": "prbs", "amplitude": AMPLITUDE, "clock": 0.1, "register": 7, "ramp": 0.05},
}
BAND = (0.05, 20.0)
UNCERTAINTY = 0.1 / math.sqrt(3.0)
FILES = ("calibration_drives.csv", "calibration_drives.md")
#: Lines below this fraction of the strongest line's power are round-off.
ROUND_OFF = 1e-10


@dataclass(frozen=True)
class DriveStudy:
    """One row per drive (figures as in the module docstring), the Markdown text, the files written."""

    rows: list[dict]
    text: str
    files: tuple[Path, ...]


def _input(name: str, mean: float, duration: float) -> dict:
    drive = dict(DRIVES[name])
    if drive["kind"] == "steps":
        return {"kind": "steps", "initial": mean, "times": drive["times"], "values": [mean + drive["offset"]]}
    if drive["kind"] == "chirp":
        drive["sweep_time"] = duration
    return {**drive, "mean": mean}


def sensitivities(step: float = 0.01) -> np.ndarray:
    """d log eps / d log p of Algorithm 2 for each calibration parameter (K: 0, Algorithm 2 does not use it), by
    forward differences of ``step`` on the noise-free Table 3 record of the paper's well in sandstone."""
    from estimators.calibration import calibrated_well
    from estimators.pipelines import estimate_direct
    from estimators.reconstruction import BitReconstructor

    base, rock = paper_case(), paper_rocks()["sandstone"]
    clean = clean_run(base, rock)

    def eps(well) -> float:
        bit = BitReconstructor(well).fit(clean.t[:2]).reconstruct(clean.t, clean.top_force, clean.top_velocity)
        return estimate_direct(well, bit).intrinsic_energy

    p = well_parameters(base.well, base.well.bit.cutting_coefficient(rock.intrinsic_energy))
    nominal = eps(base.well)
    out = np.zeros(p.size)
    for j in range(p.size - 1):
        moved = p.copy()
        moved[j] *= 1.0 + step
        out[j] = math.log(eps(calibrated_well(base.well, moved)) / nominal) / math.log(1.0 + step)
    return out


def drive_table(duration: float = DURATION, snr: float = SNR, uncertainty: float = UNCERTAINTY) -> list[dict]:
    """One row per drive of :data:`DRIVES` (module docstring)."""
    from cosim.run.simulation import simulate

    base = rock_scenario(paper_case(), paper_rocks()["sandstone"])
    mean = base.top_force_source().steady_level
    well = base.well
    p = well_parameters(well, well.bit.cutting_coefficient(base.intrinsic_energy))
    reference = simulate(base.with_overrides({"simulation.duration": duration}), progress=False).sampled
    force_noise, velocity_noise = (float(np.var(reference[name])) / snr for name in TOP_AXIAL)
    prior = np.array(
        [math.sqrt(1.5) * uncertainty, math.sqrt(1.5) * uncertainty, uncertainty] * len(well.sections)
        + [uncertainty, math.inf]
    )
    prior_information = np.diag([1.0 / x**2 if math.isfinite(x) else 0.0 for x in prior])
    s = sensitivities()
    names = parameter_names(len(well.sections))
    rows = []
    for name in DRIVES:
        run = simulate(
            base.with_overrides({"input": _input(name, mean, duration), "simulation.duration": duration}),
            progress=False,
        )
        force = run.sampled["top_force"] - np.mean(run.sampled["top_force"])
        n = force.size
        frequency = np.fft.rfftfreq(n, float(run.signals["t"][1] - run.signals["t"][0]))
        w = np.fft.rfft(force)
        band = (frequency >= BAND[0]) & (frequency <= BAND[1])
        keep = band & (np.abs(w) ** 2 > ROUND_OFF * np.max(np.abs(w[band]) ** 2))
        w = w[keep]
        data = AdmittanceData(
            frequency[keep],
            w,
            admittance(p, 2j * math.pi * frequency[keep]) * w,
            n * force_noise,
            n * velocity_noise,
            duration,
            1,
            0.0,
        )
        information = fisher_information(p, data)
        values = np.linalg.eigvalsh(information)
        posterior = np.linalg.inv(information + prior_information)
        row = {
            "drive": name,
            "bit_velocity_min_mm_s": 1e3 * float(np.min(run.signals["bit_velocity"])),
            "force_rms_kn": 1e-3 * float(np.std(force)),
            "condition": float(values[-1] / values[0]) if values[0] > 1e-12 * values[-1] else math.inf,
            "direct_intrinsic_energy_std_pct": 100.0 * math.sqrt(float(s @ posterior @ s)),
        }
        bound = cramer_rao_bound(information)
        for j, parameter in enumerate(names):
            row[f"{parameter}_crb_pct"] = 100.0 * bound[j]
            row[f"{parameter}_posterior_pct"] = 100.0 * math.sqrt(posterior[j, j])
        rows.append(row)
    return rows


def drive_text(rows: list[dict], duration: float, snr: float) -> str:
    names = [k[: -len("_crb_pct")] for k in rows[0] if k.endswith("_crb_pct")]
    head = ["drive", "min bit velocity mm/s", "force rms kN", "condition", *names, "Alg. 2 eps std from it"]
    lines = [
        f"Calibration's Cramer-Rao bounds (%, the data alone; posterior with a {100 * UNCERTAINTY:.1f} % prior "
        f"in brackets) for {duration:g} s records of the paper's well in sandstone, every drive of peak "
        f"{AMPLITUDE / 1e3:g} kN, the sensors of the Table 3 record at SNR {snr:g}:\n",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]

    def pct(value: float) -> str:
        return "inf" if not math.isfinite(value) else f"{value:.2g}"

    for r in rows:
        cells = [
            r["drive"],
            f"{r['bit_velocity_min_mm_s']:.2f}",
            f"{r['force_rms_kn']:.2f}",
            "inf" if not math.isfinite(r["condition"]) else f"{r['condition']:.1e}",
        ]
        cells += [f"{pct(r[f'{n}_crb_pct'])} ({pct(r[f'{n}_posterior_pct'])})" for n in names]
        cells.append(f"{r['direct_intrinsic_energy_std_pct']:.2g} %")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def run_calibration_drives(
    out_dir: str | Path, duration: float = DURATION, snr: float = SNR, overwrite: bool = False
) -> DriveStudy:
    """The table into ``out_dir`` (:data:`FILES`)."""
    if not duration >= 20.0:
        raise ValueError(f"duration = {duration!r} s: allowed >= 20 s (the step's response needs ~10 s)")
    if not snr > 0.0:
        raise ValueError(f"snr = {snr!r}: allowed > 0")
    out = output_dir(out_dir, FILES, overwrite)
    rows = drive_table(duration, snr)
    write_table_csv(out / FILES[0], rows)
    text = drive_text(rows, duration, snr)
    (out / FILES[1]).write_text(text)
    return DriveStudy(rows, text, tuple(out / name for name in FILES))
