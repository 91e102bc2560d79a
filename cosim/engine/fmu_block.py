"""FMI 2.0 and FMI 3.0 co-simulation FMUs as blocks, through fmpy's ``FMU2Slave`` and ``FMU3Slave``.

An :class:`FmuImage` is one ``.fmu`` extracted once and its model description read
once; it keeps idle slave instances for reuse (``reset`` between runs) and frees
them and removes its temporary folder when closed, or when the process exits.
:func:`fmu_image` caches images per process, so a sweep worker extracts each FMU
once however many runs it does.

:class:`FMUBlock` drives one instance: start values (parameters and input start
values) are applied before initialization; connected inputs are set before each
``doStep`` through pre-built ctypes arrays (no per-step allocation), calling the
library's functions directly. Any FMU: the plant, the observer, a signal source; its
ports are named after its variables or, through a mapping, as the blocks around it
expect, and its outputs may be Real, Integer or Boolean variables (read as floats). A
delay block (the plant) sees its start values only during initialization, so a scenario
sets an input's start value to the level the FMU should start from; a Gauss-Seidel block
(``delay=False``, the observer) is initialized with its inputs' values at t0. An input
nothing is connected to keeps its start value over the run (the block's
``start_values``, else the model description's; the master warns which it holds).

Input interpolation. An FMI 2 FMU that declares ``canInterpolateInputs`` can take
the time derivatives of its Real inputs at the start of a step
(``fmi2SetRealInputDerivatives``) and use the input polynomial over the step instead
of a held value; the block then passes the derivatives the master latched with the
inputs (:mod:`cosim.engine.block`; the sources know theirs analytically, other
outputs give 0, a held input). FMI 3.0 Co-Simulation has no input derivatives (it
replaced them by intermediate updates, which the DrillString FMU does not provide):
its inputs are held over each step.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import logging
import shutil
from collections.abc import Mapping, Sequence
from ctypes import byref
from multiprocessing.util import Finalize
from pathlib import Path

from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2True,
)
from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64, fmi3True
from fmpy.logging import addLoggerProxy

from cosim.engine.block import Block, Port

StartValue = float | int | bool
_LOG = logging.getLogger("cosim.fmu")
#: fmi2Status and fmi3Status: OK, warning, then failures (discard, error, fatal).
_WARNING = 1
#: The variable types a block sets or reads, per FMI version: (real, integer, boolean).
_TYPES = {2: ("Real", "Integer", "Boolean"), 3: ("Float64", "Int32", "Boolean")}

Slave = FMU2Slave | FMU3Slave


class FmuImage:
    """An extracted FMI 2.0 or 3.0 co-simulation FMU with a pool of idle instances."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path).resolve()
        self.model_description = read_model_description(str(self.path))
        version = {"2.0": 2, "3.0": 3}.get(self.model_description.fmiVersion)
        if version is None or self.model_description.coSimulation is None:
            raise ValueError(f"{self.path}: not an FMI 2.0 or 3.0 co-simulation FMU")
        #: 2 or 3.
        self.fmi_version = version
        #: The FMU takes input derivatives (FMI 2 canInterpolateInputs; never in FMI 3.0).
        self.can_interpolate_inputs = version == 2 and bool(self.model_description.coSimulation.canInterpolateInputs)
        self.real_type, self.integer_type, self.boolean_type = _TYPES[version]
        self.variables = {v.name: v for v in self.model_description.modelVariables}
        self.unzipdir = extract(str(self.path))
        self._idle: list[Slave] = []
        self._created = 0
        #: Messages of status warning or worse per instance name, since the instance was last acquired.
        self.messages: dict[str, list[str]] = {}
        self._callbacks = _callbacks(functools.partial(_log, self.messages)) if version == 2 else None
        # the callbacks go along so that they outlive the instances that may call them
        self._finalizer = Finalize(self, _close, args=(self._idle, self.unzipdir, self._callbacks), exitpriority=10)

    def variable(self, name: str, causalities: Sequence[str] = ()):
        """The model variable ``name``; ``causalities`` restricts the allowed causality."""
        v = self.variables.get(name)
        if v is None:
            raise ValueError(f"{self.path.name}: no variable '{name}'")
        if causalities and v.causality not in causalities:
            raise ValueError(
                f"{self.path.name}: variable '{name}' has causality {v.causality}, allowed {', '.join(causalities)}"
            )
        return v

    def acquire(self) -> Slave:
        """An instantiated slave in the 'instantiated' state (a reset idle one, or a new one)."""
        if self._idle:
            slave = self._idle.pop()
        else:
            md = self.model_description
            self._created += 1
            name = f"{md.coSimulation.modelIdentifier}_{self._created}"
            kind = FMU2Slave if self.fmi_version == 2 else FMU3Slave
            slave = kind(
                guid=md.guid,
                unzipDirectory=self.unzipdir,
                modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName=name,
            )
            if self.fmi_version == 2:
                slave.instantiate(callbacks=self._callbacks)
            else:  # FMI 3 messages carry no instance name: one logger per instance (the slave keeps it)
                slave.instantiate(logMessage=functools.partial(_log3, self.messages, name))
        self.messages[slave.instanceName] = []
        return slave

    def failure(self, slave: Slave, what: str) -> RuntimeError:
        """An error for a failed call on ``slave``, with the FMU's last message."""
        messages = self.messages.get(slave.instanceName) or ["no message from the FMU"]
        return RuntimeError(f"{what}: {messages[-1]}")

    def release(self, slave: Slave, healthy: bool = True) -> None:
        """Terminate and reset a healthy ``slave`` for reuse; free it if it failed or the FMU refuses."""
        if healthy:
            try:
                slave.terminate()
                slave.reset()
            except FMICallException:
                healthy = False
        if healthy:
            self._idle.append(slave)
        else:
            _free(slave)

    def close(self) -> None:
        self._finalizer()


