"""The local executor: a ``concurrent.futures.ProcessPoolExecutor`` (``--workers``, default: the
cores), no scheduler needed.

The processes are forked from a fork server that has imported the simulation once (never from
the campaign's process, whose threads a fork would copy mid-state). Runs go to the workers in
batches sized from the measured run time, about ``TARGET_TASK_S`` of simulation a task (the
pool's per-task cost and the pickled base scenario, once a batch, then no longer weigh on 10 ms
LIPM runs; a full-body run goes alone). Each finished batch's rows are handed to ``on_row`` in the
campaign's process at once. A run that raises is retried once, then recorded
as an error row. A worker that dies breaks the whole pool and fails every run in flight; those
runs are then re-run one at a time, each in a fresh one-worker pool, so the run that kills its
worker is found (retried once, then an error row) and the others lose nothing.
"""

from __future__ import annotations

import multiprocessing
from collections import deque
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from humanoid_rmpc.campaign.execute import (
    Attempts,
    BatchSizer,
    OnRow,
    failure_message,
    faults,
    run_batch,
)
from humanoid_rmpc.campaign.grid import RunSpec

WORKER_DIED = "the worker process running it died"
TARGET_TASK_S = 0.1  # [s] of runs per pool task: rows land at least this often per worker


def _context() -> multiprocessing.context.BaseContext:
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["humanoid_rmpc.campaign.execute", "humanoid_rmpc.app.runner"])
    return context


def _ready() -> None:
    """A task that does nothing: its result says a worker process is up."""


def _pool_pass(
    queue: deque[RunSpec],
    workers: int,
    record: tuple[str, ...],
    attempts: Attempts,
    sizer: BatchSizer,
    started: Callable[[], None] | None = None,
) -> list[RunSpec]:
    """Run ``queue`` on one pool until it is empty or the pool breaks; returns the runs that
    were in flight when it broke (none of which can be blamed yet). ``started`` is called once
    the pool's worker processes are up."""
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=_context())
    if started is not None:
        wait([pool.submit(_ready) for _ in range(workers)])
        started()
    inflight: dict = {}  # future -> its batch of runs
    lost: list[RunSpec] = []
    broken = False
    try:
        while (queue or inflight) and not broken:
            while queue and len(inflight) < 2 * workers and not broken:
                batch = [queue.popleft() for _ in range(min(sizer.size(), len(queue)))]
                try:
                    inflight[pool.submit(run_batch, batch, record, faults())] = batch
                except BrokenProcessPool:  # broke between two waits
                    queue.extendleft(reversed(batch))
                    broken = True
            if not inflight:
                break
            done, _ = wait(inflight, return_when=FIRST_COMPLETED)
            if broken or any(isinstance(f.exception(), BrokenProcessPool) for f in done):
                broken = True
                done, _ = wait(inflight)  # the rest fail with the pool
            for future in done:
                batch = inflight.pop(future)
                exc = future.exception()
                if isinstance(exc, BrokenProcessPool):
                    lost.extend(batch)
                    continue
                if exc is None:
                    results = future.result()
                else:  # the task itself failed (not one of its runs): each run fails
                    results = [(None, failure_message(exc))] * len(batch)
                for spec, (row, message) in zip(batch, results, strict=True):
                    if row is not None:
                        sizer.add(row["wall_s"])
                        attempts.finished(spec, row)
                    elif attempts.failed(spec, message):
                        queue.appendleft(spec)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True, cancel_futures=True)
    if broken and not lost and not attempts.progress():
        raise RuntimeError("the pool's worker processes die before running anything")
    return sorted(lost, key=lambda s: s.index)


def run_pool(
    runs: Iterable[RunSpec],
    workers: int,
    record: tuple[str, ...],
    on_row: OnRow,
    started: Callable[[], None] | None = None,
) -> None:
    """Every run on a local pool of ``workers`` processes; ``started()`` once they are up."""
    attempts = Attempts(on_row)
    sizer = BatchSizer(TARGET_TASK_S)
    queue = deque(runs)
    while queue:
        lost = _pool_pass(queue, workers, record, attempts, sizer, started)
        started = None
        if len(lost) == 1:  # it was alone in flight: it killed its worker
            if attempts.failed(lost[0], WORKER_DIED):
                queue.appendleft(lost[0])
            continue
        for spec in lost:  # one at a time, to find the one that kills its worker
            while _pool_pass(deque([spec]), 1, record, attempts, sizer):
                if not attempts.failed(spec, WORKER_DIED):
                    break
