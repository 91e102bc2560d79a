"""A sweep's status counts (cosim.batch.sweep.sweep_status), the figures ``drillcosim sweep`` prints."""

from __future__ import annotations

import pyarrow as pa
import pyarrow.parquet as pq

from cosim.batch.sweep import SweepStatus, sweep_status


def test_the_status_counts_of_a_results_file(tmp_path):
    path = tmp_path / "results.parquet"
    pq.write_table(pa.table({"status": ["ok", "error", "lift_off", "ok", "lift_off"], "x": [1, 2, 3, 4, 5]}), path)
    assert sweep_status(path) == SweepStatus(runs=5, failed=1, lifting_off=2)
