"""Solve times of the MPC with footstep variables, beside the fixed-footstep MPC on the same
periods.

Usage: python benchmarks/bench_footstep_mpc.py [--repeat N]

The QPs: every period of closed-loop LIPM runs (RCL) of walk_forward (random pushes in W),
walk_push_stepping (one 150 N push, CoP saturating on the soles) and push_recovery_stepping
(standing, steps inserted after a 200 N push), each period's footstep QP built from the
adaptive plan as it was then (the landings not frozen are variables, 0-3 of them), solved in
closed-loop order as if every period adapted; the fixed-footstep QP of the same period beside
it. "solve" is the DAQP call (data update and solve), "MPC" the whole ``FootstepMpc.solve``
(gradient, bounds, rows of a fixed double support, solve, solution), "horizon" building the
period's structure from the plan (``HorizonBuilder.build``). The first pass starts with
empty caches (a structure's matrices are built on its first sight, ~1 ms): "first pass" (horizon
and MPC) counts those builds; the other passes are the steady state of a run that has seen its
gait's structures. "footsteps": periods with 0/1/2/3 footstep variables.
Single core: OMP_NUM_THREADS=1; on this shared 2-core machine compare the columns of one run
(p99s carry other jobs' interference and the interpreter's garbage collections).
"""

from __future__ import annotations

import argparse
import gc
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from humanoid_rmpc import api  # noqa: E402
from humanoid_rmpc.app.controller import build_setup  # noqa: E402
from humanoid_rmpc.app.runner import run  # noqa: E402
from humanoid_rmpc.app.stepping import FootstepAdapter  # noqa: E402
from humanoid_rmpc.control.footstep_mpc import FootstepInput  # noqa: E402

RUNS = {
    "walk_forward": ["plan.adapt.enabled=true"],
    "walk_push_stepping": ["plant.cop_saturation=true"],
    "push_recovery_stepping": ["plant.cop_saturation=true"],
}


def recorded(name: str, overrides: list[str]):
    """(setup, [(t, x, x_ref, plan)] per period) of a closed-loop run."""
    setup = build_setup(api.load(name, overrides, plant="lipm", duration=8.0))
    result = run(setup, keep_mpc_inputs=True)
    adapter = FootstepAdapter(setup)  # the plan in force each period, from the run's decisions
    periods = []
    for t, x, reference, _ in result.mpc_inputs:
        adapter.decide(t, x, reference)
        periods.append((t, x, reference, adapter.plan))
    return setup, periods


def measure(setup, periods, repeat: int):
    """Pass 0 on empty caches (every structure's matrices built on first sight), then
    ``repeat`` passes in the steady state, the same adapter (its caches and DAQP workspaces)."""
    adapter = FootstepAdapter(setup)
    adapter.changed = True  # the fixed QP with rows for any adapted double support
    mpc = adapter._fixed_mpc()
    mpc.on_infeasible = "relax"
    first, rows = [], {k: [] for k in ("solve", "mpc", "horizon", "fixed solve", "fixed mpc")}
    sizes = []
    for r in range(repeat + 1):
        for t, x, reference, plan in periods:
            start = time.perf_counter()
            hz = adapter.builder.build(plan, t)
            built = time.perf_counter()
            sol = adapter.stepper.solve(FootstepInput(x, reference, hz))
            done = time.perf_counter()
            adapter.plan = plan
            data = adapter.fixed_input(t, x, reference)
            begin = time.perf_counter()
            fixed = mpc.solve(data)
            end = time.perf_counter()
            if r == 0:
                first.append((done - start) * 1e6)
                sizes.append(len(hz.variables))
                continue
            rows["solve"].append(sol.solve_time_us)
            rows["mpc"].append((done - built) * 1e6)
            rows["horizon"].append((built - start) * 1e6)
            rows["fixed solve"].append(fixed.solve_time_us)
            rows["fixed mpc"].append((end - begin) * 1e6)
    out = {k: np.array(v) for k, v in rows.items()}
    return out, np.array(first), sizes, len(adapter.stepper._structures)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=4)
    args = parser.parse_args()
    print(
        "| run | periods | footsteps | solve median / p99 [µs] | MPC median / p99 [µs] | "
        "horizon median [µs] | fixed QP solve / MPC median [µs] | first pass median / p99 "
        "[µs] (structures) |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, overrides in RUNS.items():
        setup, periods = recorded(name, overrides)
        gc.collect()
        gc.freeze()  # the recorded periods (80 plans) are not the loop's: keep them out of GC
        t, first, sizes, structures = measure(setup, periods, args.repeat)
        counts = np.bincount(sizes, minlength=4)
        print(
            f"| {name} | {len(periods)} | {'/'.join(map(str, counts))} "
            f"| {np.median(t['solve']):.1f} / {np.percentile(t['solve'], 99):.0f} "
            f"| {np.median(t['mpc']):.1f} / {np.percentile(t['mpc'], 99):.0f} "
            f"| {np.median(t['horizon']):.0f} "
            f"| {np.median(t['fixed solve']):.1f} / {np.median(t['fixed mpc']):.1f} "
            f"| {np.median(first):.0f} / {np.percentile(first, 99):.0f} ({structures}) |"
        )


if __name__ == "__main__":
    main()
