"""The README's push-recovery figure and table from push campaigns (benchmarks/push_campaign.py).

Usage: python benchmarks/push_figure.py CAMPAIGN.jsonl [...] [--png docs/push_recovery.png]

Figure: one panel per push direction, the share of runs of that direction and impulse still up
at the end (no fall, no divergence; ``--metric survived``: exit code 0, the CoP also inside
the planned support polygon at every tick) against the push impulse [N·s], fixed (dashed) and
adapted (solid) footsteps, one colour per scenario and plant. Table (markdown, stdout): per
campaign, impulse and mode, the runs up (and exiting 0) out of those run, per direction. Runs made
with `[mpc] force_prediction` (another controller) and pushes other than 0.2 s long (the
sustained-push campaign) are left out.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DIRECTIONS = (0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0)
NAMES = {0.0: "forward", 90.0: "left", 180.0: "backward", 270.0: "right"}


PUSH_S = 0.2  # [s] the push duration of the figure's impulse axis


def load(paths: list[Path], metric: str) -> dict:
    """(scenario, plant) → (mode, impulse, direction) → [metric, exit 0, runs]."""
    out: dict = defaultdict(lambda: defaultdict(lambda: [0, 0, 0]))
    for path in paths:
        for line in path.read_text().splitlines():
            r = json.loads(line)
            if r.get("force_prediction", "none") != "none":  # another controller: not mixed in
                continue
            if abs(r["push_s"] - PUSH_S) > 1e-9:  # the impulse axis is that of 0.2 s pushes
                continue
            cell = out[(r["scenario"], r["plant"])][
                (r["mode"], r["impulse_ns"], r["direction_deg"])
            ]
            # up: to its end (a row's stop_reason "completed"), no fall, no divergence
            ran = r.get("stop_reason") == "completed"
            cell[0] += bool(r[metric]) and (ran or metric == "survived")
            cell[1] += bool(r["survived"])
            cell[2] += 1
    return out


def figure(data: dict, path: Path, metric: str) -> None:
    fig, axes = plt.subplots(2, 4, figsize=(13, 5.8), sharex=True, sharey=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    scenarios = sorted({scenario for scenario, _ in data})
    for (scenario, plant), cells in sorted(data.items()):
        colour = colours[scenarios.index(scenario) % len(colours)]
        width, alpha = (2.2, 1.0) if plant == "humanoid" else (1.0, 0.55)
        for ax, direction in zip(axes.flat, DIRECTIONS, strict=True):
            for mode, style, marker in (("adapted", "-", "o"), ("fixed", "--", "x")):
                points = sorted(
                    (impulse, s / n)
                    for (m, impulse, d), (s, _, n) in cells.items()
                    if m == mode and d == direction
                )
                if not points:
                    continue
                x, y = zip(*points, strict=True)
                label = f"{scenario}, {plant}, {mode}" if direction == 0.0 else None
                ax.plot(
                    x,
                    y,
                    style,
                    marker=marker,
                    ms=4,
                    lw=width,
                    alpha=alpha,
                    color=colour,
                    label=label,
                )
    for ax, direction in zip(axes.flat, DIRECTIONS, strict=True):
        name = NAMES.get(direction, "")
        ax.set_title(f"push towards {direction:g}° {name}".strip(), fontsize=9)
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("impulse [N·s] (0.2 s push)")
    for ax in axes[:, 0]:
        ax.set_ylabel("up at the end" if metric == "up" else "exit 0")
    fig.legend(loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(
        "Share of runs "
        + ("still up (no fall)" if metric == "up" else "exiting 0")
        + ": fixed (dashed, ×) vs adapted (solid, o) footsteps, RCL-MPC; "
        "full body thick, LIPM thin",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0.08, 1, 0.96))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def table(data: dict) -> str:
    head = " | ".join(f"{d:g}°" for d in DIRECTIONS)
    lines = [f"| campaign | impulse [N·s] | footsteps | {head} | all up | all exit 0 |"]
    lines.append("| --- | --- | --- | " + " | ".join("---" for _ in DIRECTIONS) + " | --- | --- |")
    for (scenario, plant), cells in sorted(data.items()):
        impulses = sorted({k[1] for k in cells})
        for impulse in impulses:
            for mode in ("fixed", "adapted"):
                row, total = [], [0, 0, 0]
                for d in DIRECTIONS:
                    s, ok, n = cells.get((mode, impulse, d), (0, 0, 0))
                    row.append(f"{s}/{n}" if n else "—")
                    total = [total[0] + s, total[1] + ok, total[2] + n]
                if total[2]:
                    lines.append(
                        f"| {scenario} ({plant}) | {impulse:g} | {mode} | {' | '.join(row)} "
                        f"| {total[0]}/{total[2]} | {total[1]}/{total[2]} |"
                    )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("campaigns", nargs="+", type=Path)
    parser.add_argument("--png", type=Path, default=Path("docs/push_recovery.png"))
    parser.add_argument("--metric", choices=("up", "survived"), default="up")
    args = parser.parse_args()
    data = load(args.campaigns, args.metric)
    figure(data, args.png, args.metric)
    print(table(data))


if __name__ == "__main__":
    main()
