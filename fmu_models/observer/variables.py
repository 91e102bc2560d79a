"""The Observer FMU's variables: the single source of truth (the generated ``model_variables.h``,
the model descriptions and the documentation's table all follow from :data:`VARIABLES`).

The observer is the streaming bit-state reconstruction of one well
(:class:`estimators.reconstruction.streaming.StreamingReconstructor`) as an FMU: top signals in,
bit estimates one travel time back out. Its well lives in its resource file (``resources/``,
:mod:`fmu_models.observer.resource`), not in parameters: ``sample_interval`` and ``torsion`` are
fixed by the build, and the FMU refuses other values. SI units; force and torque as the plant's
(force positive in compression, velocity positive downward, rotation positive in the drilling
direction). Value references as every model's (:mod:`fmu_models.variable_table`).
"""

from __future__ import annotations

from fmu_models.variable_table import Variable

MODEL_IDENTIFIER = "Observer"
#: The resource file the model reads (``resources/observer.bin``) and the text its magic starts with
#: (then a zero byte: :mod:`fmu_models.observer.resource`).
RESOURCE_NAME = "observer.bin"
RESOURCE_MAGIC = "DCOBSV1"
#: The channels with torsion (v, w~, Omega, tau; 2 without), the longest FIR advance (samples) and the
#: most low-pass sections a resource may hold (the generated header's OB_MAX_*).
MAX_CHANNELS = 4
MAX_DELAY = 1_000_000
MAX_LOWPASS_SECTIONS = 8
#: Placeholder start values (an FMU is built with its well's: ``build_fmu(start_values=...)``).
_PLACEHOLDER_SAMPLE_INTERVAL = 1e-3

UNITS = {
    "N": ({"kg": 1, "m": 1, "s": -2}, None),
    "N.m": ({"kg": 1, "m": 2, "s": -2}, None),
    "m/s": ({"m": 1, "s": -1}, None),
    "rad/s": ({"rad": 1, "s": -1}, None),
    "s": ({"s": 1}, None),
    "Hz": ({"s": -1}, None),
}

_TOP = (
    ("top_force", "TOP_FORCE", "N", "Measured top force w(t, 0) (positive in compression)"),
    ("top_velocity", "TOP_VELOCITY", "m/s", "Measured top velocity v(t, 0) (positive downward)"),
    ("top_torque", "TOP_TORQUE", "N.m", "Measured top torque (torsion only; not read otherwise)"),
    ("top_angular_velocity", "TOP_ANGULAR_VELOCITY", "rad/s", "Measured top angular velocity (torsion only)"),
)
_BIT = (
    ("bit_force", "BIT_FORCE", "N", "Estimated bit force w(t_e, L) at estimate_time (0 while not valid)"),
    ("bit_velocity", "BIT_VELOCITY", "m/s", "Estimated bit velocity v(t_e, L) at estimate_time (0 while not valid)"),
    ("bit_torque", "BIT_TORQUE", "N.m", "Estimated torque on bit at estimate_time (torsion only, else 0)"),
    (
        "bit_angular_velocity",
        "BIT_ANGULAR_VELOCITY",
        "rad/s",
        "Estimated bit angular velocity at estimate_time (torsion only, else 0)",
    ),
)

VARIABLES: tuple[Variable, ...] = (
    # Reals
    Variable(
        "sample_interval",
        "Real",
        "parameter",
        "fixed",
        _PLACEHOLDER_SAMPLE_INTERVAL,
        "Sample interval dt of the inputs, fixed by the build (the resource's): doStep sizes are whole multiples",
        "SAMPLE_INTERVAL",
        unit="s",
        minimum=0.0,
    ),
    *(Variable(name, "Real", "input", "continuous", 0.0, text, c_name, unit=unit) for name, c_name, unit, text in _TOP),
    *(
        Variable(name, "Real", "output", "discrete", None, text, c_name, unit=unit, initial="calculated")
        for name, c_name, unit, text in _BIT
    ),
    Variable(
        "estimate_time",
        "Real",
        "output",
        "discrete",
        None,
        "Time the estimates refer to: the last input sample's time minus delay_samples sample intervals "
        "(the low-pass group delay not subtracted)",
        "ESTIMATE_TIME",
        unit="s",
        initial="calculated",
    ),
    Variable(
        "latency",
        "Real",
        "calculatedParameter",
        "fixed",
        None,
        "Latency of the estimates: delay_samples sample intervals plus the low-pass group delay "
        "sqrt(2)/(2 pi cutoff) at zero frequency",
        "LATENCY",
        unit="s",
        initial="calculated",
    ),
    Variable(
        "cutoff",
        "Real",
        "calculatedParameter",
        "fixed",
        None,
        "Cut-off of the causal Butterworth low-pass of the inputs (0: none)",
        "CUTOFF",
        unit="Hz",
        initial="calculated",
    ),
    # Integers
    Variable(
        "delay_samples",
        "Integer",
        "calculatedParameter",
        "fixed",
        None,
        "The FIR's advance, samples: the estimates are of the sample this many intervals back",
        "DELAY_SAMPLES",
        initial="calculated",
    ),
    Variable(
        "window_samples",
        "Integer",
        "calculatedParameter",
        "fixed",
        None,
        "Samples the FIR window holds (2 delay_samples + 1): valid from this many samples on",
        "WINDOW_SAMPLES",
        initial="calculated",
    ),
    # Booleans
    Variable(
        "torsion",
        "Boolean",
        "parameter",
        "fixed",
        False,
        "Torsion: the top torque and angular velocity reconstructed too; fixed by the build (the resource's)",
        "TORSION",
    ),
    Variable(
        "valid",
        "Boolean",
        "output",
        "discrete",
        None,
        "False while the window fills (the first window_samples - 1 samples): the estimates are then 0",
        "VALID",
        initial="calculated",
    ),
)
