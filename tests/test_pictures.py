"""The pictures of a run: the video decoded back frame by frame, the snapshot's views (the
whole robot framed, the top view metric), and the figure's legend and time-axis marks; all in
the palette's colours. Offscreen rendering uses MuJoCo's EGL (``MUJOCO_GL=egl``)."""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import imageio_ffmpeg
import matplotlib.colors as mcolors
import mujoco
import numpy as np
import pytest

from humanoid_rmpc.app.events import push_intervals
from humanoid_rmpc.app.overlay import frame_at, push_arrow
from humanoid_rmpc.app.palette import COLOURS, rgb01
from humanoid_rmpc.app.plot import figure
from humanoid_rmpc.app.render import frame_renderer
from humanoid_rmpc.app.video import VIEW_SIZE, frame_ticks, render_video

ROOT = Path(__file__).resolve().parents[1]


def colour_mask(image: np.ndarray, name: str, tolerance: int = 40) -> np.ndarray:
    """Pixels within ``tolerance`` (per channel) of the palette colour ``name``."""
    diff = np.abs(image.astype(int) - np.array(COLOURS[name]))
    return np.all(diff <= tolerance, axis=-1)


def segment_distance(p, a, b) -> float:
    """Distance [m] of point p to the segment ab."""
    ab = b - a
    s = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + s * ab)))


def pixel_of(extent, size, xy) -> tuple[float, float]:
    """(column, row) of world point xy [m] in a top view of ``extent`` and ``size`` (w, h)."""
    x0, x1, y0, y1 = extent
    w, h = size
    return (xy[0] - x0) / (x1 - x0) * w, (y1 - xy[1]) / (y1 - y0) * h


@pytest.fixture(scope="module")
def video(pushed_standing, tmp_path_factory):
    path = tmp_path_factory.mktemp("video") / "run.mp4"
    count = render_video(pushed_standing, path, fps=5.0)
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    w, h = meta["size"]
    frames = [np.frombuffer(f, np.uint8).reshape(h, w, 3) for f in reader]
    return pushed_standing, path, count, meta, frames


def test_video_decodes_to_the_frames_asked_for(video):
    result, path, count, meta, frames = video
    assert not list(path.parent.glob(".*partial*"))
    duration = len(result.log["time"]) * 0.005  # [s] 1.3 s
    assert count == len(frames) == len(np.arange(0.0, duration - 1e-9, 0.2))  # 0, 0.2, … 1.2 s
    assert meta["fps"] == pytest.approx(5.0)
    assert tuple(meta["size"]) == (2 * VIEW_SIZE[0], VIEW_SIZE[1])  # side view | top view


def test_video_top_view_shows_the_cop_where_it_was_measured(video):
    """In the top half of each frame the measured CoP's red dot sits at the logged CoP (the top
    view is metric on the floor), the support polygon's grey outline is drawn, and the push
    arrow's colour appears only while the 45 N pulse acts (1.0 to 1.2 s)."""
    result, _, _, _, frames = video
    log = result.log
    w, h = VIEW_SIZE
    ticks = frame_ticks(log["time"], 5.0)
    with frame_renderer(result, VIEW_SIZE, "--video") as renderer:
        extents = [renderer.top_extent(k) for k in ticks]
    pushes = push_intervals(log["time"], log["push"])
    assert [(round(a, 3), round(b, 3)) for a, b, _ in pushes] == [(1.0, 1.2)]
    for frame, k, extent in zip(frames, ticks, extents, strict=True):
        top = frame[:, w:]
        red = colour_mask(top, "cop")
        assert red.sum() > 30, f"no CoP dot at t = {log['time'][k]:.2f} s"
        rows, cols = np.nonzero(red)
        col, row = pixel_of(extent, (w, h), log["cop"][k])
        assert abs(cols.mean() - col) < 3.0 and abs(rows.mean() - row) < 3.0  # ≈ 2.4 mm a px
        pushing = 1.0 - 1e-9 <= log["time"][k] < 1.2
        support = result.setup.plan.phases[int(log["phase"][k])].polygon.vertices()
        arrow = push_arrow(frame_at(result, k), on_ground=True)
        for mid in (support + np.roll(support, -1, axis=0)) / 2:  # the grey outline, not floor
            if arrow is not None and segment_distance(mid, arrow[0][:2], arrow[1][:2]) < 0.02:
                continue  # under the push arrow
            col, row = pixel_of(extent, (w, h), mid)
            patch = top[int(row) - 2 : int(row) + 3, int(col) - 2 : int(col) + 3].astype(int)
            grey = np.abs(patch[..., 0] - patch[..., 2]) < 25  # the floor is blue: B − R ≈ 85
            assert grey.any(), (log["time"][k], mid)
        assert (colour_mask(top, "push").sum() > 100) == pushing, log["time"][k]


def test_side_view_frames_the_whole_robot(pushed_standing):
    """A segmentation render with the side camera: every robot geom's pixels lie inside the
    frame with a margin, and the head is among them."""
    with frame_renderer(pushed_standing, (480, 400), "--snapshot") as frames:
        r = frames.renderer
        r.enable_segmentation_rendering()
        try:
            frames.side_scene(0)
            ids = r.render()[:, :, 0]  # the geom id of each pixel
        finally:
            r.disable_segmentation_rendering()
        robot = np.isin(ids, frames.geoms)
        rows, cols = np.nonzero(robot)
        assert rows.min() > 10 and rows.max() < 400 - 10
        assert cols.min() > 10 and cols.max() < 480 - 10
        m = frames.model
        head = [g for g in frames.geoms if "head" in m.body(m.geom_bodyid[g]).name]
        assert head and np.isin(ids, head).sum() > 100


