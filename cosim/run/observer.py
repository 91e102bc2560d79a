"""The Observer FMU of a scenario (``drillcosim fmu build-observer``): the scenario's streaming
reconstruction (:class:`estimators.reconstruction.streaming.StreamingReconstructor`, as
``[estimators.streaming]`` and the run would build it: the well, the communication step as the
sample interval, the cut-off, the kernel grid, torsion) shipped in ``resources/observer.bin``
(:mod:`fmu_models.observer.resource`) of an FMU built from ``fmu_models/observer/``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from cosim.scenarios.loader import Scenario
from estimators.reconstruction.streaming import StreamingReconstructor


def observer_reconstructor(scenario: Scenario) -> StreamingReconstructor:
    """The scenario's streaming reconstruction, reset (its FIR matrix and filter built); a scenario without
    ``[estimators.streaming]`` or with side friction is refused (the reconstruction is linear)."""
    settings = scenario.estimators.streaming
    if settings is None:
        raise ValueError(
            "[estimators.streaming]: the scenario has none (allowed: a scenario with it; its cutoff and "
            "kernel_cells set the observer)"
        )
    return StreamingReconstructor(
        scenario.well, scenario.step, settings.kernel_cells, settings.cutoff, scenario.torsion
    ).reset()


def observer_resource(reconstructor: StreamingReconstructor) -> bytes:
    """``resources/observer.bin`` of a reset streaming reconstruction."""
    from fmu_models.observer.resource import encode

    return encode(
        sample_interval=reconstructor.dt_,
        delay=reconstructor.delay_,
        gravity=reconstructor.gravity_,
        cutoff=reconstructor.cutoff_,
        latency=reconstructor.latency_,
        sos=reconstructor.sos_,
        zi=reconstructor.zi_,
        weights=reconstructor.weights_,
    )


def observer_fmu(scenario: Scenario, output: str | Path | None = None, fmi_version: int = 2) -> Path:
    """The scenario's Observer FMU (FMI 2.0, or 3.0), built and cached; copied to ``output`` when given."""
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
        start_values={"sample_interval": reconstructor.dt_, "torsion": bool(scenario.torsion)},
        model=model,
        resources={RESOURCE_NAME: observer_resource(reconstructor)},
    )


def build_observer_fmu(scenario: Scenario, output: str | Path, fmi_version: int = 2, overwrite: bool = False) -> Path:
    """``drillcosim fmu build-observer``: :func:`observer_fmu` written to ``output`` (a file, or a directory that
    exists: the FMU's own name inside it), an existing file only with ``overwrite`` (checked before the build)."""
    from cosim.io.output_dir import output_file
    from fmu_models.build import fmu_name
    from fmu_models.observer.spec import SPEC

    target = Path(output)
    target = output_file(target / fmu_name(fmi_version, SPEC) if target.is_dir() else target, overwrite)
    return observer_fmu(scenario, target, fmi_version)
