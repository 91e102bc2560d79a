"""The paper's studies as library code: one module per study, each with one function that runs it.

* :mod:`~cosim.studies.noise_sensitivity`: Figures 7-10 (and their torsional analogues),
  :func:`~cosim.studies.noise_sensitivity.run_noise_sensitivity`;
* :mod:`~cosim.studies.table3_rocks`: Table 3, :func:`~cosim.studies.table3_rocks.run_table3`;
* :mod:`~cosim.studies.mismatch`: Table 4, the estimators given a wrong well,
  :func:`~cosim.studies.mismatch.run_mismatch`
  (the paper's protocol, and the user's: with and without calibration);
* :mod:`~cosim.studies.calibration_drives`: the calibration's Cramer-Rao bounds per hook-load drive,
  :func:`~cosim.studies.calibration_drives.run_calibration_drives`;
* :mod:`~cosim.studies.coulomb`: Figures 13-14 (side friction, section 7.1), :func:`~cosim.studies.coulomb.run_coulomb`;
* shared by them: :mod:`~cosim.studies.noisy_trials` (the noisy runs of Tables 3-4),
  :mod:`~cosim.studies.paper_tables` (tables beside the paper's), :mod:`~cosim.batch.worker_caches`
  (per-process set-up of their tasks).

Each takes its sizes, the reconstruction's keywords, a :class:`cosim.batch.executor.Executor`
(this process, a local pool or a Dask cluster) and an output directory, checked before
the work starts (:func:`cosim.io.output_dir.output_dir`: created, writable, no earlier
results unless ``overwrite``); it writes its files and returns what it found.
``drillcosim study`` is their command line (:mod:`cosim.cli.study_commands`). The five
functions are also names of this package (``from cosim.studies import run_table3``).
"""

from __future__ import annotations

from estimators.lazy import lazy_exports

#: Public name -> the module that defines it (imported on first use, so that ``drillcosim study -h`` stays fast).
_EXPORTS = {
    "run_noise_sensitivity": "cosim.studies.noise_sensitivity",
    "run_table3": "cosim.studies.table3_rocks",
    "run_mismatch": "cosim.studies.mismatch",
    "run_calibration_drives": "cosim.studies.calibration_drives",
    "run_coulomb": "cosim.studies.coulomb",
}

__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports("cosim.studies", _EXPORTS, globals())
