"""The ``[estimators]`` section of a scenario: which of the paper's estimators run beside the FMU.

Each sub-table turns one estimator on; an absent sub-table leaves it off, and a scenario
without ``[estimators]`` runs the simulator and the sensors only. SI units.

``[estimators.streaming]``: the streaming bit-state reconstruction (paper section 4, online:
one sample in, one estimate out, latency = the travel time rounded up + the low-pass's
group delay). Keys ``cutoff`` (Hz of the causal 2nd-order Butterworth low-pass of the
measured top signals; ``"auto"`` = 1 / travel time, the default; 0 = none),
``kernel_cells`` (the backstepping kernel grid, default 500) and ``component``: ``"python"``
(the default: :class:`cosim.run.blocks.reconstruction.ReconstructionBlock`) or ``"fmu"`` (the
observer FMU built for the scenario's well with these settings, FMI 2.0, in its place:
:class:`cosim.run.blocks.observer.ObserverBlock`; the same estimates to round-off).

``[estimators.tracker]``: Algorithm 2 online on the streamed bit estimates (needs
``streaming``): eps by least squares on the last ``window`` seconds (default 10) of the
band-passed bit balance, ``band`` = [low, high] Hz (default [0.3, 3.0]); see
:class:`estimators.direct.OnlineDirectEstimator`.

``[estimators.record]``: the whole record's bit states reconstructed after the run (batch,
the valid window only), with ``smoother`` (``"wiener"``, ``"none"`` or ``"auto"``, the
default: the Wiener smoother unless a cut-off is given, as on the command line), ``cutoff``
(Hz, ``"auto"`` or 0 = none, the default: the zero-phase Butterworth pre-filter, instead of
the smoother) and ``kernel_cells``.

``[estimators.network]``: Algorithm 3 online, the spectral network of ``model`` (a file written by
``drillcosim train-ml``, relative to the scenario file) on a sliding ``window`` of the measured
top signals (s; default: the model's training records' duration, the least it accepts),
updated every ``interval`` seconds (default 1); see
:class:`estimators.spectral_online.SlidingSpectralEstimator`.

``[estimators.calibration]``: the well calibrated from the record before the record estimators
(:class:`estimators.calibration.WellCalibrator`): the record reconstruction and SWD then use the
calibrated well (the streaming estimators run before the record exists, with the scenario's).
Keys ``uncertainty`` (the relative standard deviation of each of the scenario's L, E, rho, A,
k and Mb, default 0.05), ``band`` ([low, high] Hz fitted, default [0.2, 20.0]) and ``settle``
(s skipped at the start for the start-up transient; absent: from the well's slowest mode). The
drive must be periodic (``[input] kind = "prbs"``, whose period is then passed exactly; another
drive's is found from the top force) and the run long enough for the transient and a period.

``[estimators.swd]``: Algorithm 1 on the record of the surface geophones (the paper's 100
receivers) that the true bit force of the last ``window`` seconds (default 10, at least the 3 s
gather plus the travel time at each end) radiates through the rock at the bit over those seconds
(:func:`cosim.run.geophones.recorded_rock`: it must give ``vp`` and ``vs``; a formation change inside them
is refused), with the bit force of the same seconds reconstructed from the measured top signals,
geophone noise at ``snr`` per channel (absent: noise-free).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from cosim.scenarios.schema import Key, SchemaError, number, validate
from estimators.well import Bit

#: What runs the streaming reconstruction: the Python block, or the observer FMU.
COMPONENTS = ("python", "fmu")
_KERNEL_CELLS = Key("integer", low=2, high=100_000, required=False, default=500)
_CUTOFF = Key("cutoff", "Hz", required=False, default="auto")

SCHEMA: dict[str, dict[str, Key]] = {
    "streaming": {
        "cutoff": _CUTOFF,
        "kernel_cells": _KERNEL_CELLS,
        "component": Key("string", choices=COMPONENTS, required=False, default="python"),
    },
    "tracker": {
        "window": number("s", high=1e5, positive=True, required=False, default=10.0),
        "band": Key("numbers", "Hz", 0.0, 1e4, open_low=True, length=(2, 2), required=False, default=[0.3, 3.0]),
    },
    "record": {
        "smoother": Key("string", choices=("auto", "wiener", "none"), required=False, default="auto"),
        "cutoff": Key("cutoff", "Hz", required=False, default=0.0),
        "kernel_cells": _KERNEL_CELLS,
    },
    "network": {
        "model": Key("string"),
        "window": number("s", high=1e5, positive=True, required=False),
        "interval": number("s", high=1e5, positive=True, required=False, default=1.0),
    },
    "swd": {
        "snr": number("", high=1e12, positive=True, required=False),
        "window": number("s", high=1e5, positive=True, required=False, default=10.0),
    },
    "calibration": {
        "uncertainty": number("", high=1.0, positive=True, required=False, default=0.05),
        "band": Key("numbers", "Hz", 0.0, 1e4, open_low=True, length=(2, 2), required=False, default=[0.2, 20.0]),
        "settle": number("s", 0.0, 1e6, required=False),
    },
}


@dataclass(frozen=True)
class Streaming:
    """Streaming reconstruction: low-pass ``cutoff`` (Hz, "auto" or None), ``kernel_cells`` and the
    ``component`` that runs it (one of :data:`COMPONENTS`)."""

    cutoff: float | str | None
    kernel_cells: int
    component: str = "python"


@dataclass(frozen=True)
class Tracker:
    """Algorithm 2 online: ``window`` (s) and ``band`` (Hz, Hz)."""

    window: float
    band: tuple[float, float]


@dataclass(frozen=True)
class RecordReconstruction:
    """The record reconstructed after the run: :class:`estimators.reconstruction.BitReconstructor` keywords."""

    smoother: str | None
    cutoff: float | str | None
    kernel_cells: int

    def options(self) -> dict[str, object]:
        return {"kernel_cells": self.kernel_cells, "cutoff": self.cutoff, "smoother": self.smoother}


@dataclass(frozen=True)
class Network:
    """Algorithm 3 online with the model file ``model`` (absolute path), a sliding ``window`` (s; None: the
    model's training records' duration) and an estimate every ``interval`` s."""

    model: str
    window: float | None
    interval: float


@dataclass(frozen=True)
class Swd:
    """Algorithm 1: geophone noise ``snr`` (None: noise-free), bit force ``window`` (s)."""

    snr: float | None
    window: float


@dataclass(frozen=True)
class Calibration:
    """The well's calibration: :class:`estimators.calibration.WellCalibrator` keywords but the period."""

    uncertainty: float
    band: tuple[float, float]
    settle: float | str

    def options(self) -> dict[str, object]:
        return {"uncertainty": self.uncertainty, "band": self.band, "settle": self.settle}


