"""The campaign figure: survival rate against push magnitude and against impulse.

One row of panels per W design (the file's W, or W designed for each push) and push direction,
left the magnitude [N] with the theoretical f_max (26)-(27) drawn, right the impulse
|f|·duration [N s]; one colour per scheme (OL drawn widest, RCL narrowest, so that equal curves
stay visible). Random magnitudes (and impulses of random magnitudes or durations) are binned
in ``BINS`` bins; grid values are plotted as they are. Directions are kept apart when there are
at most four, otherwise grouped in four 90° sectors around ±x and ±y.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

BINS = 12
COLOURS = {"ol": "tab:blue", "cl": "tab:orange", "rcl": "tab:green"}
WIDTHS = {"ol": 4.0, "cl": 2.5, "rcl": 1.2}  # [pt]
SECTORS = ("+x (±45°)", "+y (±45°)", "−x (±45°)", "−y (±45°)")


def _direction_labels(rows: list[dict]) -> list[str]:
    directions = [r["push_direction_deg"] for r in rows]
    distinct = sorted(set(directions))
    if len(distinct) <= len(SECTORS):
        return [f"{d:g}°" for d in directions]
    sector = np.round(np.mod(np.asarray(directions, dtype=float), 360.0) / 90.0).astype(int) % 4
    return [SECTORS[s] for s in sector]


def _panel(key: tuple[str, str]) -> tuple:
    """Panels: W designs, then directions in angle order (sector labels in their own order)."""
    design, direction = key
    if direction in SECTORS:
        return design, SECTORS.index(direction)
    return design, float(direction.rstrip("°"))


def _survival(x: np.ndarray, survived: np.ndarray, edges: np.ndarray | None):
    """Points (x, survival rate): per distinct x, or per bin of ``edges`` (at the bin centres)."""
    if edges is None:
        xs = np.unique(x)
        rates = np.array([survived[x == v].mean() for v in xs])
        return xs, rates
    index = np.clip(np.digitize(x, edges) - 1, 0, len(edges) - 2)
    centres = 0.5 * (edges[:-1] + edges[1:])
    keep = [i for i in range(len(centres)) if np.any(index == i)]
    return centres[keep], np.array([survived[index == i].mean() for i in keep])


def _edges(values: np.ndarray, binned: bool) -> np.ndarray | None:
    if not binned or len(np.unique(values)) < 2:
        return None
    return np.linspace(values.min(), values.max(), BINS + 1)


def plot_survival(
    rows: list[dict],
    f_max: float,
    path: Path,
    title: str,
    random_magnitude: bool,
    random_impulse: bool,
) -> None:
    """Write the survival figure of a campaign with a push to ``path`` (PNG); ``random_*``: the
    magnitudes / impulses are random draws (binned) rather than grid values."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = _direction_labels(rows)
    panels = sorted({(r["push_design_w"], labels[i]) for i, r in enumerate(rows)}, key=_panel)
    magnitude = np.array([r["push_magnitude_n"] for r in rows], dtype=float)
    impulse = np.array([r["push_impulse_ns"] for r in rows], dtype=float)
    survived = np.array([bool(r["survived"]) for r in rows], dtype=float)
    edges = {"m": _edges(magnitude, random_magnitude), "i": _edges(impulse, random_impulse)}
    fig, axes = plt.subplots(
        len(panels), 2, figsize=(11, 3.2 * len(panels)), squeeze=False, sharey=True
    )
    groups: dict[tuple, list[int]] = defaultdict(list)
    for i, r in enumerate(rows):
        groups[(r["push_design_w"], labels[i], r["scheme"])].append(i)
    for (design, direction, scheme), index in sorted(groups.items()):
        row = panels.index((design, direction))
        index = np.asarray(index)
        for col, (values, key) in enumerate(((magnitude, "m"), (impulse, "i"))):
            x, rate = _survival(values[index], survived[index], edges[key])
            axes[row, col].plot(
                x,
                rate,
                color=COLOURS.get(scheme, "k"),
                lw=WIDTHS.get(scheme, 1.5),
                marker="o",
                markersize=WIDTHS.get(scheme, 1.5) + 1.0,
                label=f"{scheme.upper()}-MPC ({len(index)} runs)",
            )
    for row, (design, direction) in enumerate(panels):
        what = "W designed for each |f|" if design == "per_push" else "W of the scenario file"
        left, right = axes[row]
        left.axvline(f_max, color="crimson", lw=1.2, ls="--", zorder=5)
        left.annotate(
            f" f_max (27) = {f_max:.1f} N", (f_max, 0.5), fontsize=8, rotation=90, va="center"
        )
        left.set_title(f"{what}, push towards {direction}: survival against |f|", fontsize=9)
        right.set_title(f"{what}, push towards {direction}: against impulse", fontsize=9)
        left.set_xlabel("push magnitude |f| [N]")
        right.set_xlabel("impulse |f| · duration [N s]")
        left.set_ylabel("survival rate")
        for ax in (left, right):
            ax.set_ylim(-0.05, 1.05)
            ax.grid(alpha=0.3)
        left.legend(fontsize=7, loc="lower left")
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
