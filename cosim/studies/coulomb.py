"""Figures 13-14 of the paper (section 7.1): the bit force and bit velocity, true against reconstructed, with
the wall's Coulomb friction, noise-free; and the bit torque and angular velocity beside them (7.2).

The run: the stick-slip scenario's well (the paper's, with the paper's friction mu_s 0.45, mu_k 0.28,
v_c 0.25 m/s, in granite), the paper's top force (mean -855 kN and a 4 kN sinusoid at 1 Hz), the top drive's
setpoint at 10 rad/s; every point of the string slides
(the drill pipe's rim at about 0.6 m/s). The reconstruction: the characteristics with the kinetic friction
(:class:`estimators.reconstruction.BitReconstructor`), the valid mask, no smoother (noise-free).

The truth. The FMU's outputs with the wall's friction converge at second order in the cells (docs/model.md,
section 7; within 1e-4 of their std at 500 cells where every point slides); Q and Q_ac are given twice: the
reconstruction of the FMU's record at ``cells`` against its bit outputs, and the reconstruction of the
Richardson record (4 y(2 cells) - y(cells)) / 3 (every signal, top and bit, of a second run at twice the cells
extrapolated with the first) against its bit signals: the grid-converged comparison, which the figures show.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosim.io.output_dir import output_dir
from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_AXIAL, TOP_TORSION, plot_unit
from cosim.scenarios.loader import Scenario, load_scenario
from cosim.studies.sizes import COULOMB_CELLS as CELLS
from cosim.studies.sizes import COULOMB_DURATION as DURATION
from estimators.reconstruction import BitEstimate, BitReconstructor
from estimators.reconstruction.quality import reconstruction_quality

#: The bit signals the study reconstructs, in the order of the quality figures.
RECONSTRUCTED = (*BIT_AXIAL, *BIT_TORSION)
#: The top signals the reconstruction takes, in the order of
#: :meth:`estimators.reconstruction.BitReconstructor.reconstruct`.
MEASURED = (*TOP_AXIAL, *TOP_TORSION)
FILES = (
    "coulomb.csv",
    "coulomb.txt",
    "coulomb_bit_force.png",
    "coulomb_bit_velocity.png",
    "coulomb_bit_torque.png",
    "coulomb_bit_angular_velocity.png",
)


def richardson_record(
    coarse: dict[str, np.ndarray], fine: dict[str, np.ndarray], names: tuple[str, ...]
) -> dict[str, np.ndarray]:
    """The second-order Richardson extrapolation (4 y(2n) - y(n)) / 3 of the signals ``names`` of two FMU
    records on the same times, at n cells (``coarse``) and 2n (``fine``): the grid-converged record to
    O(dx^3) of an FMU whose outputs converge at second order."""
    return {name: (4.0 * fine[name] - coarse[name]) / 3.0 for name in names}


def coulomb_scenario(duration: float = DURATION, cells: int = CELLS) -> Scenario:
    """The study's run (module docstring), at 1 ms."""
    return load_scenario("stick_slip").with_overrides(
        {
            "top_drive.speed": 10.0,
            "input": {"kind": "sine", "mean": -855e3, "amplitude": 4e3, "frequency": 1.0},
            "simulation.duration": duration,
            "simulation.cells": cells,
            "simulation.step": 1e-3,
        }
    )


@dataclass(frozen=True)
class CoulombResult:
    """``estimate`` (the reconstruction of the Richardson record, the figures'), ``truth`` and ``reference`` (the
    FMU's bit signals at ``cells`` and the Richardson record's, on the record's t), ``quality`` (Q, Q_ac in dB
    on the valid samples, of the reconstruction of the FMU's record at ``cells`` against it) and
    ``reference_quality`` (of ``estimate`` against ``reference``), ``text`` (the summary), ``files`` written."""

    estimate: BitEstimate
    t: np.ndarray
    truth: dict[str, np.ndarray]
    reference: dict[str, np.ndarray]
    quality: dict[str, float]
    reference_quality: dict[str, float]
    text: str
    files: list[Path]


