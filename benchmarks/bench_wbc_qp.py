"""The whole-body QPs of a closed-loop run, re-solved in their order by each configuration.

Usage: python benchmarks/bench_wbc_qp.py [SCENARIO] [SECONDS]   (default walk_forward, 8 s)

Records every whole-body QP of the run (RCL, full body) with the support it belongs to, then
solves the sequence again with: ProxSuite as configured (ρ = 1e-8), ProxSuite with its default
proximal step ρ = 1e-6, and DAQP, each warm-started along the sequence as in the loop (one solver
object per support). Prints per configuration the median and p99 solve time [µs] (update and
solve), mean iterations, and the largest difference of the joint torques [N·m] from DAQP's
(an exact active-set solution, to its 1e-6 primal tolerance). One core (OMP_NUM_THREADS=1).
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import replace

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from humanoid_rmpc import api  # noqa: E402
from humanoid_rmpc.app.controller import build_setup  # noqa: E402
from humanoid_rmpc.app.runner import make_plant, run  # noqa: E402
from humanoid_rmpc.control.qp_proxsuite import ProxQpSettings  # noqa: E402
from humanoid_rmpc.control.wbc_support import make_solver  # noqa: E402

FIELDS = ("H", "g", "A", "b", "C", "l", "u")


def record(name: str, seconds: float) -> list[tuple[tuple[str, ...], dict, np.ndarray]]:
    """(support, QP data, torque rows) of every whole-body solve of a run."""
    setup = build_setup(api.load(name, duration=seconds, scheme="rcl"))
    plant = make_plant(setup)
    wbc = plant.wbc
    solve, kept = wbc.solve, []

    def recording_solve():
        sqp = wbc._support
        qp = sqp.qp
        kept.append((sqp.support, {k: getattr(qp, k).copy() for k in FIELDS}, sqp.torque_rows))
        return solve()

    wbc.solve = recording_solve
    run(setup, plant)
    return kept


def replay(qps, solver: str, settings: ProxQpSettings) -> tuple[np.ndarray, np.ndarray, list]:
    """Solve the sequence; (times [µs], iterations, torques without h_a per QP)."""
    objects, times, iterations, torques = {}, [], [], []
    previous, last = None, None
    for support, data, torque_rows in qps:
        qp = objects.get(support)
        if qp is None:
            n, n_eq, n_in = data["H"].shape[0], data["A"].shape[0], data["C"].shape[0]
            qp = objects[support] = make_solver(solver, n, n_eq, n_in, settings)
        for key in FIELDS:
            getattr(qp, key)[:] = data[key]
        initial = None
        if support != previous and last is not None:  # a new support: from the last q̈
            initial = np.zeros(len(data["g"]))
            nv = torque_rows.shape[0] + 6
            initial[:nv] = last[:nv]
        start = time.perf_counter()
        x = qp.solve(initial) if initial is not None else qp.solve()
        times.append((time.perf_counter() - start) * 1e6)
        iterations.append(qp.iterations)
        torques.append(torque_rows @ x)
        previous, last = support, x.copy()
    return np.array(times), np.array(iterations), torques


def main(name: str = "walk_forward", seconds: float = 8.0) -> None:
    qps = record(name, seconds)
    print(f"{len(qps)} whole-body QPs of {name} ({seconds:g} s, RCL)")
    configurations = {
        "ProxSuite, rho 1e-8 (default)": ("proxsuite", ProxQpSettings()),
        "ProxSuite, rho 1e-6": ("proxsuite", replace(ProxQpSettings(), rho=1e-6)),
        "DAQP": ("daqp", ProxQpSettings()),
    }
    results = {label: replay(qps, *spec) for label, spec in configurations.items()}
    reference = results["DAQP"][2]
    print(f"  {'':32s} {'median µs':>10s} {'p99 µs':>8s} {'iterations':>10s} {'|Δτ| max':>9s}")
    for label, (times, iterations, torques) in results.items():
        gap = max(float(np.abs(a - b).max()) for a, b in zip(torques, reference, strict=True))
        print(
            f"  {label:32s} {np.median(times):10.1f} {np.percentile(times, 99):8.1f}"
            f" {iterations.mean():10.2f} {gap:9.1e}"
        )


if __name__ == "__main__":
    args = sys.argv[1:]
    main(args[0] if args else "walk_forward", float(args[1]) if len(args) > 1 else 8.0)
