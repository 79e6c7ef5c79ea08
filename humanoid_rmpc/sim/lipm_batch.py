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

from functools import lru_cache

import numpy as np

from humanoid_rmpc.theory.lipm import push_to_uncertainty


@lru_cache(maxsize=16)
def _period_maps(A_bytes: bytes, B_bytes: bytes, gain_bytes: bytes, n: int) -> tuple:
    """(A^i, F_i, A_cl^i for i = 0 … n, and the map of a period's v^l onto δ^i), read-only,
    for the LIPM (A, B) of a plant under the gain K (each given as its float64 bytes): the same
    for every run of a setup, so computed once."""
    A = np.frombuffer(A_bytes).reshape(2, 2)
    B = np.frombuffer(B_bytes)
    closed = A + np.outer(B, np.frombuffer(gain_bytes))
    ref_free = np.array([np.linalg.matrix_power(A, i) for i in range(n + 1)])
    ref_forced = np.zeros((n + 1, 2))
    for i in range(1, n + 1):
        ref_forced[i] = A @ ref_forced[i - 1] + B
    err_free = np.array([np.linalg.matrix_power(closed, i) for i in range(n + 1)])
    conv = np.zeros((n + 1, 2, n))  # δ^i = A_cl^i δ^0 + Σ_l conv[i, :, l] v^l
    for i in range(1, n + 1):
        conv[i, :, : i - 1] = closed @ conv[i - 1, :, : i - 1]
        conv[i, :, i - 1] = B
    for array in (ref_free, ref_forced, err_free, conv):
        array.setflags(write=False)
    return ref_free, ref_forced, err_free, conv


class LipmBatch:
    """A run of ``ticks`` ticks in periods of ``per`` ticks, for one LIPM plant."""

    def __init__(self, plant, gain: np.ndarray, pushes: np.ndarray, per: int) -> None:
        ticks = len(pushes)
        self.ticks, self.per = ticks, per
        self.periods = -(-ticks // per)
        n = per
        self.gain = np.asarray(gain, dtype=float)
        self.ref_free, self.ref_forced, self.err_free, conv = _period_maps(
            np.asarray(plant.A, dtype=float).tobytes(),
            np.asarray(plant.B, dtype=float).tobytes(),
            self.gain.tobytes(),
            n,
        )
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

    def end_maps(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Period k's maps to its end: x_ref^n = x_ref^0 @ ref_map + p_ref · forced and
        δ^n = δ^0 @ err_map + (the pushes' part, :attr:`end_pushes`), per axis (row vectors)."""
        return self._end[k][:3]

    @property
    def end_pushes(self) -> np.ndarray:
        """(periods, 4) δ's disturbance part at each period's end, (c_x, ċ_x, c_y, ċ_y)."""
        ends = [n for *_, n in self._end]
        return self.err_pushed[np.arange(self.periods), ends].reshape(self.periods, 4)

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