def run_coulomb(
    output: str | Path, duration: float = DURATION, cells: int = CELLS, overwrite: bool = False
) -> CoulombResult:
    """Run the study (module docstring) into the directory ``output``: coulomb.csv (t, the four bit signals
    true, Richardson reference and reconstructed, valid), coulomb.txt and a figure per signal."""
    from cosim.run.simulation import simulate

    out = output_dir(output, FILES, overwrite)
    coarse, fine = (simulate(coulomb_scenario(duration, c)).signals for c in (cells, 2 * cells))
    well = coulomb_scenario(duration, cells).well
    t = coarse["t"]
    reconstructor = BitReconstructor(well, method="characteristics", smoother=None, torsion=True).fit(t)
    richardson = richardson_record(coarse, fine, (*MEASURED, *RECONSTRUCTED))

    def reconstruct(record: dict[str, np.ndarray]) -> BitEstimate:
        return reconstructor.reconstruct(t, *(record[name] for name in MEASURED))

    truth = {name: coarse[name] for name in RECONSTRUCTED}
    reference = {name: richardson[name] for name in RECONSTRUCTED}
    quality = reconstruction_quality(reconstruct(coarse), t, *truth.values())
    estimate = reconstruct(richardson)
    reference_quality = reconstruction_quality(estimate, t, *reference.values())
    text = _summary(duration, cells, estimate, quality, reference_quality)
    files = [out / name for name in FILES]
    _write_csv(files[0], t, estimate, truth, reference)
    files[1].write_text(text)
    for name, path in zip(RECONSTRUCTED, files[2:], strict=True):
        _plot(t, reference[name], estimate, name, path)
    return CoulombResult(estimate, t, truth, reference, quality, reference_quality, text, files)


def _summary(duration: float, cells: int, estimate: BitEstimate, quality: dict, reference: dict) -> str:
    lines = [
        f"Coulomb friction, noise-free, {duration:g} s at 1 ms, FMU at {cells} and {2 * cells} cells; "
        f"valid {estimate.valid_fraction:.1%} of the {estimate.t.size} reconstructed samples",
        f"{'signal':<22}{'Q / Q_ac, FMU record':>22}{'Q / Q_ac, Richardson record':>30}",
    ]
    for name in RECONSTRUCTED:
        key = name.removeprefix("bit_")
        lines.append(
            f"{name:<22}{quality[f'q_{key}']:>11.1f} / {quality[f'q_ac_{key}']:<8.1f}"
            f"{reference[f'q_{key}']:>19.1f} / {reference[f'q_ac_{key}']:<8.1f}"
        )
    return "\n".join(lines) + "\n"


def _write_csv(path: Path, t: np.ndarray, estimate: BitEstimate, truth: dict, reference: dict) -> None:
    from cosim.io.tables import write_csv

    window = np.isin(t, estimate.t)
    columns = {"t": estimate.t}
    for name in RECONSTRUCTED:
        columns |= {
            f"{name}_true": truth[name][window],
            f"{name}_reference": reference[name][window],
            f"{name}_estimate": getattr(estimate, name),
        }
    write_csv(path, columns | {"valid": estimate.valid_mask.astype(float)})


def _plot(t: np.ndarray, truth: np.ndarray, estimate: BitEstimate, name: str, path: Path) -> None:
    """Figure 13 (force) or 14 (velocity), and their torsional pair: true and reconstructed against time,
    invalid samples greyed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scale, unit = plot_unit(name)
    fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
    ax.plot(t, scale * truth, label="true (FMU, Richardson of two grids)", lw=1.0)
    ax.plot(estimate.t, scale * getattr(estimate, name), label="reconstructed, kinetic friction", lw=1.0, alpha=0.8)
    invalid = ~estimate.valid_mask
    if invalid.any():
        ax.fill_between(
            estimate.t,
            0,
            1,
            where=invalid,
            transform=ax.get_xaxis_transform(),
            color="grey",
            alpha=0.2,
            label="not valid (some point at or below v_c)",
        )
    ax.set(
        xlabel="t (s)",
        ylabel=f"{name.replace('_', ' ')} ({unit})",
        title=f"{name.replace('_', ' ')} with Coulomb side friction, noise-free",
    )
    ax.legend(loc="best")
    fig.savefig(path, dpi=120)
    plt.close(fig)
