"""``humanoid-rmpc campaign FILE --out DIR``: validate, skip what is done, run the rest, report.

Nothing is written before the whole campaign (every run's scenario) is validated. Then each
finished run lands in ``DIR/runs/`` at once; at the end — or on an interruption — the table
``DIR/results.parquet``, ``DIR/summary.json`` and (with a push) ``DIR/survival.png`` are rebuilt
from every finished run. Running the same command again runs only what is missing.
"""

from __future__ import annotations

import os
import shutil
import signal
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

from humanoid_rmpc import __version__
from humanoid_rmpc.app.summary import write_json_atomic
from humanoid_rmpc.campaign.cluster import connect, run_dask
from humanoid_rmpc.campaign.grid import expand
from humanoid_rmpc.campaign.pool import run_pool
from humanoid_rmpc.campaign.report import summarize_campaign
from humanoid_rmpc.campaign.spec import load_campaign
from humanoid_rmpc.campaign.store import RunStore, table, write_table_atomic
from humanoid_rmpc.errors import ScenarioError


def default_workers() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


class _NoBar:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def _progress(total: int, done: int, enabled: bool):
    """A tqdm bar over the runs (with its ETA); redrawn every minute when not on a terminal."""
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    tty = sys.stderr.isatty()
    return tqdm(
        total=total, initial=done, unit="run", smoothing=0.05, mininterval=0.5 if tty else 60.0
    )


@contextmanager
def _sigterm_interrupts():
    """SIGTERM (``kill PID`` of a campaign started with nohup, where SIGINT is ignored) stops the
    campaign like Ctrl-C: finished runs are kept and the table is rebuilt from them."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run_campaign(
    path: Path,
    out: Path,
    workers: int | None = None,
    scheduler: str | None = None,
    client=None,
    progress: bool = True,
) -> dict:
    """Run (or finish) the campaign of ``path`` into ``out``; returns the summary dict.

    ``client``: an existing ``distributed.Client`` (tests, notebooks) instead of ``scheduler``.
    """
    if workers is not None and workers < 1:
        raise ScenarioError("--workers", workers, "an integer >= 1")
    if out.exists() and not out.is_dir():
        raise ScenarioError("--out", str(out), "a directory")
    campaign = load_campaign(path)
    runs = expand(campaign)
    if scheduler is not None and client is None:
        client = connect(scheduler)
    store = RunStore(out)
    done = store.done()
    todo = [r for r in runs.runs if r.run_id not in done]
    out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(campaign.source, out / "campaign.toml")
    bar = _progress(len(runs.runs), len(runs.runs) - len(todo), progress)
    ran = 0

    def on_row(row: dict) -> None:
        nonlocal ran
        store.write(row)
        ran += 1
        bar.update(1)

    start = time.perf_counter()
    ready = start  # the executor's workers are up (a Dask cluster is up before)

    def started() -> None:
        nonlocal ready
        ready = time.perf_counter()

    workers = workers or default_workers()
    try:
        with _sigterm_interrupts():
            if client is not None:
                run_dask(client, todo, campaign.record, on_row)
            else:
                run_pool(todo, workers, campaign.record, on_row, started)
    finally:
        end = time.perf_counter()
        elapsed, running = end - start, end - ready
        bar.close()
        if scheduler is not None:
            client.close()
        rows = store.rows([r.run_id for r in runs.runs])
        axis_keys = list(runs.runs[0].values) if runs.runs else []
        write_table_atomic(out / "results.parquet", table(rows, axis_keys))
        meta = {
            "campaign": campaign.name,
            "description": campaign.description,
            "file": str(campaign.source),
            "scenario": str(campaign.scenario),
            "f_max_n": runs.f_max,
            "runs_planned": len(runs.runs),
            "runs_finished": len(rows),
            "complete": len(rows) == len(runs.runs),
            "this_invocation": {
                "runs": ran,
                "skipped": len(runs.runs) - len(todo),
                "wall_s": elapsed,
                "runs_per_s": ran / elapsed if ran and elapsed > 0 else None,
                # the pool's start (its fork server importing the simulation) left out
                "executor_start_s": ready - start,
                "runs_per_s_started": ran / running if ran and running > 0 else None,
                "executor": "dask" if client is not None else f"pool ({workers} workers)",
            },
            "version": __version__,
        }
        grid_keys = {a.key for a in campaign.axes if a.grid is not None}
        summary = summarize_campaign(rows, grid_keys, meta)
        write_json_atomic(out / "summary.json", summary)
        if campaign.push_unit is not None and rows:
            from humanoid_rmpc.campaign.figure import plot_survival

            title = f"{campaign.name}: {len(rows)} runs ({campaign.scenario.stem})"
            random = {a.key for a in campaign.random_axes}
            magnitude = f"push_magnitude_{campaign.push_unit}" in random
            impulse = magnitude or "push_duration_s" in random or "push_onset_s" in random
            plot_survival(rows, runs.f_max, out / "survival.png", title, magnitude, impulse)
    return summary
