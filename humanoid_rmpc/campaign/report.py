"""The campaign summary: counts per group of runs, worst margins, and the empirical f_max.

Runs are grouped by plant, scheme and — when the campaign has a push — the W design and the push
direction (a grid of directions is kept apart; random directions are pooled). Per group:

- ``falls``: runs that fell; ``cop_violations``: runs whose CoP left 𝒫 beyond the plant's
  tolerance at some tick; ``relaxed_runs`` / ``relaxed_periods``: runs with, and the number of, MPC
  periods whose terminal constraint (29) was relaxed; ``rejected``: runs for which no controller
  exists (𝒫 ⊖ 𝒩 ⊖ KZ empty); ``errors``: runs that raised twice;
- ``cop_min_margin_m`` (worst over the runs that ran: −inf once a run has no foot on the
  ground), ``cop_min_margin_up_m`` (worst over the runs that did not fall) and
  ``tube_max_gauge`` (largest);
- ``empirical_f_max_n``: the largest push magnitude F of the group such that every run with a
  magnitude ≤ F survived (None if the smallest one already failed); ``first_failure_n``: the
  smallest magnitude with a run that did not survive.
"""

from __future__ import annotations

import math
from collections import defaultdict


def _group_keys(rows: list[dict], grid_keys: set[str]) -> list[str]:
    keys = ["plant", "scheme"]
    if rows and "push_design_w" in rows[0]:
        keys.append("push_design_w")
    if "push_direction_deg" in grid_keys:
        keys.append("push_direction_deg")
    return keys


def _finite(values) -> list[float]:
    return [v for v in values if v is not None and not math.isnan(v)]


def empirical_f_max(rows: list[dict]) -> tuple[float | None, float | None]:
    """(largest F with every run of magnitude ≤ F survived, smallest failing magnitude) [N]."""
    by_magnitude: dict[float, bool] = defaultdict(lambda: True)
    for r in rows:
        by_magnitude[r["push_magnitude_n"]] &= bool(r["survived"])
    best, first_failure = None, None
    for magnitude in sorted(by_magnitude):
        if not by_magnitude[magnitude]:
            first_failure = magnitude
            break
        best = magnitude
    return best, first_failure


def group_stats(rows: list[dict]) -> dict:
    ran = [r for r in rows if r["status"] == "ran"]
    margins = [r["cop_min_margin_m"] for r in ran if r["cop_min_margin_m"] is not None]
    up = [r["cop_min_margin_m"] for r in ran if not r["fell"] and r["cop_min_margin_m"] is not None]
    gauges = _finite(r["tube_max_gauge"] for r in ran)
    out = {
        "runs": len(rows),
        "survived": sum(bool(r["survived"]) for r in rows),
        "falls": sum(bool(r["fell"]) for r in ran),
        "cop_violations": sum(not r["cop_inside"] for r in ran),
        "relaxed_runs": sum((r["mpc_relaxed"] or 0) > 0 for r in ran),
        "relaxed_periods": sum(r["mpc_relaxed"] or 0 for r in ran),
        "mpc_failures": sum(r["mpc_failures"] or 0 for r in ran),
        "wbc_failures": sum(r["wbc_failures"] or 0 for r in ran),
        "rejected": sum(r["status"] == "rejected" for r in rows),
        "errors": sum(r["status"] == "error" for r in rows),
        "cop_min_margin_m": min(margins) if margins else None,
        "cop_min_margin_up_m": min(up) if up else None,
        "tube_max_gauge": max(gauges) if gauges else None,
        "wall_s_mean": (sum(_finite(r["wall_s"] for r in ran)) / len(ran)) if ran else None,
    }
    if rows and "push_magnitude_n" in rows[0]:
        out["empirical_f_max_n"], out["first_failure_n"] = empirical_f_max(rows)
        out["push_magnitude_max_n"] = max(r["push_magnitude_n"] for r in rows)
    return out


def _order(key: tuple) -> tuple:
    """Numbers in numeric order, then text."""
    return tuple((0, v, "") if isinstance(v, int | float) else (1, 0, str(v)) for v in key)


def summarize_campaign(rows: list[dict], grid_keys: set[str], meta: dict) -> dict:
    """The summary JSON of a campaign's rows."""
    keys = _group_keys(rows, grid_keys)
    groups: dict[tuple, list[dict]] = defaultdict(list)
    for r in rows:
        groups[tuple(r[k] for k in keys)].append(r)
    return {
        **meta,
        "group_by": keys,
        "total": group_stats(rows) if rows else {"runs": 0},
        "groups": [
            {**dict(zip(keys, key, strict=True)), **group_stats(groups[key])}
            for key in sorted(groups, key=_order)
        ],
    }


def _mm(value: float | None) -> str:
    return "   -   " if value is None else f"{value * 1e3:+7.1f}"


def format_summary(summary: dict) -> str:
    """The summary as a table, one line per group."""
    keys = summary["group_by"]
    head = "".join(f"{k.removeprefix('push_'):>15}" for k in keys)
    has_push = any("empirical_f_max_n" in g for g in summary["groups"])
    partial = "" if summary["complete"] else f" (PARTIAL: of {summary['runs_planned']} planned)"
    lines = [
        f"{summary['campaign']}: {summary['total']['runs']} runs{partial}, "
        f"theoretical f_max (27) = {summary['f_max_n']:.1f} N",
        head + "   runs  survived  falls  CoP out  relaxed (runs/periods)  min margin [mm]"
        "  (not fallen)  max gauge" + ("  empirical f_max [N]" if has_push else ""),
    ]
    for g in summary["groups"]:
        cells = "".join(f"{str(g[k]):>15}" for k in keys)
        gauge = "-" if g["tube_max_gauge"] is None else f"{g['tube_max_gauge']:.3f}"
        line = (
            f"{cells}{g['runs']:7d}{g['survived']:10d}{g['falls']:7d}{g['cop_violations']:9d}"
            f"{g['relaxed_runs']:12d} / {g['relaxed_periods']:<9d}{_mm(g['cop_min_margin_m']):>17}"
            f"{_mm(g['cop_min_margin_up_m']):>14}{gauge:>11}"
        )
        if has_push:
            f = g.get("empirical_f_max_n")
            line += f"{'-' if f is None else f'{f:.1f}':>21}"
        if g["rejected"] or g["errors"]:
            line += f"  ({g['rejected']} rejected, {g['errors']} errors)"
        lines.append(line)
    return "\n".join(lines)
