"""The block interface of the co-simulation master.

A block has named inputs and outputs, each with an SI unit, and three calls:
``initialize(t0)`` (outputs now hold their values at t0), ``step(t, h)`` (advance
from t to t + h; outputs now hold their values at t + h) and ``finalize()``.

Values live in two flat, fixed-length sequences the master reads and writes in
place: ``block.u`` (inputs, in the order of ``block.inputs``) and ``block.y``
(outputs). Plain lists by default; a block may use any mutable float sequence
(the FMU block uses ctypes arrays handed straight to the FMI calls).

Timing of inputs. By default a block has direct feedthrough: its outputs at t + h
are computed from its inputs at t + h, so it steps after the blocks that feed it
(Gauss-Seidel). A block that declares ``delay = True`` (an FMI co-simulation slave:
its outputs at t + h follow from inputs held over [t, t + h]) reads its inputs at
t, before anyone steps; connections into it therefore impose no order and break
cycles through it. FMU blocks declare a delay by default (``FMUBlock(delay=False)``
couples them in classic Gauss-Seidel fashion instead; ``FMUBlock(feedthrough=True)`` is a
direct-feedthrough FMU, the observer, which takes the inputs of t + h after its step).

Time derivatives. A block may also give the time derivatives of its outputs,
``dy[k - 1][j]`` the k-th derivative of output j (unit/s^k, at the same time as ``y``,
from the right), up to ``output_derivative_order`` (the sources know them
analytically). A delay block that can use its inputs' derivatives over a step (an
FMI 2 FMU that can interpolate inputs) declares ``input_derivative_order`` and holds
them in ``du``; the master copies the derivatives it has (the source's order or the
block's, whichever is lower) with the values at t, and leaves the others at 0.

Unconnected inputs. An input nothing is connected to is an error at wiring time, unless
the block gives it a value of its own (:meth:`Block.input_default`: an FMU's start
value); the master then holds it at that value over the run and warns which inputs
it holds.
"""

from __future__ import annotations

from collections.abc import MutableSequence, Sequence
from dataclasses import dataclass

from cosim.io.signals import unit


@dataclass(frozen=True)
class Port:
    """A named input or output carrying one real value in the given SI unit ("" = dimensionless)."""

    name: str
    unit: str = ""


def signal_ports(names: Sequence[str]) -> list[Port]:
    """Ports of the registered signals ``names`` (:mod:`cosim.io.signals`), each in its registered unit."""
    return [Port(name, unit(name)) for name in names]


class Block:
    """Base class: stores name and ports, allocates ``u`` and ``y``; subclasses implement ``step``."""

    #: True when the outputs at t + h depend only on the inputs up to t (see the module docstring).
    delay: bool = False
    #: Highest order of the outputs' time derivatives kept in ``dy`` (0: none).
    output_derivative_order: int = 0
    #: Set by the master for its run: the orders of ``dy`` it reads (a block may skip the others).
    output_derivatives_used: int = 0
    #: Highest order of the inputs' time derivatives the block takes in ``du`` (0: none; delay blocks only).
    input_derivative_order: int = 0
    #: Values the block keeps per communication point (a recorder: its inputs and the time), 8 bytes each.
    values_per_step: int = 0

    def __init__(self, name: str, inputs: Sequence[Port] = (), outputs: Sequence[Port] = ()) -> None:
        self.name = name
        self.inputs: tuple[Port, ...] = tuple(inputs)
        self.outputs: tuple[Port, ...] = tuple(outputs)
        for kind, ports in (("input", self.inputs), ("output", self.outputs)):
            names = [p.name for p in ports]
            if len(set(names)) != len(names):
                raise ValueError(f"block '{name}': duplicate {kind} names in {names}")
        self.u: MutableSequence[float] = [0.0] * len(self.inputs)
        self.y: MutableSequence[float] = [0.0] * len(self.outputs)
        #: du[k - 1][i], dy[k - 1][j]: k-th time derivatives of input i and output j.
        self.du: list[MutableSequence[float]] = []
        self.dy: list[MutableSequence[float]] = []

    def input_index(self, port: str) -> int:
        return _index(self, self.inputs, port, "input")

    def output_index(self, port: str) -> int:
        return _index(self, self.outputs, port, "output")

    def input_default(self, index: int) -> float | None:
        """The value input ``index`` holds when nothing is connected to it (its unit), or None: it must be
        connected (the default)."""
        return None

    def initialize(self, t0: float) -> None:
        """Prepare a run starting at t0 (s); afterwards ``y`` holds the outputs at t0."""

    def step(self, t: float, h: float) -> None:
        """Advance from t to t + h (s); afterwards ``y`` holds the outputs at t + h."""
        raise NotImplementedError

    def finalize(self) -> None:
        """End the run (the block may be initialized again for another run)."""


def _index(block: Block, ports: tuple[Port, ...], name: str, kind: str) -> int:
    for i, p in enumerate(ports):
        if p.name == name:
            return i
    allowed = ", ".join(p.name for p in ports) or "none"
    raise ValueError(f"block '{block.name}' has no {kind} '{name}': its {kind}s are {allowed}")