@dataclass(frozen=True)
class EstimatorSettings:
    """The estimators a scenario runs; None for those it does not."""

    streaming: Streaming | None = None
    tracker: Tracker | None = None
    record: RecordReconstruction | None = None
    network: Network | None = None
    swd: Swd | None = None
    calibration: Calibration | None = None

    @property
    def any(self) -> bool:
        return any(getattr(self, name) is not None for name in SCHEMA)


def validate_estimators(table: object, where: str, base_dir: Path) -> dict:
    """The validated ``[estimators]`` document (defaults filled in, the model path made absolute)."""
    if not isinstance(table, Mapping):
        raise SchemaError(f"{where} must be a table of estimator tables ({', '.join(SCHEMA)})")
    unknown = [k for k in table if k not in SCHEMA]
    if unknown:
        raise SchemaError(f"{where} unknown estimator '{unknown[0]}': allowed {', '.join(SCHEMA)}")
    doc = {name: _validate_one(table[name], name, f"{where[:-1]}.{name}]") for name in SCHEMA if name in table}
    if "tracker" in doc and "streaming" not in doc:
        raise SchemaError(
            f"{where[:-1]}.tracker] needs [estimators.streaming]: the tracker runs on the streamed bit estimates"
        )
    record = doc.get("record", {})
    if record.get("smoother") == "wiener" and record.get("cutoff") not in (None, 0.0):
        raise SchemaError(
            f'{where[:-1]}.record] smoother = "wiener" with cutoff = {record["cutoff"]!r}: '
            "allowed one of them (the smoother measures the noise the low-pass would remove)"
        )
    for name, default in (("tracker", (0.3, 3.0)), ("calibration", (0.2, 20.0))):
        low, high = doc.get(name, {}).get("band", default)
        if not low < high:
            raise SchemaError(f"{where[:-1]}.{name}] band = {[low, high]}: allowed [low, high] with low < high (Hz)")
    if "band" in doc.get("calibration", {}):
        _check_calibration_band(*doc["calibration"]["band"], where)
    if "network" in doc:
        doc["network"]["model"] = str((base_dir / doc["network"]["model"]).resolve())
    return doc