def test_snapshot_is_written(pushed_standing, tmp_path):
    from humanoid_rmpc.app.snapshot import render_snapshot

    path = tmp_path / "snap.png"
    render_snapshot(pushed_standing, path, times=[0.5, 1.1])
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_figure_legend_outside_the_data_and_time_axis_marks(pushed_standing):
    """The legend's box does not overlap either axes; the measured and the commanded CoP are
    separate, labelled lines in the palette's colours; the pulse is shaded where it acts."""
    fig = figure(pushed_standing)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    (legend,) = fig.legends
    box = legend.get_window_extent(renderer)
    for ax in fig.axes:
        assert not box.overlaps(ax.get_window_extent(renderer))
    labels = {t.get_text() for t in legend.get_texts()}
    assert {"measured CoP (contact forces)", "commanded CoP p (10)", "push on the CoM"} <= labels
    ax = fig.axes[1]  # x (forward): the pulse is along +x
    lines = {line.get_label(): line for line in ax.get_lines()}
    measured, commanded = lines["measured CoP (contact forces)"], lines["commanded CoP p (10)"]
    np.testing.assert_array_equal(measured.get_ydata(), pushed_standing.log["cop"][:, 0])
    np.testing.assert_array_equal(commanded.get_ydata(), pushed_standing.log["cop_command"][:, 0])
    assert mcolors.to_rgb(measured.get_color()) == pytest.approx(rgb01("cop"))
    assert mcolors.to_rgb(commanded.get_color()) == pytest.approx(rgb01("cop_command"))
    spans = [p for p in ax.patches if p.get_label() == "push on the CoM"]
    assert len(spans) == 1
    x0, x1 = spans[0].get_x(), spans[0].get_x() + spans[0].get_width()
    assert (x0, x1) == pytest.approx((1.0, 1.2))


def test_figure_marks_the_fall():
    from humanoid_rmpc.app.controller import build_setup
    from humanoid_rmpc.app.runner import run
    from humanoid_rmpc.scenario.schema import load_scenario

    scenario = load_scenario(ROOT / "scenarios/paper_s2_uncertainty.toml").with_overrides(
        "cl", None
    )
    result = run(build_setup(scenario))
    assert result.fell
    fig = figure(result)
    for ax in fig.axes:
        (fall,) = [line for line in ax.get_lines() if line.get_label().startswith("fall")]
        assert fall.get_xdata()[0] == result.fall_time
        assert mcolors.to_rgb(fall.get_color()) == pytest.approx(rgb01("fall"))


def test_overlay_uses_the_palette(pushed_standing):
    """The geoms drawn into a MuJoCo scene carry the palette's colours (same as the figure)."""
    from humanoid_rmpc.app.overlay import draw

    with frame_renderer(pushed_standing, (64, 64)) as frames:
        scene = mujoco.MjvScene(frames.model, maxgeom=100)
        k = int(np.searchsorted(pushed_standing.log["time"], 1.1))
        draw(scene, frame_at(pushed_standing, k))
        colours = {tuple(np.round(scene.geoms[i].rgba[:3], 4)) for i in range(scene.ngeom)}
    for name in ("support", "tightened", "cop", "capture_point", "com", "push"):
        assert tuple(np.round(np.array(rgb01(name), np.float32), 4)) in colours, name


def test_long_push_arrow_reaches_the_com(pushed_standing):
    """A 230 N push is a 2.3 m arrow, longer than the top view: it is drawn from the edge of
    the view up to the CoM (MuJoCo drew nothing for an arrow geom that long)."""
    from dataclasses import replace

    log = dict(pushed_standing.log)
    log["push"] = log["push"].copy()
    k = 100
    log["push"][k] = [125.0, 196.0]  # [N]
    result = replace(pushed_standing, log=log)
    with frame_renderer(result, (480, 400)) as frames:
        image, extent = frames.top_view(k), frames.top_extent(k)
    cyan = colour_mask(image, "push")
    direction = np.array([125.0, 196.0]) / np.hypot(125.0, 196.0)
    com = log["com"][k]
    for distance in (0.08, 0.2, 0.35):  # [m] behind the CoM along the push, inside the view
        col, row = pixel_of(extent, (480, 400), com - distance * direction)
        assert cyan[int(row) - 3 : int(row) + 4, int(col) - 3 : int(col) + 4].any(), distance


def test_cli_renders_offscreen_without_mujoco_gl_set(tmp_path):
    """The CLI chooses EGL itself for --snapshot and --video, before anything imports MuJoCo
    (MuJoCo reads MUJOCO_GL once, at import): a shell without MUJOCO_GL and without a display
    gets its pictures."""
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[1]
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY")}
    snapshot, video = tmp_path / "s.png", tmp_path / "v.mp4"
    out = subprocess.run(
        [sys.executable, "-m", "humanoid_rmpc.app.cli", "run", "push_recovery_standing",
         "--duration", "0.1", "--quiet", "--snapshot", str(snapshot), "--video", str(video),
         "--fps", "20"],
        capture_output=True, text=True, env=env, cwd=root, timeout=300,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    assert snapshot.stat().st_size > 10_000
    reader = imageio_ffmpeg.read_frames(str(video))
    meta = next(reader)
    frames = sum(1 for _ in reader)
    assert frames == 2 and meta["size"] == (2 * VIEW_SIZE[0], VIEW_SIZE[1])
