"""Frames of a full-body run (``--snapshot PATH.png``): columns at chosen times, each the side
view of the whole robot over the top view of the ground (:mod:`humanoid_rmpc.app.render`), with
the controller's quantities in the palette's colours and a 0.1 m ruler in the top view.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from humanoid_rmpc.app.palette import rgb01
from humanoid_rmpc.app.render import SCALE_LENGTH, frame_renderer

LEGEND = (
    ("support", "support polygon P"),
    ("tightened", "P ⊖ N ⊖ KZ"),
    ("cop", "measured CoP"),
    ("capture_point", "CP ξ"),
    ("com", "CoM"),
    ("push", "push (1 cm per N)"),
)


def snapshot_ticks(t: np.ndarray, times: list[float] | None) -> list[int]:
    """Log indices of the requested times [s] (default: four, spread over the run)."""
    times = times if times is not None else list(np.linspace(t[0], t[-1], 4))
    return [int(np.clip(np.searchsorted(t, when), 0, len(t) - 1)) for when in times]


def render_snapshot(
    result,
    path: Path,
    times: list[float] | None = None,
    size: tuple[int, int] = (480, 400),
) -> None:
    """A row of frames of the run at ``times`` [s], written to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    with frame_renderer(result, size, "--snapshot") as frames:
        log = result.log
        t = log["time"]
        ticks = snapshot_ticks(t, times)
        fig, axes = plt.subplots(2, len(ticks), figsize=(3.2 * len(ticks), 6.0), squeeze=False)
        for column, k in enumerate(ticks):
            side, top = axes[0, column], axes[1, column]
            side.imshow(frames.side_view(k))
            side.axis("off")
            extent = frames.top_extent(k)
            top.imshow(frames.top_view(k), extent=extent)
            x, y = frames.scale_origin(k)
            top.text(
                x + SCALE_LENGTH / 2,
                y + 0.02,
                "10 cm",
                color="white",
                ha="center",
                va="bottom",
                fontsize=8,
            )
            top.set_xlim(extent[:2])
            top.set_ylim(extent[2:])
            top.axis("off")
            push = float(np.linalg.norm(log["push"][k]))
            title = f"t = {t[k]:.2f} s" + (f", push {push:.0f} N" if push > 0 else "")
            side.set_title(title, fontsize=9)
    handles = [
        Line2D(
            [],
            [],
            color=rgb01(key),
            lw=0 if key in ("cop", "capture_point", "com") else 2,
            marker="o" if key in ("cop", "capture_point", "com") else None,
            label=label,
        )
        for key, label in LEGEND
    ]
    s = result.setup.scenario
    fig.suptitle(
        f"{s.name} — {s.mpc.scheme.upper()}-MPC on the full body. Top row: side view (robot see "
        "through); bottom row: the ground from above (x to the right, y up)",
        fontsize=9,
    )
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
