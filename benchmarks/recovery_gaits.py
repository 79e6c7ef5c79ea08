"""The momentum-recovery variants beyond W on other gaits and robots: 30 full-body runs per mode.

Usage: python benchmarks/recovery_gaits.py [MODE ...] [--workers 2] [--after 3.8]

MODE is a ``[plant] momentum_recovery`` value (default: off adapted push). Each run is one of the
shipped walks with its disturbances replaced by one 0.2 s push beyond W, footstep adaptation on:
150 N on walk_fast, walk_turn and humanoid_s3_walk, 250 N on TALOS (talos_walk_forward), 90 N on
the G1 (g1_walk_forward), each in three directions (45°, 90°, 270°) at two onsets (2.3 s, 3.1 s),
run until ``--after`` seconds after the push ends (or the file's end). The forces are 3.1, 4.2 and
7.6 times the f_max of (27) of HRP-2, TALOS and the G1. Prints per mode the runs still up at the
end (push_campaign's criterion: no fall, no divergence) and those with exit code 0 (also the CoP
in the planned polygon at every tick), then every run that is not both.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from push_campaign import up  # the campaigns' "up" (benchmarks/ is the script's directory)

from humanoid_rmpc import api

RUNS = (
    ("walk_fast", 150.0),
    ("walk_turn", 150.0),
    ("humanoid_s3_walk", 150.0),
    ("talos_walk_forward", 250.0),
    ("g1_walk_forward", 90.0),
)
DIRECTIONS = (45.0, 90.0, 270.0)  # [deg]
ONSETS = (2.3, 3.1)  # [s]
PUSH = 0.2  # [s]


def one(job: tuple[str, float, float, float, str, float]) -> tuple:
    name, force, angle, start, mode, after = job
    a = np.radians(angle)
    vector = [round(float(force * np.cos(a)), 6), round(float(force * np.sin(a)), 6)]
    push = {
        "kind": "constant",
        "start_s": start,
        "end_s": round(start + PUSH, 6),
        "force_n": vector,
    }
    overrides = {
        "disturbance": [push],
        "plan.adapt.enabled": True,
        "plant.momentum_recovery": mode,
    }
    full = api.load(name)
    duration = min(full.duration, round(start + PUSH + after, 6))
    run = api.simulate(api.load(name, overrides, duration=duration))
    s = run.summary
    return name, angle, start, mode, up(s), run.exit_code, s["stop_reason"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("modes", nargs="*", default=["off", "adapted", "push"])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--after", type=float, default=3.8, help="[s] run on after the push")
    args = parser.parse_args()
    jobs = [
        (name, force, angle, start, mode, args.after)
        for mode in args.modes
        for name, force in RUNS
        for angle in DIRECTIONS
        for start in ONSETS
    ]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(one, jobs, chunksize=1))
    for mode in args.modes:
        mine = [r for r in rows if r[3] == mode]
        print(
            f"{mode:8s} up {sum(r[4] for r in mine)}/{len(mine)}, "
            f"exit 0 {sum(r[5] == 0 for r in mine)}/{len(mine)}"
        )
        for name, angle, start, _, still_up, code, reason in mine:
            if not still_up or code != 0:
                print(f"    {name:20s} {angle:5.0f}° {start:.1f} s  exit {code}  {reason}")


if __name__ == "__main__":
    main()
