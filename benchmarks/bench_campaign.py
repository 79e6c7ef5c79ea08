"""Campaign throughput: lipm_random (fewer samples) on 1 and 2 workers, on the process pool and
on a Dask LocalCluster, each into a fresh directory; prints runs/s and the 2-worker speed-up.

    python benchmarks/bench_campaign.py [--samples 300] [--repeat 2] [--after-start]
        [--executors pool dask plain]

The time is the driver's execution phase (this_invocation.wall_s: pool start-up included; the
LocalCluster is started before and not counted), for the same runs in every configuration; with
``--after-start`` the pool is timed from the moment its workers are up (runs_per_s_started), as
the LocalCluster is. The same runs are also timed on plain processes (one share of the runs
each, started together after they are up, nothing written, no executor): the floor that any
executor's 2-worker speed-up on this machine is to be read against (two busy cores are slower
per core than one on a shared virtual machine).
1 and 2 workers alternate ``--repeat`` times. On a shared virtual machine the rate of the same
configuration moves by ~30 % between tries, so three figures are printed: the best rate of each
(the least disturbed try), the median rate of each, and the median of the ratios of the
consecutive (1 worker, 2 workers) pairs (the two runs of a pair meet the most similar load).
"""

from __future__ import annotations

import argparse
import multiprocessing
import re
import statistics
import tempfile
import time
from pathlib import Path

from humanoid_rmpc.campaign.driver import run_campaign
from humanoid_rmpc.campaign.execute import run_one
from humanoid_rmpc.campaign.grid import expand
from humanoid_rmpc.campaign.spec import load_campaign

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = ROOT / "campaigns" / "lipm_random.toml"


def _reduced(samples: int, folder: Path) -> Path:
    text = CAMPAIGN.read_text(encoding="utf-8")
    text = re.sub(r"^samples = \d+", f"samples = {samples}", text, flags=re.M)
    scenario = (CAMPAIGN.parent / re.search(r'^scenario = "(.*)"', text, re.M).group(1)).resolve()
    text = re.sub(r'^scenario = ".*"', f'scenario = "{scenario.as_posix()}"', text, flags=re.M)
    path = folder / "lipm_random_bench.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _pool(path: Path, out: Path, workers: int, rate: str) -> float:
    summary = run_campaign(path, out, workers=workers, progress=False)
    return summary["this_invocation"][rate]


def _share(runs, start, times) -> None:
    """One plain process: its runs, timed from the moment every process is up."""
    run_one(runs[0])  # the imports and the first setup, before the clock
    start.wait()
    t0 = time.perf_counter()  # CLOCK_MONOTONIC: comparable across processes
    for spec in runs:
        run_one(spec)
    times.put((t0, time.perf_counter()))


def _plain(path: Path, out: Path, workers: int, rate: str) -> float:
    runs = list(expand(load_campaign(path)).runs)
    context = multiprocessing.get_context("spawn")
    start, times = context.Barrier(workers), context.Queue()
    shares = [runs[i::workers] for i in range(workers)]
    procs = [context.Process(target=_share, args=(share, start, times)) for share in shares]
    for proc in procs:
        proc.start()
    spans = [times.get() for _ in procs]
    for proc in procs:
        proc.join()
    return len(runs) / (max(b for _, b in spans) - min(a for a, _ in spans))


def _dask(path: Path, out: Path, workers: int, rate: str) -> float:
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            host="127.0.0.1",
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        ) as cluster,
        Client(cluster) as client,
    ):
        summary = run_campaign(path, out, client=client, progress=False)
    return summary["this_invocation"][rate]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=300, help="samples per scheme")
    parser.add_argument("--repeat", type=int, default=2, help="alternations of 1 and 2 workers")
    parser.add_argument(
        "--after-start",
        action="store_true",
        help="time the pool from its workers' start on, as the LocalCluster (started before)",
    )
    parser.add_argument(
        "--executors",
        nargs="+",
        choices=("pool", "dask", "plain"),
        default=("pool", "dask", "plain"),
        help="which to time (default: all three)",
    )
    args = parser.parse_args()
    rate = "runs_per_s_started" if args.after_start else "runs_per_s"
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        path = _reduced(args.samples, folder)
        print(f"lipm_random with {args.samples} samples per scheme: {3 * args.samples} runs")
        executors = {"pool": ("pool", _pool), "dask": ("LocalCluster", _dask)}
        executors["plain"] = ("plain processes", _plain)
        for name, execute in (executors[e] for e in args.executors):
            rates: dict[int, list[float]] = {1: [], 2: []}
            for i in range(args.repeat):
                for w in (1, 2):
                    rates[w].append(execute(path, folder / f"{name}{w}-{i}", w, rate))
            best = {w: max(r) for w, r in rates.items()}
            median = {w: statistics.median(r) for w, r in rates.items()}
            pairs = [b / a for a, b in zip(rates[1], rates[2], strict=True)]
            every = "  ".join(f"{w}: " + ", ".join(f"{x:.1f}" for x in r) for w, r in rates.items())
            print(
                f"{name:15} best: 1 worker {best[1]:6.1f} runs/s, 2 workers {best[2]:6.1f} runs/s,"
                f" {best[2] / best[1]:.2f}x | median: {median[1]:6.1f}, {median[2]:6.1f} runs/s,"
                f" {median[2] / median[1]:.2f}x | pairs: median {statistics.median(pairs):.2f}x"
                f" ({', '.join(f'{p:.2f}' for p in pairs)})\n    every try, runs/s: {every}"
            )


if __name__ == "__main__":
    main()
