"""One run: the plant, the master of a scenario, its result, its summary and its files.

* :mod:`~cosim.run.plant`: the DrillString FMU and its start values from a scenario;
* :mod:`~cosim.run.simulation`: :func:`~cosim.run.simulation.simulate` and
  :class:`~cosim.run.simulation.SimulationResult` (the recorded signals and their summary);
* :mod:`~cosim.run.blocks`: the paper's estimators as blocks beside the FMU;
* :mod:`~cosim.run.geophones`: the geophones' record of the bit force (Algorithm 1's input);
* :mod:`~cosim.run.summary`: a run's summary figures, pure functions of its arrays;
* :mod:`~cosim.run.report`: a run's files (results, plots, summary, the scenario as run, the SWD record);
* :mod:`~cosim.run.files`: a run to files, the library of ``drillcosim run`` and ``simulate``;
* :mod:`~cosim.run.analysis`: the estimators on measurement files, the library of ``drillcosim reconstruct``
  and ``estimate``.

Imports the engine, the scenarios, the file formats (:mod:`cosim.io`) and the estimators; nothing of
:mod:`cosim.batch`, :mod:`cosim.studies` or :mod:`cosim.cli`.
"""
