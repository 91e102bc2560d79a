"""The executor of sweeps and studies: this process, a local pool, a Dask cluster; caches, errors, stopping."""

from __future__ import annotations

import functools
import os
import signal
import tempfile
import time
from pathlib import Path

import pytest

from cosim.batch.executor import Executor, WorkerDied

#: Cache misses of :func:`_set_up` in this process.
_SET_UPS = 0


@functools.lru_cache(maxsize=4)
def _set_up(key: str) -> str:
    global _SET_UPS
    _SET_UPS += 1
    return key.upper()


def cached_task(key: str) -> tuple[int, int, str]:
    """(worker pid, set-ups done in that worker, the set-up's value)."""
    value = _set_up(key)
    return os.getpid(), _SET_UPS, value


def square(x: int) -> int:
    time.sleep(0.01 * (x % 3))  # finish out of order
    return x * x


def failing(x: int) -> int:
    if x == 3:
        raise ValueError(f"task {x} fails")
    return x


def crashing(x: int) -> int:
    if x == 2:
        os._exit(7)
    return x


def sigint_state(_: object) -> tuple[bool, bool]:
    """(SIGINT blocked in this process since its start, SIGINT ignored)."""
    blocked = next(line for line in open("/proc/self/status") if line.startswith("SigBlk:")).split()[1]
    return bool(int(blocked, 16) & (1 << (signal.SIGINT - 1))), signal.getsignal(signal.SIGINT) == signal.SIG_IGN


def temporary_folder(_: object) -> str:
    return tempfile.mkdtemp()


def sleeping_then_marking(job: tuple[float, str]) -> int:
    """Sleep ``job[0]`` s, then create the file ``job[1]``: the file tells that the task ran to its end."""
    seconds, marker = job
    time.sleep(seconds)
    Path(marker).touch()
    return os.getpid()


@pytest.mark.parametrize("workers", [1, 2])
def test_results_as_they_finish_or_in_order(workers):
    executor = Executor(workers)
    assert list(executor.map(square, range(12), ordered=True)) == [x * x for x in range(12)]
    assert sorted(executor.map(square, range(12))) == [x * x for x in range(12)]


def test_per_process_cache_is_filled_once_per_worker():
    with Executor(2) as executor:
        first = list(executor.map(cached_task, ["well"] * 10))
        second = list(executor.map(cached_task, ["well"] * 10))  # the same workers, their caches kept
    assert {value for _, _, value in first + second} == {"WELL"}
    assert all(set_ups == 1 for _, set_ups, _ in first + second)
    pids = {pid for pid, _, _ in first}
    assert os.getpid() not in pids and 1 <= len(pids) <= 2 and {pid for pid, _, _ in second} <= pids


@pytest.mark.parametrize("workers", [1, 2])
def test_a_tasks_error_is_raised_with_its_traceback(workers):
    executor = Executor(workers)
    with pytest.raises(ValueError, match="task 3 fails") as error:
        list(executor.map(failing, range(6)))
    if workers > 1:
        assert "in failing" in str(error.value.__cause__)
    assert sorted(executor.map(failing, [0, 1, 2])) == [0, 1, 2]  # usable again


def test_a_dying_worker_is_reported():
    with pytest.raises(WorkerDied, match=r"exit code 7\) while running task 2"):
        list(Executor(2).map(crashing, range(4), ordered=True))


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="reads the signal mask from /proc")
def test_workers_are_deaf_to_ctrl_c_from_their_start():
    """A terminal's Ctrl-C reaches the whole process group; a worker still importing must not die of it."""
    with Executor(2) as executor:
        states = list(executor.map(sigint_state, range(4)))
    assert states == [(True, True)] * 4
    assert not sigint_state(None)[0]  # the driver's own mask is given back


def test_workers_temporary_files_are_removed_with_them():
    folders = list(Executor(2).map(temporary_folder, range(4)))
    assert len(set(folders)) == 4 and not any(os.path.exists(f) for f in folders)
    assert all(os.path.basename(os.path.dirname(f)).startswith("cosim-workers-") for f in folders)


def test_stopping_early_does_not_wait_for_running_tasks(tmp_path):
    """Two tasks of a minute each are running when the caller stops: their workers are gone before they end.

    A task that ran to its end leaves its marker file; a stop that waited for the running tasks would leave two.
    """
    markers = [str(tmp_path / f"task-{i}") for i in range(3)]
    results = Executor(2).map(sleeping_then_marking, list(zip([0.0, 60.0, 60.0], markers)))
    worker = next(results)
    results.close()
    with pytest.raises(ProcessLookupError):
        os.kill(worker, 0)
    assert [Path(m).exists() for m in markers] == [True, False, False]


def test_dask_cluster_gives_the_same_results():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        executor = Executor(scheduler=c.scheduler_address)
        assert list(executor.map(square, range(8), ordered=True)) == [x * x for x in range(8)]
        with pytest.raises(ValueError, match="task 3 fails"):
            list(executor.map(failing, range(6)))
    assert executor.describe().startswith("Dask cluster at tcp://")


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"workers": 0}, "workers = 0: allowed an integer >= 1"),
        ({"workers": 2, "scheduler": "tcp://x:1"}, "allowed one of them"),
    ],
)
def test_bad_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Executor(**kwargs)