def _free(slave: Slave) -> None:
    # nothing more can be done with an instance that fails to free itself
    with contextlib.suppress(Exception):
        slave.freeInstance()


def _close(idle: list[Slave], unzipdir: str, callbacks: fmi2CallbackFunctions | None) -> None:
    while idle:
        _free(idle.pop())
    shutil.rmtree(unzipdir, ignore_errors=True)


_IMAGES: dict[tuple[str, float], FmuImage] = {}


def fmu_image(path: str | Path) -> FmuImage:
    """The process-wide image of the FMU file at ``path`` (re-extracted if the file changed)."""
    p = Path(path).resolve()
    key = (str(p), p.stat().st_mtime)
    if key not in _IMAGES:
        _IMAGES[key] = FmuImage(p)
    return _IMAGES[key]


class FMUBlock(Block):
    """An FMU as a block: ``inputs`` (Real inputs) and ``outputs`` (variables of any causality: Real, Integer
    or Boolean, the last two read as floats, a Boolean 1.0 or 0.0) by FMU variable name, each a port of that
    name; or, as mappings port name -> FMU variable name, ports named as the blocks around it expect.

    ``start_values`` maps parameter and input names to values (Real, Integer or
    Boolean variables; FMI 3: Float64, Int32, Boolean), applied before every
    initialization.

    ``delay`` (default True): the FMU's inputs over a step are the values at the
    step's start, as in fmpy's ``simulate_fmu``, and connections into it break
    cycles; during initialization it sees its start values. False gives classic
    Gauss-Seidel coupling: the FMU steps after the blocks feeding it and takes
    their values already advanced to t + h, and it is initialized with their
    values at t0 (its connected inputs are set in initialization mode).

    ``feedthrough`` (implies ``delay`` False): an FMU whose outputs at a communication point
    depend directly on its inputs there (a sampled observer: the inputs set at t are the
    sample of t, and the next ``doStep`` commits it). It steps after the blocks feeding it
    and is initialized with their values at t0, like a Gauss-Seidel block; each step is
    ``doStep(t, h)`` on the inputs of t, then the inputs at t + h are set and the outputs
    at t + h read, which take them in.

    ``input_derivatives``: highest order of the inputs' time derivatives passed at each
    step (fmi2SetRealInputDerivatives); default 1 for a delay block of an FMU that can
    interpolate inputs, else 0 (held inputs); 0 turns it off. Orders above 1 need an FMU
    that accepts them (FMI 2 does not declare the highest order; DrillString takes 2).
    """

    def __init__(
        self,
        name: str,
        fmu: str | Path | FmuImage,
        inputs: Sequence[str] | Mapping[str, str] = (),
        outputs: Sequence[str] | Mapping[str, str] = (),
        start_values: Mapping[str, StartValue] | None = None,
        delay: bool = True,
        input_derivatives: int | None = None,
        feedthrough: bool = False,
    ) -> None:
        self.feedthrough = feedthrough
        self.delay = delay and not feedthrough
        self.image = fmu if isinstance(fmu, FmuImage) else fmu_image(fmu)
        inputs, outputs = _port_variables(inputs), _port_variables(outputs)
        in_vars = [self._real(n) for n in inputs.values()]
        out_vars = [self.image.variable(n) for n in outputs.values()]
        super().__init__(
            name,
            [Port(port, _unit(v)) for port, v in zip(inputs, in_vars, strict=True)],
            [Port(port, _unit(v)) for port, v in zip(outputs, out_vars, strict=True)],
        )
        #: The FMU variable behind each input port and each output port, in port order.
        self.input_variables: tuple[str, ...] = tuple(inputs.values())
        self.output_variables: tuple[str, ...] = tuple(outputs.values())
        self._outputs = _OutputReader(self.image, out_vars)
        self.input_derivative_order = self._derivative_order(input_derivatives) if in_vars else 0
        n_in, order = len(in_vars), self.input_derivative_order
        self._vr_in = (ctypes.c_uint * n_in)(*[v.valueReference for v in in_vars])
        self.u = (ctypes.c_double * n_in)()
        self.y = self._outputs.y
        # du[k] views the k-th block of one array handed whole to fmi2SetRealInputDerivatives.
        self._du = (ctypes.c_double * (n_in * order))()
        self.du = [
            (ctypes.c_double * n_in).from_buffer(self._du, k * n_in * ctypes.sizeof(ctypes.c_double))
            for k in range(order)
        ]
        self._vr_du = (ctypes.c_uint * (n_in * order))(*(list(self._vr_in) * order))
        self._order_du = (ctypes.c_int * (n_in * order))(*[k + 1 for k in range(order) for _ in range(n_in)])
        self.start_values: dict[str, StartValue] = {}
        self.set_start_values(start_values or {})
        self._slave: Slave | None = None

    @property
    def interpolates_inputs(self) -> bool:
        """The inputs follow their derivatives over each step (else they are held)."""
        return self.input_derivative_order > 0

    def _derivative_order(self, requested: int | None) -> int:
        image = self.image
        if requested is None:
            return 1 if image.can_interpolate_inputs and self.delay else 0
        if requested != int(requested) or requested < 0:
            raise ValueError(f"block '{self.name}': input_derivatives = {requested!r}: allowed an integer >= 0")
        if requested > 0 and not image.can_interpolate_inputs:
            why = (
                "FMI 3.0 co-simulation has no input derivatives"
                if image.fmi_version == 3
                else "its canInterpolateInputs is false"
            )
            raise ValueError(
                f"block '{self.name}': input_derivatives = {requested}: {image.path.name} cannot "
                f"interpolate inputs ({why}); allowed 0"
            )
        if requested > 0 and not self.delay:
            raise ValueError(
                f"block '{self.name}': input_derivatives = {requested} needs delay = True "
                "(derivatives describe the inputs from the step's start on); allowed 0"
            )
        return int(requested)

    def _real(self, name: str):
        v = self.image.variable(name, ("input",))
        if v.type != self.image.real_type:
            raise ValueError(
                f"{self.image.path.name}: variable '{name}' is {v.type}, a block port must be {self.image.real_type}"
            )
        return v

    def input_default(self, index: int) -> float | None:
        """Input ``index``'s start value (its unit): the block's ``start_values``, else the model description's
        (None if it has none)."""
        name = self.input_variables[index]
        start = self.start_values.get(name, self.image.variables[name].start)
        return None if start is None else float(start)

    def set_start_values(self, values: Mapping[str, StartValue]) -> None:
        """Add or replace start values (parameters or inputs) used from the next initialization on."""
        for name in values:
            v = self.image.variable(name, ("parameter", "input"))
            if v.type not in _TYPES[self.image.fmi_version]:
                raise ValueError(f"{self.image.path.name}: cannot set {v.type} variable '{name}'")
        self.start_values.update(values)

    def initialize(self, t0: float) -> None:
        image = self.image
        slave = self._slave = image.acquire()
        self._healthy = True
        setters = (
            (image.real_type, slave.setReal if image.fmi_version == 2 else slave.setFloat64),
            (image.integer_type, slave.setInteger if image.fmi_version == 2 else slave.setInt32),
            (image.boolean_type, slave.setBoolean),
        )
        try:
            if image.fmi_version == 2:
                slave.setupExperiment(startTime=t0)
            for kind, setter in setters:
                names = [n for n in self.start_values if image.variables[n].type == kind]
                if names:
                    setter([image.variables[n].valueReference for n in names], [self.start_values[n] for n in names])
            if not self.delay and len(self.u):  # Gauss-Seidel: the inputs at t0, which the master has copied
                setters[0][1](list(self._vr_in), list(self.u))
            if image.fmi_version == 2:
                slave.enterInitializationMode()
            else:
                slave.enterInitializationMode(startTime=t0)
            slave.exitInitializationMode()
        except FMICallException as e:
            self._healthy = False
            raise image.failure(slave, f"block '{self.name}': {e}") from None
        ctypes.memset(self._du, 0, ctypes.sizeof(self._du))  # derivatives no source gives stay 0
        # The hot path calls the library's functions directly (fmpy's wrappers add a Python
        # call and a logging check per call, about 2 us), through handles without argument
        # conversion that take ready ctypes objects (0.4 us a call instead of 0.8), and
        # checks the status itself.
        self._component = ctypes.c_void_p(slave.component)
        dll = slave.dll
        self._n_in, self._n_du = (ctypes.c_size_t(len(a)) for a in (self.u, self._du))
        self._read_outputs = self._outputs.bind(dll)
        self._any_in, self._any_du = len(self.u) > 0, len(self._du) > 0
        self._fmi2 = image.fmi_version == 2
        if self._fmi2:
            self._set_real = _raw(dll, "fmi2SetReal")
            self._set_derivatives = _raw(dll, "fmi2SetRealInputDerivatives")
            self._do_step = _raw(dll, "fmi2DoStep", ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int)
        else:
            self._set_real = _raw(dll, "fmi3SetFloat64")
            self._do_step = _raw(
                dll,
                "fmi3DoStep",
                ctypes.c_void_p,
                ctypes.c_double,
                ctypes.c_double,
                fmi3Boolean,
                *[ctypes.POINTER(fmi3Boolean)] * 3,
                ctypes.POINTER(fmi3Float64),
            )
            # doStep's results: eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime
            self._terminate = fmi3Boolean()
            self._step_results = (
                ctypes.pointer(fmi3Boolean()),
                ctypes.pointer(self._terminate),
                ctypes.pointer(fmi3Boolean()),
                ctypes.pointer(fmi3Float64()),
            )
        status = self._read_outputs(self._component)
        if status > _WARNING:
            self._healthy = False
            raise image.failure(slave, f"block '{self.name}': status {status} reading the outputs at t = {t0!r} s")

    def step(self, t: float, h: float) -> None:
        c = self._component
        if self.feedthrough:
            status = self._do_step_once(c, t, h)
            status = max(status, self._set_inputs(c), self._read_outputs(c))
        elif self._fmi2:
            status = self._set_real(c, self._vr_in, self._n_in, self.u) if self._any_in else 0
            if self._any_du:
                status = max(status, self._set_derivatives(c, self._vr_du, self._n_du, self._order_du, self._du))
            status = max(status, self._do_step(c, t, h, fmi2True), self._read_outputs(c))
        else:
            status = max(self._set_inputs(c), self._do_step_once(c, t, h), self._read_outputs(c))
        if status > _WARNING or (not self._fmi2 and self._terminate.value):
            self._fail_step(status, t)

    def _set_inputs(self, c: ctypes.c_void_p) -> int:
        """Set the inputs ``u``; the status (0 without inputs)."""
        if not self._any_in:
            return 0
        if self._fmi2:
            return self._set_real(c, self._vr_in, self._n_in, self.u)
        return self._set_real(c, self._vr_in, self._n_in, self.u, self._n_in)

    def _do_step_once(self, c: ctypes.c_void_p, t: float, h: float) -> int:
        """``doStep(t, h)``; its status."""
        if self._fmi2:
            return self._do_step(c, t, h, fmi2True)
        return self._do_step(c, t, h, fmi3True, *self._step_results)

    def _fail_step(self, status: int, t: float) -> None:
        """The error of a step from ``t`` (s) that returned ``status`` or in which an FMI 3 FMU asked to terminate."""
        if not self._fmi2 and self._terminate.value:
            status = max(status, _WARNING + 1)
            self.image.messages[self._slave.instanceName].append("the FMU asked to terminate the simulation")
        self._healthy = False
        raise self.image.failure(self._slave, f"block '{self.name}': status {status} in the step from t = {t!r} s")

    def finalize(self) -> None:
        if self._slave is not None:
            self.image.release(self._slave, self._healthy)
            self._slave = None


