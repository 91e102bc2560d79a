"""Online estimator blocks: the paper's estimators running inside the co-simulation, beside the FMU.

* :mod:`~cosim.run.blocks.reconstruction`: the streaming bit-state reconstruction (section 4, online);
* :mod:`~cosim.run.blocks.observer`: the same as the observer FMU (``[estimators.streaming] component = "fmu"``);
* :mod:`~cosim.run.blocks.rock_tracking`: Algorithm 2 by recursive least squares on the streamed bit states;
* :mod:`~cosim.run.blocks.network_tracking`: Algorithm 3, the spectral network on a sliding window of the top signals;
* :mod:`~cosim.run.blocks.record_estimators`: those that need the whole record (batch reconstruction, Algorithm 1).
"""
