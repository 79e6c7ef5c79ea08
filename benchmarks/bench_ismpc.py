"""The full loop side by side with IS-MPC (DIAG-Robotics-Lab/ismpc), interleaved on one core.

Usage: python benchmarks/bench_ismpc.py PATH_TO_ISMPC [--seconds S] [--rounds R]
                                        [--compare CHECKOUT] [--daqp]

PATH_TO_ISMPC is a checkout of https://github.com/DIAG-Robotics-Lab/ismpc (fetching it is the
user's step: ``git clone https://github.com/DIAG-Robotics-Lab/ismpc``; its dependencies — numpy,
pin, mujoco, proxsuite, piqp, matplotlib — are this project's too). Both are walking humanoids
on the same Python stack (MuJoCo, Pinocchio, ProxSuite): IS-MPC's HRP-4 walks its own footstep
plan with MuJoCo at its model's 10 ms step, one MPC and one inverse-dynamics QP per step; this
project's `walk_forward` runs MuJoCo at 1 kHz, the whole-body QP every τ = 5 ms and RCL-MPC every
T = 0.1 s. Each round runs both for S simulated seconds (default 8), each in a fresh process, one
after the other (which one first alternates from round to round), and the script prints the
real-time factors (simulated / wall time of the loop alone, setup excluded; and simulated /
process CPU time, which a loaded machine inflates less) of every round, their medians and the
ratio of the medians. IS-MPC is
driven headless by its own controller class (``sim_mujoco.Hrp4Controller``: ``control()`` then
``mujoco.mj_step``, as its viewer loop does), its printed timings silenced.

``--daqp`` also runs this loop with the whole-body QP solved by DAQP (``[plant] wbc_solver =
"daqp"``) in the same rounds. ``--compare CHECKOUT`` runs another checkout of this project (its
``humanoid_rmpc`` first on ``PYTHONPATH``: say, an earlier commit's ``git worktree``) in the
same rounds, all of them in a rotating order; the machine's speed can drift between rounds, so
besides the ratio of the medians the script prints the median of the per-round ratios.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ISMPC_DRIVER = """
import contextlib, io, json, os, sys, time
os.environ["MPLBACKEND"] = "Agg"
sys.path.insert(0, os.getcwd())
import mujoco
import sim_mujoco
with contextlib.redirect_stdout(io.StringIO()):
    node = sim_mujoco.Hrp4Controller()
    dt = node.params["world_time_step"]
    steps = int(round(float(sys.argv[1]) / dt))
    start, cpu = time.perf_counter(), time.process_time()
    for _ in range(steps):
        node.control()
        mujoco.mj_step(node.model, node.data)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
