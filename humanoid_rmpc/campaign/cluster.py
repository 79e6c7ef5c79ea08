"""The distributed executor: the runs as futures on a Dask cluster (``--scheduler tcp://host:port``,
a scheduler and workers the user started the Dask way, or a ``LocalCluster``).

Runs are sent in batches (:func:`~humanoid_rmpc.campaign.execute.run_batch`) sized from the
measured run time so that a task simulates about ``TARGET_TASK_S``: Dask's per-task cost (a few
ms of scheduler and client work) would otherwise dominate 20 ms LIPM runs; a full-body run (~2
s) goes alone. The first tasks hold one run each, to measure. ``as_completed`` keeps two tasks
per worker thread in flight and each finished row is handed to ``on_row`` at once.

Failures: a run that raises inside a batch is sent again alone, once, then recorded as an error
row. When a worker dies the scheduler reschedules its tasks itself; a task that takes down
``distributed.scheduler.allowed-failures`` + 1 workers (default 4) fails with ``KilledWorker``:
its runs are then sent one per task, and a run that fails alone twice is an error row. A task
whose result was lost with a worker that died after it finished is not a failure: the scheduler
computes it again and it is waited for.
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Iterable

from humanoid_rmpc.campaign.execute import (
    Attempts,
    BatchSizer,
    OnRow,
    failure_message,
    faults,
    run_batch,
)
from humanoid_rmpc.campaign.grid import RunSpec
from humanoid_rmpc.errors import ScenarioError

TARGET_TASK_S = 0.5  # [s] of runs per Dask task
MAX_BATCH = 64  # runs per task at most


def _failure(future) -> str:
    """The message of a failed (erred or cancelled) Dask future."""
    try:
        exc = future.exception()
    except BaseException as cancelled:  # a cancelled future raises instead
        exc = cancelled
    return failure_message(exc) if exc is not None else f"future {future.status}"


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
    """Every run on the Dask cluster of ``client``."""
    from distributed import as_completed

    attempts = Attempts(on_row)
    fault = faults()
    queue = deque(runs)
    alone: deque[RunSpec] = deque()  # retries, and the runs of a batch whose worker died
    batches: dict[str, list[RunSpec]] = {}
    sizer = BatchSizer(TARGET_TASK_S, MAX_BATCH)
    serial = itertools.count()

    def top_up(pending) -> None:
        slots = 2 * max(1, sum(client.nthreads().values()))
        while (alone or queue) and pending.count() < slots:
            if alone:
                batch = [alone.popleft()]
            else:
                batch = [queue.popleft() for _ in range(min(sizer.size(), len(queue)))]
            key = f"humanoid-rmpc-{batch[0].run_id}-{len(batch)}-{next(serial)}"
            batches[key] = batch
            pending.add(client.submit(run_batch, batch, record, fault, key=key, pure=False))

    pending = as_completed()
    top_up(pending)
    for future in pending:
        if future.status == "lost":  # its worker died holding the result: Dask recomputes it
            pending.add(future)
            continue
        batch = batches.pop(future.key)
        if future.status == "finished":
            for spec, (row, message) in zip(batch, future.result(), strict=True):
                if row is not None:
                    sizer.add(row["wall_s"])
                    attempts.finished(spec, row)
                elif attempts.failed(spec, message):
                    alone.append(spec)
        elif len(batch) > 1:  # a worker died under it: find the run that kills, one at a time
            alone.extend(batch)
        elif attempts.failed(batch[0], _failure(future)):
            alone.append(batch[0])
        future.release()
        top_up(pending)
