"""Command line: ``humanoid-rmpc run SCENARIO``, ``margins``, ``model-error``, ``list``, ``fields``,
``campaign``.

SCENARIO is a file or the name of a shipped scenario. Bad input (a malformed scenario, an unknown
key, an inconsistent rate, a W the theory cannot handle, a bad option or output path) prints one
line naming the field and exits with code 2, writing nothing. A run that fails (falls, diverges,
the CoP leaves 𝒫, the MPC or the simulation fails) exits with code 1.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

import numpy as np

from humanoid_rmpc import __version__
from humanoid_rmpc.app.cli_live import add_live_options, check_live_options, open_live
from humanoid_rmpc.app.cli_scenario import (
    REFERENCE_COMMANDS,
    add_override_options,
    add_reference_commands,
    add_scenario_argument,
    scenario_from_args,
)
from humanoid_rmpc.campaign.command import add_campaign_command, campaign_command
from humanoid_rmpc.errors import HumanoidRmpcError

DEFAULT_SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "paper_s1_shift.toml"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit code 2
        self.exit(2, f"humanoid-rmpc: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="humanoid-rmpc", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"humanoid-rmpc {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser("run", help="simulate a scenario")
    add_scenario_argument(run)
    add_override_options(run)
    run.add_argument("--scheme", help="ol | cl | rcl (overrides the file)")
    run.add_argument("--plant", help="lipm | humanoid (overrides the file)")
    run.add_argument("--summary", type=Path, help="write the summary JSON here")
    run.add_argument("--plot", type=Path, help="write the paper-style figure (PNG) here")
    run.add_argument("--rrd", type=Path, help="write a Rerun recording here")
    run.add_argument("--snapshot", type=Path, help="render frames of a full-body run (PNG) here")
    add_live_options(run)
    run.add_argument(
        "--quiet",
        action="store_true",
        help="no progress bar, no summary on stdout, no whole-body QP warnings",
    )
    margins = sub.add_parser("margins", help="print k, KZ, W_max, f_max and the tightened polygon")
    add_scenario_argument(margins, nargs="?")
    margins.set_defaults(scenario=str(DEFAULT_SCENARIO))
    error = sub.add_parser("model-error", help="measure the model error 𝒩 of runs")
    error.add_argument("scenarios", nargs="+", help="scenario files or shipped names")
    error.add_argument("--scheme", help="ol | cl | rcl (overrides the files)")
    error.add_argument("--plant", default="humanoid", help="lipm | humanoid (default humanoid)")
    error.add_argument(
        "--seeds",
        type=_seed_range,
        metavar="S|A-B",
        help="run each scenario once per seed S (A-B: every seed from A to B), as run --seed S; "
        "the hull covers them all",
    )
    add_reference_commands(sub)
    add_campaign_command(sub)
    return parser


def _outputs(args: argparse.Namespace) -> dict[str, tuple[Path | None, tuple[str, ...]]]:
    """Every output option of ``run``: (path, accepted suffixes), checked before the run."""
    return {
        "--summary": (args.summary, (".json",)),
        "--plot": (args.plot, (".png",)),
        "--rrd": (args.rrd, (".rrd",)),
        "--snapshot": (args.snapshot, (".png",)),
        "--video": (args.video, (".mp4",)),
    }


def _margins(args: argparse.Namespace) -> int:
    from humanoid_rmpc.app.controller import build_setup
    from humanoid_rmpc.scenario.library import resolve
    from humanoid_rmpc.scenario.schema import load_scenario
    from humanoid_rmpc.theory.margins import max_uncertainty

    setup = build_setup(load_scenario(resolve(args.scenario)))
    s, m = setup.scenario, setup.margins
    kz = m.control_margin()
    ey = np.array([0.0, 1.0])
    first = setup.plan.polygons()[0]
    w_max = max_uncertainty(first, setup.omega, s.timing.tau)
    print(f"scenario          {s.name}")
    c_z = s.robot.com_height
    print(f"omega             {setup.omega:.4f} 1/s  (sqrt(g / c_z), c_z = {c_z:g} m)")
    print(f"k (22)            {m.k:.4f}")
    print(f"KB                {m.kb:.5f}  (= -e^(omega tau); eq. (25) prints -e^(-omega tau))")
    print(f"KZ on y (25)      [{-kz.support(-ey):+.4f}, {kz.support(ey):+.4f}] m")
    print(f"KZ on x           [{-kz.support(-ey[::-1]):+.4f}, {kz.support(ey[::-1]):+.4f}] m")
    print(f"W_max on y (26)   [{-w_max.support(-ey):+.4f}, {w_max.support(ey):+.4f}] m")
    print(f"f_max (27)        {setup.push_limit:.2f} N  (m = {s.robot.mass:g} kg)")
    tight = setup.tightened[0]
    print("P (-) N (-) KZ    phase 0, vertices [m]:")
    for v in tight.vertices():
        print(f"                  ({v[0]:+.4f}, {v[1]:+.4f})")
    return 0


def _seed_range(text: str) -> range:
    """``S`` or ``A-B`` (A ≤ B, both ≥ 0, at most 1000 seeds) as a range of seeds."""
    first, _, last = text.partition("-")
    try:
        a, b = int(first), int(last or first)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected S or A-B (integers), got {text!r}") from None
    if not 0 <= a <= b or b - a >= 1000:
        raise argparse.ArgumentTypeError(f"expected 0 <= A <= B < A + 1000, got {text!r}")
    return range(a, b + 1)


def _model_error(args: argparse.Namespace) -> int:
    from humanoid_rmpc.api import load
    from humanoid_rmpc.app.controller import build_setup
    from humanoid_rmpc.app.model_error import measure
    from humanoid_rmpc.app.runner import run

    seeds = args.seeds if args.seeds is not None else [None]
    setups = [
        (seed, build_setup(load(path, seed=seed, scheme=args.scheme, plant=args.plant)))
        for path in args.scenarios
        for seed in seeds
    ]
    hull = None
    print(
        f"{'scenario':28}{'scheme':7}{'seed':>5} {'outcome':22}"
        f"{'CoP gap g [mm] x, y':>30}{'LIPM residual e [mm] x, y':>32}"
    )
    for seed, setup in setups:
        result = run(setup)
        b = measure(result, settle=0.0)
        g, e = b.cop_gap * 1e3, b.lipm_residual * 1e3
        print(
            f"{setup.scenario.name:28}{setup.scenario.mpc.scheme:7}"
            f"{'' if seed is None else seed:>5} {result.stop_reason[:21]:22}"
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
        sys.stdout.flush()
    print(
        f"hull [m]: model_error_x_m = {np.round(hull[0], 5).tolist()}, "
        f"model_error_y_m = {np.round(hull[1], 5).tolist()}"
    )
    return 0


def _run(args: argparse.Namespace) -> int:
    if (args.snapshot is not None or args.video is not None) and not args.view:
        import os

        os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
    from humanoid_rmpc.app.controller import build_setup
    from humanoid_rmpc.app.observer import Observers
    from humanoid_rmpc.app.outputs import check_outputs
    from humanoid_rmpc.app.progress import progress_bar
    from humanoid_rmpc.app.runner import run
    from humanoid_rmpc.app.summary import exit_code, summarize, write_json_atomic

    check_outputs(_outputs(args))
    check_live_options(args)
    scenario = scenario_from_args(args)
    setup = build_setup(scenario)
    plant, view, stream = open_live(args, setup)
    observer = Observers(*(o for o in (view, stream) if o is not None))
    with progress_bar(scenario.duration, enabled=not args.quiet and not args.view) as progress:
        result = run(setup, plant=plant, progress=progress, observer=observer)
    summary = summarize(result)
    _report_wbc_failures(summary, args.quiet)
    if stream is not None:
        stream.finish(result)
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
    if args.video is not None:
        from humanoid_rmpc.app.video import render_video

        render_video(result, args.video, args.fps)
        summary["video"] = str(args.video)
    if args.summary is not None:
        write_json_atomic(args.summary, summary)
    if not args.quiet:
        print(json.dumps(summary, indent=2, allow_nan=False))
        print(_verdict(summary, args))
    if view is not None:
        view.hold()
    return exit_code(summary)


def _report_wbc_failures(summary: dict, quiet: bool) -> None:
    """After the first failed whole-body QP's warning, the count of the rest (not with --quiet)."""
    count = summary.get("wbc_failures", 0)
    if count > 1 and not quiet:
        logging.getLogger("humanoid_rmpc").warning(
            "%d whole-body QPs failed in this run; the previous torques were held each time", count
        )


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
    keys = ("summary", "plot", "rrd", "snapshot", "video")
    files = [f"{k}: {getattr(args, k)}" for k in keys if getattr(args, k)]
    who = f"{summary['scenario']} ({summary['scheme'].upper()}-MPC, {summary['plant']})"
    out = f"{who}: {status}; {cop}."
    return out + (" " + ", ".join(files) if files else "")


def main(argv: list[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:  # --help, --version, a usage error (one line, code 2)
        return exc.code if isinstance(exc.code, int) else 2
    quiet = getattr(args, "quiet", False)
    package_log = logging.getLogger("humanoid_rmpc")
    level = package_log.level
    if quiet:
        package_log.setLevel(logging.ERROR)  # --quiet: no whole-body QP warnings either
    try:
        if args.command == "margins":
            return _margins(args)
        if args.command == "model-error":
            return _model_error(args)
        if args.command in REFERENCE_COMMANDS:
            return REFERENCE_COMMANDS[args.command](args)
        if args.command == "campaign":
            return campaign_command(args)
        return _run(args)
    except HumanoidRmpcError as exc:
        print(f"humanoid-rmpc: error: {exc}", file=sys.stderr)
        return 2
    finally:
        package_log.setLevel(level)


if __name__ == "__main__":
    sys.exit(main())