#: The tables of ``[estimators]`` that fit the paper's linear bit law (8) (keys of
#: :data:`estimators.well.LINEAR_LAW_FITS`).
LINEAR_LAW = ("tracker", "network", "calibration")


def check_bit_law(doc: Mapping, bit: Bit, where: str) -> None:
    """Refuse, when the file is read rather than after its run, an estimator of the validated ``[estimators]``
    document ``doc`` that fits the paper's linear bit law (:data:`LINEAR_LAW`) where ``bit`` cuts by another
    (:meth:`estimators.well.Bit.require_linear_law`): the reconstruction and SWD take either law."""
    for name in LINEAR_LAW:
        if name in doc:
            try:
                bit.require_linear_law(name)
            except ValueError as e:
                raise SchemaError(
                    f"{where[:-1]}.{name}]: {e}; leave [estimators.{name}] out, or [bit] law = 'linear'"
                ) from None


def _check_calibration_band(low: float, high: float, where: str) -> None:
    """Refuse, when the file is read rather than after its run, a calibration ``band`` whose low end the calibrator
    would refuse whatever the well (:func:`estimators.calibration.calibrator.highest_low`; imported only for a
    scenario that calibrates, which imports the calibrator anyway)."""
    from estimators.calibration.calibrator import band_allowed, highest_low

    if low > highest_low(high):
        raise SchemaError(f"{where[:-1]}.calibration] band = {[low, high]}: allowed {band_allowed(high)}")


def _validate_one(table: object, name: str, where: str) -> dict:
    schema = SCHEMA[name]
    plain = {k: v for k, v in schema.items() if v.kind != "cutoff"}
    cutoffs = [k for k, v in schema.items() if v.kind == "cutoff"]
    if not isinstance(table, Mapping):
        raise SchemaError(f"{where} must be a table")
    result = validate({k: v for k, v in table.items() if k not in cutoffs}, plain, where)
    for key in cutoffs:
        result[key] = _cutoff(table.get(key, schema[key].default), f"{where} {key}")
    return {k: result[k] for k in schema if k in result}


def _cutoff(value: object, where: str) -> float | str:
    if value == "auto" or (
        isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value) and value >= 0.0
    ):
        return value if value == "auto" else float(value)
    raise SchemaError(f'{where} = {value!r} is out of range: allowed a frequency >= 0 Hz (0 = none) or "auto"')


def estimator_settings(doc: Mapping | None) -> EstimatorSettings:
    """The settings of a validated ``[estimators]`` document (None: no estimators)."""
    if not doc:
        return EstimatorSettings()

    def cutoff(value: float | str) -> float | str | None:
        return None if value == 0.0 else value

    streaming = doc.get("streaming")
    tracker = doc.get("tracker")
    record = doc.get("record")
    swd = doc.get("swd")
    network = doc.get("network")
    calibration = doc.get("calibration")
    return EstimatorSettings(
        streaming=Streaming(cutoff(streaming["cutoff"]), streaming["kernel_cells"], streaming["component"])
        if streaming
        else None,
        tracker=Tracker(tracker["window"], tuple(tracker["band"])) if tracker else None,
        record=RecordReconstruction(
            {"none": None}.get(record["smoother"], record["smoother"]), cutoff(record["cutoff"]), record["kernel_cells"]
        )
        if record
        else None,
        network=Network(network["model"], network.get("window"), network["interval"]) if network else None,
        swd=Swd(swd.get("snr"), swd["window"]) if swd else None,
        calibration=Calibration(
            calibration["uncertainty"], tuple(calibration["band"]), calibration.get("settle", "auto")
        )
        if calibration is not None
        else None,
    )
