"""Run every shipped scenario with every scheme on its plant and print the README's table.

Usage: python benchmarks/scenario_table.py [--plants lipm,humanoid] [SCENARIO.toml ...]

Each scenario runs on the plant its file names (the paper's scenarios on the full body are the
humanoid_s* files); ``--plants`` keeps the rows of those plants only. Each row names the
scenario and its description; each cell: "ok" (completed, CoP inside 𝒫 at every tick),
"diverges t s" (LIPM: the capture point left the support for good), "falls t s", "blows up" or
"CoP out", with the minimum CoP margin [mm] and the number of relaxed MPC periods. The README's
table is this script's output, pasted unchanged.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.app.runner import run
from humanoid_rmpc.app.summary import summarize
from humanoid_rmpc.errors import HumanoidRmpcError
from humanoid_rmpc.scenario.schema import load_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def cell(summary: dict) -> str:
    margin = summary["cop_min_margin_m"]
    mm = f"{margin * 1e3:+.1f} mm" if margin is not None and abs(margin) < 10 else "—"
    falls = f"falls {summary['fall_time_s']:.1f} s" if summary["fell"] else ""
    if summary["diverged"]:
        out = ", ".join(filter(None, [f"diverges {summary['diverged_time_s']:.1f} s", falls]))
    elif summary["fell"]:
        out = falls
    elif summary["stop_reason"].startswith("simulation blew up"):
        out = "blows up"
    elif not summary["completed"]:
        out = "MPC fails"
    elif not summary["cop_inside"]:
        out = f"CoP out ({mm})"
    else:
        out = f"ok ({mm})"
    if summary["mpc_relaxed"]:
        out += f", {summary['mpc_relaxed']} relaxed"
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=Path)
    parser.add_argument("--plants", default="lipm,humanoid")
    args = parser.parse_args()
    paths = args.scenarios or sorted(SCENARIOS.glob("*.toml"))
    plants = args.plants.split(",")
    print("| scenario | plant | OL-MPC | CL-MPC | RCL-MPC |")
    print("| --- | --- | --- | --- | --- |")
    for path in paths:
        base = load_scenario(path)
        if base.plant.kind not in plants:
            continue
        cells = []
        for scheme in ("ol", "cl", "rcl"):
            try:
                setup = build_setup(base.with_overrides(scheme, None))
                cells.append(cell(summarize(run(setup))))
            except HumanoidRmpcError as exc:
                cells.append(f"n/a ({exc})")
        row = f"| `{base.name}` — {base.description} | {base.plant.kind} | " + " | ".join(cells)
        print(row + " |", flush=True)


if __name__ == "__main__":
    sys.exit(main())
