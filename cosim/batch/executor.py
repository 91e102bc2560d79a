"""Where many independent tasks run: this process, a local pool of processes, or a Dask cluster.

One interface for sweeps and studies::

    with Executor(workers=2) as executor:            # or Executor(scheduler="tcp://host:8786")
        for row in executor.map(run_task, tasks, progress=True, unit="run"):
            ...                                        # results as they finish (ordered=True: in task order)

A task is a picklable value and the function a module-level one; workers get nothing
else, so per-worker set-up (an FMU extracted, reconstruction kernels fitted, a network
loaded) lives in per-process caches (``functools.lru_cache`` keyed by picklable values,
see :mod:`cosim.batch.worker_caches`), which work the same in a local pool and on
Dask. ``workers=1`` runs the tasks in this process, in order.

Local pool: ``workers`` processes started with ``spawn``, each fed one task at a time
over its own pipe (no shared queue, no feeder thread, no lock a killed worker could
hold). Workers are deaf to SIGINT from their first instruction (a terminal's Ctrl-C
reaches the whole process group; the driver alone decides). When the caller stops
early or an exception leaves :meth:`Executor.map` or the ``with`` block
(KeyboardInterrupt, SystemExit from SIGTERM, a task's error), pending tasks are
dropped and the workers are killed at once (SIGKILL: an asynchronous exception could
land where Python swallows it); running tasks are not waited for. A worker's
temporary files (its extracted FMU) live in the pool's temporary folder, which the
driver removes once the workers are gone. A worker that dies while running a task
raises :class:`WorkerDied`.

Dask: a ``distributed.Client`` connected to ``scheduler``; the workers must import
``cosim`` and see the files tasks name (FMU, models). Stopping cancels the futures and
closes the client; the cluster's own workers are the cluster's business.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import shutil
import signal
import tempfile
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from multiprocessing import connection, get_context, resource_tracker
from typing import Any

from tqdm import tqdm

#: Seconds a worker gets to finish after it is told to quit at a normal end (then it is killed).
QUIT_GRACE = 5.0
#: Seconds the Dask client gets to close.
DASK_CLOSE_TIMEOUT = 2.0


class WorkerDied(RuntimeError):
    """A worker process ended while running a task (a crash in compiled code, the out-of-memory killer)."""


class RemoteTraceback(Exception):
    """The traceback of a task's exception in a worker process (set as the exception's ``__cause__``)."""

    def __str__(self) -> str:
        return self.args[0]


class Executor:
    """Runs picklable tasks: in this process (``workers=1``), in ``workers`` spawned local processes
    (default: the CPU count), or on the dask.distributed cluster at ``scheduler`` (then no ``workers``).

    Re-entrant context manager: the pool (or the client) starts at the first :meth:`map`
    and lives until the outermost ``with`` ends, so a study's sweeps and trials share it.
    """

    def __init__(self, workers: int | None = None, scheduler: str | None = None) -> None:
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise ValueError(f"workers = {workers!r}: allowed an integer >= 1")
        if workers is not None and scheduler:
            raise ValueError(
                f"workers = {workers} with scheduler = {scheduler!r}: allowed one of them "
                "(a Dask cluster has its own workers)"
            )
        self.scheduler = scheduler or None
        self.workers = None if self.scheduler else (workers or os.cpu_count() or 1)
        self._depth = 0
        self._backend: _Pool | _Dask | None = None

    def describe(self) -> str:
        """Where the tasks run, for reports."""
        if self.scheduler:
            return f"Dask cluster at {self.scheduler}"
        return "this process" if self.workers == 1 else f"{self.workers} local processes"

    def __enter__(self) -> Executor:
        self._depth += 1
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self._depth -= 1
        if exc_type is not None:
            self._stop()
        elif self._depth == 0:
            self._close()

    def map(
        self,
        function: Callable[[Any], Any],
        tasks: Iterable[Any],
        *,
        ordered: bool = False,
        progress: bool = False,
        unit: str = "task",
        initial: int = 0,
    ) -> Iterator[Any]:
        """``function(task)`` for every task: results as they finish, or in task order (``ordered``).

        progress: a tqdm bar on stderr (``initial`` tasks already done before, e.g. a resumed
        sweep's). A task's exception is raised here, after the other tasks are dropped.
        """
        tasks = list(tasks)
        with self, tqdm(total=initial + len(tasks), initial=initial, unit=unit, disable=not progress) as bar:
            finished = self._finished(function, tasks)
            for result in _in_order(finished) if ordered else (r for _, r in finished):
                bar.update()
                yield result

    def _finished(self, function: Callable[[Any], Any], tasks: list) -> Iterator[tuple[int, Any]]:
        if self.workers == 1:
            return ((i, function(task)) for i, task in enumerate(tasks))
        if self._backend is None:
            self._backend = _Dask(self.scheduler) if self.scheduler else _Pool(self.workers)
        return self._backend.run(function, tasks)

    def _stop(self) -> None:
        """Drop pending tasks and stop the workers now (further Ctrl-C ignored meanwhile)."""
        backend, self._backend = self._backend, None
        if backend is not None:
            with _sigint_ignored():
                backend.stop()

    def _close(self) -> None:
        backend, self._backend = self._backend, None
        if backend is not None:
            backend.close()


def _in_order(finished: Iterable[tuple[int, Any]]) -> Iterator[Any]:
    waiting: dict[int, Any] = {}
    following = 0
    for index, result in finished:
        waiting[index] = result
        while following in waiting:
            yield waiting.pop(following)
            following += 1


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Ctrl-C held back, not lost, while worker processes start: a process started meanwhile inherits the
    signal mask, so it is deaf to SIGINT from its first instruction (as multiprocessing starts its resource
    tracker), and this process sees the interrupt once every worker has started (and can be stopped)."""
    resource_tracker.ensure_running()  # first: starting it unblocks SIGINT, which would undo the block below
    caught: list[int] = []
    in_main = threading.current_thread() is threading.main_thread()
    # the handler too: another thread (a BLAS pool's) may take the signal and run the handler in this one
    handler = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum)) if in_main else None
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        if in_main:
            signal.signal(signal.SIGINT, signal.default_int_handler if handler is None else handler)
            if caught:
                signal.raise_signal(signal.SIGINT)


