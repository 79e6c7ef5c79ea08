"""Which of a push campaign's pushes could any stepping survive? Each row of the campaign files
(``benchmarks/push_campaign.py``) checked against the LIPM bound of
:mod:`humanoid_rmpc.app.viability`, beside what the run did.

Usage: python benchmarks/push_viability.py CAMPAIGN.jsonl [...] [--min-swing S] [--sweep]

The state at each push start is the scenario's unpushed gait on the LIPM (before its push a
campaign run follows it; the full body's CoM tracks it to ~0.1 mm there). Per file and mode it
prints the runs up and fallen among the pushes the bound calls survivable and among those it
calls not; with ``--sweep``, for every push not survivable, the longest shortest-swing at which it
would be (the swing the legs would have to manage).
"""

from __future__ import annotations

import argparse
import json
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from humanoid_rmpc import api
from humanoid_rmpc.app.viability import push_verdict

_NOMINAL: dict[tuple[str, float], tuple] = {}


def nominal(scenario: str, until: float):
    """(scenario, plan, times, capture points) of the unpushed gait on the LIPM, to ``until``."""
    key = (scenario, until)
    if key not in _NOMINAL:
        duration = float(np.ceil((until + 0.2) / 0.1) * 0.1)
        s = api.load(
            scenario, ["disturbance[0].force_n=[0.0, 0.0]"], plant="lipm", duration=duration
        )
        run = api.simulate(s)
        _NOMINAL[key] = (s, run.result.setup.plan, run.log["time"], run.log["capture_point"])
    return _NOMINAL[key]


def verdict(row: dict, until: float, min_swing: float | None):
    s, plan, times, xi = nominal(row["scenario"], until)
    k = int(np.argmin(np.abs(times - row["start_s"])))
    angle = np.radians(row["direction_deg"])
    force = row["force_n"] * np.array([np.cos(angle), np.sin(angle)])
    return push_verdict(s, plan, row["start_s"], xi[k], force, row["push_s"], min_swing)


def swing_needed(row: dict, until: float, start: float) -> float | None:
    """The longest shortest-swing (0.01 s steps from ``start`` down) that makes it survivable."""
    swing = start
    while swing > 0.045:
        if verdict(row, until, swing).survivable:
            return swing
        swing = round(swing - 0.01, 6)
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+", type=Path)
    parser.add_argument("--min-swing", type=float, default=None, help="[s] (retime_lead_s)")
    parser.add_argument("--sweep", action="store_true")
    args = parser.parse_args()
    for path in args.files:
        rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
        if not rows:
            continue
        until = max(r["start_s"] for r in rows)
        counts: dict[tuple, Counter] = defaultdict(Counter)
        lost: list[str] = []
        for row in rows:
            v = verdict(row, until, args.min_swing)
            mode = f"{row['plant']} {row['mode']} {row['force_n']:.0f} N × {row['push_s']} s"
            counts[mode][(v.survivable, row["up"])] += 1
            if row["up"] != v.survivable or (args.sweep and not v.survivable):
                text = (
                    f"  {mode:32s} {row['force_n']:5.0f} N {row['direction_deg']:5.0f}° "
                    f"t={row['start_s']:.3f}: {'up' if row['up'] else 'down'}, bound: "
                    f"{'survivable' if v.survivable else 'not survivable'}"
                )
                if not v.survivable:
                    best = min(a.margin for a in v.axes if not a.survivable)
                    text += f" (short by {-best * 1000:.1f} mm)"
                    if args.sweep:
                        swing = swing_needed(row, until, 0.29)
                        text += f"; survivable with swings of {swing:.2f} s" if swing else ""
                lost.append(text)
        print(f"{path}:")
        for mode, c in sorted(counts.items()):
            print(
                f"  {mode:32s} survivable: {c[(True, True)]} up / {c[(True, False)]} down;"
                f"  not survivable: {c[(False, True)]} up / {c[(False, False)]} down"
            )
        for text in lost:
            print(text)


if __name__ == "__main__":
    main()