def _port_variables(ports: Sequence[str] | Mapping[str, str]) -> dict[str, str]:
    """Port name -> FMU variable name: a mapping as given, a sequence of names each its own port."""
    return dict(ports) if isinstance(ports, Mapping) else {name: name for name in ports}


#: The getter of each variable type an output may have, per FMI version: (function, its ctypes value type).
_GETTERS = {
    2: {
        "Real": ("fmi2GetReal", ctypes.c_double),
        "Integer": ("fmi2GetInteger", ctypes.c_int),
        "Boolean": ("fmi2GetBoolean", ctypes.c_int),
    },
    3: {
        "Float64": ("fmi3GetFloat64", ctypes.c_double),
        "Int32": ("fmi3GetInt32", ctypes.c_int32),
        "Boolean": ("fmi3GetBoolean", ctypes.c_bool),
    },
}


class _OutputReader:
    """Reads a block's output variables into ``y`` (a float per port): one getter call per variable type.

    Real outputs alone (the plant) are read straight into ``y``; with Integer or Boolean outputs each type
    goes into a buffer of its own and is copied into ``y`` at its ports (a Boolean as 1.0 or 0.0)."""

    def __init__(self, image: FmuImage, variables: Sequence) -> None:
        getters = _GETTERS[image.fmi_version]
        for v in variables:
            if v.type not in getters:
                raise ValueError(
                    f"{image.path.name}: variable '{v.name}' is {v.type}, a block output must be one of "
                    f"{', '.join(getters)}"
                )
        self.y = (ctypes.c_double * len(variables))()
        self._fmi3 = image.fmi_version == 3
        self._groups = []
        for kind, (function, value_type) in getters.items():
            ports = [i for i, v in enumerate(variables) if v.type == kind]
            if not ports:
                continue
            direct = kind == image.real_type and len(ports) == len(variables)
            buffer = self.y if direct else (value_type * len(ports))()
            references = (ctypes.c_uint * len(ports))(*[variables[i].valueReference for i in ports])
            self._groups.append((function, references, ctypes.c_size_t(len(ports)), buffer, None if direct else ports))

    def bind(self, dll: ctypes.CDLL):
        """The function ``read(component) -> status`` on the library ``dll`` of an instance."""
        calls = [(_raw(dll, function), *rest) for function, *rest in self._groups]
        y, fmi3 = self.y, self._fmi3

        def read(component: ctypes.c_void_p) -> int:
            status = 0
            for get, references, n, buffer, ports in calls:
                status = max(
                    status, get(component, references, n, buffer, n) if fmi3 else get(component, references, n, buffer)
                )
                if ports is not None:
                    for k, i in enumerate(ports):
                        y[i] = float(buffer[k])
            return status

        return read