def _serve(conn: connection.Connection, tmpdir: str) -> None:
    """A worker's loop: (index, function, task) in, (index, ok, result or (exception, traceback)) out;
    None to quit. Temporary files go to ``tmpdir``, the pool's."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    tempfile.tempdir = tmpdir
    # tqdm's default lock is a named semaphore, which a killed worker would leave to the resource tracker
    tqdm.set_lock(threading.RLock())
    while (message := conn.recv()) is not None:
        index, function, task = message
        try:
            reply = (index, True, function(task))
        except Exception as e:  # the driver decides what a task's failure means
            reply = (index, False, _portable(e))
        try:
            conn.send(reply)
        except Exception as e:  # an unpicklable result
            conn.send((index, False, _portable(e)))


def _portable(error: Exception) -> tuple[Exception, str]:
    """``error`` (or, if it cannot be pickled, a RuntimeError saying what it was) and its traceback text."""
    text = "".join(traceback.format_exception(error))
    try:
        pickle.dumps(error)
    except Exception:
        error = RuntimeError(f"{type(error).__name__}: {error}")
    return error, text


class _Worker:
    def __init__(self, context, number: int, tmpdir: str) -> None:
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_serve, args=(child, tmpdir), daemon=True, name=f"cosim-worker-{number}")
        self.process.start()
        child.close()
        self.task: int | None = None


def _died(worker: _Worker) -> WorkerDied:
    worker.process.join(QUIT_GRACE)
    return WorkerDied(f"a worker process ended (exit code {worker.process.exitcode}) while running task {worker.task}")


class _Pool:
    """Local worker processes, started when first needed."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.workers: list[_Worker] = []
        self.tmpdir: str | None = None
        self._context = get_context("spawn")

    def run(self, function: Callable[[Any], Any], tasks: list) -> Iterator[tuple[int, Any]]:
        pending = list(enumerate(tasks))[::-1]
        with _sigint_deferred():
            self.tmpdir = self.tmpdir or tempfile.mkdtemp(prefix="cosim-workers-")
            while len(self.workers) < min(self.size, len(tasks)):
                self.workers.append(_Worker(self._context, len(self.workers), self.tmpdir))
        busy: dict[connection.Connection, _Worker] = {}
        idle = list(self.workers)
        while pending or busy:
            while idle and pending:
                worker = idle.pop()
                worker.task, task = pending.pop()
                try:
                    worker.conn.send((worker.task, function, task))
                except OSError:
                    raise _died(worker) from None
                busy[worker.conn] = worker
            ready = connection.wait([*busy, *(w.process.sentinel for w in busy.values())])
            for conn in [r for r in ready if r in busy]:  # results first: a worker may end after sending one
                worker = busy.pop(conn)
                try:
                    index, ok, value = conn.recv()
                except (EOFError, OSError):
                    raise _died(worker) from None
                worker.task = None
                idle.append(worker)
                if not ok:
                    error, text = value
                    raise error from RemoteTraceback(text)
                yield index, value
            for worker in busy.values():
                if worker.process.sentinel in ready:
                    raise _died(worker)

    def stop(self) -> None:
        for w in self.workers:
            with contextlib.suppress(Exception):
                w.process.kill()
        self._reap(0.0)

    def close(self) -> None:
        for w in self.workers:
            with contextlib.suppress(OSError):
                w.conn.send(None)
        self._reap(QUIT_GRACE)

    def _reap(self, grace: float) -> None:
        """Wait up to ``grace`` seconds for every worker to end, then kill the rest."""
        deadline = time.monotonic() + grace
        running = [w.process.sentinel for w in self.workers]
        while running and (left := deadline - time.monotonic()) > 0.0:
            ended = connection.wait(running, timeout=left)
            running = [s for s in running if s not in ended]
        for w in self.workers:
            if w.process.is_alive():
                w.process.kill()
            w.process.join()
            w.conn.close()
        self.workers = []
        if self.tmpdir:
            shutil.rmtree(self.tmpdir, ignore_errors=True)
            self.tmpdir = None


class _Dask:
    """A client of a dask.distributed scheduler."""

    def __init__(self, scheduler: str) -> None:
        from distributed import Client

        try:
            self.client = Client(scheduler, timeout=30)
        except (OSError, TimeoutError) as e:
            raise ValueError(f"scheduler = {scheduler!r}: cannot connect to a Dask scheduler there ({e})") from None
        self.futures: list = []

    def run(self, function: Callable[[Any], Any], tasks: list) -> Iterator[tuple[int, Any]]:
        from distributed import as_completed

        self.futures = self.client.map(function, tasks, pure=False)
        index = {f.key: i for i, f in enumerate(self.futures)}
        for future in as_completed(self.futures):
            yield index[future.key], future.result()
        self.futures = []

    def stop(self) -> None:
        with contextlib.suppress(Exception):
            self.client.cancel(self.futures, force=True)
        self.close()

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.client.close(timeout=DASK_CLOSE_TIMEOUT)
