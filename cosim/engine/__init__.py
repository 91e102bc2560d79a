"""The co-simulation engine: blocks, the master that steps them, and the blocks every run uses.

* :mod:`~cosim.engine.block`: the block interface (ports with SI units, ``initialize``/``step``/``finalize``);
* :mod:`~cosim.engine.master`: the fixed-step master (Gauss-Seidel order, delays of FMU slaves);
* :mod:`~cosim.engine.fmu_block`: FMI 2.0 and 3.0 co-simulation FMUs as blocks (fmpy), any FMU (the plant,
  the observer), its ports named after its variables or mapped to them; FMI 2 FMUs that can interpolate
  inputs get the sources' time derivatives (FMI 3.0 co-simulation has no input derivatives: its inputs are
  held over each step);
* :mod:`~cosim.engine.sources`: signal sources (constant, sines, chirp, steps, playback);
* :mod:`~cosim.engine.sensor`: sensors with white noise at a given SNR (paper eq. 42);
* :mod:`~cosim.engine.recorder`: the recorder (its files: :mod:`cosim.io.tables`);
* :mod:`~cosim.engine.adapters`: estimator objects as blocks (per sample or on a record).
"""
