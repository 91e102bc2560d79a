"""The Observer FMU of a scenario (``drillcosim fmu build-observer``): the scenario's streaming
reconstruction (:class:`estimators.reconstruction.streaming.StreamingReconstructor`, as
``[estimators.streaming]`` and the run would build it: the well, the communication step as the
sample interval, the cut-off, the kernel grid, torsion; without that table its defaults) shipped in
``resources/observer.bin`` (:mod:`fmu_models.observer.resource`) of an FMU built from ``fmu_models/observer/``.
With ``rock_tracker``, Algorithm 2 online (:class:`estimators.direct.OnlineDirectEstimator`, with
``[estimators.tracker]``'s window and band, or their defaults) goes into the same file: plain least squares,
without the bias compensation the run takes from its sensors' noise (known only once a pilot run gave the
signals' rms).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from cosim.scenarios.estimators import Streaming, Tracker, estimator_settings, validate_estimators
from cosim.scenarios.loader import Scenario
from estimators.direct import OnlineDirectEstimator
from estimators.reconstruction.streaming import StreamingReconstructor


def observer_reconstructor(scenario: Scenario) -> StreamingReconstructor:
    """The scenario's streaming reconstruction, reset (its FIR matrix and filter built): its
    ``[estimators.streaming]`` settings, or their defaults when it has none; a well with side friction is
    refused (the reconstruction is linear)."""
    settings = scenario.estimators.streaming or default_streaming()
    return StreamingReconstructor(
        scenario.well, scenario.step, settings.kernel_cells, settings.cutoff, scenario.torsion
    ).reset()


def default_streaming() -> Streaming:
    """The ``[estimators.streaming]`` settings of an empty table: the scenario schema's defaults."""
    return estimator_settings(validate_estimators({"streaming": {}}, "[estimators]", Path.cwd())).streaming


def observer_tracker(scenario: Scenario) -> OnlineDirectEstimator:
    """The scenario's online rock tracker as the Observer FMU runs it, reset: ``[estimators.tracker]``'s window
    and band (their defaults without the table), plain least squares (no noise model), for the well at the bit's
    speed (:meth:`cosim.scenarios.loader.Scenario.well_at_bit_speed`)."""
    settings = scenario.estimators.tracker or _default_tracker()
    return OnlineDirectEstimator(
        scenario.well_at_bit_speed("tracker"), scenario.step, settings.window, settings.band
    ).reset()


def _default_tracker() -> Tracker:
    doc = validate_estimators({"streaming": {}, "tracker": {}}, "[estimators]", Path.cwd())
    return estimator_settings(doc).tracker


def observer_resource(reconstructor: StreamingReconstructor, tracker: OnlineDirectEstimator | None = None) -> bytes:
    """``resources/observer.bin`` of a reset streaming reconstruction (and a reset rock tracker)."""
    from fmu_models.observer.resource import TrackerTable, encode

    rock = None
    if tracker is not None:
        well = tracker.well
        rock = TrackerTable(
            tracker.window_samples_,
            well.bha.mass,
            well.bit.radius,
            well.bit.zeta,
            well.bit.omega,
            tuple(map(float, tracker.regressor_noise_)),
            tracker.sos_,
        )

    return encode(
        sample_interval=reconstructor.dt_,
        delay=reconstructor.delay_,
        gravity=reconstructor.gravity_,
        cutoff=reconstructor.cutoff_,
        latency=reconstructor.latency_,
        sos=reconstructor.sos_,
        zi=reconstructor.zi_,
        weights=reconstructor.weights_,
        tracker=rock,
    )


def observer_fmu(
    scenario: Scenario, output: str | Path | None = None, fmi_version: int = 2, rock_tracker: bool = False
) -> Path:
    """The scenario's Observer FMU (FMI 2.0, or 3.0; with the online rock tracker), built and cached; copied to
    ``output`` when given."""
    from fmu_models.build import build_fmu
    from fmu_models.observer.spec import SPEC
    from fmu_models.observer.variables import RESOURCE_NAME

    reconstructor = observer_reconstructor(scenario)
    model = dataclasses.replace(
        SPEC, default_experiment=(scenario.start_time, scenario.start_time + scenario.duration, reconstructor.dt_)
    )
    return build_fmu(
        output,
        fmi_version=fmi_version,
        start_values={
            "sample_interval": reconstructor.dt_,
            "torsion": bool(scenario.torsion),
            "rock_tracker": rock_tracker,
        },
        model=model,
        resources={
            RESOURCE_NAME: observer_resource(reconstructor, observer_tracker(scenario) if rock_tracker else None)
        },
    )


def build_observer_fmu(
    scenario: Scenario, output: str | Path, fmi_version: int = 2, overwrite: bool = False, rock_tracker: bool = False
) -> Path:
    """``drillcosim fmu build-observer``: :func:`observer_fmu` written to ``output`` (a file, or a directory that
    exists: the FMU's own name inside it), an existing file only with ``overwrite`` (checked before the build)."""
    from cosim.io.output_dir import output_file
    from fmu_models.build import fmu_name
    from fmu_models.observer.spec import SPEC

    target = Path(output)
    target = output_file(target / fmu_name(fmi_version, SPEC) if target.is_dir() else target, overwrite)
    return observer_fmu(scenario, target, fmi_version, rock_tracker)
