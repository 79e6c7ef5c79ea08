"""What watches a run as it goes: the live viewer (``run --view``), the live Rerun stream
(``run --spawn``). The base class watches nothing; :class:`Observers` combines several.

Per tick (plants stepped tick by tick only, see ``needs_ticks``) the runner asks
:meth:`RunObserver.external_push` for a push the simulator applies by itself this tick (the
viewer's mouse drag), logs it with the scheduled one, steps the plant, and shows the tick to
:meth:`RunObserver.tick`, which may stop the run. After each MPC period it hands over the
period's rows of the log (:meth:`RunObserver.period`).
"""

from __future__ import annotations

import numpy as np


class RunObserver:
    """Watches nothing (the runner's default)."""

    needs_ticks = False  # True: the plant must be stepped tick by tick (no closed-form period)
    stop_reason = ""  # why :meth:`tick` stopped the run

    def external_push(self) -> np.ndarray | None:
        """(2,) [N] horizontal push at the CoM applied this tick by someone else, or None."""
        return None

    def tick(self, phase: int, measurement, push: np.ndarray) -> bool:
        """After the plant's step (``measurement``, the tick's logged ``push`` [N]); False
        stops the run."""
        return True

    def period(self, rows: dict[str, np.ndarray], mpc: dict[str, np.ndarray]) -> None:
        """After each MPC period: its per-tick rows and its MPC entries (one row each)."""


class Observers(RunObserver):
    """Several observers as one: pushes add up, any of them may stop the run."""

    def __init__(self, *observers: RunObserver) -> None:
        self.observers = observers
        self.needs_ticks = any(o.needs_ticks for o in observers)

    def external_push(self) -> np.ndarray | None:
        pushes = [p for p in (o.external_push() for o in self.observers) if p is not None]
        return sum(pushes[1:], pushes[0]) if pushes else None

    def tick(self, phase: int, measurement, push: np.ndarray) -> bool:
        for o in self.observers:
            if not o.tick(phase, measurement, push):
                self.stop_reason = o.stop_reason
                return False
        return True

    def period(self, rows: dict[str, np.ndarray], mpc: dict[str, np.ndarray]) -> None:
        for o in self.observers:
            o.period(rows, mpc)
