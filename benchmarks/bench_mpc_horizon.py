"""RCL-MPC over a sweep of (T, N): conditioning, accuracy against a reference optimum, solve time.

Usage: python benchmarks/bench_mpc_horizon.py [--scenarios a,b] [--sweep T:N,T:N] [--scheme rcl]

For each (T, N) and each paper scenario (LIPM) the closed loop is run to its end; then its QPs
are solved again in closed-loop order by a fresh MPC (the loop's warm path: same solutions) and
each period's p_ref and x_ref^0 are compared with

- a certified bound: the distance of the DAQP solution to the optimum implied by its own
  primal-dual pair (``control.qp.distance_bound``, in the whitened variables, times the largest
  map from them to metres);
- Clarabel at tight tolerance on the same QP (where it returns "solved": an interior point
  method converges slowly on weakly active rows and on the marginally feasible QPs of
  scenario 2, so its own error can reach ~1e-6 m).

Columns: the Hessian's condition number in capture-point coordinates and in the condensed ones
(the formulation this replaced), whether the run completed with no relaxed period, the largest
certified bound and the largest difference to Clarabel [m], and the backend's solve time
(update + solve) per period after the first (which also sets the workspace up), median and
p99 [µs]. One core (OMP_NUM_THREADS=1).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from humanoid_rmpc.app.controller import build_mpc, build_setup  # noqa: E402
from humanoid_rmpc.app.runner import run  # noqa: E402
from humanoid_rmpc.control.qp import distance_bound, make_backend  # noqa: E402
from humanoid_rmpc.errors import SolverError  # noqa: E402
from humanoid_rmpc.scenario.overrides import parse_override  # noqa: E402
from humanoid_rmpc.scenario.schema import load_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from condensed_mpc import condensed_qp  # noqa: E402  (the formulation this one replaced)

SCENARIOS = ROOT / "scenarios"
PAPER = "paper_s1_shift,paper_s2_uncertainty,paper_s3_walk"
SWEEP = "0.2:16,0.1:16,0.1:32,0.1:48,0.1:64,0.1:100,0.01:100"


def measure(name: str, scheme: str, period: float, horizon: int) -> dict:
    overrides = [
        parse_override(f"timing.mpc_period_s={period}"),
        parse_override(f"timing.horizon={horizon}"),
        parse_override(f'mpc.scheme="{scheme}"'),
        parse_override('plant.kind="lipm"'),
    ]
    setup = build_setup(load_scenario(SCENARIOS / f"{name}.toml", overrides))
    result = run(setup, keep_mpc_inputs=True)
    mpc = build_mpc(setup)
    metres = mpc.sensitivity()
    scale = max(metres["cop"], metres["com"])
    certified, clarabel, clarabel_failed, times = 0.0, 0.0, 0, []
    for i, data in enumerate(result.mpc_inputs):
        problem = mpc.build(data)
        try:
            solved = mpc._backend.solve(*problem)
        except SolverError:  # relaxed (or failed) periods are counted by the run itself
            continue
        if i:  # the first solve also sets the workspace up
            times.append(solved.solve_time_us)
        mine = mpc.solution_from(data, solved)
        certified = max(certified, distance_bound(*problem, solved) * scale)
        try:
            reference = mpc.solution_from(
                data, make_backend("clarabel", mpc.n, mpc.m).solve(*problem)
            )
        except SolverError:
            clarabel_failed += 1
            continue
        clarabel = max(
            clarabel,
            float(np.abs(mine.cop_reference - reference.cop_reference).max()),
            float(np.abs(mine.initial_reference[:, 0] - reference.initial_reference[:, 0]).max()),
        )
    condensed = np.linalg.cond(condensed_qp(mpc, result.mpc_inputs[0])[0])
    return {
        "cond": mpc.cost.condition_number(),
        "condensed": condensed,
        "ok": result.completed and not result.log["mpc_relaxed"].any(),
        "periods": len(result.mpc_inputs),
        "certified": certified,
        "clarabel": clarabel,
        "clarabel_failed": clarabel_failed,
        "median": float(np.median(times)),
        "p99": float(np.percentile(times, 99)),
        "stop": result.stop_reason,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", default=PAPER)
    parser.add_argument("--sweep", default=SWEEP)
    parser.add_argument("--scheme", default="rcl")
    args = parser.parse_args()
    print(
        f"{'scenario':22}{'T [s]':>6}{'N':>5}{'cond':>9}{'condensed':>11}{'run':>6}"
        f"{'certified [m]':>15}{'Clarabel [m]':>14}{'median':>8}{'p99':>8}"
    )
    for item in args.sweep.split(","):
        period, horizon = float(item.split(":")[0]), int(item.split(":")[1])
        for name in args.scenarios.split(","):
            r = measure(name, args.scheme, period, horizon)
            run_cell = "ok" if r["ok"] else "FAIL"
            failed = f" ({r['clarabel_failed']} n/s)" if r["clarabel_failed"] else ""
            print(
                f"{name:22}{period:>6}{horizon:>5}{r['cond']:>9.2g}{r['condensed']:>11.2g}"
                f"{run_cell:>6}{r['certified']:>15.1e}{r['clarabel']:>14.1e}{failed}"
                f"{r['median']:>8.1f}{r['p99']:>8.1f}",
                flush=True,
            )
            if not r["ok"]:
                print(f"    {r['stop']}")


if __name__ == "__main__":
    main()
