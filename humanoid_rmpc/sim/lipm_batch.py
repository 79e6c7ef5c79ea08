"""The LIPM plant under the tracking law (10), a whole run at a time, in closed form.

With p = p_ref + K δ held per tick the reference and the error evolve independently over an MPC
period of n ticks:

    x_ref^i = A^i x_ref^0 + F_i p_ref,    F_i = Σ_{l<i} A^l B,
    δ^i     = A_cl^i δ^0 + Σ_{l<i} A_cl^{i−1−l} B v^l,   A_cl = A + BK,

so the closed loop needs, per period, only the state at its end (a few 2 × 2 products); the
disturbance part of δ (pushes and model-error draws, known for the whole run in advance) is
computed for every period at once, and so is every per-tick series once the run is over. A test
checks this against tick-by-tick stepping.
"""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.theory.lipm import push_to_uncertainty


class LipmBatch:
    """A run of ``ticks`` ticks in periods of ``per`` ticks, for one LIPM plant."""

    def __init__(self, plant, gain: np.ndarray, pushes: np.ndarray, per: int) -> None:
        ticks = len(pushes)
        self.ticks, self.per = ticks, per
        self.periods = -(-ticks // per)
        A, B = plant.A, plant.B
        closed = A + np.outer(B, gain)
        n = per
        self.ref_free = np.array([np.linalg.matrix_power(A, i) for i in range(n + 1)])
        self.ref_forced = np.zeros((n + 1, 2))
        for i in range(1, n + 1):
            self.ref_forced[i] = A @ self.ref_forced[i - 1] + B
        self.err_free = np.array([np.linalg.matrix_power(closed, i) for i in range(n + 1)])
        conv = np.zeros((n + 1, 2, n))  # δ^i = A_cl^i δ^0 + Σ_l conv[i, :, l] v^l
        for i in range(1, n + 1):
            conv[i, :, : i - 1] = closed @ conv[i - 1, :, : i - 1]
            conv[i, :, i - 1] = B
        self.gain = np.asarray(gain, dtype=float)
        self.pushes = pushes  # (ticks, 2) [N]
        self.model_errors = plant.draw_errors(ticks)  # g (ticks, 2) [m]
        v = push_to_uncertainty(pushes, plant.mass, plant.omega) + self.model_errors
        padded = np.zeros((self.periods * per, 2))
        padded[:ticks] = v
        # δ's disturbance part at ticks 0..n of each period: (periods, n + 1, axis, state).
        pushed = conv.reshape(-1, n) @ padded.reshape(-1, per, 2)  # (periods, (n+1)·2, axis)
        self.err_pushed = pushed.reshape(-1, n + 1, 2, 2).transpose(0, 1, 3, 2).copy()
        # Per-period end maps (the last period may be shorter).
        self._end = [self._end_maps(n)] * self.periods
        last = ticks - (self.periods - 1) * per
        self._end[-1] = self._end_maps(last)
        self.omega = plant.omega

    def _end_maps(self, n: int) -> tuple:
        return (self.ref_free[n].T, self.ref_forced[n], self.err_free[n].T, n)

    def end_of_period(self, k: int, state, reference, cop_reference):
        """(state, reference propagated) at the end of period k, from its start state, x_ref^0
        and p_ref ((2 axes, 2) each; p_ref (2,))."""
        ref_map, forced, err_map, n = self._end[k]
        ref = reference @ ref_map + cop_reference[:, None] * forced
        return ref + (state - reference) @ err_map + self.err_pushed[k, n], ref

    def series(self, states, references, cop_references, ticks: int):
        """Per tick, for the first ``ticks`` ticks: states, references, commanded CoPs, applied
        CoPs (with the model error), and the capture point after the tick. Inputs per period
        (periods, 2, 2) / (periods, 2)."""
        k, n = len(states), self.per
        # (k, axis, t) @ (n+1, t, s) → (k, n+1, axis, s) as one matrix product
        ref_free = self.ref_free.transpose(2, 0, 1).reshape(2, -1)  # (t, (n+1)·s)
        err_free = self.err_free.transpose(2, 0, 1).reshape(2, -1)
        ref = (references @ ref_free).reshape(k, 2, n + 1, 2).transpose(0, 2, 1, 3)
        ref = ref + self.ref_forced[None, :, None, :] * cop_references[:, None, :, None]
        err = (states - references) @ err_free
        err = err.reshape(k, 2, n + 1, 2).transpose(0, 2, 1, 3) + self.err_pushed[:k]
        x = ref + err  # (k, n + 1, 2, 2): ticks 0..n of each period
        cop = cop_references[:, None, :] + err[:, :n] @ self.gain
        after = x[:, 1:, :, 0] + x[:, 1:, :, 1] / self.omega  # ξ after each tick
        flat = slice(0, ticks)
        cop = cop.reshape(-1, 2)[flat]
        return (
            x[:, :n].reshape(-1, 2, 2)[flat],
            ref[:, :n].reshape(-1, 2, 2)[flat],
            cop,
            cop + self.model_errors[flat],
            after.reshape(-1, 2)[flat],
        )
