"""The master: ordering, algebraic loops, delays, time keeping, wiring errors."""

from __future__ import annotations

import pytest

from cosim.engine.block import Block, Port
from cosim.engine.master import AlgebraicLoopError, Master, UnconnectedInputWarning, connect
from cosim.engine.recorder import Recorder
from cosim.engine.sources import Constant, Sine


class Gain(Block):
    """y = k u (direct feedthrough), remembers the times it was stepped at."""

    def __init__(self, name: str, k: float = 2.0, delay: bool = False) -> None:
        super().__init__(name, [Port("u", "N")], [Port("y", "N")])
        self.k, self.delay, self.times = k, delay, []

    def initialize(self, t0: float) -> None:
        self.y[0] = self.k * self.u[0]

    def step(self, t: float, h: float) -> None:
        self.times.append((t, h))
        self.y[0] = self.k * self.u[0]


def test_order_follows_connections_not_the_list():
    src = Constant("src", 3.0, "N")
    a, b = Gain("a"), Gain("b")
    m = Master([b, a, src], connect(("a.y", "b.u"), ("src.value", "a.u")), step=0.1)
    assert [x.name for x in m.order] == ["src", "a", "b"]


def test_gauss_seidel_feedthrough_sees_same_step_values():
    src = Sine("src", 0.0, 1.0, 1.0, unit="N")
    a = Gain("a", 2.0)
    rec = Recorder("rec", [Port("y", "N")])
    Master([src, a, rec], connect(("src.value", "a.u"), ("a.y", "rec.y")), step=0.01).run(1.0)
    d = rec.data()
    assert d["y"] == pytest.approx([2.0 * src.value(t) for t in d["t"]], abs=1e-15)


def test_cycle_is_an_error_naming_the_blocks():
    a, b, c = Gain("a"), Gain("b"), Constant("c", 1.0, "N")
    with pytest.raises(AlgebraicLoopError, match="a, b"):
        Master([c, a, b], connect(("a.y", "b.u"), ("b.y", "a.u")), step=0.1)


def test_a_delay_breaks_the_cycle_and_reads_inputs_at_the_step_start():
    a, b = Gain("a", 1.0, delay=True), Gain("b", 1.0)
    a.initialize = lambda t0: a.y.__setitem__(0, 1.0)  # seed the loop
    rec = Recorder("rec", [Port("b", "N")])
    m = Master([a, b, rec], connect(("a.y", "b.u"), ("b.y", "a.u"), ("b.y", "rec.b")), step=0.5)
    assert [x.name for x in m.order][:2] == ["a", "b"]
    m.run(2.0)
    assert rec.data()["b"].tolist() == [1.0] * 5


def test_time_is_t0_plus_n_h_without_drift():
    src, g = Constant("c", 1.0, "N"), Gain("g")
    n, h, t0 = 10_000, 0.1, 3.0
    Master([src, g], connect(("c.value", "g.u")), step=h, start_time=t0).run(n * h)
    assert len(g.times) == n
    assert all(
        t == t0 + k * h and t + dt == pytest.approx(t0 + (k + 1) * h, abs=1e-12) for k, (t, dt) in enumerate(g.times)
    )


@pytest.mark.parametrize(
    ("pairs", "message"),
    [
        ([("c.value", "g.nope")], "no input 'nope'"),
        ([("x.value", "g.u")], "block one of"),
        ([("c.value", "g.u"), ("c.value", "g.u")], "several sources"),
    ],
)
def test_wiring_errors(pairs, message):
    with pytest.raises(ValueError, match=message):
        Master([Constant("c", 1.0, "N"), Gain("g")], connect(*pairs), step=0.1)


def test_unit_mismatch_is_an_error():
    with pytest.raises(ValueError, match="unit 'm/s' does not match 'N'"):
        Master([Constant("c", 1.0, "m/s"), Gain("g")], connect(("c.value", "g.u")), step=0.1)


def test_duration_must_be_whole_steps():
    m = Master([Constant("c", 1.0)], [], step=0.3)
    with pytest.raises(ValueError, match="multiple of the step"):
        m.run(1.0)


def test_finalize_runs_after_a_failing_step():
    class Failing(Gain):
        finalized = False

        def step(self, t, h):
            raise RuntimeError("boom")

        def finalize(self):
            self.finalized = True

    f = Failing("f")
    with pytest.raises(RuntimeError, match="boom"):
        Master([Constant("c", 1.0, "N"), f], connect(("c.value", "f.u")), step=0.1).run(1.0)
    assert f.finalized


def test_recorder_writes_csv_and_parquet(tmp_path):
    import pyarrow.parquet as pq

    rec = Recorder("rec", [Port("force", "N")])
    Master([Sine("s", 1.0, 2.0, 3.0, unit="N"), rec], connect(("s.value", "rec.force")), step=0.01).run(1.0)
    rec.write_csv(tmp_path / "r.csv")
    rec.write_parquet(tmp_path / "r.parquet")
    lines = (tmp_path / "r.csv").read_text().splitlines()
    assert lines[0] == "t,force" and len(lines) == 102
    table = pq.read_table(tmp_path / "r.parquet")
    assert table.schema.field("force").metadata[b"unit"] == b"N"
    t, force = (float(x) for x in lines[50].split(","))
    assert lines[50].startswith("0.49,") and t == pytest.approx(table["t"][49].as_py(), rel=1e-12)
    assert force == table["force"][49].as_py()


def test_an_unconnected_recorder_input_is_an_error_naming_it():
    rec = Recorder("rec", [Port("force", "N"), Port("speed", "m/s")])
    with pytest.raises(ValueError, match=r"input rec\.speed not connected"):
        Master([Constant("c", 1.0, "N"), rec], connect(("c.value", "rec.force")), step=0.1)


def test_an_input_with_a_value_of_its_own_is_held_there_with_a_warning():
    class Biased(Gain):
        def input_default(self, index):
            return 7.0

    g, rec = Biased("g"), Recorder("rec", [Port("y", "N")])
    with pytest.warns(UnconnectedInputWarning, match=r"g\.u = 7 N"):
        m = Master([g, rec], connect(("g.y", "rec.y")), step=0.1)
    m.run(0.5)
    assert rec.data()["y"].tolist() == [14.0] * 6


def test_record_bytes_is_what_the_recorders_keep():
    rec = Recorder("rec", [Port("force", "N"), Port("again", "N")])
    m = Master(
        [Sine("s", 1.0, 2.0, 3.0, unit="N"), rec],
        connect(("s.value", "rec.force"), ("s.value", "rec.again")),
        step=1e-3,
    )
    m.run(10.0)  # more steps than the recorder packs at once
    assert m.record_bytes(10.0) == sum(column.nbytes for column in rec.data().values())
    assert rec.data()["t"][-1] == pytest.approx(10.0) and len(rec.data()["t"]) == 10_001
