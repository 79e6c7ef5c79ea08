"""The CLI's pictures and live views of a full-body run: ``--video PATH.mp4 [--fps N]``,
``--view [--speed S]`` (MuJoCo's viewer, the mouse drag as a push) and ``--spawn`` (the Rerun
recording streamed while the run goes).

Kept apart from :mod:`humanoid_rmpc.app.cli` (which wires the subcommands): everything these
options need is checked here before the run — the values of ``--fps`` and ``--speed`` (and that
they tune an option that was given), a full-body plant, an offscreen OpenGL for ``--snapshot``
and ``--video``, a display for ``--view`` — each a one-line error, exit code 2, nothing written.
The output paths themselves are checked with the others (:mod:`humanoid_rmpc.app.outputs`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from humanoid_rmpc.errors import ScenarioError

FPS = 30.0  # [Hz] --video's default frame rate
SPEED = 1.0  # [-] --view's default simulated seconds per wall-clock second


def add_live_options(run: argparse.ArgumentParser) -> None:
    run.add_argument("--video", type=Path, help="render a video of a full-body run (MP4) here")
    run.add_argument("--fps", type=float, help=f"frames per second of --video (default {FPS:g})")
    run.add_argument(
        "--view", action="store_true", help="watch the full body live in MuJoCo's viewer"
    )
    run.add_argument(
        "--speed", type=float, help=f"--view: simulated s per wall s (default {SPEED:g})"
    )
    run.add_argument("--spawn", action="store_true", help="stream the recording to a Rerun viewer")


def check_live_options(args: argparse.Namespace) -> None:
    """``--fps`` and ``--speed``: a number in range, and only with the option they tune (a
    value given to nothing is a mistake the user would not see). Defaults filled in."""
    from humanoid_rmpc.app.video import check_fps
    from humanoid_rmpc.app.viewer import check_speed

    for option, value, owner, given in (
        ("--fps", args.fps, "--video", args.video is not None),
        ("--speed", args.speed, "--view", args.view),
    ):
        if value is not None and not given:
            raise ScenarioError(option, value, f"only together with {owner}")
    args.fps = FPS if args.fps is None else args.fps
    args.speed = SPEED if args.speed is None else args.speed
    check_fps(args.fps)
    check_speed(args.speed)


def open_live(args: argparse.Namespace, setup):
    """(plant, live view, live recording) of ``--view`` / ``--spawn`` (None where not asked),
    after the checks that need no simulation: full body, offscreen GL, display."""
    full_body = setup.scenario.plant.kind != "lipm"
    for option, wanted in (
        ("--view", args.view),
        ("--video", args.video is not None),
        ("--snapshot", args.snapshot is not None),
    ):
        if wanted and not full_body:
            raise ScenarioError(option, "lipm", "a full-body run (--plant humanoid)")
    if args.video is not None or args.snapshot is not None:
        from humanoid_rmpc.app.render import check_offscreen

        check_offscreen("--video" if args.video is not None else "--snapshot")
    plant, view, stream = None, None, None
    if args.view:
        from humanoid_rmpc.app.plants import make_plant
        from humanoid_rmpc.app.viewer import check_display, open_view

        check_display()
        plant = make_plant(setup)
        view = open_view(setup, plant, args.speed)
    if args.spawn:
        from humanoid_rmpc.app.recording import LiveRecording

        stream = LiveRecording(setup, robot=getattr(plant, "robot", None))
    return plant, view, stream
