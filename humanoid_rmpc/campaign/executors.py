"""Where a campaign's runs execute: a local process pool, or a Dask distributed cluster.

Both call :func:`~humanoid_rmpc.campaign.execute.run_one` for each run and hand each finished
row to ``on_row`` in this process, which writes it at once; both retry a run that failed once
and then record an error row with the message, so a run that raises, or kills its worker, loses
only itself.

- :func:`run_pool`: ``concurrent.futures.ProcessPoolExecutor``, its processes forked from a
  fork server that has imported the simulation once (never from this process, whose threads a
  fork would copy mid-state). A worker that
  dies breaks the whole pool and fails every run in flight; those runs are then re-run one at a
  time, each in a fresh one-worker pool, so the run that kills its worker is found and the others
  lose nothing.
- :func:`run_dask`: a ``distributed.Client`` on a scheduler the user started (or a
  ``LocalCluster``), with futures and ``as_completed``. When a worker dies the scheduler itself
  reschedules its tasks (a task that takes down ``distributed.scheduler.allowed-failures`` + 1
  workers fails with ``KilledWorker``); a failed future is resubmitted once.
"""

from __future__ import annotations

import multiprocessing
from collections import deque
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from humanoid_rmpc.campaign.execute import error_row, faults, run_one
from humanoid_rmpc.campaign.grid import RunSpec
from humanoid_rmpc.errors import ScenarioError

MAX_ATTEMPTS = 2  # a failed run is retried once
WORKER_DIED = "the worker process running it died"

OnRow = Callable[[dict], None]


class _Attempts:
    """Counts each run's attempts; records the error row once they are used up."""

    def __init__(self, on_row: OnRow) -> None:
        self.on_row = on_row
        self.failures: dict[str, int] = {}
        self.rows = 0  # rows handed to on_row
        self._seen = 0

    def finished(self, spec: RunSpec, row: dict) -> None:
        row["attempts"] = self.failures.get(spec.run_id, 0) + 1
        self.rows += 1
        self.on_row(row)

    def progress(self) -> bool:
        """Whether any row was recorded since the last call."""
        seen, self._seen = self._seen, self.rows
        return self.rows > seen

    def failed(self, spec: RunSpec, message: str) -> bool:
        """Count a failure; True if the run is to be tried again."""
        n = self.failures.get(spec.run_id, 0) + 1
        self.failures[spec.run_id] = n
        if n < MAX_ATTEMPTS:
            return True
        self.rows += 1
        self.on_row(error_row(spec, message, n))
        return False


def _message(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def _context() -> multiprocessing.context.BaseContext:
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["humanoid_rmpc.campaign.execute", "humanoid_rmpc.app.runner"])
    return context


def _pool_pass(
    queue: deque[RunSpec], workers: int, record: tuple[str, ...], attempts: _Attempts
) -> list[RunSpec]:
    """Run ``queue`` on one pool until it is empty or the pool breaks; returns the runs that
    were in flight when it broke (none of which can be blamed yet)."""
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=_context())
    inflight: dict = {}
    lost: list[RunSpec] = []
    broken = False
    try:
        while (queue or inflight) and not broken:
            while queue and len(inflight) < 2 * workers and not broken:
                spec = queue.popleft()
                try:
                    inflight[pool.submit(run_one, spec, record, faults())] = spec
                except BrokenProcessPool:  # broke between two waits
                    queue.appendleft(spec)
                    broken = True
            if not inflight:
                break
            done, _ = wait(inflight, return_when=FIRST_COMPLETED)
            if broken or any(isinstance(f.exception(), BrokenProcessPool) for f in done):
                broken = True
                done, _ = wait(inflight)  # the rest fail with the pool
            for future in done:
                spec = inflight.pop(future)
                exc = future.exception()
                if exc is None:
                    attempts.finished(spec, future.result())
                elif isinstance(exc, BrokenProcessPool):
                    lost.append(spec)
                elif attempts.failed(spec, _message(exc)):
                    queue.appendleft(spec)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True, cancel_futures=True)
    if broken and not lost and not attempts.progress():
        raise RuntimeError("the pool's worker processes die before running anything")
    return sorted(lost, key=lambda s: s.index)


def run_pool(runs: Iterable[RunSpec], workers: int, record: tuple[str, ...], on_row: OnRow) -> None:
    """Every run on a local pool of ``workers`` processes."""
    attempts = _Attempts(on_row)
    queue = deque(runs)
    while queue:
        lost = _pool_pass(queue, workers, record, attempts)
        if len(lost) == 1:  # it was alone in flight: it killed its worker
            if attempts.failed(lost[0], WORKER_DIED):
                queue.appendleft(lost[0])
            continue
        for spec in lost:  # one at a time, to find the one that kills its worker
            while _pool_pass(deque([spec]), 1, record, attempts):
                if not attempts.failed(spec, WORKER_DIED):
                    break


def _failure(future) -> str:
    """The message of a failed (erred or cancelled) Dask future."""
    try:
        exc = future.exception()
    except BaseException as cancelled:  # a cancelled future raises instead
        exc = cancelled
    return _message(exc) if exc is not None else f"future {future.status}"


def connect(address: str, timeout: float = 10.0):
    """A ``distributed.Client`` on the scheduler at ``address`` (``tcp://host:port``)."""
    from distributed import Client

    try:
        return Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ScenarioError(
            "--scheduler", address, f"a reachable Dask scheduler (tcp://host:port): {exc}"
        ) from None


def run_dask(client, runs: Iterable[RunSpec], record: tuple[str, ...], on_row: OnRow) -> None:
    """Every run as a future on the Dask cluster of ``client``."""
    from distributed import as_completed

    attempts = _Attempts(on_row)
    specs: dict[str, RunSpec] = {}
    fault = faults()

    def submit(spec: RunSpec):
        n = attempts.failures.get(spec.run_id, 0)
        key = f"humanoid-rmpc-run-{spec.run_id}-{n}"
        specs[key] = spec
        return client.submit(run_one, spec, record, fault, key=key, pure=False)

    pending = as_completed([submit(spec) for spec in runs])
    for future in pending:
        spec = specs.pop(future.key)
        if future.status == "finished":
            attempts.finished(spec, future.result())
        elif attempts.failed(spec, _failure(future)):
            pending.add(submit(spec))
        future.release()
