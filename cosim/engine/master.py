"""Fixed-step co-simulation master.

Time is t_n = t0 + n h (s), computed from n, never accumulated; each step hands a
block the exact interval [t_n, t_{n+1}]. Order of calls in one step (see
:mod:`cosim.engine.block` for the timing of inputs):

1. copy the outputs at t_n into the inputs of the delay blocks (FMU slaves), with
   their time derivatives where the delay block takes them and the source has them;
2. step the blocks in Gauss-Seidel order: each non-delay block first copies its
   inputs from outputs its upstream blocks have just advanced to t_{n+1}.

The order is a topological sort of the connections into non-delay blocks; a cycle
among them (an algebraic loop) is an error naming its blocks. An input nothing is
connected to is an error naming it, unless its block gives it a value of its own
(:meth:`~cosim.engine.block.Block.input_default`, an FMU input's start value): the
master then holds it at that value and warns (:class:`UnconnectedInputWarning`). The hot loop uses
pre-resolved (destination, index, source, index) tuples and no per-step dicts.
"""

from __future__ import annotations

import math
import sys
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

from tqdm import tqdm

from cosim.engine.block import Block
from cosim.io.signals import same_unit

#: Runs with at least this many steps show a progress bar by default (when stderr is a terminal).
PROGRESS_MIN_STEPS = 20_000
#: The progress bar is updated this many times per run at most.
_PROGRESS_UPDATES = 100


@dataclass(frozen=True)
class Connection:
    """``source`` output feeds ``target`` input, both written ``"block.port"``."""

    source: str
    target: str


class AlgebraicLoopError(ValueError):
    """A cycle of direct-feedthrough connections."""


class UnconnectedInputWarning(UserWarning):
    """Inputs nothing is connected to, held at their block's own values (an FMU's start values)."""


def connect(*pairs: tuple[str, str]) -> list[Connection]:
    """Connections from ``("block.output", "block.input")`` pairs."""
    return [Connection(s, t) for s, t in pairs]


