"""Scripted co-simulation of the drill string: the FMU, sources, sensors, estimators, recorders.

The few names a script needs::

    from cosim import load_scenario, simulate
    result = simulate(load_scenario())           # the paper's case, its estimators online
    result.summary()["intrinsic_energy_estimate"]  # (value in Pa, "Pa")

One run, in reading order: a scenario (:mod:`cosim.scenarios`) builds the well
(:class:`estimators.Well`) and the blocks: sources (:mod:`cosim.engine.sources`) -> the
DrillString FMU (:mod:`cosim.engine.fmu_block`, start values from :mod:`cosim.run.plant`) ->
sensors (:mod:`cosim.engine.sensor`) -> the estimator blocks (:mod:`cosim.run.blocks`) -> the
recorder; the master (:mod:`cosim.engine.master`) steps them, :mod:`cosim.run.simulation` ties
this together and :mod:`cosim.run.report` writes the files (their formats: :mod:`cosim.io`).
Many runs: :mod:`cosim.batch` (sweeps and network training, on a local process pool or a Dask
cluster). The paper's studies: :mod:`cosim.studies`. The command line ``drillcosim``
(:mod:`cosim.cli`) is a thin front over these. Each sub-package is a layer that imports only
the ones below it (io < engine, scenarios < run < batch < studies < cli: README, "Layout").

Names are imported on first use, so that ``import cosim`` (and the command line's start)
stays fast.

Every command has a library function behind it, which its handler only parses arguments for: ``run``
:func:`~cosim.run.files.run_scenario`, ``simulate`` :func:`~cosim.run.files.simulate_file`, ``reconstruct``
:func:`~cosim.run.analysis.reconstruct_file`, ``estimate`` :func:`~cosim.run.analysis.estimate_file`,
``sweep`` :func:`~cosim.batch.sweep.run_sweep`, ``train-ml``
:func:`~cosim.batch.network_training.train_file`, ``fmu`` :func:`~cosim.run.plant.build_default_fmu` and
:func:`~cosim.run.plant.validate_fmu`, ``study`` the ``run_*`` functions of :mod:`cosim.studies`.
"""

from __future__ import annotations

from estimators.lazy import lazy_exports

#: Public name -> the module that defines it.
_EXPORTS = {
    "Scenario": "cosim.scenarios.loader",
    "load_scenario": "cosim.scenarios.loader",
    "parse_scenario": "cosim.scenarios.loader",
    "paper_case": "cosim.scenarios.loader",
    "paper_rocks": "cosim.scenarios.loader",
    "SchemaError": "cosim.scenarios.schema",
    "simulate": "cosim.run.simulation",
    "SimulationResult": "cosim.run.simulation",
    "build_master": "cosim.run.simulation",
    "write_run": "cosim.run.report",
    "run_scenario": "cosim.run.files",
    "simulate_file": "cosim.run.files",
    "reconstruct_file": "cosim.run.analysis",
    "estimate_file": "cosim.run.analysis",
    "ReconstructionResult": "cosim.run.analysis",
    "FileEstimate": "cosim.run.analysis",
    "run_figures": "cosim.run.summary",
    "read_measurements": "cosim.io.measurements",
    "Sweep": "cosim.batch.sweep",
    "load_sweep": "cosim.batch.sweep",
    "run_sweep": "cosim.batch.sweep",
    "Master": "cosim.engine.master",
    "connect": "cosim.engine.master",
    "Block": "cosim.engine.block",
    "Port": "cosim.engine.block",
    "FMUBlock": "cosim.engine.fmu_block",
    "FmuImage": "cosim.engine.fmu_block",
    "fmu_image": "cosim.engine.fmu_block",
    "default_fmu": "cosim.run.plant",
    "fmu_start_values": "cosim.run.plant",
    "Constant": "cosim.engine.sources",
    "Sine": "cosim.engine.sources",
    "SumOfSines": "cosim.engine.sources",
    "Chirp": "cosim.engine.sources",
    "Prbs": "cosim.engine.sources",
    "Steps": "cosim.engine.sources",
    "Playback": "cosim.engine.sources",
    "Sensor": "cosim.engine.sensor",
    "SensorBlock": "cosim.engine.sensor",
    "Recorder": "cosim.engine.recorder",
    "OnlineBlock": "cosim.engine.adapters",
    "BatchBlock": "cosim.engine.adapters",
    "ReconstructionBlock": "cosim.run.blocks.reconstruction",
    "IntrinsicEnergyTracker": "cosim.run.blocks.rock_tracking",
    "ObserverBlock": "cosim.run.blocks.observer",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports("cosim", _EXPORTS, globals())
