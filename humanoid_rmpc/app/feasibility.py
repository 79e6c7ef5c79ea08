"""Which uncertainty field empties 𝒫 ⊖ 𝒩 ⊖ KZ (19), and by how much it must shrink.

(19) shifts each half-plane of 𝒫 by h_𝒩 + h_KZ, which grows linearly when one interval of W
(or of 𝒩) is scaled, so emptiness is monotone in that scale: a bisection finds the largest scale
s ∈ [0, 1] of one field that leaves (19) non-empty. The field named is the one that needs the
least change (W before 𝒩: when 𝒩 alone already empties (19), 𝒩 is at fault whatever W is).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from humanoid_rmpc.errors import EmptySetError, ScenarioError
from humanoid_rmpc.scenario.schema import Scenario, Uncertainty
from humanoid_rmpc.theory.margins import push_disc, robust_margins, uncertainty_box
from humanoid_rmpc.theory.sets import Polytope

BISECTIONS = 40


def _fits(scenario: Scenario, u: Uncertainty, omega: float, polygon: Polytope) -> bool:
    W = (
        push_disc(u.push_max, scenario.robot.mass, omega)
        if u.push_max is not None
        else uncertainty_box(u.w_x, u.w_y)
    )
    N = uncertainty_box(u.model_error_x, u.model_error_y)
    margins = robust_margins(omega, scenario.timing.tau, W, N, u.model_error_in_tube)
    try:
        margins.tighten(polygon)
    except EmptySetError:
        return False
    return True


def _largest_scale(fits: Callable[[float], bool]) -> float | None:
    """The largest s in [0, 1] with fits(s) (fits is monotone), None if not even s = 0."""
    if not fits(0.0):
        return None
    lo, hi = 0.0, 1.0
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if fits(mid) else (lo, mid)
    return math.floor(lo * 1000.0) / 1000.0  # rounded down: the suggested size does fit


def _scaled(interval: tuple[float, float], s: float) -> tuple[float, float]:
    return (interval[0] * s, interval[1] * s)


def empty_margin_error(
    scenario: Scenario, omega: float, polygon: Polytope, phase: int, push_limit: float
) -> ScenarioError:
    """The one-line error for a plan phase whose (19) is empty, naming the field at fault."""
    u = scenario.uncertainty
    where = f"𝒫 ⊖ 𝒩 ⊖ KZ (19) is empty for the support polygon of plan phase {phase}"

    def fits(v: Uncertainty) -> bool:
        return _fits(scenario, v, omega, polygon)

    no_w = replace(u, w_x=(0.0, 0.0), w_y=(0.0, 0.0), push_max=None)
    if not fits(no_w):  # 𝒩 alone empties (19)
        options = []
        for key, attr in (
            ("model_error_x_m", "model_error_x"),
            ("model_error_y_m", "model_error_y"),
        ):
            value = getattr(u, attr)
            s = _largest_scale(lambda s, a=attr, v=value: fits(replace(no_w, **{a: _scaled(v, s)})))
            if s is not None and any(value):
                options.append((s, key, value))
        if not options:
            s = _largest_scale(
                lambda s: fits(
                    replace(
                        no_w,
                        model_error_x=_scaled(u.model_error_x, s),
                        model_error_y=_scaled(u.model_error_y, s),
                    )
                )
            )
            options = [(s or 0.0, "model_error_y_m", u.model_error_y)]
        s, key, value = max(options)
        return ScenarioError(
            f"uncertainty.{key}",
            list(value),
            f"𝒩 too large: {where} even without W; {key} must shrink to {s:.1%} of its size "
            f"({_interval_text(_scaled(value, s))})",
        )
    if u.push_max is not None:
        s = _largest_scale(lambda s: fits(replace(u, push_max=u.push_max * s)))
        return ScenarioError(
            "uncertainty.push_max_n",
            u.push_max,
            f"W too large: {where}; pushes up to {(s or 0.0) * u.push_max:.1f} N fit with this 𝒩 "
            f"({push_limit:.1f} N with 𝒩 = 0, W_max of (26))",
        )
    options = []
    for key, attr in (("w_x_m", "w_x"), ("w_y_m", "w_y")):
        value = getattr(u, attr)
        s = _largest_scale(lambda s, a=attr, v=value: fits(replace(u, **{a: _scaled(v, s)})))
        if s is not None and any(value):
            options.append((s, key, value))
    if not options:  # neither axis alone: both must shrink
        s = _largest_scale(lambda s: fits(replace(u, w_x=_scaled(u.w_x, s), w_y=_scaled(u.w_y, s))))
        key, value = ("w_y_m", u.w_y) if any(u.w_y) else ("w_x_m", u.w_x)
        return ScenarioError(
            f"uncertainty.{key}",
            list(value),
            f"W too large: {where}; w_x_m and w_y_m must both shrink to {(s or 0.0):.1%} of "
            f"their size with this 𝒩",
        )
    s, key, value = max(options)
    return ScenarioError(
        f"uncertainty.{key}",
        list(value),
        f"W too large: {where}; {key} must shrink to {s:.1%} of its size "
        f"({_interval_text(_scaled(value, s))}) with this 𝒩 (pushes up to {push_limit:.1f} N "
        "with 𝒩 = 0, W_max of (26))",
    )


def _interval_text(interval: tuple[float, float]) -> str:
    lo, hi = np.round(interval, 5)
    return f"[{lo:+.4f}, {hi:+.4f}] m"
