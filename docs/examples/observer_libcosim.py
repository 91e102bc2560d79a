"""The observer FMU in libcosim (libcosimpy): build it for a scenario's well, feed it a measured record through
an override manipulator, read the estimates with a last-value observer (docs/observer.md)."""

import numpy as np
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from cosim import load_scenario, simulate
from cosim.run.observer import observer_fmu
from estimators.metrics import quality_ac

# The well, the sample interval (1 ms) and the low-pass: the default scenario's [estimators.streaming].
scenario = load_scenario().with_overrides({"simulation.duration": 5.0})
fmu = str(observer_fmu(scenario, "Observer.fmu"))  # as `drillcosim fmu build-observer default -o Observer.fmu`

# A measured record of that well: 5 s of hook load and hook speed at SNR 5, and the true bit signals.
record = simulate(scenario.with_overrides({"estimators": {}}))
t, dt = record.signals["t"], scenario.step

log_output_level(CosimLogLevel.WARNING)  # libcosim's own messages: warnings and errors only
execution = CosimExecution.from_step_size(step_size=round(dt * 1e9))  # libcosim counts time in ns
index = execution.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="observer"))
vr = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
feed = CosimManipulator.create_override()
execution.add_manipulator(feed)
last = CosimObserver.create_last_value()
execution.add_observer(last)
times, estimates = [], []
for k in range(t.size - 1):
    # The sample of t_k in, one step of dt, the estimates at t_(k+1) out (read while that sample is held).
    feed.slave_real_values(
        index, [vr["top_force"], vr["top_velocity"]], [record.measured[n][k] for n in ("top_force", "top_velocity")]
    )
    execution.step(1)
    if last.last_boolean_values(index, [vr["valid"]])[0]:  # false while the window fills
        times.append(t[k + 1])
        estimates.append(last.last_real_values(index, [vr["bit_force"], vr["bit_velocity"]]))

latency = last.last_real_values(index, [vr["latency"]])[0]  # s: the estimate at t is of the bit at t - latency
times, (force, velocity) = np.array(times), np.array(estimates).T
truth = {name: np.interp(times - latency, t, record.signals[name]) for name in ("bit_force", "bit_velocity")}
print(
    f"{times.size} estimates from t = {times[0]:.3f} s, each of the bit {latency:.3f} s earlier; Q_ac "
    f"bit force {quality_ac(truth['bit_force'], force):.1f} dB, bit velocity "
    f"{quality_ac(truth['bit_velocity'], velocity):.1f} dB"
)
