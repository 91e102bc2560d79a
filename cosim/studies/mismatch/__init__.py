"""The mismatch study (the paper's Table 4, section 6.2.4): eps of sandstone estimated with a wrong model of the
well, every assumed parameter perturbed by up to d = 10, 20, 30 %; :func:`run_mismatch` (``drillcosim study
mismatch``).

Two protocols, each with its own files in the same directory:

* :mod:`cosim.studies.mismatch.paper`, the paper's: the truth simulated with the true well, the estimators
  given the perturbed one (the network trained on the nominal well, run on a perturbed truth);
* :mod:`cosim.studies.mismatch.user`, as a user meets it: the truth nominal, the estimators' well off, with and
  without calibrating it first.

:mod:`cosim.studies.mismatch.wells` holds the perturbed wells both share (run k assumes the same well in both)
and the paper's figures.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from cosim.batch.executor import Executor
from cosim.io.output_dir import output_dir
from cosim.studies.mismatch import paper, user
from cosim.studies.mismatch.paper import DISTURBANCES
from cosim.studies.noisy_trials import check_sizes
from cosim.studies.paper_tables import reconstruction_text
from cosim.studies.sizes import ML_RUNS
from cosim.studies.sizes import TABLE4_PROTOCOLS as PROTOCOLS
from cosim.studies.sizes import TABLE4_RUNS as RUNS
from cosim.studies.sizes import TABLE4_SNR as SNR
from cosim.studies.table3_rocks import PaperTable


@dataclass(frozen=True)
class MismatchStudy:
    """``study mismatch``'s outcome: each protocol's rows and table (None if not run), the text, the files."""

    paper: PaperTable | None
    user: PaperTable | None
    text: str
    files: tuple[Path, ...]


def run_mismatch(
    out_dir: str | Path,
    runs: int = RUNS,
    snr: float = SNR,
    options: Mapping[str, object] | None = None,
    seed: int = 0,
    ml_runs: int = ML_RUNS,
    executor: Executor | None = None,
    overwrite: bool = False,
    progress: bool = False,
    protocols: tuple[str, ...] = PROTOCOLS,
) -> MismatchStudy:
    """Table 4 into ``out_dir``: ``runs`` runs per disturbance (:data:`DISTURBANCES`) at ``snr``, in the
    ``protocols`` of :data:`PROTOCOLS`: "paper" (:mod:`cosim.studies.mismatch.paper`; the network trained on
    ``ml_runs`` simulations of the nominal well, 0: no network column) and "user" (:mod:`cosim.studies.mismatch.user`:
    one network per d, trained with that well uncertainty); ``options`` the reconstruction's keywords."""
    check_sizes(runs, snr, ml_runs)
    unknown = [p for p in protocols if p not in PROTOCOLS]
    if unknown or not protocols:
        raise ValueError(f"protocols = {list(protocols)}: allowed one or more of {', '.join(PROTOCOLS)}")
    files = (paper.FILES if "paper" in protocols else ()) + (
        (*user.FILES, *user.network_files(DISTURBANCES)) if "user" in protocols else ()
    )
    out = output_dir(out_dir, files, overwrite)
    executor = executor or Executor()
    paper_result = user_result = None
    with executor:
        if "paper" in protocols:
            paper_result = paper.paper_protocol(out, runs, snr, options, seed, ml_runs, executor, progress)
        if "user" in protocols:
            rows, table, text, written = user.user_protocol(
                out, runs, snr, options, seed, ml_runs, executor, DISTURBANCES, reconstruction_text(options), progress
            )
            user_result = PaperTable(rows, table, text, tuple(written))
    done = [p for p in (paper_result, user_result) if p is not None]
    text, files = "\n".join(p.text for p in done), tuple(f for p in done for f in p.files)
    return MismatchStudy(paper_result, user_result, text, files)
