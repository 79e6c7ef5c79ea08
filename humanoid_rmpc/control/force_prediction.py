"""The external force the MPC predicts: the part of the plant's estimate f̂ that lies beyond W.

A push f on the CoM is the CoP-equivalent offset v = −f/(mω²) (27) in the LIPM,
x⁺ = A x + B (p + v). The paper's MPC plans for v ∈ W around zero; a push beyond W (a sustained
push of more than f_max, say) is invisible to its prediction, and with fixed footsteps the
guarantee ends there. Offset-free MPC predicts the estimated disturbance held over the horizon.
Here only its part beyond W is predicted,

    v̂_b = v̂ − Π_W(v̂),    v̂ = −f̂/(mω²),

with Π_W the nearest point of W. The rest, Π_W(v̂), lies in W, so the disturbance the tube still
has to reject, v − v̂_b, is in W whenever the estimate is exact and the push does not change
over the period: the paper's invariance argument holds for it unchanged. A push inside W gives
v̂_b = 0, so a run whose pushes stay in W is the run without prediction, tick for tick.

With v̂_b held, the LIPM reads x⁺ = A x + B p_e with the effective CoP p_e = p + v̂_b, and the
MPC of :mod:`~humanoid_rmpc.control.mpc` is solved in p_e: every CoP-side quantity moves by v̂_b
(the polygons of (19), the terminal polygon of (29), p_d, and c_d, the CoM at rest over p_d,
which under the force is p_d + v̂_b), the state does not, and the CoP sent on is p_e − v̂_b. The
tracking reference (9) is integrated with p_e (``control.tracking``), so x − x_ref follows the
tube dynamics driven by v − v̂_b.

How long the force is predicted to last is a model: the QPs take v̂_b per step of the horizon,
v̂_b^0 … v̂_b^{N−1}, and at the terminal state, v̂_b^N. Here it is held over all of them (the
constant disturbance of offset-free MPC). Measured on the LIPM (README), a prediction lasting
as long again as the push had lasted (one step at first) did no better on 0.2 s pushes and lost
the sustained ones; what costs the short pushes is elsewhere: a predicted push is planned
against, with the CoP inside the tightened polygons, while an unpredicted one is rejected by the
tracking feedback, which uses the margin KZ (and, saturating, the whole sole) against it.

When it starts is a choice too (``after``, ``[mpc] force_prediction_after_s``): the estimate
beyond W is predicted only once it has been beyond W at every period start for ``after``
seconds. A push that ends sooner is never planned against: it is left, as without prediction,
to the tracking feedback, the stepping and the angular momentum; a sustained one is predicted
from then on, until the estimate comes back inside W.
"""

from __future__ import annotations

import math

import numpy as np

from humanoid_rmpc.theory.lipm import push_to_uncertainty
from humanoid_rmpc.theory.nearest import nearest_point
from humanoid_rmpc.theory.sets import Polytope


class ForcePrediction:
    """v̂_b of an estimate f̂ for one (W, m, ω), held over a horizon of N steps."""

    def __init__(
        self, W: Polytope, mass: float, omega: float, horizon: int = 1, after: float = 0.0
    ) -> None:
        self.W, self.mass, self.omega, self.horizon = W, mass, omega, horizon
        self.after = after  # [s] beyond W this long before it is predicted (module docstring)
        self._beyond_since: float | None = None  # [s] first period start of the current run
        # [N] the largest force whose v lies in W whatever its direction: the distance from the
        # origin to W's boundary (W holds the origin), as a force
        inner = max(0.0, float(W.signed_distance(np.zeros(W.dim))))
        self._inner_force = inner * mass * omega**2

    def horizon_offsets(self, force: np.ndarray, time: float = 0.0) -> np.ndarray | None:
        """v̂_b at steps 0 … N−1 and at the terminal state (N + 1, 2) [m] for the estimate
        ``force`` (2,) [N] of the period starting at ``time`` [s] (periods in order), or None
        when nothing is predicted: the estimate inside W, or beyond it for less than
        :attr:`after`."""
        offset = self.offset(force)
        if not offset.any():
            self._beyond_since = None
            return None
        if self._beyond_since is None:
            self._beyond_since = time
        if time - self._beyond_since < self.after - 1e-9:  # 1e-9 s: the period grid's round-off
            return None
        return np.tile(offset, (self.horizon + 1, 1))

    def offset(self, force: np.ndarray) -> np.ndarray:
        """v̂_b (2,) [m] of the horizontal estimate ``force`` (2,) [N]; zero inside W."""
        v = push_to_uncertainty(np.asarray(force, dtype=float)[:2], self.mass, self.omega)
        return v - nearest_point(self.W, v)

    def beyond(self, force: np.ndarray) -> float:
        """How far the horizontal estimate ``force`` (2,) [N] lies beyond W, |mω² v̂_b| [N]."""
        if math.hypot(float(force[0]), float(force[1])) <= self._inner_force:
            return 0.0  # inside W's inscribed disc: no projection needed (the per-tick case)
        return float(np.hypot(*self.force(self.offset(force))))

    def force(self, offset: np.ndarray) -> np.ndarray:
        """The part of the force that ``offset`` predicts, −mω² v̂_b (2,) [N]."""
        return -np.asarray(offset, dtype=float) * (self.mass * self.omega**2)
