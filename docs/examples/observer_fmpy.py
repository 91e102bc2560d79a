"""The observer FMU in fmpy: build it for a scenario's well, feed it a measured record sample by sample, read
the estimates (docs/observer.md, "Using the observer in another tool")."""

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from cosim import load_scenario, simulate
from cosim.run.observer import observer_fmu
from estimators.metrics import quality_ac

# The well, the sample interval (1 ms) and the low-pass: the default scenario's [estimators.streaming].
scenario = load_scenario().with_overrides({"simulation.duration": 5.0})
fmu = str(observer_fmu(scenario, "Observer.fmu"))  # as `drillcosim fmu build-observer default -o Observer.fmu`

# A measured record of that well: 5 s of hook load and hook speed at SNR 5 (a rig's CSV file is read with
# cosim.io.measurements.read_measurements), and the true bit signals to score the estimates.
record = simulate(scenario.with_overrides({"estimators": {}}))
t, dt = record.signals["t"], scenario.step

description = read_model_description(fmu)
vr = {v.name: v.valueReference for v in description.modelVariables}
observer = FMU2Slave(
    guid=description.guid,
    unzipDirectory=extract(fmu),
    modelIdentifier=description.coSimulation.modelIdentifier,
    instanceName="observer",
)
observer.instantiate()
observer.setupExperiment(startTime=t[0])
observer.enterInitializationMode()
observer.exitInitializationMode()
latency = observer.getReal([vr["latency"]])[0]  # s: the estimate at t is of the bit at t - latency
top = [vr["top_force"], vr["top_velocity"]]
bit = [vr["bit_force"], vr["bit_velocity"]]
times, estimates = [], []
for k in range(t.size):
    # The sample of t_k in, the estimates out at once (direct feedthrough), then the step to the next sample.
    observer.setReal(top, [record.measured["top_force"][k], record.measured["top_velocity"][k]])
    if observer.getBoolean([vr["valid"]])[0]:  # false while the window fills
        times.append(t[k])
        estimates.append(observer.getReal(bit))
    observer.doStep(currentCommunicationPoint=t[k], communicationStepSize=dt)
observer.terminate()
observer.freeInstance()

times, (force, velocity) = np.array(times), np.array(estimates).T
truth = {name: np.interp(times - latency, t, record.signals[name]) for name in ("bit_force", "bit_velocity")}
print(
    f"{times.size} estimates from t = {times[0]:.3f} s, each of the bit {latency:.3f} s earlier; Q_ac "
    f"bit force {quality_ac(truth['bit_force'], force):.1f} dB, bit velocity "
    f"{quality_ac(truth['bit_velocity'], velocity):.1f} dB"
)
