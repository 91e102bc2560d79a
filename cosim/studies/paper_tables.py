"""Tables 3-4 beside the paper's: rows of mean / std of eps (MPa) per algorithm, as Markdown, CSV and a plot.

A table is a list of rows (dicts); :func:`algorithm_cells` fills, for one group of
runs (a rock, or a disturbance level), the paper's mean and std, ours, and how ours
compares with the targets: the mean within 2 % of the truth (``*_mean_error_pct``),
the std against the paper's (``*_std_ratio`` = ours / the paper's).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from cosim.studies.noisy_trials import ML_UNAVAILABLE, summary


def algorithm_cells(
    rows: list[dict], algorithm: str, paper: tuple[float, float], truth: float, missing: str = ML_UNAVAILABLE
) -> dict:
    """Paper's and our mean / std (MPa) of one algorithm over ``rows``, errors against ``truth`` (MPa);
    ``missing`` says why when the rows have no such estimates."""
    cells = {f"{algorithm}_paper_mean": paper[0], f"{algorithm}_paper_std": paper[1]}
    if not any(f"{algorithm}_mpa" in r for r in rows):
        cells.update({f"{algorithm}_mean": math.nan, f"{algorithm}_std": math.nan, f"{algorithm}_note": missing})
        return cells
    mean, std, failed = summary(rows, f"{algorithm}_mpa")
    time_mean, _, _ = summary(rows, f"{algorithm}_s")
    cells.update(
        {
            f"{algorithm}_mean": mean,
            f"{algorithm}_std": std,
            f"{algorithm}_mean_error_pct": 100.0 * (mean - truth) / truth,
            f"{algorithm}_std_ratio": std / paper[1],
            f"{algorithm}_failed": failed,
            f"{algorithm}_time_s": time_mean,
        }
    )
    return cells


def write_table_csv(path: Path, table: Sequence[dict]) -> None:
    keys = list(dict.fromkeys(k for row in table for k in row))
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, keys)
        writer.writeheader()
        writer.writerows(table)


def write_runs_csv(path: Path, rows: Sequence[dict]) -> None:
    """Every run's row (eps MPa, Vp, Vs m/s, wall times s, error messages)."""
    write_table_csv(path, rows)


def reconstruction_text(options: Mapping[str, object] | None) -> str:
    """The reconstruction's keywords, for a table's caption."""
    if not options:
        return "reconstruction: BitReconstructor's defaults"
    return "reconstruction: " + ", ".join(f"{key} {value}" for key, value in sorted(options.items()))


def _fmt(value: float, digits: int = 2) -> str:
    return "n/a" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"


#: Column titles of the paper's three algorithms.
TITLES = {"swd": "SWD (Alg. 1)", "direct": "direct (Alg. 2)", "ml": "network (Alg. 3)"}


def markdown(
    table: Sequence[dict],
    key: str,
    key_title: str,
    algorithms: Sequence[str] = ("swd", "direct", "ml"),
    extra: Sequence[tuple[str, str]] = (),
    titles: Mapping[str, str] = TITLES,
) -> str:
    """One line per group: key, extra columns, then per algorithm 'ours mean / std (paper mean / std)'; the
    mean and std are over the runs the algorithm did not refuse, and the cell says how many it refused."""
    head = [key_title, *(title for _, title in extra), *(titles[a] for a in algorithms)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in table:
        cells = [str(row[key]), *(_fmt(row[k]) for k, _ in extra)]
        for a in algorithms:
            ours = "not available" if f"{a}_note" in row else f"{_fmt(row[f'{a}_mean'])} / {_fmt(row[f'{a}_std'])}"
            if row.get(f"{a}_failed"):
                ours += f", {row[f'{a}_failed']} refused"
            cells.append(f"{ours} (paper {_fmt(row[f'{a}_paper_mean'])} / {_fmt(row[f'{a}_paper_std'])})")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot_groups(
    rows: list[dict],
    group: str,
    groups: Sequence[object],
    truths: Sequence[float],
    paper: Sequence[dict[str, tuple[float, float]]],
    path: Path,
    title: str,
    swd_targets: Sequence[float] | None = None,
    algorithms: Mapping[str, tuple[str, str | None]] | None = None,
) -> None:
    """Per group, one panel: our eps per run (dots) per algorithm, the paper's mean +- std (bars), the truth
    and, if given, SWD's own target (31) of the true Vp (dashed). algorithms: column -> (label, the paper's
    column it is held against, or None); default the paper's three."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    columns = algorithms or {"swd": ("SWD", "swd"), "direct": ("direct", "direct"), "ml": ("network", "ml")}
    fig = Figure(figsize=(4.0 * len(groups) * max(1.0, len(columns) / 3.0), 4.0))
    for k, (value, truth, reference) in enumerate(zip(groups, truths, paper, strict=True)):
        ax = fig.add_subplot(1, len(groups), k + 1)
        mine = [r for r in rows if r[group] == value]
        present = [a for a in columns if any(f"{a}_mpa" in r for r in mine)]
        for x, algorithm in enumerate(present):
            eps = [r[f"{algorithm}_mpa"] for r in mine]
            ax.plot([x - 0.1] * len(eps), eps, ".", alpha=0.4, label="ours (runs)" if x == 0 else None)
            if columns[algorithm][1] is not None:
                mean, std = reference[columns[algorithm][1]]
                ax.errorbar(
                    [x + 0.1],
                    [mean],
                    [std],
                    fmt="s",
                    color="k",
                    capsize=4,
                    label="paper mean +- std" if x == 0 else None,
                )
        ax.axhline(truth, color="g", lw=1, label="simulated eps")
        if swd_targets is not None:
            ax.axhline(swd_targets[k], color="g", lw=1, ls="--", label="(31) of true Vp")
        ax.set_xticks(range(len(present)), [columns[a][0] for a in present], fontsize=7)
        ax.set_title(f"{value}")
        ax.set_ylabel("eps, MPa")
        if k == 0:
            ax.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
