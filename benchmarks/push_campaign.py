"""Push campaigns: one push per run, in each of 8 directions, at random phases of the gait, with
fixed and with adapted footsteps; one JSON line per run (appended as runs finish, so a campaign
killed half way keeps what it did).

Usage: python benchmarks/push_campaign.py SCENARIO --force 150 [--push-s 0.2] [--phases 10]
       [--window 2.0 6.0] [--after 3.0] [--plant lipm|humanoid] [--set key=value ...]
       [--modes fixed,adapted] [--seed 0] [--out out/campaign/NAME.jsonl]

The scenario's first ``[[disturbance]]`` is the push: its start, end and force are set per run
(force_n = F (cos θ, sin θ), θ = 0, π/4, …), the run lasts until ``--after`` seconds after the
push ends. Push starts are drawn uniformly on the τ grid in ``--window`` (the same starts for
every direction and mode: seed ``--seed``); standing scenarios take ``--phases 1 --window 1 1``.
Each row keeps both outcomes: "up" (ran to its end with no fall, and on the LIPM no
divergence: the issue's criterion for walking; a run the MPC stopped early, its QP not solved
even relaxed, is not up) and "survived" (exit code 0: completed, no fall, no divergence, the CoP
inside the planned support polygon at every tick, the full body's measured CoP within its contact
tolerance; a sole touching down before its planned touchdown puts the CoP outside the planned
single support while it is inside the soles on the ground).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from humanoid_rmpc import api

MODES = ("fixed", "adapted")


def push_starts(window: tuple[float, float], count: int, tau: float, seed: int) -> list[float]:
    rng = np.random.default_rng(seed)
    lo, hi = window
    if count == 1 and lo == hi:
        return [lo]
    ticks = rng.integers(round(lo / tau), round(hi / tau) + 1, size=count)
    return [round(float(k) * tau, 6) for k in ticks]


def up(summary: dict) -> bool:
    """Ran to its end with no fall and no divergence (the CoP may have left the polygon)."""
    return summary["stop_reason"] == "completed" and not (summary["fell"] or summary["diverged"])


def one_run(
    scenario: str,
    plant: str | None,
    sets: list[str],
    force: float,
    angle: float,
    start: float,
    push: float,
    after: float,
    mode: str,
) -> dict:
    vector = [round(float(force * np.cos(angle)), 6), round(float(force * np.sin(angle)), 6)]
    end = round(start + push, 6)
    period = 0.1
    duration = period * np.ceil((end + after) / period - 1e-9)
    overrides = [
        *sets,
        f"disturbance[0].start_s={start}",
        f"disturbance[0].end_s={end}",
        f"disturbance[0].force_n={vector}",
        f"plan.adapt.enabled={'true' if mode == 'adapted' else 'false'}",
    ]
    s = api.load(scenario, overrides, plant=plant, duration=float(round(duration, 6)))
    begin = time.process_time()
    run = api.simulate(s)
    cpu = time.process_time() - begin
    summary = run.summary
    adaptation = run.result.adaptation
    return {
        "scenario": s.name,
        "plant": s.plant.kind,
        "mode": mode,
        "force_prediction": s.mpc.force_prediction,
        "force_n": force,
        "push_s": push,
        "impulse_ns": force * push,
        "direction_deg": round(float(np.degrees(angle)), 3),
        "start_s": start,
        "survived": run.exit_code == 0,
        "up": up(summary),
        "stop_reason": summary["stop_reason"],
        "fell": summary["fell"],
        "diverged": summary["diverged"],
        "cop_inside": summary["cop_inside"],
        "cop_min_margin_m": summary["cop_min_margin_m"],
        "mpc_relaxed": summary["mpc_relaxed"],
        "inserted_steps": adaptation.inserted_steps if adaptation else 0,
        "adapted_periods": int(np.count_nonzero(run.log["mpc_mode"])) if adaptation else 0,
        "cpu_s": cpu,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--force", type=float, nargs="+", required=True, help="[N]")
    parser.add_argument("--push-s", type=float, default=0.2)
    parser.add_argument("--phases", type=int, default=10)
    parser.add_argument("--window", type=float, nargs=2, default=(2.0, 6.0))
    parser.add_argument("--after", type=float, default=3.0)
    parser.add_argument("--directions", type=int, default=8)
    parser.add_argument("--plant", default=None)
    parser.add_argument("--set", dest="sets", action="append", default=[])
    parser.add_argument("--modes", default=",".join(MODES))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    tau = api.load(args.scenario, args.sets, plant=args.plant).timing.tau
    starts = push_starts(tuple(args.window), args.phases, tau, args.seed)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    done = set()
    if args.out.exists():  # resume: skip runs already written
        for line in args.out.read_text().splitlines():
            r = json.loads(line)
            done.add((r["mode"], r["force_n"], r["direction_deg"], r["start_s"]))
    with args.out.open("a", encoding="utf-8") as out:
        for force in args.force:
            for d in range(args.directions):
                angle = 2 * np.pi * d / args.directions
                for start in starts:
                    for mode in args.modes.split(","):
                        key = (mode, force, round(float(np.degrees(angle)), 3), start)
                        if key in done:
                            continue
                        row = one_run(
                            args.scenario,
                            args.plant,
                            args.sets,
                            force,
                            angle,
                            start,
                            args.push_s,
                            args.after,
                            mode,
                        )
                        out.write(json.dumps(row) + "\n")
                        out.flush()
                        print(
                            f"{mode:8s} {force:5.0f} N {row['direction_deg']:5.0f}° "
                            f"t={start:.3f} {'ok' if row['survived'] else 'FAIL'} "
                            f"{row['stop_reason'][:60]} ({row['cpu_s']:.1f} s)",
                            flush=True,
                        )


if __name__ == "__main__":
    main()
