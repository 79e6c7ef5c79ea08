"""Command line: ``humanoid-rmpc run SCENARIO.toml`` and ``humanoid-rmpc margins [SCENARIO.toml]``.

Bad input (a malformed scenario, an unknown key, an inconsistent rate, a W the theory cannot
handle, a bad option) prints one line naming the field and exits with code 2, writing nothing.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from humanoid_rmpc.errors import HumanoidRmpcError, ScenarioError

DEFAULT_SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "paper_s1_shift.toml"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit code 2
        self.exit(2, f"humanoid-rmpc: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="humanoid-rmpc", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser("run", help="simulate a scenario")
    run.add_argument("scenario", type=Path)
    run.add_argument("--scheme", help="ol | cl | rcl (overrides the file)")
    run.add_argument("--plant", help="lipm | humanoid (overrides the file)")
    run.add_argument("--summary", type=Path, help="write the summary JSON here")
    run.add_argument("--plot", type=Path, help="write the paper-style figure (PNG) here")
    run.add_argument("--rrd", type=Path, help="write a Rerun recording here")
    run.add_argument("--snapshot", type=Path, help="render frames of a full-body run (PNG) here")
    run.add_argument("--quiet", action="store_true", help="no progress bar, no summary on stdout")
    margins = sub.add_parser("margins", help="print k, KZ, W_max, f_max and the tightened polygon")
    margins.add_argument("scenario", type=Path, nargs="?", default=DEFAULT_SCENARIO)
    error = sub.add_parser("model-error", help="measure the model error 𝒩 of runs")
    error.add_argument("scenarios", type=Path, nargs="+")
    error.add_argument("--scheme", help="ol | cl | rcl (overrides the files)")
    error.add_argument("--plant", default="humanoid", help="lipm | humanoid (default humanoid)")
    _campaign_parser(sub)
    return parser


def _campaign_parser(sub) -> None:
    campaign = sub.add_parser("campaign", help="run a robustness campaign (many runs) into DIR")
    campaign.add_argument("file", type=Path, help="campaign TOML (see campaigns/)")
    campaign.add_argument("--out", type=Path, required=True, help="output directory")
    campaign.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    campaign.add_argument("--scheduler", help="run on a Dask cluster: tcp://host:port")
    campaign.add_argument("--quiet", action="store_true", help="no progress bar, no table")


def _campaign(args: argparse.Namespace) -> int:
    """Exit code 0 when every run has its row (whatever its outcome) and none is an error row;
    1 when some are missing (interrupted) or errors; 2 for a bad campaign file or option."""
    from humanoid_rmpc.campaign.driver import run_campaign
    from humanoid_rmpc.campaign.report import format_summary

    if args.workers is not None and args.scheduler is not None:
        raise ScenarioError("--workers", args.workers, "no --workers with --scheduler")
    summary = run_campaign(
        args.file, args.out, args.workers, args.scheduler, progress=not args.quiet
    )
    if not args.quiet:
        print(format_summary(summary))
        print(f"results: {args.out / 'results.parquet'}, summary: {args.out / 'summary.json'}")
    return 0 if summary["complete"] and summary["total"].get("errors", 0) == 0 else 1


def _check_output(path: Path | None, option: str, suffixes: tuple[str, ...]) -> None:
    if path is None:
        return
    if path.suffix.lower() not in suffixes:
        raise ScenarioError(
            option, str(path), f"expected a file name ending in {'/'.join(suffixes)}"
        )
    if path.exists() and path.is_dir():
        raise ScenarioError(option, str(path), "expected a file path, not a directory")


def _margins(args: argparse.Namespace) -> int:
    from humanoid_rmpc.app.controller import build_setup
    from humanoid_rmpc.scenario.schema import load_scenario
    from humanoid_rmpc.theory.margins import max_uncertainty

    setup = build_setup(load_scenario(args.scenario))
    s, m = setup.scenario, setup.margins
    kz = m.control_margin()
    ey = np.array([0.0, 1.0])
    first = setup.plan.polygons()[0]
    w_max = max_uncertainty(first, setup.omega, s.timing.tau)
    print(f"scenario          {s.name}")
    print(f"omega             {setup.omega:.4f} 1/s  (sqrt(g / c_z), c_z = {s.robot.com_height} m)")
    print(f"k (22)            {m.k:.4f}")
    print(f"KB                {m.kb:.5f}  (= -e^(omega tau); eq. (25) prints -e^(-omega tau))")
    print(f"KZ on y (25)      [{-kz.support(-ey):+.4f}, {kz.support(ey):+.4f}] m")
    print(f"KZ on x           [{-kz.support(-ey[::-1]):+.4f}, {kz.support(ey[::-1]):+.4f}] m")
    print(f"W_max on y (26)   [{-w_max.support(-ey):+.4f}, {w_max.support(ey):+.4f}] m")
    print(f"f_max (27)        {setup.push_limit:.2f} N  (m = {s.robot.mass} kg)")
    tight = setup.tightened[0]
    print("P (-) N (-) KZ    phase 0, vertices [m]:")
    for v in tight.vertices():
        print(f"                  ({v[0]:+.4f}, {v[1]:+.4f})")
    return 0


def _model_error(args: argparse.Namespace) -> int:
    from humanoid_rmpc.app.controller import build_setup
    from humanoid_rmpc.app.model_error import measure
    from humanoid_rmpc.app.runner import run
    from humanoid_rmpc.scenario.schema import load_scenario

    setups = [
        build_setup(load_scenario(path).with_overrides(args.scheme, args.plant))
        for path in args.scenarios
    ]
    hull = None
    print(
        f"{'scenario':28}{'scheme':7}{'outcome':22}"
        f"{'CoP gap g [mm] x, y':>30}{'LIPM residual e [mm] x, y':>32}"
    )
    for setup in setups:
        result = run(setup)
        b = measure(result, settle=0.0)
        g, e = b.cop_gap * 1e3, b.lipm_residual * 1e3
        print(
            f"{setup.scenario.name:28}{setup.scenario.mpc.scheme:7}{result.stop_reason[:21]:22}"
            f"  [{g[0, 0]:+.2f}, {g[0, 1]:+.2f}] [{g[1, 0]:+.2f}, {g[1, 1]:+.2f}]"
            f"  [{e[0, 0]:+.2f}, {e[0, 1]:+.2f}] [{e[1, 0]:+.2f}, {e[1, 1]:+.2f}]"
        )
        hull = (
            b.hull
            if hull is None
            else np.column_stack(
                [np.minimum(hull[:, 0], b.hull[:, 0]), np.maximum(hull[:, 1], b.hull[:, 1])]
            )
        )
    print(
        f"hull [m]: model_error_x_m = {np.round(hull[0], 5).tolist()}, "
        f"model_error_y_m = {np.round(hull[1], 5).tolist()}"
    )
    return 0


def _run(args: argparse.Namespace) -> int:
    from humanoid_rmpc.app.controller import build_setup
    from humanoid_rmpc.app.progress import progress_bar
    from humanoid_rmpc.app.runner import run
    from humanoid_rmpc.app.summary import exit_code, summarize, write_json_atomic
    from humanoid_rmpc.scenario.schema import load_scenario

    _check_output(args.summary, "--summary", (".json",))
    _check_output(args.plot, "--plot", (".png",))
    _check_output(args.rrd, "--rrd", (".rrd",))
    _check_output(args.snapshot, "--snapshot", (".png",))
    if args.snapshot is not None:
        import os

        os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
    scenario = load_scenario(args.scenario).with_overrides(args.scheme, args.plant)
    setup = build_setup(scenario)
    with progress_bar(scenario.duration, enabled=not args.quiet) as progress:
        result = run(setup, progress=progress)
    summary = summarize(result)
    if args.plot is not None:
        from humanoid_rmpc.app.plot import plot_run

        plot_run(result, args.plot)
        summary["plot"] = str(args.plot)
    if args.rrd is not None:
        from humanoid_rmpc.app.recording import record_run

        record_run(result, args.rrd)
        summary["recording"] = str(args.rrd)
    if args.snapshot is not None:
        from humanoid_rmpc.app.snapshot import render_snapshot

        render_snapshot(result, args.snapshot)
        summary["snapshot"] = str(args.snapshot)
    if args.summary is not None:
        write_json_atomic(args.summary, summary)
    if not args.quiet:
        print(json.dumps(summary, indent=2))
        print(_verdict(summary, args))
    return exit_code(summary)


def _verdict(summary: dict, args: argparse.Namespace) -> str:
    """The run in one sentence, with where its files are."""
    margin = summary["cop_min_margin_m"]
    what = "measured" if summary["plant"] == "humanoid" else "applied"
    if summary["cop_inside"]:
        cop = f"the {what} CoP stayed inside the support polygon at every tick"
    else:
        cop = f"the {what} CoP LEFT the support polygon"
    if margin is not None and np.isfinite(margin):
        if summary["cop_inside"] and margin < 0.0:
            cop += " (min margin 0.0 mm: on the edge, within the plant's tolerance)"
        else:
            cop += f" (min margin {margin * 1e3:+.1f} mm)"
    status = "completed" if summary["completed"] else summary["stop_reason"]
    keys = ("summary", "plot", "rrd", "snapshot")
    files = [f"{k}: {getattr(args, k)}" for k in keys if getattr(args, k)]
    who = f"{summary['scenario']} ({summary['scheme'].upper()}-MPC, {summary['plant']})"
    out = f"{who}: {status}; {cop}."
    return out + (" " + ", ".join(files) if files else "")


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "margins":
            return _margins(args)
        if args.command == "model-error":
            return _model_error(args)
        if args.command == "campaign":
            return _campaign(args)
        return _run(args)
    except HumanoidRmpcError as exc:
        print(f"humanoid-rmpc: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
