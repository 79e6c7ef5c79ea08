"""Whole-body task-space inverse dynamics: one QP per control tick (ProxSuite by default).

Decision variables x = [q̈ (nv), λ_k per contact sole k (6)]: the generalised accelerations and
one wrench per sole in contact, λ = [f, τ] in the sole frame at the sole centre (a 6-D wrench
rather than four corner forces: 12 variables instead of 24 in double support, and the exact
corner-force cone of a rectangular sole written on the wrench, Caron et al., "Stability of
surface contacts", ICRA 2015). A swinging sole has no variables (its wrench is zero, exactly).
The joint torques are eliminated: they follow from the actuated rows of the dynamics,

    τ = M_a q̈ + h_a − Σ J_a,kᵀ λ_k.

Hard constraints (the layout of each support's QP: :mod:`humanoid_rmpc.control.wbc_support`):

- floating-base dynamics, the 6 unactuated rows: M_u q̈ + h_u = Σ J_u,kᵀ λ_k;
- per contact sole k: sole acceleration J_k q̈ + J̇_k v = −K_d v_k (LOCAL, 6 rows);
- per contact sole, 17 rows on λ_k: f_min ≤ f_z ≤ f_max (force-transfer ramp: f_max =
  weight·m·g·(1 + margin)), the friction pyramid |f_x|, |f_y| ≤ μ/√2 f_z (inside MuJoCo's cone),
  the CoP in the sole |τ_x| ≤ l_y f_z, |τ_y| ≤ l_x f_z, and the 8 yaw-torque rows of the
  corner-force cone;
- torque limits: τ_min ≤ M_a q̈ + h_a − Σ J_a,kᵀ λ_k ≤ τ_max;
- joint position limits as acceleration bounds: q_min ≤ q + v h + ½ q̈ h² ≤ q_max over the
  horizon h (hinge joints: q[7:] and v[6:] share the joint order).

External force. A force f̂ [N] (the plant's estimate of a push, world frame), applied like the
pushes to the base body at the whole-body CoM, enters the unactuated rows of the dynamics as its
generalised force on the free flyer (:meth:`RobotTerms.base_force`); it moves the CoM without a
moment about it.

Cost Σ wᵢ‖Tᵢ q̈ − tᵢ‖² + regularisation, with the tasks: horizontal CoM acceleration of the LIPM
(7) with the commanded CoP p held and the push, c̈ = ω²(c − p) + f̂/m, averaged over the time h
the torques will be held (:func:`lipm_mean_acceleration`), so that the CoM follows (7) and, with
L̇ = 0 and c̈ᶻ = 0, the contact CoP is p: the model error n of (5) is what the QP's L̇ and c̈ᶻ
leave; CoM height PD; angular momentum damping L̇ = −K_L L (its horizontal rows priced low while
:attr:`WholeBodyController.recovering`, beyond W: ``WbcConfig.recovery_angular_momentum_weight``);
base and torso upright with the feet's mean yaw; swing-foot pose tracking (feed-forward + PD); a
posture PD toward the stand configuration.

Per tick the build fills preallocated arrays in place: the rows of the task matrix are written
with their weights folded into the copy, the Hessian's q̈ block is one product TᵀT, and what
changes only with the support (which QP, which rows are swing rows) or with the feet's headings
is set when it changes.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from humanoid_rmpc.control.qp_proxsuite import NO_BOUND
from humanoid_rmpc.control.wbc_config import WbcConfig
from humanoid_rmpc.control.wbc_support import (
    CONE_ROWS,
    SOLVERS,
    WRENCH,
    WRENCH_SCALE,
    SupportQp,
    contact_cone,
)
from humanoid_rmpc.control.wbc_swing import SwingTask
from humanoid_rmpc.control.wbc_tasks import RobotTerms, mean_yaw, rotation_error, yaw_rotation
from humanoid_rmpc.plan.contacts import SIDES, ContactTargets

__all__ = [
    "CONE_ROWS",
    "WRENCH",
    "WRENCH_SCALE",
    "WbcConfig",
    "WbcSolution",
    "WholeBodyController",
    "contact_cone",
    "lipm_mean_acceleration",
]

GRAVITY = 9.81  # [m/s²]
TASK_ROWS = 24  # CoM 3, angular momentum 3, base 3, torso 3, swing 6 + 6


class WbcSolution(NamedTuple):
    """One tick's solution."""

    joint_accelerations: np.ndarray  # (nv,) q̈, Pinocchio's local velocity convention
    wrenches: np.ndarray  # (2, 6) [f (N), τ (N·m)] per sole (left, right), sole frame
    joint_torques: np.ndarray  # (nv − 6,) τ [N·m], Pinocchio joint order
    iterations: int  # solver iterations


