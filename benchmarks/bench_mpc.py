"""MPC solve times per scheme and QP backend, standing and walking, and the LIPM real-time factor.

Usage: python benchmarks/bench_mpc.py [--repeat N] [--runs N]

The QPs are the ones closed-loop runs actually solve (recorded MpcInputs), rebuilt and solved in
their closed-loop order by each backend, so the numbers include the real active sets and, while
walking, a constraint matrix that changes every period (the MPC hands the same C object for the
same sequence of polygon shapes; a backend re-reads C only when it is a new one). Groups:
standing (paper scenarios 1 and 2) and walking (paper_s3_walk, walk_forward on the LIPM).
"solve" is the backend's call (data update and solve), "MPC" the whole ``RobustMpc.solve``
(gradient, bounds, constraint matrix, solve, solution). Backends other than DAQP are measured,
not offered: their column "vs DAQP" is the largest p_ref / c_ref difference [m] to DAQP's
solution, "fail" the QPs they declared infeasible or could not solve (DAQP solved them all).

LIPM closed loop: ``run(setup)`` end to end (MPC built, every period solved, every per-tick
series and margin computed), median of --runs runs; "cpu" is the process CPU time (the shared
machine's load inflates wall time), both as real-time factors. Single core: OMP_NUM_THREADS=1.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from humanoid_rmpc.app.controller import build_mpc, build_setup  # noqa: E402
from humanoid_rmpc.app.runner import run  # noqa: E402
from humanoid_rmpc.control.qp import make_backend  # noqa: E402
from humanoid_rmpc.errors import SolverError  # noqa: E402
from humanoid_rmpc.scenario.schema import load_scenario  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
GROUPS = {
    "standing": ("paper_s1_shift", "paper_s2_uncertainty"),
    "walking": ("paper_s3_walk", "walk_forward"),
}
BACKENDS = ("daqp", "proxsuite", "piqp")


def lipm_setup(name: str, scheme: str):
    return build_setup(load_scenario(SCENARIOS / f"{name}.toml").with_overrides(scheme, "lipm"))


def backend_times(setup, inputs, backend: str, repeat: int):
    """(solve times [µs], max difference to DAQP [m], failures) over the run's QPs in order."""
    mpc = build_mpc(setup)
    problems = [mpc.build(data) for data in inputs]
    reference = build_mpc(setup)
    exact = [reference.solve(data) for data in inputs]
    times, worst, failures = [], 0.0, 0
    for _ in range(repeat):
        solver = make_backend(backend, mpc.n, mpc.m)
        for i, (data, problem) in enumerate(zip(inputs, problems, strict=True)):
            try:
                result = solver.solve(*problem)
            except SolverError:
                failures += exact[i].relaxed is False
                continue
            if i:  # the first solve also sets the workspace up
                times.append(result.solve_time_us)
            if exact[i].relaxed:
                continue
            sol = mpc.solution_from(data, result)
            worst = max(
                worst,
                float(np.abs(sol.cop_reference - exact[i].cop_reference).max()),
                float(np.abs(sol.predicted[:, :, 0] - exact[i].predicted[:, :, 0]).max()),
            )
    return np.array(times), worst, failures // repeat


def mpc_times(setup, inputs, repeat: int) -> np.ndarray:
    """Whole RobustMpc.solve wall times [µs], a fresh MPC per pass, as the loop calls it."""
    times = []
    for _ in range(repeat):
        mpc = build_mpc(setup)
        for i, data in enumerate(inputs):
            start = time.perf_counter()
            mpc.solve(data)
            if i:
                times.append((time.perf_counter() - start) * 1e6)
    return np.array(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--runs", type=int, default=15)
    parser.add_argument(
        "--loop-only", action="store_true", help="only the LIPM closed loop (no QP tables)"
    )
    args = parser.parse_args()
    if not args.loop_only:
        qp_tables(args)
    closed_loop(args)


def qp_tables(args) -> None:
    print("MPC QP solve time [µs] on recorded closed-loop QPs (LIPM plant)")
    print(
        f"{'group':10}{'scheme':8}{'backend':11}{'n':>4}{'m':>5}{'solve med':>11}{'p99':>8}"
        f"{'MPC med':>9}{'p99':>8}{'vs DAQP [m]':>13}{'fail':>6}"
    )
    for group, names in GROUPS.items():
        for scheme in ("ol", "cl", "rcl"):
            setups = [lipm_setup(name, scheme) for name in names]
            recorded = [(s, run(s, keep_mpc_inputs=True).mpc_inputs) for s in setups]
            whole = np.concatenate([mpc_times(s, inp, args.repeat) for s, inp in recorded])
            mpc = build_mpc(setups[-1])
            for backend in BACKENDS:
                parts = [backend_times(s, inp, backend, args.repeat) for s, inp in recorded]
                times = np.concatenate([p[0] for p in parts])
                worst = max(p[1] for p in parts)
                fails = sum(p[2] for p in parts)
                mpc_cells = (
                    f"{np.median(whole):>9.1f}{np.percentile(whole, 99):>8.1f}"
                    if backend == "daqp"
                    else f"{'':>17}"
                )
                versus = f"{worst:>13.1e}" if backend != "daqp" else f"{'':>13}"
                print(
                    f"{group:10}{scheme:8}{backend:11}{mpc.n:>4}{mpc.m:>5}"
                    f"{np.median(times):>11.1f}{np.percentile(times, 99):>8.1f}"
                    f"{mpc_cells}{versus}{fails:>6}",
                    flush=True,
                )
    print()
    print("In the loop: walk_forward on the LIPM, RCL (the backend's time as the run logs it)")
    setup = lipm_setup("walk_forward", "rcl")
    logged = np.concatenate([run(setup).log["mpc_solve_us"][1:] for _ in range(args.repeat)])
    print(
        f"  DAQP solve: median {np.median(logged):.1f} µs, p99 {np.percentile(logged, 99):.1f} µs"
        f" over {len(logged)} periods"
    )
    print()


def closed_loop(args) -> None:
    print(f"LIPM closed loop, run() end to end, median of {args.runs} runs")
    print(
        f"{'scenario':24}{'scheme':8}{'sim [s]':>8}{'cpu [ms]':>10}{'RTF cpu':>9}{'RTF wall':>10}"
    )
    for name in (*GROUPS["standing"], *GROUPS["walking"]):
        for scheme in ("ol", "cl", "rcl"):
            setup = lipm_setup(name, scheme)
            run(setup)
            cpu, wall = [], []
            for _ in range(args.runs):
                c0, w0 = time.process_time(), time.perf_counter()
                result = run(setup)
                cpu.append(time.process_time() - c0)
                wall.append(time.perf_counter() - w0)
            sim = len(result.log["time"]) * setup.scenario.timing.tau
            c, w = float(np.median(cpu)), float(np.median(wall))
            print(f"{name:24}{scheme:8}{sim:>8.1f}{c * 1e3:>10.1f}{sim / c:>9.0f}{sim / w:>10.0f}")


if __name__ == "__main__":
    main()
