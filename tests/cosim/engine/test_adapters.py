"""Estimator objects as blocks through the adapters."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.engine.adapters import BatchBlock, OnlineBlock
from cosim.engine.block import Port
from cosim.engine.master import Master, connect
from cosim.engine.recorder import Recorder
from cosim.engine.sources import Sine
from estimators.direct import OnlineDirectEstimator
from scenario_helpers import paper_well


def test_online_estimator_as_an_online_block():
    """A bit trajectory satisfying the bit balance exactly: the online estimator in a block finds eps, and a
    new run starts afresh."""
    well, eps = paper_well(), 57e6
    estimator = OnlineDirectEstimator(well, 1e-3, window=1.0)
    cutting = well.bit.radius * well.bit.zeta * eps / well.bit.omega
    velocity = Sine("v", 0.02, 0.005, 1.0, unit="m/s")
    force = OnlineBlock(
        "force",
        Stateless(lambda v, a: well.bha.mass * a + cutting * v + well.bit.friction_weight - well.bha_weight()),
        [Port("v", "m/s"), Port("a", "m/s^2")],
        [Port("force", "N")],
    )
    acceleration = OnlineBlock(
        "a", Stateless(lambda t: 0.005 * 2 * np.pi * np.cos(2 * np.pi * t)), [Port("t", "s")], [Port("a", "m/s^2")]
    )
    clock = Ramp("clock")
    online = OnlineBlock("online", estimator, [Port("force", "N"), Port("v", "m/s")], [Port("eps", "Pa")])
    rec = Recorder("rec", [Port("eps", "Pa")])
    master = Master(
        [online, force, acceleration, clock, velocity, rec],
        connect(
            ("clock.value", "a.t"),
            ("v.value", "force.v"),
            ("a.a", "force.a"),
            ("force.force", "online.force"),
            ("v.value", "online.v"),
            ("online.eps", "rec.eps"),
        ),
        step=1e-3,
    )
    master.run(4.0)
    assert rec.data()["eps"][-1] == pytest.approx(eps, rel=1e-3)
    master.run(0.01)  # a new run starts from an empty window again
    assert np.isnan(rec.data()["eps"]).all()


class Stateless:
    """A function of the inputs as an online estimator (:class:`estimators.online.OnlineEstimator`): nothing to
    reset."""

    def __init__(self, function) -> None:
        self.update = function

    def reset(self) -> Stateless:
        return self


class Ramp(Sine):
    """value(t) = t."""

    def __init__(self, name: str) -> None:
        super().__init__(name, 0.0, 0.0, 1.0, unit="s")

    def value(self, t: float) -> float:
        return t


def test_batch_block_hands_the_record_to_the_function():
    source = Sine("s", 1.0, 2.0, 5.0, unit="N")
    batch = BatchBlock("mean", lambda t, force: (t[-1], float(np.mean(force))), [Port("force", "N")])
    Master([source, batch], connect(("s.value", "mean.force")), step=1e-3).run(1.0)
    end, mean = batch.result()
    assert end == pytest.approx(1.0) and mean == pytest.approx(1.0, abs=1e-3)


def test_several_outputs():
    block = OnlineBlock("two", Stateless(lambda x: (x, 2 * x)), [Port("x")], [Port("a"), Port("b")])
    block.u[0] = 3.0
    block.initialize(0.0)
    assert block.y == [3.0, 6.0]
