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
"""

from __future__ import annotations

import numpy as np

from humanoid_rmpc.theory.lipm import push_to_uncertainty
from humanoid_rmpc.theory.nearest import nearest_point
from humanoid_rmpc.theory.sets import Polytope

ZERO = np.zeros(2)
ZERO.setflags(write=False)


class ForcePrediction:
    """v̂_b of an estimate f̂ for one (W, m, ω)."""

    def __init__(self, W: Polytope, mass: float, omega: float) -> None:
        self.W, self.mass, self.omega = W, mass, omega

    def offset(self, force: np.ndarray) -> np.ndarray:
        """v̂_b (2,) [m] of the horizontal estimate ``force`` (2,) [N]; zero inside W."""
        v = push_to_uncertainty(np.asarray(force, dtype=float)[:2], self.mass, self.omega)
        return v - nearest_point(self.W, v)

    def force(self, offset: np.ndarray) -> np.ndarray:
        """The part of the force that ``offset`` predicts, −mω² v̂_b (2,) [N]."""
        return -np.asarray(offset, dtype=float) * (self.mass * self.omega**2)