def _raw(dll: ctypes.CDLL, name: str, *argtypes):
    """A handle on the library's function ``name`` returning a status, with the given argument
    types only (none: the caller passes ctypes objects of the right types)."""
    function = dll._FuncPtr((name, dll))
    function.restype = ctypes.c_int
    if argtypes:
        function.argtypes = argtypes
    return function


def _log(
    messages: dict[str, list[str]], component, instance: bytes, status: int, category: bytes, message: bytes
) -> None:
    """FMI 2 logger: keeps warnings and errors in ``messages``; warnings also go to the ``cosim.fmu`` logger.

    Errors are not logged: they reach the caller in the exception of the failed call.
    """
    _keep(messages, instance.decode(), status, message)


def _log3(messages: dict[str, list[str]], name: str, environment, status: int, category: bytes, message: bytes) -> None:
    """FMI 3 logger of the instance ``name``: as :func:`_log`."""
    _keep(messages, name, status, message)


def _keep(messages: dict[str, list[str]], name: str, status: int, message: bytes) -> None:
    text = message.decode("utf-8", "replace")
    if status >= _WARNING:
        messages.setdefault(name, []).append(text)
    _LOG.log(logging.WARNING if status == _WARNING else logging.DEBUG, "%s: %s", name, text)


def _callbacks(log) -> fmi2CallbackFunctions:
    """FMI 2 callbacks with ``log`` as logger (fmpy's C proxy formats the variadic message first)."""
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    return callbacks


def _unit(variable) -> str:
    unit = variable.unit or (variable.declaredType.unit if variable.declaredType is not None else None)
    return unit or ""
