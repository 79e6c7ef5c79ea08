"""The paper-style figure of a run (Figs. 2-6): per axis, the CP, the CoP, the desired position,
the support polygon's bounds and the tightened bounds 𝒫 ⊖ 𝒩 ⊖ KZ over time, with the pushes
shaded and the fall marked on the time axis. On the full body the measured CoP (contact forces)
and the commanded CoP p of the tracking law (10) are both drawn; on the LIPM they are the same.
The legend sits to the right of the axes, outside the data.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from humanoid_rmpc.app.events import push_intervals
from humanoid_rmpc.app.palette import rgb01


def axis_bounds(polygons, axis: int) -> np.ndarray:
    """(len, 2) [min, max] of each polygon along world axis 0 (x) or 1 (y) [m]."""
    e = np.eye(2)[axis]
    return np.array([[-p.support(-e), p.support(e)] for p in polygons])


def figure(result):
    """The matplotlib figure of ``result`` (a RunResult); :func:`plot_run` saves it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    log, setup = result.log, result.setup
    t = log["time"]
    phases = log["phase"].astype(int)
    support = axis_bounds(setup.plan.polygons(), 0), axis_bounds(setup.plan.polygons(), 1)
    tight = axis_bounds(setup.tightened, 0), axis_bounds(setup.tightened, 1)
    full_body = setup.scenario.plant.kind != "lipm"
    pushes = push_intervals(t, log["push"])
    fig, axes = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
    for axis, ax in zip((1, 0), axes, strict=True):
        name = "y (lateral)" if axis == 1 else "x (forward)"
        for i, (start, end, _) in enumerate(pushes):
            ax.axvspan(
                start,
                end,
                color=rgb01("push"),
                alpha=0.15,
                lw=0,
                label="push on the CoM" if i == 0 else None,
            )
        ax.fill_between(
            t,
            support[axis][phases, 0],
            support[axis][phases, 1],
            step="post",
            color=rgb01("support"),
            alpha=0.25,
            lw=0,
            label="support polygon P",
        )
        for j, side in enumerate((0, 1)):
            ax.step(
                t,
                tight[axis][phases, side],
                where="post",
                color=rgb01("tightened"),
                ls="--",
                lw=1,
                label="tightened P ⊖ N ⊖ KZ" if j == 0 else None,
            )
        ax.plot(
            t,
            log["desired_cop"][:, axis],
            color=rgb01("desired_cop"),
            ls=":",
            lw=1.5,
            label="desired p_d = ξ_d",
        )
        if full_body:
            ax.plot(
                t,
                log["cop_command"][:, axis],
                color=rgb01("cop_command"),
                lw=0.8,
                label="commanded CoP p (10)",
            )
            cop_label = "measured CoP (contact forces)"
        else:
            cop_label = "CoP p (applied = commanded)"
        ax.plot(t, log["cop"][:, axis], color=rgb01("cop"), lw=0.8, label=cop_label)
        ax.plot(
            t, log["capture_point"][:, axis], color=rgb01("capture_point"), lw=1.5, label="CP ξ"
        )
        reference_cp = log["reference"][:, axis, 0] + log["reference"][:, axis, 1] / setup.omega
        ax.plot(t, reference_cp, color=rgb01("reference_cp"), lw=1, label="reference CP ξ_ref")
        if result.fell and result.fall_time is not None:
            ax.axvline(
                result.fall_time,
                color=rgb01("fall"),
                lw=1.5,
                label=f"fall (t = {result.fall_time:.2f} s)",
            )
        ax.set_ylabel(f"{name} [m]")
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.legend(
        *axes[0].get_legend_handles_labels(),
        loc="center left",
        bbox_to_anchor=(0.80, 0.5),
        fontsize=8,
        frameon=False,
    )
    s = setup.scenario
    status = "completed" if result.completed else result.stop_reason
    fig.suptitle(f"{s.name} — {s.mpc.scheme.upper()}-MPC on {s.plant.kind} — {status}")
    fig.tight_layout(rect=(0, 0, 0.80, 1))
    return fig


def plot_run(result, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig = figure(result)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