height = float(node.data.qpos[2])
print(json.dumps({"simulated": steps * dt, "wall": wall, "cpu": cpu, "base_height": height}))
"""

OURS_DRIVER = """
import json, sys, time
from humanoid_rmpc import api
from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.app.runner import make_plant, run
from humanoid_rmpc.app.summary import summarize
changes = {"plant.wbc_solver": sys.argv[2]} if len(sys.argv) > 2 else {}
setup = build_setup(api.load("walk_forward", changes, duration=float(sys.argv[1]), scheme="rcl"))
plant = make_plant(setup)
cpu = time.process_time()
s = summarize(run(setup, plant))
cpu = time.process_time() - cpu
out = {"simulated": s["duration_s"], "wall": s["wall_s"], "cpu": cpu, "ok": s["completed"]}
print(json.dumps(out))
"""


def measure(
    driver: str, seconds: float, cwd: Path | None, path: Path | None = None, *extra: str
) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1")
    if path is not None:  # another checkout of this project
        env["PYTHONPATH"] = str(path)
    out = subprocess.run(
        [sys.executable, "-c", driver, str(seconds), *extra],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    result = json.loads(out.stdout.strip().splitlines()[-1])
    result["rtf"] = result["simulated"] / result["wall"]
    result["cpu_rtf"] = result["simulated"] / result["cpu"]
    return result


# the ratio printed for each extra run, numerator / denominator (names of the runs): an earlier
# checkout against this one, DAQP's loop against ProxSuite's
EXTRA_RATIOS = {"compared": ("humanoid_rmpc", "compared"), "daqp": ("daqp", "humanoid_rmpc")}


def per_round(top: list[float], bottom: list[float]) -> list[float]:
    """Each round's ratio of two runs' real-time factors."""
    return [x / y for x, y in zip(top, bottom, strict=True)]


def median(values: list[float]) -> float:
    ordered = sorted(values)
    mid = len(ordered) // 2
    return ordered[mid] if len(ordered) % 2 else 0.5 * (ordered[mid - 1] + ordered[mid])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("ismpc", type=Path, help="a checkout of DIAG-Robotics-Lab/ismpc")
    parser.add_argument("--seconds", type=float, default=8.0, help="simulated time per run [s]")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--compare", type=Path, help="another checkout of this project, run too")
    parser.add_argument(
        "--daqp", action="store_true", help="also this loop with [plant] wbc_solver = daqp"
    )
    args = parser.parse_args()
    if not (args.ismpc / "sim_mujoco.py").is_file():
        parser.error(f"{args.ismpc} is not an ismpc checkout (no sim_mujoco.py)")
    if args.compare is not None and not (args.compare / "humanoid_rmpc").is_dir():
        parser.error(f"{args.compare} is not a checkout of this project (no humanoid_rmpc/)")
    runs = {
        "humanoid_rmpc": lambda: measure(OURS_DRIVER, args.seconds, None),
        "ismpc": lambda: measure(ISMPC_DRIVER, args.seconds, args.ismpc),
    }
    if args.compare is not None:
        # from "/": ``python -c`` puts the working directory first on sys.path, where a checkout
        # of this project would shadow the one on PYTHONPATH
        runs["compared"] = lambda: measure(OURS_DRIVER, args.seconds, Path("/"), args.compare)
    if args.daqp:
        runs["daqp"] = lambda: measure(OURS_DRIVER, args.seconds, None, None, "daqp")
    names = list(runs)
    rows = {key: {name: [] for name in names} for key in ("wall", "cpu")}
    for k in range(args.rounds):
        got = {}
        for name in names[k % len(names) :] + names[: k % len(names)]:
            got[name] = runs[name]()
        for key, field in (("wall", "rtf"), ("cpu", "cpu_rtf")):
            for name in names:
                rows[key][name].append(got[name][field])
        a, b = got["humanoid_rmpc"], got["ismpc"]
        line = (
            f"round {k + 1}: humanoid_rmpc walk_forward {a['rtf']:.2f}x real time "
            f"({a['cpu_rtf']:.2f}x of CPU time, completed: {a['ok']}), ismpc {b['rtf']:.2f}x "
            f"({b['cpu_rtf']:.2f}x, base at {b['base_height']:.2f} m)"
        )
        for name in names[2:]:
            c = got[name]
            line += f", {name} {c['rtf']:.2f}x ({c['cpu_rtf']:.2f}x, completed: {c['ok']})"
        print(line, flush=True)
    for key, table in rows.items():
        ours, theirs = table["humanoid_rmpc"], table["ismpc"]
        line = (
            f"median real-time factor ({key} time): humanoid_rmpc {median(ours):.2f}x, "
            f"ismpc {median(theirs):.2f}x, ratio {median(ours) / median(theirs):.2f} "
            f"(per round {median(per_round(ours, theirs)):.2f})"
        )
        for name in names[2:]:
            other = table[name]
            top, bottom = EXTRA_RATIOS[name]
            line += (
                f"; {name} {median(other):.2f}x (ratio to ismpc "
                f"{median(other) / median(theirs):.2f}, per round "
                f"{median(per_round(other, theirs)):.2f}), {top} / {bottom} "
                f"{median(table[top]) / median(table[bottom]):.3f} (per round "
                f"{median(per_round(table[top], table[bottom])):.3f})"
            )
        print(line)


if __name__ == "__main__":
    main()
