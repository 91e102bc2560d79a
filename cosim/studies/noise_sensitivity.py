"""Figures 7-10 of the paper (section 6.1): :func:`run_noise_sensitivity` (``drillcosim study noise-sensitivity``).

Case: the paper's (the embedded default scenario) drilling unconsolidated sand
(eps = 11 MPa, :func:`cosim.scenarios.loader.paper_rocks`), as the paper's figures do; or
any scenario file (its rock as given). With the default input (-855 kN + 4 kN at
1 Hz) the bit keeps drilling in sand: bit velocity 0.0656 m/s at least, 0.0830 m/s
on average (60 s, 500 cells); the study prints the minimum of every run it makes.

The noise-free simulation runs once (the scenario's sensors are dropped). Each
realization then measures the two top signals with the scenario's sensor model,
:class:`cosim.engine.sensor.Sensor`: white Gaussian noise at SNR = var(noise-free)/sigma^2
(42), seeds (``seed``, grid row, grid column, run, signal), so every cell and run
is reproducible and independent. The reconstruction (``options``: keywords of
:class:`estimators.reconstruction.BitReconstructor`) is fitted once per worker process
(:mod:`cosim.batch.worker_caches`); a grid cell is one task of the executor. Per grid
cell (top-force SNR x top-velocity SNR) the mean and standard deviation over the runs
of Q and Q_ac (43), dB, of the bit force and bit velocity on the valid window.

The pair of signals (:data:`PAIRS`): ``axial`` (the paper's: top force and velocity, bit
force and velocity) or ``torsion`` (section 7.2: top torque and angular velocity, bit
torque and angular velocity; the same grid, the analogue of Figures 9-10). The torsional
case is the paper's well with the torsion on and the top drive at 10 rad/s
(:data:`TORSION_SPEED`), without side friction (the default scenario has none); its
axial top signals enter the reconstruction noise-free: without friction the axial and
torsional reconstructions are independent (their noise cannot reach the other pair's
estimates), with friction the marching couples them through the sliding direction and
clean axial signals keep the grid a study of the torsional pair alone. A scenario file
with friction needs ``method="characteristics"`` (the marching, slower), else the
reconstruction refuses it before the simulation.

Files written to the output directory (:func:`files`; earlier ones are replaced only
with ``overwrite``), ``<pair>`` the pair's names:

* the pair's CSV (``noise_sensitivity.csv``, ``noise_sensitivity_torsion.csv``):
  ``snr_<top signal>`` for the two top signals, ``runs`` and
  ``<figure>_mean, <figure>_std`` for each of the pair's figures
  (:data:`estimators.reconstruction.quality.QUALITY_FIGURES` or ``TORSION_QUALITY_FIGURES``, dB);
* ``<bit signal>_quality.png`` (Figures 9-10 and their torsional analogues):
  heat maps of the mean Q and Q_ac with the Q = 10 dB contour (dashed);
* ``<bit signal>_time.png`` (Figures 7-8 and analogues): the true and the estimated bit
  state for one realization at SNR 10 on both top signals of the pair (seeds (``seed``, signal)).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosim.batch.executor import Executor
from cosim.batch.worker_caches import fitted_reconstructor, frozen_options
from cosim.engine.sensor import Sensor
from cosim.io.output_dir import output_dir
from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_AXIAL, TOP_TORSION, plot_unit
from cosim.io.tables import write_csv
from cosim.scenarios.loader import Scenario, apply_overrides, load_scenario, paper_case, paper_rocks, parse_scenario
from cosim.studies.sizes import NOISE_RUNS as RUNS
from cosim.studies.sizes import NOISE_SNR_VALUES as SNR_VALUES
from cosim.studies.sizes import NOISE_TORSION_SPEED as TORSION_SPEED
from estimators.reconstruction import BitEstimate
from estimators.reconstruction.quality import QUALITY_FIGURES, TORSION_QUALITY_FIGURES, reconstruction_quality
from estimators.well import Well

#: SNR of both top signals in the time plots (Figures 7-8).
TIME_PLOT_SNR = 10.0
#: The paper's success line (dB).
SUCCESS = 10.0


@dataclass(frozen=True)
class SignalPair:
    """The two top signals a grid puts noise on (grid rows, columns), the two bit signals it scores, their
    figures (dB, in :func:`~estimators.reconstruction.quality.reconstruction_quality`'s order), the CSV's
    name and whether the reconstruction needs the torsion."""

    name: str
    top: tuple[str, str]
    bit: tuple[str, str]
    figures: tuple[str, ...]
    csv: str
    torsion: bool

    @property
    def reconstruction_top(self) -> tuple[str, ...]:
        """The top signals the reconstruction takes, in its order (the axial ones first)."""
        return TOP_AXIAL + (self.top if self.torsion else ())

    @property
    def reconstruction_bit(self) -> tuple[str, ...]:
        """The true bit signals its quality takes, in its order."""
        return BIT_AXIAL + (self.bit if self.torsion else ())


def label(signal: str) -> str:
    """A signal's name in axes and headers: ``top_angular_velocity`` -> ``top-angular-velocity``."""
    return signal.replace("_", "-")


#: The study's pairs of signals, by name (``--pair``).
PAIRS = {
    "axial": SignalPair("axial", TOP_AXIAL, BIT_AXIAL, QUALITY_FIGURES, "noise_sensitivity.csv", torsion=False),
    "torsion": SignalPair(
        "torsion", TOP_TORSION, BIT_TORSION, TORSION_QUALITY_FIGURES, "noise_sensitivity_torsion.csv", torsion=True
    ),
}
AXIAL = PAIRS["axial"]


def files(pair: SignalPair = AXIAL) -> tuple[str, ...]:
    """The files the study of ``pair`` writes: its CSV, then per bit signal its quality and time figures."""
    return (pair.csv, *(f"{s}_{kind}.png" for s in pair.bit for kind in ("quality", "time")))


#: The files the (axial) study writes.
FILES = files()


@dataclass(frozen=True)
class NoiseFreeRecord:
    """One noise-free run: the well, t (s), the pair of signals studied and ``signals``: the top signals the
    reconstruction takes (as sampled at the communication step) and the true bit signals, N, m/s, N m, rad/s."""

    well: Well
    t: np.ndarray
    signals: dict[str, np.ndarray]
    pair: SignalPair = AXIAL

    def measured(self, snr_first: float, snr_second: float, seed: Sequence[int]) -> dict[str, np.ndarray]:
        """The reconstruction's top signals: the pair's two through sensors at the given SNRs, seeds (*seed, 0)
        and (*seed, 1); the others (the axial ones of the torsion pair) noise-free."""
        rate = 1.0 / self.step
        top = {name: self.signals[name] for name in self.pair.reconstruction_top}
        for k, (snr, name) in enumerate(zip((snr_first, snr_second), self.pair.top, strict=True)):
            top[name] = Sensor(snr=snr, rate=rate, seed=(*seed, k)).measure(self.t, self.signals[name])[1]
        return top

    @property
    def step(self) -> float:
        """Sample step, s."""
        return float(self.t[1] - self.t[0])

    def quality(self, estimate: BitEstimate) -> dict[str, float]:
        """The pair's figures (dB) of ``estimate``."""
        figures = reconstruction_quality(estimate, self.t, *(self.signals[b] for b in self.pair.reconstruction_bit))
        return {name: figures[name] for name in self.pair.figures}

    def reconstruct(self, options: tuple[tuple[str, object], ...], top: Mapping[str, np.ndarray]) -> BitEstimate:
        """The bit estimate from the top signals ``top`` (:meth:`measured`), by the reconstruction ``options``
        (with the torsion for the torsion pair) fitted to this well."""
        return fitted_reconstructor(self.well, self.step, reconstruction_options(options, self.pair)).reconstruct(
            self.t, *(top[name] for name in self.pair.reconstruction_top)
        )


def reconstruction_options(
    options: Mapping[str, object] | tuple[tuple[str, object], ...] | None, pair: SignalPair
) -> tuple[tuple[str, object], ...]:
    """``options`` frozen (:func:`frozen_options`), with ``torsion=True`` for a torsional pair."""
    options = dict(options or {})
    return frozen_options(options | {"torsion": True} if pair.torsion else options)


def study_scenario(path: str | Path | None = None, pair: SignalPair = AXIAL) -> Scenario:
    """The scenario file at ``path`` or, by default, the paper's case in sand (for a torsional ``pair`` with the
    torsion on and the top drive at :data:`TORSION_SPEED`); without sensors."""
    if path is None:
        sand = paper_rocks()["sand"]
        overrides = {
            "rock.name": sand.name,
            "rock.intrinsic_energy": sand.intrinsic_energy,
            "rock.vp": sand.vp,
            "rock.vs": sand.vs,
            "rock.density": sand.density,
        }
        if pair.torsion:
            overrides |= {"torsion.enabled": True, "top_drive.speed": TORSION_SPEED}
        data = apply_overrides(paper_case().data, overrides)
        source = "default scenario in sand" + (f", torsion at {TORSION_SPEED:g} rad/s" if pair.torsion else "")
    else:
        scenario = load_scenario(path)
        data, source = dict(scenario.data), scenario.source
    data.pop("sensors", None)
    return parse_scenario(data, source)


def check_torsion(scenario: Scenario, pair: SignalPair) -> None:
    """ValueError if ``pair`` is torsional and ``scenario``'s torsion is off."""
    if pair.torsion and not scenario.torsion:
        raise ValueError(
            f"{scenario.source}: torsion = off ([torsion] enabled = false) is out of range for the "
            f"{pair.name} pair: allowed a scenario with [torsion] enabled = true"
        )


def check_case(scenario: Scenario, pair: SignalPair, options: Mapping[str, object] | None) -> None:
    """ValueError if ``scenario`` cannot give ``pair``'s record (the torsion off for a torsional pair) or the
    reconstruction ``options`` refuse its well (side friction without the characteristics): before the run."""
    check_torsion(scenario, pair)
    fitted_reconstructor(scenario.well, scenario.step, reconstruction_options(options, pair))


def noise_free_record(scenario: Scenario, pair: SignalPair = AXIAL) -> NoiseFreeRecord:
    """Simulate ``scenario`` once (its sensors, if any, ignored)."""
    from cosim.run.simulation import simulate

    check_torsion(scenario, pair)
    result = simulate(scenario)
    recorded = result.signals | result.sampled  # the axial top signals as a sensor samples them
    signals = {name: recorded[name] for name in (*pair.reconstruction_top, *pair.reconstruction_bit)}
    return NoiseFreeRecord(scenario.well, result.signals["t"], signals, pair)


@dataclass(frozen=True)
class Cell:
    """One grid cell, a task: indices (row = the pair's first top signal's SNR, column = the second's), SNRs,
    runs, base seed, the noise-free record and the reconstruction options (sorted keywords)."""

    row: int
    column: int
    snr_first: float
    snr_second: float
    runs: int
    seed: int
    record: NoiseFreeRecord
    options: tuple[tuple[str, object], ...]


def cell_quality(cell: Cell) -> tuple[int, int, np.ndarray]:
    """The cell's row and column and the (runs, figures of the pair) figures of its noise realizations, dB."""
    rows = []
    for run in range(cell.runs):
        noisy = cell.record.measured(cell.snr_first, cell.snr_second, (cell.seed, cell.row, cell.column, run))
        rows.append(list(cell.record.quality(cell.record.reconstruct(cell.options, noisy)).values()))
    return cell.row, cell.column, np.array(rows)


def check_grid(snr_values: Sequence[float], runs: int) -> None:
    """ValueError naming the first of ``snr_values`` (as the sensors check them) or ``runs`` out of range."""
    for snr in snr_values:
        Sensor(snr=snr)
    if runs < 1:
        raise ValueError(f"runs = {runs}: allowed >= 1")


def noise_sensitivity(
    record: NoiseFreeRecord,
    options: Mapping[str, object] | None = None,
    snr_values: Sequence[float] = SNR_VALUES,
    runs: int = RUNS,
    seed: int = 0,
    executor: Executor | None = None,
    progress: bool = False,
) -> dict[str, np.ndarray]:
    """The study's table: columns ``snr_<first top signal>``, ``snr_<second top signal>`` of the record's pair
    (``snr_top_force``, ``snr_top_velocity`` for the axial one), ``runs``, ``<figure>_mean``, ``<figure>_std``
    (dB), one row per grid cell (``snr_values`` sorted, first signal's SNR major). ``options``:
    :class:`estimators.reconstruction.BitReconstructor` keywords (default: its defaults); ``executor``: where
    the cells run (default: a local pool)."""
    check_grid(snr_values, runs)
    snr_values = sorted(set(snr_values))
    pair = record.pair
    cells = [
        Cell(i, j, first, second, runs, seed, record, frozen_options(options))
        for i, first in enumerate(snr_values)
        for j, second in enumerate(snr_values)
    ]
    figures = np.zeros((len(cells), runs, len(pair.figures)))
    for row, column, values in (executor or Executor()).map(cell_quality, cells, progress=progress, unit="cell"):
        figures[row * len(snr_values) + column] = values
    table = {
        f"snr_{pair.top[0]}": np.array([c.snr_first for c in cells]),
        f"snr_{pair.top[1]}": np.array([c.snr_second for c in cells]),
        "runs": np.full(len(cells), float(runs)),
    }
    for k, name in enumerate(pair.figures):
        table[f"{name}_mean"] = figures[:, :, k].mean(axis=1)
        table[f"{name}_std"] = figures[:, :, k].std(axis=1)
    return table


def grid(table: dict[str, np.ndarray], column: str) -> np.ndarray:
    """``column`` as a square array: row = the second top signal's SNR, column = the first's (as plotted)."""
    n = round(np.sqrt(table[column].size))
    return table[column].reshape(n, n).T


def plot_quality(table: dict[str, np.ndarray], pair: SignalPair, signal: str, path: Path) -> None:
    """Heat maps of the mean Q and Q_ac of ``signal`` (one of the pair's bit signals), dashed Q = 10 dB
    contour."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    short = signal.removeprefix("bit_")
    name = signal.replace("_", " ")
    snr = np.unique(table[f"snr_{pair.top[0]}"])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
    for ax, figure, kind in zip(axes, (f"q_{short}", f"q_ac_{short}"), ("Q", "Q_ac"), strict=True):
        values = grid(table, f"{figure}_mean")
        mesh = ax.pcolormesh(snr, snr, values, shading="nearest", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=f"{kind} (dB)")
        if snr.size > 1 and values.min() < SUCCESS < values.max():
            ax.contour(snr, snr, values, levels=[SUCCESS], colors="white", linestyles="dashed")
        ax.set(xlabel=f"{label(pair.top[0])} SNR", ylabel=f"{label(pair.top[1])} SNR", title=f"{name}: mean {kind}")
    fig.suptitle(f"{name} reconstruction quality, {int(table['runs'][0])} runs per cell (dashed: {SUCCESS:g} dB)")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_time(record: NoiseFreeRecord, estimate: BitEstimate, path_for: dict[str, Path]) -> None:
    """Figures 7-8 (or their torsional analogues): true and estimated bit signals of the record's pair (in the
    pair's units) against time (s)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for signal, path in path_for.items():
        scale, unit = plot_unit(signal)
        name = signal.replace("_", " ")
        fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
        ax.plot(record.t, scale * record.signals[signal], label="true", lw=1.0)
        ax.plot(estimate.t, scale * getattr(estimate, signal), label="estimated", lw=1.0, alpha=0.8)
        ax.set(
            xlabel="t (s)",
            ylabel=f"{name} ({unit})",
            title=f"{name}: true and estimated, SNR {TIME_PLOT_SNR:g} on both top signals",
        )
        ax.legend()
        fig.savefig(path, dpi=120)
        plt.close(fig)


@dataclass(frozen=True)
class NoiseSensitivity:
    """The study's outcome: its scenario, the noise-free record, the table (:func:`noise_sensitivity`) and the
    files written."""

    scenario: Scenario
    record: NoiseFreeRecord
    table: dict[str, np.ndarray]
    files: tuple[Path, ...]


def run_noise_sensitivity(
    out_dir: str | Path,
    scenario: Scenario | None = None,
    options: Mapping[str, object] | None = None,
    snr_values: Sequence[float] = SNR_VALUES,
    runs: int = RUNS,
    seed: int = 0,
    executor: Executor | None = None,
    overwrite: bool = False,
    progress: bool = False,
    pair: SignalPair = AXIAL,
) -> NoiseSensitivity:
    """The whole study of ``pair`` into ``out_dir`` (:func:`files`, checked first; earlier ones replaced only
    with ``overwrite``): the table and Figures 7-10 (or their torsional analogues) for ``scenario`` (default
    :func:`study_scenario` of ``pair``)."""
    check_grid(snr_values, runs)
    scenario = scenario or study_scenario(pair=pair)
    check_case(scenario, pair, options)
    names = files(pair)
    out = output_dir(out_dir, names, overwrite)
    record = noise_free_record(scenario, pair)
    table = noise_sensitivity(record, options, snr_values, runs, seed, executor, progress)
    paths = [out / name for name in names]
    write_csv(paths[0], table)
    for signal in pair.bit:
        plot_quality(table, pair, signal, out / f"{signal}_quality.png")
    noisy = record.measured(TIME_PLOT_SNR, TIME_PLOT_SNR, (seed,))
    plot_time(record, record.reconstruct(frozen_options(options), noisy), {s: out / f"{s}_time.png" for s in pair.bit})
    return NoiseSensitivity(scenario, record, table, tuple(paths))
