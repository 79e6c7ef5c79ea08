"""A footstep plan whose landing points move and into which steps are inserted during a run.

The plan stays a :class:`~humanoid_rmpc.plan.footsteps.FootstepPlan` (phases, polygons, desired
CoP, contact targets), rebuilt from its phases whenever a landing moves; what the rebuild must
not lose is kept beside it:

- the swing paths of swings that were in flight when their landing moved
  (:class:`~humanoid_rmpc.plan.retarget.SwingPath`: re-planned from the foot's current state, no
  jump in position, velocity or acceleration);
- each single-support phase's planned stride: the offset of its landing point from the stance
  sole it steps from, in the scenario's plan (or, for an inserted step, in the stance the robot
  stood in), which the footstep QP's cost keeps;
- the number of steps inserted;
- how much longer than planned each double support has been held.

Moving the landing of phase i moves every later landing by the same offset (the strides after
it are kept), so the rest of the walk follows the adapted step. Phase indices never change: an
insertion splits the last phase (standing forever), so the ticks already logged keep theirs.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from humanoid_rmpc.plan.footsteps import OTHER, FootstepPlan
from humanoid_rmpc.plan.retarget import SwingPath
from humanoid_rmpc.scenario.schema import Phase, PlanParams


class AdaptivePlan(FootstepPlan):
    def __init__(
        self,
        params: PlanParams,
        foot_length: float,
        foot_width: float,
        period: float,
        swings: dict[int, SwingPath] | None = None,
        strides: dict[int, np.ndarray] | None = None,
        inserted: int = 0,
        ids: tuple[int, ...] | None = None,
        holds: dict[int, float] | None = None,
    ) -> None:
        super().__init__(params, foot_length, foot_width, period)
        self.params = params
        # each phase's identity: its index in the scenario's plan, or a number from there on for
        # an inserted phase (indices move on an insertion, identities do not)
        self.ids = tuple(range(len(self.phases))) if ids is None else tuple(ids)
        if len(self.ids) != len(self.phases):
            raise ValueError("one identity per phase")
        self.swings = dict(swings or {})  # phase index → retargeted swing
        if strides is None:  # the scenario's own strides
            strides = {
                i: np.array([p.land.x, p.land.y]) - p.feet[p.support].xy
                for i, p in enumerate(self.phases)
                if p.land is not None
            }
        self.strides = strides  # phase index → planned landing − stance [m] (world frame)
        self.inserted = inserted  # steps inserted so far
        self.holds = dict(holds or {})  # phase index → [s] its double support was lengthened

    def origin(self, i: int, planned: int) -> int | None:
        """The index in the scenario's plan (of ``planned`` phases) of phase i, or None for an
        inserted phase."""
        return self.ids[i] if self.ids[i] < planned else None

    def _new_ids(self, count: int) -> tuple[int, ...]:
        start = max(self.ids) + 1
        return tuple(range(start, start + count))

    def _rebuilt(self, phases: list[Phase], **changes) -> AdaptivePlan:
        kept = {"swings": self.swings, "strides": self.strides, "inserted": self.inserted}
        kept["ids"], kept["holds"] = self.ids, self.holds
        kept.update(changes)
        return AdaptivePlan(
            replace(self.params, phases=tuple(phases)),
            self.foot_length,
            self.foot_width,
            self.period,
            **kept,
        )

    def landing(self, i: int) -> np.ndarray:
        """(2,) [m] where the swing of phase i lands now."""
        land = self.phases[i].land
        return np.array([land.x, land.y])

    def moved(self, t: float, landings: dict[int, np.ndarray]) -> AdaptivePlan:
        """The plan with the swing of each phase i in ``landings`` landing at landings[i] (2,)
        [m] (yaw kept), decided at time t [s]; every later landing moves with the last one."""
        if not landings:
            return self
        phases = list(self.params.phases)
        swings = dict(self.swings)
        last = max(landings)
        shift = np.asarray(landings[last], dtype=float) - self.landing(last)
        for i, phase in enumerate(self.phases):
            if phase.land is None:
                continue
            if i in landings:
                xy = np.asarray(landings[i], dtype=float)
            elif i > last:
                xy = self.landing(i) + shift
            else:
                continue
            if np.allclose(xy, self.landing(i), rtol=0.0, atol=1e-12):
                continue
            phases[i] = replace(phases[i], land=(float(xy[0]), float(xy[1]), phase.land.yaw))
            if phase.start < t < phase.end:  # in flight: re-planned from its current state
                path = swings.get(i) or self._path(i)
                swings[i] = path.retargeted(t - phase.start, xy)
        return self._rebuilt(phases, swings=swings)

    def retimed(self, t: float, i: int, end: float) -> AdaptivePlan:
        """The plan with the swing of phase i (in flight at time t [s]) touching down at ``end``
        [s] instead; every later phase moves with it."""
        phase = self.phases[i]
        if not phase.start < t < phase.end or phase.land is None:
            raise ValueError(f"phase {i} is not a swing in flight at t = {t:.3f} s")
        phases = list(self.params.phases)
        phases[i] = replace(phases[i], duration=end - phase.start)
        swings = dict(self.swings)
        path = swings.get(i) or self._path(i)
        swings[i] = path.retimed(t - phase.start, end - phase.start, self.landing(i))
        return self._rebuilt(phases, swings=swings)

    def hold_phase(self, t: float) -> int | None:
        """The double support that :meth:`held` lengthens at time t [s]: the one under way, or in
        a single support the one that follows it; None where that is the last phase (standing:
        it lasts forever) or there is none."""
        i = self.phase_index(t)
        if self.phases[i].support != "both":
            i += 1
        if i >= len(self.phases) - 1 or self.phases[i].support != "both":
            return None
        return i

    def held(self, t: float, extra: float) -> AdaptivePlan:
        """The plan with the double support of :meth:`hold_phase` lasting ``extra`` [s] longer:
        the next lift-off comes later and every later phase moves with it (counted in
        :attr:`holds`)."""
        i = self.hold_phase(t)
        if i is None:
            raise ValueError(f"no double support to hold at t = {t:.3f} s")
        phases = list(self.params.phases)
        phases[i] = replace(phases[i], duration=self._durations[i] + extra)
        holds = dict(self.holds)
        holds[i] = holds.get(i, 0.0) + extra
        return self._rebuilt(phases, holds=holds)

    def _path(self, i: int) -> SwingPath:
        phase = self.phases[i]
        lift = phase.feet[OTHER[phase.support]]
        return SwingPath(
            (lift.x, lift.y, lift.yaw),
            (phase.land.x, phase.land.y, phase.land.yaw),
            self._durations[i],
            self.swing_height,
        )

    def with_steps(self, t: float, swing: str, single: float, double: float) -> AdaptivePlan:
        """The plan standing in its last phase (double support) at time t [s] with two steps
        inserted: the ``swing`` foot lifts off one MPC period after t, lands (where it stands
        now, until the footstep QP moves it) after ``single`` [s], and after ``double`` [s] of
        double support the other foot steps to beside it as the feet stand now; then standing."""
        last = len(self.phases) - 1
        phase = self.phases[last]
        if phase.support != "both" or not phase.start <= t + 1e-9:  # phase_index's tolerance
            raise ValueError("steps are inserted only into the last phase, in double support")
        stance = OTHER[swing]
        feet = phase.feet
        here = feet[swing].xy
        offset = feet[stance].xy - here  # the closing step lands where the stance foot stood
        phases = list(self.params.phases)
        lift_off = t + self.period
        phases[last] = replace(phases[last], duration=lift_off - phase.start)
        phases += [
            Phase(duration=single, support=stance, land=(*map(float, here), feet[swing].yaw)),
            Phase(duration=double, support="both"),
            Phase(
                duration=single,
                support=swing,
                land=(*map(float, here + offset), feet[stance].yaw),
            ),
            Phase(duration=1.0, support="both"),  # the last phase lasts forever
        ]
        strides = dict(self.strides)
        strides[last + 1] = here - feet[stance].xy
        strides[last + 3] = offset
        ids = self.ids + self._new_ids(4)
        return self._rebuilt(phases, strides=strides, inserted=self.inserted + 2, ids=ids)

    def with_step_first(self, t: float, swing: str, single: float, double: float) -> AdaptivePlan:
        """The plan walking in a double support (not its last phase) at time t [s] with one
        step inserted before the planned next one: the ``swing`` foot (the next single
        support's stance foot) lifts off one MPC period after t (or as the double support
        ends), lands where it stands now (until the footstep QP moves it) after ``single``
        [s], and after ``double`` [s] of double support the plan goes on with the step it had
        planned next. The steps already taken keep their phase indices."""
        i = self.phase_index(t)
        phase = self.phases[i]
        if phase.support != "both" or i == len(self.phases) - 1:
            raise ValueError("a step is inserted first only in a double support while walking")
        nxt = self.phases[i + 1]
        if nxt.support != swing:
            raise ValueError(f"the {swing} foot is not the next single support's stance foot")
        stance = OTHER[swing]
        feet = phase.feet
        here = feet[swing].xy
        lift_off = min(t + self.period, phase.end)
        phases = list(self.params.phases)
        phases[i] = replace(phases[i], duration=lift_off - phase.start)
        phases[i + 1 : i + 1] = [
            Phase(duration=single, support=stance, land=(*map(float, here), feet[swing].yaw)),
            Phase(duration=double, support="both"),
        ]

        def shifted(table: dict) -> dict:  # later phases two indices on
            return {k if k <= i else k + 2: v for k, v in table.items()}

        strides = shifted(self.strides)
        strides[i + 1] = here - feet[stance].xy
        ids = self.ids[: i + 1] + self._new_ids(2) + self.ids[i + 1 :]
        return self._rebuilt(
            phases,
            strides=strides,
            swings=shifted(self.swings),
            holds=shifted(self.holds),
            inserted=self.inserted + 1,
            ids=ids,
        )

    def _swing(self, i: int, lift, t: float):
        path = self.swings.get(i)
        if path is None:
            return super()._swing(i, lift, t)
        return path.target(t - self.phases[i].start)
