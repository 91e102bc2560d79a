"""Table 3 of the paper (section 6.2), three rocks x three algorithms: :func:`run_table3` (``study rock-table``).

Case: the default scenario (the paper's well, -855 kN + 4 kN at 1 Hz, 60 s at 1 kHz,
500 cells) drilling each rock of :func:`cosim.scenarios.loader.paper_rocks`, simulated once
noise-free; then ``runs`` noisy runs per rock at ``snr`` (default 5, the paper's)
on all signals: top force, top velocity, SWD traces (:mod:`cosim.studies.noisy_trials`).
Reconstruction: ``options`` (the command line's default is the Wiener smoother: docs/decisions.md,
"Two filters, the Wiener smoother the default").

Files in the output directory (:data:`FILES`, checked before the first run; earlier
ones are replaced only with ``overwrite``): ``runs.csv`` (every run), ``table3.csv`` and
``table3.md`` (ours beside the paper's, errors, std ratios, wall time per estimate),
``table3.png``, ``network.joblib`` (the network, trained on ``ml_runs`` simulations of
the default scenario varying eps and w_f, its top sensors at ``snr``, the SNR of the records it reads:
:func:`cosim.studies.noisy_trials.study_base`, :mod:`cosim.batch.network_training`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from cosim.batch.executor import Executor
from cosim.batch.worker_caches import frozen_options
from cosim.io.output_dir import output_dir
from cosim.scenarios.loader import paper_case, paper_rocks
from cosim.studies.noisy_trials import Trial, check_sizes, clean_run, run_trials, study_base, train_network
from cosim.studies.paper_tables import (
    algorithm_cells,
    markdown,
    plot_groups,
    reconstruction_text,
    write_runs_csv,
    write_table_csv,
)
from cosim.studies.sizes import ML_RUNS
from cosim.studies.sizes import TABLE3_RUNS as RUNS
from cosim.studies.sizes import TABLE3_SNR as SNR
from estimators.rock_relations import intrinsic_energy_from_vp

#: Table 3 of the paper: rock -> algorithm -> (mean, std), MPa.
PAPER_TABLE3 = {
    "sand": {"swd": (11.1, 0.4), "direct": (10.2, 1.1), "ml": (9.7, 2.0)},
    "sandstone": {"swd": (57.2, 0.32), "direct": (53.5, 2.19), "ml": (60.9, 3.3)},
    "granite": {"swd": (175.38, 0.5), "direct": (186.0, 24.0), "ml": (184.0, 17.8)},
}


#: The files the study writes.
FILES = ("runs.csv", "table3.csv", "table3.md", "table3.png", "network.joblib")


@dataclass(frozen=True)
class PaperTable:
    """A rock study's outcome: every run's row, one table row per group (rock or disturbance), the Markdown
    text written, the files written."""

    rows: list[dict]
    table: list[dict]
    text: str
    files: tuple[Path, ...]


def rock_table(
    runs: int,
    snr: float,
    options: Mapping[str, object] | None = None,
    executor: Executor | None = None,
    seed: int = 0,
    ml_model: str | None = None,
    progress: bool = False,
) -> tuple[list[dict], list[dict]]:
    """(every run's row, one table row per rock); ml_model: the network's file, or None."""
    base = paper_case()
    cleans = [clean_run(base, rock) for rock in paper_rocks().values()]
    frozen = frozen_options(options)
    trials = [Trial(c, base.well, snr, seed, k, frozen, c.rock.name, ml_model) for c in cleans for k in range(runs)]
    rows = run_trials(trials, executor, progress)
    table = []
    for clean in cleans:
        rock = clean.rock
        mine = [r for r in rows if r["rock"] == rock.name]
        truth, eq31 = rock.intrinsic_energy / 1e6, float(intrinsic_energy_from_vp(rock.vp)) / 1e6
        row = {"rock": rock.name, "true_mpa": truth, "eq31_true_vp_mpa": eq31, "runs": len(mine)}
        row.update(algorithm_cells(mine, "swd", PAPER_TABLE3[rock.name]["swd"], truth))
        row["swd_mean_error_vs_eq31_pct"] = 100.0 * (row["swd_mean"] - eq31) / eq31
        row.update(algorithm_cells(mine, "direct", PAPER_TABLE3[rock.name]["direct"], truth))
        row.update(algorithm_cells(mine, "ml", PAPER_TABLE3[rock.name]["ml"], truth))
        table.append(row)
    return rows, table


def run_table3(
    out_dir: str | Path,
    runs: int = RUNS,
    snr: float = SNR,
    options: Mapping[str, object] | None = None,
    seed: int = 0,
    ml_runs: int = ML_RUNS,
    executor: Executor | None = None,
    overwrite: bool = False,
    progress: bool = False,
) -> PaperTable:
    """Table 3 into ``out_dir``: ``runs`` noisy runs per rock at ``snr``, the network trained on ``ml_runs``
    simulations at ``snr`` too (0: no network column), ``options`` the reconstruction's keywords."""
    check_sizes(runs, snr, ml_runs)
    out = output_dir(out_dir, FILES, overwrite)
    executor = executor or Executor()
    with executor:
        network = train_network(study_base(snr), ml_runs, seed, executor, out)
        rows, table = rock_table(runs, snr, options, executor, seed, network, progress)
    write_runs_csv(out / "runs.csv", rows)
    write_table_csv(out / "table3.csv", table)
    text = (
        f"Table 3: eps (MPa), mean / std over {runs} runs at SNR {snr:g} on all signals; "
        f"{reconstruction_text(options)}\n\n"
        + markdown(table, "rock", "rock", extra=(("true_mpa", "simulated eps"), ("eq31_true_vp_mpa", "(31) of Vp")))
        + "\nWall time per estimate (s): "
        + ", ".join(
            f"{r['rock']}: SWD {r['swd_time_s']:.3f}, direct {r['direct_time_s']:.4f}"
            + (f", network {r['ml_time_s']:.4f}" if "ml_time_s" in r else "")
            for r in table
        )
        + "\n"
    )
    (out / "table3.md").write_text(text)
    plot_groups(
        rows,
        "rock",
        [r["rock"] for r in table],
        [r["true_mpa"] for r in table],
        [PAPER_TABLE3[r["rock"]] for r in table],
        out / "table3.png",
        f"Table 3, SNR {snr:g}",
        [r["eq31_true_vp_mpa"] for r in table],
    )
    written = [out / name for name in FILES if name != "network.joblib" or network]
    return PaperTable(rows, table, text, tuple(written))