class Master:
    """Runs ``blocks`` wired by ``connections`` with communication step ``step`` (s) from ``start_time`` (s)."""

    def __init__(
        self, blocks: Sequence[Block], connections: Sequence[Connection], step: float, start_time: float = 0.0
    ) -> None:
        if not (math.isfinite(step) and step > 0.0):
            raise ValueError(f"communication step = {step!r} s: allowed a finite value > 0")
        self.blocks: dict[str, Block] = {}
        for b in blocks:
            if b.name in self.blocks:
                raise ValueError(f"two blocks are named '{b.name}'")
            self.blocks[b.name] = b
        self.step_size = float(step)
        self.start_time = float(start_time)
        self._links = [self._resolve(c) for c in connections]
        targets = [(dst.name, i) for dst, i, _, _ in self._links]
        for key in targets:
            if targets.count(key) > 1:
                raise ValueError(f"input '{key[0]}.{self.blocks[key[0]].inputs[key[1]].name}' has several sources")
        #: The inputs nothing is connected to, as (block, input index): held at the block's value for them.
        self.unconnected = self._unconnected(set(targets))
        self.order = self._sort()

    def _unconnected(self, connected: set[tuple[str, int]]) -> list[tuple[Block, int]]:
        """The inputs outside ``connected``: an error if any has no value of its own, else a warning naming them."""
        free = [(b, i) for b in self.blocks.values() for i in range(len(b.inputs)) if (b.name, i) not in connected]
        needed = [f"{b.name}.{b.inputs[i].name}" for b, i in free if b.input_default(i) is None]
        if needed:
            raise ValueError(
                f"input{'s' if len(needed) > 1 else ''} {', '.join(needed)} not connected: connect a "
                "source to each (only inputs with a value of their own, an FMU's start values, may "
                "stay unconnected)"
            )
        if free:
            held = ", ".join(
                f"{b.name}.{b.inputs[i].name} = {b.input_default(i):g} {b.inputs[i].unit}".rstrip() for b, i in free
            )
            warnings.warn(
                f"inputs not connected, held at their start values: {held}", UnconnectedInputWarning, stacklevel=3
            )
        return free

    def _resolve(self, c: Connection) -> tuple[Block, int, Block, int]:
        src, out = self._split(c.source)
        dst, inp = self._split(c.target)
        i, j = dst.input_index(inp), src.output_index(out)
        if not same_unit(dst.inputs[i].unit, src.outputs[j].unit):
            raise ValueError(
                f"connection {c.source} -> {c.target}: unit '{src.outputs[j].unit}' "
                f"does not match '{dst.inputs[i].unit}'"
            )
        return dst, i, src, j

    def _split(self, ref: str) -> tuple[Block, str]:
        name, sep, port = ref.partition(".")
        if not sep or name not in self.blocks:
            raise ValueError(f"'{ref}': expected 'block.port' with block one of {', '.join(self.blocks)}")
        return self.blocks[name], port

    def _sort(self) -> list[Block]:
        """Topological order of the feedthrough connections (Kahn), stable in the given block order."""
        upstream: dict[str, set[str]] = {name: set() for name in self.blocks}
        for dst, _, src, _ in self._links:
            if not dst.delay and src.name != dst.name:
                upstream[dst.name].add(src.name)
            elif not dst.delay:
                raise AlgebraicLoopError(f"algebraic loop: block '{dst.name}' feeds itself")
        order: list[Block] = []
        done: set[str] = set()
        while len(order) < len(self.blocks):
            ready = [n for n in self.blocks if n not in done and upstream[n] <= done]
            if not ready:
                stuck = [n for n in self.blocks if n not in done]
                raise AlgebraicLoopError(
                    f"algebraic loop among blocks {', '.join(stuck)}: break it with a block that declares a delay"
                )
            order.extend(self.blocks[n] for n in ready)
            done.update(ready)
        return order

    def n_steps(self, duration: float) -> int:
        """Number of steps covering ``duration`` (s), which must be a whole number of steps."""
        n = round(duration / self.step_size)
        if n < 1 or not math.isclose(n * self.step_size, duration, rel_tol=1e-9, abs_tol=1e-12):
            raise ValueError(f"duration = {duration!r} s: allowed a positive multiple of the step {self.step_size} s")
        return n

    def record_bytes(self, duration: float) -> int:
        """Bytes the blocks keep over a run of ``duration`` (s): 8 per value, ``values_per_step`` values a block
        at every communication point (the recorders)."""
        return 8 * (self.n_steps(duration) + 1) * sum(b.values_per_step for b in self.blocks.values())

    def run(self, duration: float, progress: bool | None = None) -> None:
        """Initialize every block, advance ``duration`` (s), finalize every block (also on errors)."""
        n = self.n_steps(duration)
        if progress is None:
            progress = n >= PROGRESS_MIN_STEPS and sys.stderr.isatty()
        t0 = self.start_time
        for b in self.order:
            b.output_derivatives_used = max(
                [
                    min(dst.input_derivative_order, src.output_derivative_order)
                    for dst, _, src, _ in self._links
                    if src is b and dst.delay
                ],
                default=0,
            )
        for b, i in self.unconnected:
            b.u[i] = b.input_default(i)
        try:
            for b in self.order:
                if not b.delay:
                    self._copy([link for link in self._links if link[0] is b])
                b.initialize(t0)
            self._advance(n, progress)
        finally:
            for b in self.order:
                b.finalize()

    @staticmethod
    def _copy(links: list[tuple[Block, int, Block, int]]) -> None:
        for dst, i, src, j in links:
            dst.u[i] = src.y[j]

    def _advance(self, n_total: int, progress: bool) -> None:
        latch = [(dst.u, i, src.y, j) for dst, i, src, j in self._links if dst.delay]
        latch += [
            (dst.du[k], i, src.dy[k], j)
            for dst, i, src, j in self._links
            if dst.delay
            for k in range(min(dst.input_derivative_order, src.output_derivative_order))
        ]
        plan = [
            (b.step, [(dst.u, i, src.y, j) for dst, i, src, j in self._links if dst is b and not b.delay])
            for b in self.order
        ]
        t0, h = self.start_time, self.step_size
        chunk = max(1, n_total // _PROGRESS_UPDATES) if progress else n_total
        with tqdm(total=n_total, unit="step", disable=not progress) as bar:
            for start in range(0, n_total, chunk):
                stop = min(start + chunk, n_total)
                t = t0 + start * h
                for n in range(start + 1, stop + 1):
                    t_next = t0 + n * h
                    dt = t_next - t
                    for du, i, sy, j in latch:
                        du[i] = sy[j]
                    for step, copies in plan:
                        for du, i, sy, j in copies:
                            du[i] = sy[j]
                        step(t, dt)
                    t = t_next
                bar.update(stop - start)
