"""The full closed loop on the humanoid: MuJoCo at 1 kHz, whole-body QP at τ, RCL-MPC at T.

Usage: python benchmarks/bench_loop.py [SCENARIO.toml ...] [--rounds R] [--seconds S]
                                       [--solver proxsuite|daqp]

Prints, per scenario, the median over R rounds (default 3) of the real-time factor of the whole
loop (simulated time / wall time of the run, setup excluded; "CPU": / process CPU time of the
run, which a loaded machine inflates less) and the per-tick costs [µs] (median / p99, each the
median over the rounds of the round's own) of the MPC solve (per period), the whole-body QP
(build + solve + torques) and the whole plant tick (QP + 5 MuJoCo steps + measurement); with
``--each``, every round's line too. ``--seconds`` shortens the runs; ``--solver`` picks the
whole-body QP solver (``[plant] wbc_solver``). One core (OMP_NUM_THREADS=1). To compare
with another checkout, run this script from each, alternately, one right after the other.
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from humanoid_rmpc import api  # noqa: E402
from humanoid_rmpc.app.controller import build_setup  # noqa: E402
from humanoid_rmpc.app.runner import make_plant, run  # noqa: E402
from humanoid_rmpc.app.summary import summarize  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
DEFAULT = ("humanoid_s2_uncertainty.toml", "walk_in_place.toml", "walk_forward.toml")


def stat(summaries: list[dict], key: str) -> str:
    """Median over the rounds of each round's median and p99 of ``key``."""
    none = {"median": float("nan"), "p99": float("nan")}
    rounds = [s.get(key) or none for s in summaries]
    median = np.median([r["median"] for r in rounds])
    p99 = np.median([r["p99"] for r in rounds])
    return f"{median:>7.0f} /{p99:>6.0f}"


def line(summary: dict, factors, cpu, summaries) -> str:
    return (
        f"{summary['scenario']:26}{summary['duration_s']:>8.1f}"
        f"{np.median(factors):>7.1f}{np.median(cpu):>7.1f}{stat(summaries, 'mpc_solve_us'):>16}"
        f"{stat(summaries, 'wbc_solve_us'):>16}{stat(summaries, 'plant_tick_us'):>16}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=Path)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=None, help="shorten each run [s]")
    parser.add_argument("--solver", default="proxsuite", choices=("proxsuite", "daqp"))
    parser.add_argument("--each", action="store_true", help="print every round as well")
    args = parser.parse_args()
    paths = args.scenarios or [SCENARIOS / name for name in DEFAULT]
    print(
        f"{'scenario':26}{'sim [s]':>8}{'RTF':>7}{'CPU':>7}"
        f"{'MPC µs':>16}{'WBC QP µs':>16}{'tick µs':>16}"
    )
    for path in paths:
        scenario = api.load(path, {"plant.wbc_solver": args.solver}, scheme="rcl")
        if args.seconds is not None:
            scenario = replace(scenario, duration=args.seconds)
        setup = build_setup(scenario)
        factors, cpu, summaries = [], [], []
        for k in range(args.rounds):
            plant = make_plant(setup)
            start = time.process_time()
            result = run(setup, plant)
            used = time.process_time() - start
            summary = summarize(result)
            factors.append(summary["realtime_factor"])
            cpu.append(summary["duration_s"] / used)
            summaries.append(summary)
            if args.each:
                print(f"  round {k + 1}: " + line(summary, factors[-1:], cpu[-1:], summaries[-1:]))
        print(line(summary, factors, cpu, summaries), flush=True)


if __name__ == "__main__":
    main()
