"""Batches of runs: the executor and what runs many scenarios through it.

* :mod:`~cosim.batch.executor`: this process, a local process pool or a Dask cluster;
* :mod:`~cosim.batch.sweep`: parameter sweeps of a scenario, their results table;
* :mod:`~cosim.batch.network_training`: Algorithm 3's training set (a sweep) and its network;
* :mod:`~cosim.batch.worker_caches`: per-process set-up of the tasks (a fitted reconstruction).

Imports :mod:`cosim.run` and below; nothing of :mod:`cosim.studies` or :mod:`cosim.cli`.
"""