def lipm_mean_acceleration(
    com: float, com_velocity: float, cop: float, omega: float, hold: float
) -> float:
    """Mean CoM acceleration [m/s²] of the LIPM c̈ = ω²(c − p) over ``hold`` [s] with p held:
    (ċ(h) − ċ(0)) / h = [ω sinh(ωh)(c − p) + (cosh(ωh) − 1) ċ] / h, → ω²(c − p) as h → 0.
    Torques held over h then give the CoM the LIPM's velocity at the end of the hold."""
    if hold <= 0.0:
        return omega * omega * (com - cop)
    wh = omega * hold
    return (omega * math.sinh(wh) * (com - cop) + (math.cosh(wh) - 1.0) * com_velocity) / hold


class WholeBodyController:
    """The whole-body QPs of one robot (one per support, built on first use), refilled per tick."""

    def __init__(
        self,
        terms: RobotTerms,
        stand_q: np.ndarray,
        torque_limits: np.ndarray,
        sole_half_extents: tuple[float, float],
        config: WbcConfig | None = None,
        joint_limits: tuple[np.ndarray, np.ndarray] | None = None,
        upper_body: np.ndarray | None = None,
    ) -> None:
        """``joint_limits`` (q_min, q_max) [rad] and the ``upper_body`` mask (bool) are per
        actuated joint, in Pinocchio's joint order; ``torque_limits`` is |τ|max or (τ_min, τ_max).
        """
        self.terms = terms
        self.config = cfg = config or WbcConfig()
        if cfg.solver not in SOLVERS:
            raise ValueError(f"unknown whole-body QP solver {cfg.solver!r} (one of {SOLVERS})")
        nv = terms.nv
        self.nv, self.na = nv, nv - 6
        limits = np.asarray(torque_limits, dtype=float)
        if limits.ndim == 1:
            limits = np.stack([-limits, limits])
        self.torque_min, self.torque_max = limits[0].copy(), limits[1].copy()  # [N·m]
        self.stand_q = np.asarray(stand_q, dtype=float).copy()
        self.half_extents = (float(sole_half_extents[0]), float(sole_half_extents[1]))  # [m]
        self.weight = terms.mass * GRAVITY  # [N]
        if terms.model.nq != nv + 1:
            raise ValueError("the whole-body QP expects a free base and hinge/slide joints only")
        self._cone = contact_cone(cfg.friction, *self.half_extents)
        self._wrench_regularisation = WRENCH_SCALE**2 * np.array(
            [cfg.force_regularisation] * 3 + [cfg.moment_regularisation] * 3
        )
        self._supports: dict[tuple[str, ...], SupportQp] = {}
        self._support: SupportQp | None = None  # the support of the last build
        self._solved: SupportQp | None = None  # the support of the last solution
        # joint limits as q̈ bounds: (q_min − q − v h)·2/h² ≤ q̈ ≤ (q_max − q − v h)·2/h²
        if joint_limits is None:
            joint_limits = (np.full(self.na, -np.inf), np.full(self.na, np.inf))
        margin, h = cfg.joint_limit_margin, cfg.joint_limit_horizon
        self.joint_min = np.asarray(joint_limits[0], dtype=float) + margin  # [rad]
        self.joint_max = np.asarray(joint_limits[1], dtype=float) - margin  # [rad]
        self._limited = np.isfinite(self.joint_min) & np.isfinite(self.joint_max)
        self._all_limited = bool(self._limited.all())
        self._limit_scale = 2.0 / h**2  # [1/s²]
        self._scaled_min = np.where(self._limited, self.joint_min, 0.0) * self._limit_scale
        self._scaled_max = np.where(self._limited, self.joint_max, 0.0) * self._limit_scale
        self._limit_work = np.zeros(self.na)
        # tasks: rows T (TASK_ROWS, nv) and targets y, both with their √weights folded in
        sqrt_w = np.sqrt(
            [cfg.com_weight] * 2
            + [cfg.com_height_weight]
            + [cfg.angular_momentum_weight] * 2
            + [cfg.yaw_momentum_weight]
            + [cfg.base_weight] * 3
            + [cfg.torso_weight] * 3
            + [cfg.swing_weight] * 12
        )
        self._sqrt_w = sqrt_w
        self._com_row_scale = (sqrt_w[0:3] / terms.mass)[:, None]
        self._momentum_row_scale = sqrt_w[3:6, None].copy()
        # beyond W (``recovering``): the horizontal angular-momentum rows priced low
        recovery_w = sqrt_w.copy()
        recovery_w[3:5] = math.sqrt(cfg.recovery_angular_momentum_weight)
        self._recovery_sqrt_w = recovery_w
        self._recovery_momentum_row_scale = recovery_w[3:6, None].copy()
        self.recovering = False  # set per tick by the plant: beyond W, see WbcConfig
        self._task = np.zeros((TASK_ROWS, nv))
        self._target = np.zeros(TASK_ROWS)
        self._orientation_rows = (
            ("base", self._task[6:9], self._target[6:9], float(sqrt_w[6])),
            ("torso", self._task[9:12], self._target[9:12], float(sqrt_w[9])),
        )
        self._swing = tuple(
            SwingTask(
                side,
                self._task[12 + 6 * k : 18 + 6 * k],
                self._target[12 + 6 * k : 18 + 6 * k],
                float(sqrt_w[12]),
                cfg,
            )
            for k, side in enumerate(SIDES)
        )
        upper = np.zeros(self.na, dtype=bool) if upper_body is None else np.asarray(upper_body)
        self.posture_weights = np.where(upper, cfg.upper_body_posture_weight, cfg.posture_weight)
        self._posture_kp = cfg.posture_kp * self.posture_weights
        self._posture_kd = cfg.posture_kd * self.posture_weights
        self._posture_work = (np.zeros(self.na), np.zeros(self.na))
        self._regularisation = np.full(nv, cfg.acceleration_regularisation)
        self._regularisation[6:] += self.posture_weights
        self.com_acceleration_target = np.zeros(3)  # [m/s²] of the last build
        self.external_force = np.zeros(3)  # [N] f̂ at the CoM, world frame, used by build
        self._external_generalised = np.zeros(6)  # f̂ on the free flyer [N, N·m]
        self._hold_terms: tuple[float, float, float, float] | None = None  # (ω, h, ω sinh, cosh−1)
        self._heading_key: tuple[float, float] | None = None
        self._heading = np.eye(3)
        self.torques = np.zeros(self.na)
        self._in_contact = np.zeros(2, dtype=bool)
        self.retries = 0  # failed solves redone from scratch, every support's QP together
        self.torque_limited = 0  # solves whose torque rows were active (the whole QP solved)

    @property
    def in_contact(self) -> np.ndarray:
        """(2,) bool: the soles (left, right) that the last build treated as contacts."""
        return self._in_contact

    @property
    def qp(self):
        """The QP of the support of the last build (or of double support before any)."""
        return (self._support or self._support_qp(SIDES)).qp

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Evaluate the model at the measured state (Pinocchio q (nq,), v (nv,))."""
        self.terms.update(q, v)

    def _support_qp(self, support: tuple[str, ...]) -> SupportQp:
        qp = self._supports.get(support)
        if qp is None:
            cfg = self.config
            qp = SupportQp(
                support, self.nv, self._cone, self._wrench_regularisation, cfg.solver, cfg.qp
            )
            self._supports[support] = qp
        return qp

    def build(
        self,
        cop: np.ndarray,
        com_height: float,
        omega: float,
        contacts: ContactTargets,
        hold: float = 0.0,
    ) -> None:
        """Fill the QP for the commanded CoP ``cop`` (2,) [m], LIPM ``com_height`` [m], ω [1/s],
        torques held for ``hold`` [s], with :attr:`external_force` at the CoM."""
        t, cfg = self.terms, self.config
        feet = (contacts.left, contacts.right)
        left_on, right_on = bool(feet[0].in_contact), bool(feet[1].in_contact)
        in_contact = self._in_contact
        in_contact[0], in_contact[1] = left_on, right_on
        support = ("left", "right") if left_on and right_on else ("left",) if left_on else ()
        if right_on and not left_on:
            support = ("right",)
        sqp = self._support = self._support_qp(support)
        ground = 0.0  # [m] mean height of the support soles
        if left_on and right_on:
            ground = (float(feet[0].position[2]) + float(feet[1].position[2])) / 2
        elif support:
            ground = float(feet[0 if left_on else 1].position[2])

        # Dynamics: unactuated rows as equalities, actuated rows inside the torque limits.
        inertia, bias = t.inertia, t.bias
        np.copyto(sqp.base_q, inertia[:6])
        np.negative(bias[:6], out=sqp.base_b)
        np.copyto(sqp.torque_q, inertia[6:])
        np.subtract(self.torque_min, bias[6:], out=sqp.torque_l)
        np.subtract(self.torque_max, bias[6:], out=sqp.torque_u)
        force = self.external_force
        fx, fy, fz = force.tolist()
        if fx or fy or fz:  # M_u q̈ + h_u = Σ J_u,kᵀ λ_k + f̂ on the free flyer
            external = self._external_generalised
            t.base_force(force, t.com, external)
            sqp.base_b += external
        weight = self.weight * (1.0 + cfg.ramp_margin) / WRENCH_SCALE
        for blocks in sqp.contacts:
            foot = feet[0] if blocks.side == "left" else feet[1]
            frame = t.sole(blocks.side)
            J = frame.jacobian
            np.multiply(J[:, :6].T, -WRENCH_SCALE, out=blocks.base_wrench)
            np.multiply(J[:, 6:].T, -WRENCH_SCALE, out=blocks.torque_wrench)
            np.copyto(blocks.rows_q, J)
            rows_b = blocks.rows_b
            np.multiply(frame.velocity, -cfg.contact_kd, out=rows_b)
            rows_b -= frame.drift
            f_max = max(foot.weight, 0.0) * weight
            f_min = min(
                max(cfg.min_normal_force * foot.weight, foot.min_force) / WRENCH_SCALE, f_max
            )
            blocks.force_bounds[0][0] = f_min
            blocks.force_bounds[1][0] = f_max
        for k in range(2):
            if in_contact[k]:
                self._swing[k].stop()
            else:
                self._swing[k].fill(t, feet[k])

        # Tasks, as rows T q̈ = target with the √weights folded in.
        T, y = self._task, self._target
        np.multiply(t.centroidal_map[:3], self._com_row_scale, out=T[0:3])
        acc = self.com_acceleration_target
        cx, cy, cz = t.com.tolist()
        vx, vy, vz = t.com_velocity.tolist()
        px, py = float(cop[0]), float(cop[1])
        mass = t.mass
        if hold > 0.0:
            a_x = self._hold_acceleration(cx - px, vx, omega, hold)
            a_y = self._hold_acceleration(cy - py, vy, omega, hold)
        else:
            a_x, a_y = omega * omega * (cx - px), omega * omega * (cy - py)
        a_x += fx / mass
        a_y += fy / mass
        a_z = cfg.com_height_kp * (com_height + ground - cz) - cfg.com_height_kd * vz
        acc[0], acc[1], acc[2] = a_x, a_y, a_z
        dx, dy, dz, lx, ly, lz = t.centroidal_drift.tolist()
        hx, hy, hz = t.centroidal_momentum[3:].tolist()
        if self.recovering:
            w, momentum_scale = self._recovery_sqrt_w, self._recovery_momentum_row_scale
        else:
            w, momentum_scale = self._sqrt_w, self._momentum_row_scale
        kd = cfg.angular_momentum_kd
        y[0:6] = (
            w[0] * (a_x - dx / mass),
            w[1] * (a_y - dy / mass),
            w[2] * (a_z - dz / mass),
            w[3] * (-kd * hx - lx),
            w[4] * (-kd * hy - ly),
            w[5] * (-kd * hz - lz),
        )
        np.multiply(t.centroidal_map[3:], momentum_scale, out=T[3:6])
        heading = self._heading_of(feet[0].yaw, feet[1].yaw)
        for name, rows, target, scale in self._orientation_rows:
            orientation = t.orientation(name)
            if orientation is None:
                continue
            np.multiply(orientation.jacobian, scale, out=rows)
            error = rotation_error(orientation.rotation, heading)
            error *= cfg.orientation_kp * scale
            error -= (cfg.orientation_kd * scale) * orientation.angular_velocity
            error -= scale * orientation.drift
            target[:] = error

        nv = self.nv
        np.matmul(T.T, T, out=sqp.hessian_q)
        sqp.hessian_diagonal += self._regularisation
        g = sqp.gradient_q
        np.matmul(y, T, out=g)
        # posture PD on the joints, weighted: g_a −= w ⊙ (K_p (q* ⊖ q) − K_d v_a)
        posture, work = self._posture_work
        t.posture_error(self.stand_q, out=posture)
        posture *= self._posture_kp
        np.multiply(t.v[6:], self._posture_kd, out=work)
        posture -= work
        g[6:nv] += posture
        np.negative(g, out=g)
        self._joint_limit_bounds(sqp)

    def _hold_acceleration(self, offset: float, velocity: float, omega: float, hold: float):
        """:func:`lipm_mean_acceleration` with its hyperbolic terms computed once per (ω, h)."""
        terms = self._hold_terms
        if terms is None or terms[0] != omega or terms[1] != hold:
            wh = omega * hold
            terms = self._hold_terms = (omega, hold, omega * math.sinh(wh), math.cosh(wh) - 1.0)
        return (terms[2] * offset + terms[3] * velocity) / hold

    def _heading_of(self, left_yaw: float, right_yaw: float) -> np.ndarray:
        """Rotation of the feet's mean heading (recomputed when a yaw changes)."""
        key = (float(left_yaw), float(right_yaw))
        if key != self._heading_key:
            self._heading = yaw_rotation(mean_yaw(key))
            self._heading_key = key
        return self._heading

    def _joint_limit_bounds(self, sqp: SupportQp) -> None:
        """q̈ bounds keeping q + v h + ½ q̈ h² inside [q_min, q_max] (h = joint_limit_horizon)."""
        h = self.config.joint_limit_horizon
        q, v = self.terms.q[7:], self.terms.v[6:]
        lo, hi, work = sqp.limit_l, sqp.limit_u, self._limit_work
        np.multiply(v, h, out=work)
        work += q  # q + v h
        work *= self._limit_scale
        np.subtract(self._scaled_min, work, out=lo)
        np.subtract(self._scaled_max, work, out=hi)
        np.minimum(lo, hi, out=lo)  # beyond a limit already: the bound pulls back, stays feasible
        if not self._all_limited:
            lo[~self._limited] = -NO_BOUND
            hi[~self._limited] = NO_BOUND

    def solve(self) -> WbcSolution:
        """Solve the built QP (raises :class:`~humanoid_rmpc.errors.SolverError`) → torques."""
        sqp, solved = self._support, self._solved
        initial = None
        if solved is not None and solved is not sqp:  # a new support: start from the last one
            initial = sqp.initial_guess(solved)
        self._solved = None
        retries, limited = sqp.retries, sqp.full_solves
        try:
            sqp.solve(initial)
        finally:
            self.retries += sqp.retries - retries  # failed solves redone from scratch, all QPs
            self.torque_limited += sqp.full_solves - limited
        self._solved = sqp
        return self.solution()

    def solution(self) -> WbcSolution:
        """The last solve's accelerations, wrenches and the torques of the actuated rows."""
        sqp = self._support
        x = sqp.x
        nv = self.nv
        wrenches = np.zeros((2, WRENCH))
        for blocks in sqp.contacts:
            np.multiply(x[blocks.variables], WRENCH_SCALE, out=wrenches[SIDES.index(blocks.side)])
        # τ = M_a q̈ + h_a − Σ J_a,kᵀ λ_k: the torque rows applied to x (by the solve), plus h_a
        tau = self.torques
        np.add(sqp.joint_torques, self.terms.bias[6:], out=tau)
        return WbcSolution(x[:nv].copy(), wrenches, tau.copy(), sqp.iterations)

    def compute(
        self,
        cop: np.ndarray,
        com_height: float,
        omega: float,
        contacts: ContactTargets,
        hold: float = 0.0,
    ) -> WbcSolution:
        """:meth:`build` then :meth:`solve` (the state must have been set by :meth:`update`)."""
        self.build(cop, com_height, omega, contacts, hold)
        return self.solve()
