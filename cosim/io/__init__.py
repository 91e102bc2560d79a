"""File formats and output paths, below the run: what reads or writes a file and knows nothing of a run.

* :mod:`~cosim.io.signals`: the registry of signals (name, FMU variable, unit in FMI spelling, meaning) the
  files, the blocks and the master share;
* :mod:`~cosim.io.output_dir`: output directories and files (created, writable, no earlier results),
  atomic writes;
* :mod:`~cosim.io.tables`: CSV and Parquet tables of float columns (results files, playback inputs);
* :mod:`~cosim.io.measurements`: measurement files (CSV of the top signals, optional truth columns);
* :mod:`~cosim.io.models`: trained network files, loaded once per process.

Imports the estimators and the FMU's variable table only: the engine, the scenarios and everything above read
and write their files through it.
"""
