"""The Observer model as the generator and the builder see it (:class:`fmu_models.spec.ModelSpec`)."""

from __future__ import annotations

from pathlib import Path

from fmu_models.observer import variables
from fmu_models.spec import ModelSpec


def capabilities() -> tuple[str, ...]:
    """What the observer does (the documentation's "Capabilities")."""
    return (
        "The streaming bit-state reconstruction of one well (Auriol, Kazemi, Niculescu, MSSP 2021, section 4 "
        "online; with torsion section 7.2): from the measured top force and velocity (and with torsion the top "
        "torque and angular velocity), sampled every sample_interval, the bit force and velocity (and bit "
        "torque and angular velocity) delay_samples samples back, at estimate_time. The same operations as "
        "the Python StreamingReconstructor: an optional causal 2nd-order Butterworth low-pass per input, a ring "
        "buffer of the last window_samples samples, the well's FIR matrix (the backstepping expressions "
        "(26)-(28) chained over the sections), the buoyed weight at the bit added to the bit force.",
        "Built with the rock tracker (rock_tracker), Algorithm 2 online (section 5.1.2, the Python "
        "OnlineDirectEstimator): the valid estimates band-passed, the bit balance (37) fitted for eps by least "
        "squares over a sliding window, as intrinsic_energy_estimate.",
        "Direct feedthrough: the outputs at a communication point take the inputs set there as that point's "
        "sample; the next doStep commits it. Steps are whole multiples of sample_interval; over a longer step "
        "the held inputs are sampled at every sample time it spans.",
    )


def limits() -> tuple[tuple[str, tuple[str, ...]], ...]:
    """What it does not do (the documentation's "Limits")."""
    return (
        (
            "What it does not model",
            (
                "The reconstruction is linear: it has no side friction along the string (a well with friction "
                "needs the batch marching of the characteristics over the whole record and is refused when the "
                "observer is built). The rock tracker estimates eps only (not w_f: its band-pass removes it), by "
                "plain least squares (a build has no noise model: the noise terms are 0).",
                "The well is that of the build (resources/observer.bin): sample_interval, torsion and rock_tracker "
                "are fixed by it, and other values are refused.",
            ),
        ),
        (
            "Warm-up and outputs",
            (
                "The estimates are valid (output valid true) from the window_samples-th sample on; before, the "
                "estimate outputs are 0 and valid is false (FMI outputs are finite numbers). Without torsion "
                "the torsional inputs are not read and bit_torque, bit_angular_velocity are 0.",
                "FMI 2 input derivatives are refused (canInterpolateInputs false): the observer samples its inputs.",
            ),
        ),
    )


SPEC = ModelSpec(
    identifier=variables.MODEL_IDENTIFIER,
    directory=Path(__file__).resolve().parent,
    model_files=("model.c", "model.h", "resource.c", "tracker.c"),
    variables=variables.VARIABLES,
    units=variables.UNITS,
    description=(
        "Streaming bit-state observer of one drill string (Auriol, Kazemi, Niculescu, MSSP 2021, section 4 "
        "online): the measured top force and velocity (and torque and angular velocity with torsion) in, the "
        "bit force and velocity (and torque and angular velocity) one travel time back out, through the "
        "well's FIR matrix and a causal low-pass shipped in resources/observer.bin."
    ),
    c_prefix="OB",
    c_constants=(
        ("MAX_CHANNELS", variables.MAX_CHANNELS, "channels with torsion"),
        ("MAX_DELAY", variables.MAX_DELAY, "the longest FIR advance a resource may have, samples"),
        ("MAX_LOWPASS_SECTIONS", variables.MAX_LOWPASS_SECTIONS, ""),
        ("MAX_TRACKER_WINDOW", variables.MAX_TRACKER_WINDOW, "samples"),
        ("RESOURCE", variables.RESOURCE_NAME, "in resources/"),
        ("RESOURCE_MAGIC", variables.RESOURCE_MAGIC, "and a zero byte: the resource's first 8 bytes"),
    ),
    default_experiment=(0.0, 10.0, 0.001),
    variables_note=(
        "SI units; force positive in compression, velocity positive downward, rotation positive in the "
        "drilling direction, as the DrillString FMU's outputs the observer takes as inputs."
    ),
    capabilities=capabilities,
    limits=limits,
    resources=(variables.RESOURCE_NAME,),
    interpolates_inputs=False,
    steps_on_grid=True,
)
