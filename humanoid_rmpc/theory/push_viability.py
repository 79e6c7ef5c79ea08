"""Can any stepping survive a known push? An exact one-axis bound for the LIPM with steps.

On one horizontal axis the capture point ξ = c + ċ/ω of the LIPM (4), pushed by a force f on the
CoM, obeys

    ξ̇ = ω (ξ − p + d),   d = f / (m ω²)   [m], the push's CoP-equivalent offset (eq. (27): d = −v),

so ξ runs away from p − d at the rate ω|ξ − p + d|. With the push along +axis, ξ can be held
only while the CoP can reach ξ + d: the sole edge furthest along the push, P = max_k (y_k + l)
over the soles in contact (l the soles' half-extent along the axis), must satisfy ξ + d ≤ P.
Steps move P, within the leg's reach of the other foot, but only after a swing of some minimum
duration during which the CoP is confined to the other sole.

This module decides, for a LIPM state, a rectangular push pulse (d for ``duration`` seconds from
now) and stepping limits, whether **any** footstep sequence and CoP trajectory on this axis can
bring ξ back inside the support — and returns the schedule that does. It is a relaxation of the
planar problem, so that "not survivable" here (up to the time grid below) holds in the plane too:

- the other axis is ignored (any landing along it, no coupling through a yawed sole);
- the soles are untightened (no 𝒩, no KZ) and the push is known in advance, exactly;
- the side away from the push is ignored: the CoP may go anywhere behind ξ + d.

Exact, not approximate, within those relaxations and one restriction: lift-offs and touchdowns
fall on a grid of ``grid`` seconds (the CoP itself is optimal: held at ξ + d while the support
reaches it, at the support's edge P otherwise, which is what maximises the pull back at every
instant). The search is a dynamic programme over that grid. Its state is translation invariant:
the contact mode and the time spent in it, the feet's separation g = y_left − y_right and
ξ − y_left, whose smaller value is always better (everything downstream is monotone in it). The
landings are greedy and that is optimal: each foot lands as far along the push as its reach from
the other allows (P, and every later landing bound, only grow with the feet's positions), so g
takes three values only: the initial one and the two landings' offsets.

It is a bound on the LIPM, a point mass: a humanoid's centroidal angular momentum moves its
centroidal moment pivot off the CoP for a while (a trunk that rolls with a short push), which
the bound does not count; against a sustained push that reserve is soon spent.

Reach: ``reach[side] = (lo, hi)`` is where the sole ``side`` may land relative to the other sole
along the axis [m]. Laterally, without crossing, the left foot lands 0.16 … 0.45 m to the left of
the right one and the right foot 0.16 … 0.45 m to its right: reach = {"left": (0.16, 0.45),
"right": (−0.45, −0.16)}; :func:`mirrored` turns a push along −axis into one along +axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

from humanoid_rmpc.theory.lipm import push_to_uncertainty

SIDES = ("left", "right")
_OTHER = {"left": "right", "right": "left"}
BOTH = "both"


@dataclass(frozen=True)
class Stepping:
    """What the legs can do, along the axis."""

    half_extent: float  # [m] a sole's half-length along the axis (both soles alike)
    reach: dict[str, tuple[float, float]]  # [m] landing of each sole relative to the other
    min_swing: float  # [s] lift-off to touchdown, at least
    min_double_support: float = 0.0  # [s] touchdown to the next lift-off, at least


@dataclass(frozen=True)
class AxisState:
    """The LIPM and its feet at the push start, along the axis."""

    capture_point: float  # ξ [m]
    feet: dict[str, float]  # [m] each sole centre (a swinging sole: its lift-off position)
    swinging: str | None = None  # the sole in flight, None in double support
    elapsed: float = math.inf  # [s] since that sole's lift-off (or since the last touchdown)


class Step(NamedTuple):
    side: str
    lift_off: float  # [s] from the push start
    touchdown: float  # [s]
    position: float  # [m] where it lands (greedy: as far along the push as its reach allows)


class Verdict(NamedTuple):
    survivable: bool
    captured_at: float | None  # [s] from the push start: from then on ξ can be held (None: never)
    steps: tuple[Step, ...]  # the schedule that captures it (or the last one tried: empty)
    margin: float  # [m] the best P − (ξ + d) reached (≥ 0: captured), over the horizon


def push_offset(force: float, mass: float, omega: float) -> float:
    """d = f / (m ω²) [m]: the CoP offset that balances a force f [N] on the CoM, −v of (27)."""
    return -float(push_to_uncertainty(force, mass, omega))


def mirrored(state: AxisState, stepping: Stepping) -> tuple[AxisState, Stepping]:
    """The same situation reflected (y → −y): a push along −axis becomes one along +axis."""
    feet = {side: -y for side, y in state.feet.items()}
    reach = {side: (-hi, -lo) for side, (lo, hi) in stepping.reach.items()}
    return replace(state, capture_point=-state.capture_point, feet=feet), replace(
        stepping, reach=reach
    )


def survivable(
    omega: float,
    state: AxisState,
    offset: float,
    duration: float,
    stepping: Stepping,
    grid: float = 0.01,
    after: float = 2.0,
) -> Verdict:
    """Whether ξ can be brought back inside the support while a push of CoP-equivalent ``offset``
    d ≥ 0 [m] (along +axis) acts for ``duration`` [s] from now, or within ``after`` [s] of its
    end. ``grid`` [s]: the time step of lift-offs and touchdowns (``duration`` is rounded to it).
    """
    if offset < 0.0:
        raise ValueError(f"offset must be >= 0 m (mirror a push along -axis), got {offset}")
    if grid <= 0.0:
        raise ValueError(f"grid must be > 0 s, got {grid}")
    for side in SIDES:
        lo, hi = stepping.reach[side]
        if lo > hi:
            raise ValueError(f"reach[{side!r}] must be (lo, hi) with lo <= hi, got {(lo, hi)}")
    growth = math.exp(omega * grid)
    push_ticks = round(duration / grid)
    ticks = push_ticks + round(after / grid)
    swing_ticks = math.ceil(stepping.min_swing / grid - 1e-9)
    ds_ticks = math.ceil(stepping.min_double_support / grid - 1e-9)
    edge = stepping.half_extent
    land = {side: stepping.reach[side][1] for side in SIDES}  # greedy offsets

    left, right = state.feet["left"], state.feet["right"]
    mode = state.swinging or BOTH
    cap = swing_ticks if mode != BOTH else ds_ticks
    elapsed = (
        min(cap, math.floor(state.elapsed / grid + 1e-9)) if math.isfinite(state.elapsed) else cap
    )
    # a state: (mode, ticks in mode capped, g = y_left − y_right) → (ξ − y_left, back-pointer)
    key0 = (mode, elapsed, left - right)
    layer: dict[tuple, tuple[float, tuple | None]] = {key0: (state.capture_point - left, None)}
    history: list[dict] = [layer]
    best_margin = -math.inf

    def support_edge(mode: str, g: float) -> float:
        """P − y_left: the furthest CoP along +axis of the soles in contact."""
        if mode == BOTH:
            return max(0.0, -g) + edge
        return (0.0 if mode == "right" else -g) + edge  # the sole in contact is the other one

    for i in range(ticks + 1):
        d = offset if i < push_ticks else 0.0
        for (mode, tau, g), (x, _) in layer.items():
            margin = support_edge(mode, g) - (x + d)
            best_margin = max(best_margin, margin)
            if margin >= 0.0:  # ξ held from here on (the push ends no later than it can last)
                steps = _schedule(history, i, (mode, tau, g), grid, state)
                return Verdict(True, i * grid, steps, margin)
        if i == ticks:
            break
        following: dict[tuple, tuple[float, tuple | None]] = {}
        for (mode, tau, g), (x, _) in layer.items():
            for new_mode, new_tau, new_g, shift in _options(
                mode, tau, g, land, swing_ticks, ds_ticks
            ):
                xs = x - shift
                a = support_edge(new_mode, new_g)  # the new mode's support, over the interval
                if xs + d > a:  # CoP at the edge: ξ runs away
                    xs = (a - d) + (xs - (a - d)) * growth
                key = (new_mode, new_tau, new_g)
                if key not in following or xs < following[key][0]:
                    following[key] = (xs, (mode, tau, g))
        layer = following
        history.append(layer)
    return Verdict(False, None, (), best_margin)


def _options(
    mode: str, tau: int, g: float, land: dict[str, float], swing_ticks: int, ds_ticks: int
) -> list[tuple[str, int, float, float]]:
    """What may happen at a grid time from (mode, ticks in it, g): stay, lift a sole (double
    support), land the swinging one (then, without a minimum double support, lift the other at
    once). Each as (mode, ticks, g, shift of ξ − y_left)."""
    cap = swing_ticks if mode != BOTH else ds_ticks
    options = [(mode, min(tau + 1, cap), g, 0.0)]
    if mode == BOTH and tau >= ds_ticks:
        options += [(side, 1, g, 0.0) for side in SIDES]
    if mode != BOTH and tau >= swing_ticks:
        if mode == "left":  # the left sole lands at y_right + land: ξ − y_left shifts
            landed, shift = land["left"], land["left"] - g
        else:  # the right sole lands at y_left + land
            landed, shift = -land["right"], 0.0
        options.append((BOTH, min(1, ds_ticks), landed, shift))
        if ds_ticks == 0:  # touchdown and the other sole's lift-off at once
            options.append((_OTHER[mode], 1, landed, shift))
    return options


def _schedule(
    history: list[dict], i: int, key: tuple, grid: float, state: AxisState
) -> tuple[Step, ...]:
    """The lift-offs and touchdowns of the path that reached ``key`` at grid time ``i`` from
    ``state`` (the positions follow from the states' g)."""
    path = [key]
    for k in range(i, 0, -1):
        key = history[k][key][1]
        path.append(key)
    path.reverse()  # path[k]: the state at grid time k (its mode held over the interval before)
    steps: list[Step] = []
    lift = {state.swinging: -state.elapsed} if state.swinging else {}
    y_left = state.feet["left"]
    for k in range(1, len(path)):
        before, now, g = path[k - 1][0], path[k][0], path[k][2]
        t = (k - 1) * grid  # the event happened at the start of interval k
        if before in SIDES and now != before:  # a touchdown (then maybe the other's lift-off)
            if before == "left":
                y_left += g - path[k - 1][2]  # y_left' = y_right + g' with y_right = y_left − g
                position = y_left
            else:
                position = y_left - g
            steps.append(Step(before, lift[before], t, position))
        if now in SIDES and now != before:
            lift[now] = t
    return tuple(steps)
