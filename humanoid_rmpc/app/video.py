"""A video of a full-body run (``run --video PATH.mp4 [--fps N]``): each frame is the side view
of the whole robot beside the top view of the ground, with the overlays of ``--snapshot``
(:mod:`humanoid_rmpc.app.render`), at the logged tick nearest to each frame time.

Encoded as H.264 in MP4 by imageio-ffmpeg, whose wheel carries its own ffmpeg binary. Written
to a temporary file beside the target and renamed: nothing half-written on failure.
"""

from __future__ import annotations

import os
import uuid
from pathlib import Path

import numpy as np

from humanoid_rmpc.app.render import frame_renderer
from humanoid_rmpc.errors import HumanoidRmpcError, ScenarioError

VIEW_SIZE = (480, 400)  # [px] (width, height) of each of the two views: multiples of 16
MAX_FPS = 240.0  # [Hz]


def check_fps(fps: float) -> None:
    """One-line error for a frame rate that is not a number in (0, MAX_FPS]."""
    if not (np.isfinite(fps) and 0.0 < fps <= MAX_FPS):
        raise ScenarioError("--fps", fps, f"a number in (0, {MAX_FPS:g}] Hz")


def frame_ticks(time: np.ndarray, fps: float) -> np.ndarray:
    """Log indices of the frames: the tick nearest to each multiple of 1 / fps [s]."""
    if len(time) == 0:
        return np.zeros(0, dtype=int)
    tau = float(time[1] - time[0]) if len(time) > 1 else 1.0
    end = float(time[-1]) + tau
    frames = np.arange(float(time[0]), end - 1e-9, 1.0 / fps)
    return np.clip(np.round((frames - time[0]) / tau).astype(int), 0, len(time) - 1)


def render_video(result, path: Path, fps: float = 30.0, size=VIEW_SIZE) -> int:
    """Write the video of ``result`` to ``path`` (.mp4); returns the number of frames."""
    import imageio_ffmpeg

    check_fps(fps)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.stem}.{uuid.uuid4().hex[:8]}.partial{path.suffix}")
    ticks = frame_ticks(result.log["time"], fps)
    width, height = size
    try:
        with frame_renderer(result, size, "--video") as frames:
            writer = imageio_ffmpeg.write_frames(
                str(partial),
                (2 * width, height),
                fps=fps,
                codec="libx264",
                pix_fmt_out="yuv420p",
                quality=8,
                macro_block_size=16,
                ffmpeg_log_level="error",
            )
            writer.send(None)  # start ffmpeg
            try:
                for k in ticks:
                    image = np.hstack([frames.side_view(k), frames.top_view(k)])
                    writer.send(np.ascontiguousarray(image))
            finally:
                writer.close()
        os.replace(partial, path)
    except OSError as exc:
        raise HumanoidRmpcError(f"--video: cannot write {path} ({exc})") from None
    finally:
        partial.unlink(missing_ok=True)
    return len(ticks)
