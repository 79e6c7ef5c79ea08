"""Whole-body task-space inverse dynamics: one ProxSuite QP per control tick.

Decision variables x = [q̈ (nv), λ_left (6), λ_right (6)]: the generalised accelerations and one
wrench per sole, λ = [f, τ] in the sole frame at the sole centre (a 6-D wrench rather than four
corner forces: 12 variables instead of 24, and the exact corner-force cone of a rectangular sole
written on the wrench, Caron et al., "Stability of surface contacts", ICRA 2015). The joint
torques are eliminated: they follow from the actuated rows of the dynamics,

    τ = M_a q̈ + h_a − Σ J_a,kᵀ λ_k.

Hard constraints, all with fixed sizes whatever the support:

- floating-base dynamics, the 6 unactuated rows: M_u q̈ + h_u = Σ J_u,kᵀ λ_k;
- per foot k in contact: sole acceleration J_k q̈ + J̇_k v = −K_d v_k (LOCAL, 6 rows); a foot not
  in contact uses the same 6 rows for λ_k = 0;
- per foot, 17 rows on λ_k: f_min ≤ f_z ≤ f_max (force-transfer ramp: f_max = weight·m·g·(1 +
  margin)), the friction pyramid |f_x|, |f_y| ≤ μ/√2 f_z (inside MuJoCo's cone), the CoP in the
  sole |τ_x| ≤ l_y f_z, |τ_y| ≤ l_x f_z, and the 8 yaw-torque rows of the corner-force cone;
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
leave; CoM height PD; angular momentum damping L̇ = −K_L L; base and torso upright with the
feet's mean yaw; swing-foot pose tracking (feed-forward + PD); a posture PD toward the stand
configuration.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from humanoid_rmpc.control.qp_proxsuite import NO_BOUND, DenseQp, ProxQpSettings
from humanoid_rmpc.control.wbc_tasks import RobotTerms, mean_yaw, rotation_error, yaw_rotation
from humanoid_rmpc.plan.contacts import SIDES, ContactTargets, FootTarget

GRAVITY = 9.81  # [m/s²]
WRENCH = 6
CONE_ROWS = 17  # f_z bounds, 4 friction, 4 CoP, 8 yaw
TASK_ROWS = 24  # CoM 3, angular momentum 3, base 3, torso 3, swing 6 + 6
WRENCH_SCALE = 100.0  # [N], [N·m]: the QP's wrench variables are λ / WRENCH_SCALE (conditioning)


@dataclass(frozen=True)
class WbcConfig:
    """Gains, weights and contact parameters of the whole-body QP."""

    friction: float = 0.7  # μ, Coulomb friction of the sole on the floor [-]
    min_normal_force: float = 10.0  # [N] per stance foot at full weight
    ramp_margin: float = 0.2  # [-] f_z ≤ weight·m·g·(1 + margin)
    contact_kd: float = 20.0  # [1/s] sole velocity damping in the contact constraint
    com_height_kp: float = 100.0  # [1/s²]
    com_height_kd: float = 20.0  # [1/s]
    angular_momentum_kd: float = 10.0  # [1/s] L̇ = −K_L L
    orientation_kp: float = 200.0  # [1/s²] base and torso
    orientation_kd: float = 28.0  # [1/s]
    # Swing foot: stiff enough to set the sole down within ~0.02 mm of its target (with 900 and
    # 60 the landing sole hovered 0.05-0.3 mm above the floor and touched down late, hard)
    swing_kp: float = 6400.0  # [1/s²]
    swing_kd: float = 160.0  # [1/s]
    # The torques are held for a tick while the swing target's acceleration keeps changing: its
    # feed-forward is extrapolated this many ticks ahead from its last two values (zero-order
    # hold compensation; without it the sole lags its target by ~0.05 mm at touchdown).
    swing_feedforward_lead: float = 1.0  # [ticks]
    # A swing sole descending below landing_height is landing: the plant watches for its
    # touchdown (the plan's target creeps onto the floor, see plan.swing) and holds it there.
    landing_height: float = 3e-3  # [m]
    posture_kp: float = 40.0  # [1/s²]
    posture_kd: float = 12.0  # [1/s]
    # The centroidal tasks dominate: they are what the LIPM, and so the margins, assume. In CoP
    # terms an error of 1 mm is ω²·1 mm = 0.012 m/s² of c̈ or m g·1 mm = 0.57 N·m of L̇; these
    # weights price it at 15 and 32. With c̈ at 1e4 and L̇ at 10 (and base and torso held upright
    # at 100 and 10) the swing leg's angular momentum went uncompensated: the QP's own CoP was up
    # to 10 mm off the command while walking (walk_forward); now it is within 0.5 mm, the base
    # and torso yielding ~1° and the arms swinging to carry the momentum.
    com_weight: float = 1e5  # on (m/s²)²
    com_height_weight: float = 1e4
    angular_momentum_weight: float = 100.0  # on (N·m)²: 1 N·m of L̇ moves the CoP by 1.8 mm
    yaw_momentum_weight: float = 1.0  # on (N·m)²: L̇_z does not move the CoP
    base_weight: float = 10.0  # on (rad/s²)²
    torso_weight: float = 1.0
    # swing foot: kept stiff against the centroidal tasks (with 1e3 its tracking error at
    # touchdown grew to 0.02 mm and it met the floor at 10 mm/s)
    swing_weight: float = 1e4  # on (m/s²)², (rad/s²)²
    posture_weight: float = 1e-2  # legs: low, or the posture fights the CoM task
    upper_body_posture_weight: float = 0.1  # arms, head, chest: L̇ ≈ 0 without flailing arms
    joint_limit_horizon: float = 0.1  # [s] a joint must be able to stop within its range by then
    # [rad] the QP's joint range is the model's shrunk by this at each end: reaching the model's
    # limit engages MuJoCo's limit constraint, whose impulse the QP does not know (walk_turn:
    # a shoulder at its limit put 17 N and 6 mm of CoP error into one tick)
    joint_limit_margin: float = 0.03
    acceleration_regularisation: float = 1e-4
    force_regularisation: float = 1e-6  # on N²
    moment_regularisation: float = 1e-4  # on (N·m)², keeps each sole's CoP central
    qp: ProxQpSettings = ProxQpSettings()


class WbcSolution(NamedTuple):
    """One tick's solution."""

    joint_accelerations: np.ndarray  # (nv,) q̈, Pinocchio's local velocity convention
    wrenches: np.ndarray  # (2, 6) [f (N), τ (N·m)] per sole (left, right), sole frame
    joint_torques: np.ndarray  # (nv − 6,) τ [N·m], Pinocchio joint order
    iterations: int  # ProxSuite iterations


def lipm_mean_acceleration(
    com: float, com_velocity: float, cop: float, omega: float, hold: float
) -> float:
    """Mean CoM acceleration [m/s²] of the LIPM c̈ = ω²(c − p) over ``hold`` [s] with p held:
    (ċ(h) − ċ(0)) / h = [ω sinh(ωh)(c − p) + (cosh(ωh) − 1) ċ] / h, → ω²(c − p) as h → 0.
    Torques held over h then give the CoM the LIPM's velocity at the end of the hold."""
    if hold <= 0.0:
        return omega * omega * (com - cop)
    wh = omega * hold
    return (omega * np.sinh(wh) * (com - cop) + (np.cosh(wh) - 1.0) * com_velocity) / hold


def contact_cone(friction: float, half_length: float, half_width: float) -> np.ndarray:
    """The 17 × 6 matrix K of a rectangular sole's wrench cone; row 0 is f_z, rows 1.. are ≤ 0.

    Rows 1-4: friction pyramid ±f_x, ±f_y ≤ μ' f_z with μ' = μ/√2; rows 5-8: CoP in the sole
    ±τ_x ≤ l_y f_z, ±τ_y ≤ l_x f_z; rows 9-16: the yaw bounds of the corner-force cone,
    τ_z ≥ −μ'(X+Y) f_z + |Y f_x − μ' τ_x| + |X f_y − μ' τ_y| and
    τ_z ≤ μ'(X+Y) f_z − |Y f_x + μ' τ_x| − |X f_y + μ' τ_y| (X = l_x, Y = l_y) [Caron 2015].
    """
    mu = friction / np.sqrt(2.0)
    X, Y = half_length, half_width
    rows = [[0, 0, 1, 0, 0, 0]]
    rows += [
        [1, 0, -mu, 0, 0, 0],
        [-1, 0, -mu, 0, 0, 0],
        [0, 1, -mu, 0, 0, 0],
        [0, -1, -mu, 0, 0, 0],
    ]
    rows += [[0, 0, -Y, 1, 0, 0], [0, 0, -Y, -1, 0, 0], [0, 0, -X, 0, 1, 0], [0, 0, -X, 0, -1, 0]]
    for s1 in (1.0, -1.0):
        for s2 in (1.0, -1.0):
            rows.append([s1 * Y, s2 * X, -mu * (X + Y), -s1 * mu, -s2 * mu, -1.0])
            rows.append([s1 * Y, s2 * X, -mu * (X + Y), s1 * mu, s2 * mu, 1.0])
    return np.array(rows, dtype=float)


class _FootBlocks(NamedTuple):
    """Views of the QP arrays that belong to one foot (filled in place every tick)."""

    base_wrench: np.ndarray  # A[:6, λ_k]: −J_u,kᵀ
    torque_wrench: np.ndarray  # C[torque rows, λ_k]: −J_a,kᵀ
    rows_q: np.ndarray  # A[contact rows, q̈]
    rows_wrench: np.ndarray  # A[contact rows, λ_k]
    rows_b: np.ndarray  # b[contact rows]
    cone_l: np.ndarray  # l[cone rows]
    cone_u: np.ndarray  # u[cone rows]
    task: np.ndarray  # swing rows of the task matrix
    target: np.ndarray  # swing rows of the task target


class WholeBodyController:
    """The whole-body QP of one robot: sizes fixed at construction, data refilled every tick."""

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
        nv = terms.nv
        self.nv, self.na = nv, nv - 6
        self.n = nv + 2 * WRENCH
        limits = np.asarray(torque_limits, dtype=float)
        if limits.ndim == 1:
            limits = np.stack([-limits, limits])
        self.torque_min, self.torque_max = limits[0].copy(), limits[1].copy()  # [N·m]
        self.stand_q = np.asarray(stand_q, dtype=float).copy()
        self.half_extents = (float(sole_half_extents[0]), float(sole_half_extents[1]))  # [m]
        self.weight = terms.mass * GRAVITY  # [N]
        if terms.model.nq != nv + 1:
            raise ValueError("the whole-body QP expects a free base and hinge/slide joints only")
        n_in = 2 * CONE_ROWS + 2 * self.na
        self.qp = qp = DenseQp(self.n, 6 + 2 * WRENCH, n_in, cfg.qp)
        self._cone = contact_cone(cfg.friction, *self.half_extents)
        torque_rows = slice(2 * CONE_ROWS, 2 * CONE_ROWS + self.na)
        limit_rows = slice(2 * CONE_ROWS + self.na, n_in)
        qp.C[limit_rows, 6:nv] = np.eye(self.na)
        self._limit_l, self._limit_u = qp.l[limit_rows], qp.u[limit_rows]
        if joint_limits is None:
            joint_limits = (np.full(self.na, -np.inf), np.full(self.na, np.inf))
        margin = cfg.joint_limit_margin
        self.joint_min = np.asarray(joint_limits[0], dtype=float) + margin  # [rad]
        self.joint_max = np.asarray(joint_limits[1], dtype=float) - margin  # [rad]
        self._limited = np.isfinite(self.joint_min) & np.isfinite(self.joint_max)
        self._limit_work = np.zeros(self.na)
        self._task = np.zeros((TASK_ROWS, nv))
        self._target = np.zeros(TASK_ROWS)
        self._feet = []
        for k in range(2):
            cols = slice(nv + WRENCH * k, nv + WRENCH * (k + 1))
            rows, cone = slice(6 + WRENCH * k, 6 + WRENCH * (k + 1)), slice(17 * k, 17 * (k + 1))
            qp.C[cone, cols] = self._cone
            swing = slice(12 + 6 * k, 18 + 6 * k)
            self._feet.append(
                _FootBlocks(
                    qp.A[:6, cols],
                    qp.C[torque_rows, cols],
                    qp.A[rows, :nv],
                    qp.A[rows, nv:],
                    qp.b[rows],
                    qp.l[cone],
                    qp.u[cone],
                    self._task[swing],
                    self._target[swing],
                )
            )
        self._base_q, self._base_b = qp.A[:6, :nv], qp.b[:6]
        self._torque_rows = qp.C[torque_rows]
        self._torque_q = qp.C[torque_rows, :nv]
        self._torque_l, self._torque_u = qp.l[torque_rows], qp.u[torque_rows]
        self._sqrt_w = np.sqrt(
            [cfg.com_weight] * 2
            + [cfg.com_height_weight]
            + [cfg.angular_momentum_weight] * 2
            + [cfg.yaw_momentum_weight]
            + [cfg.base_weight] * 3
            + [cfg.torso_weight] * 3
            + [cfg.swing_weight] * 12
        )
        reg = WRENCH_SCALE**2 * np.tile(
            [cfg.force_regularisation] * 3 + [cfg.moment_regularisation] * 3, 2
        )
        qp.H[nv:, nv:] = np.diag(reg)  # constant: the cost never couples q̈ and λ otherwise
        self._hessian_qq = np.zeros((nv, nv))
        upper = np.zeros(self.na, dtype=bool) if upper_body is None else np.asarray(upper_body)
        self.posture_weights = np.where(upper, cfg.upper_body_posture_weight, cfg.posture_weight)
        self._regularisation = np.full(nv, cfg.acceleration_regularisation)
        self._regularisation[6:] += self.posture_weights
        self.com_acceleration_target = np.zeros(3)  # [m/s²] of the last build
        self.external_force = np.zeros(3)  # [N] f̂ at the CoM, world frame, used by build
        self._external_generalised = np.zeros(6)  # f̂ on the free flyer [N, N·m]
        # last tick's swing feed-forward (linear acceleration [m/s²], yaw acceleration [rad/s²])
        # per foot, None when the foot was not swinging
        self._last_swing_feedforward: list[tuple[np.ndarray, float] | None] = [None, None]
        self.torques = np.zeros(self.na)
        self._in_contact = np.zeros(2, dtype=bool)
        self._structure: list[bool | None] = [None, None]  # contact state the rows are set for

    @property
    def in_contact(self) -> np.ndarray:
        """(2,) bool: the soles (left, right) that the last build treated as contacts."""
        return self._in_contact

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Evaluate the model at the measured state (Pinocchio q (nq,), v (nv,))."""
        self.terms.update(q, v)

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
        t, cfg, qp = self.terms, self.config, self.qp
        feet = (contacts.left, contacts.right)
        in_contact = self._in_contact
        in_contact[:] = (feet[0].in_contact, feet[1].in_contact)
        n_support = int(in_contact.sum())
        ground = 0.0  # [m] mean height of the support soles
        if n_support:
            ground = sum(f.position[2] for f in feet if f.in_contact) / n_support

        # Dynamics: unactuated rows as equalities, actuated rows inside the torque limits.
        np.copyto(self._base_q, t.inertia[:6])
        np.negative(t.bias[:6], out=self._base_b)
        np.copyto(self._torque_q, t.inertia[6:])
        np.subtract(self.torque_min, t.bias[6:], out=self._torque_l)
        np.subtract(self.torque_max, t.bias[6:], out=self._torque_u)
        force = self.external_force
        if force.any():  # M_u q̈ + h_u = Σ J_u,kᵀ λ_k + f̂ on the free flyer
            external = self._external_generalised
            t.base_force(force, t.com, external)
            self._base_b += external
        for k, side in enumerate(SIDES):
            foot, frame, blocks = feet[k], t.frames[side], self._feet[k]
            J = frame.jacobian
            np.multiply(J[:, :6].T, -WRENCH_SCALE, out=blocks.base_wrench)
            np.multiply(J[:, 6:].T, -WRENCH_SCALE, out=blocks.torque_wrench)
            if self._structure[k] != bool(foot.in_contact):
                self._set_structure(k, bool(foot.in_contact))
            if foot.in_contact:
                np.copyto(blocks.rows_q, J)
                rows_b = blocks.rows_b
                np.multiply(frame.velocity, -cfg.contact_kd, out=rows_b)
                rows_b -= frame.drift
                f_max = max(foot.weight, 0.0) * self.weight * (1.0 + cfg.ramp_margin)
                f_min = min(max(cfg.min_normal_force * foot.weight, foot.min_force), f_max)
                blocks.cone_l[0] = f_min / WRENCH_SCALE
                blocks.cone_u[0] = f_max / WRENCH_SCALE
                self._last_swing_feedforward[k] = None
            else:
                self._swing_rows(k, foot, blocks)

        # Tasks, as rows T q̈ = target (weights applied below).
        T, y = self._task, self._target
        np.multiply(t.centroidal_map[:3], 1.0 / t.mass, out=T[0:3])
        acc = self.com_acceleration_target
        com, com_velocity = t.com, t.com_velocity
        for axis in (0, 1):
            acc[axis] = lipm_mean_acceleration(
                com[axis], com_velocity[axis], cop[axis], omega, hold
            )
            acc[axis] += force[axis] / t.mass
        acc[2] = cfg.com_height_kp * (com_height + ground - com[2])
        acc[2] -= cfg.com_height_kd * com_velocity[2]
        np.multiply(t.centroidal_drift[:3], -1.0 / t.mass, out=y[0:3])
        y[0:3] += acc
        np.copyto(T[3:6], t.centroidal_map[3:])
        np.multiply(t.centroidal_momentum[3:], -cfg.angular_momentum_kd, out=y[3:6])
        y[3:6] -= t.centroidal_drift[3:]
        heading = yaw_rotation(mean_yaw((feet[0].yaw, feet[1].yaw)))
        for start, name in ((6, "base"), (9, "torso")):
            orientation = t.orientations.get(name)
            if orientation is None:
                continue
            np.copyto(T[start : start + 3], orientation.jacobian)
            y[start : start + 3] = (
                cfg.orientation_kp * rotation_error(orientation.rotation, heading)
                - cfg.orientation_kd * orientation.angular_velocity
                - orientation.drift
            )
        T *= self._sqrt_w[:, None]
        y *= self._sqrt_w

        nv, Hqq = self.nv, self._hessian_qq
        np.matmul(T.T, T, out=Hqq)
        Hqq.flat[:: nv + 1] += self._regularisation
        qp.H[:nv, :nv] = Hqq
        g = qp.g[:nv]
        np.matmul(T.T, y, out=g)
        np.negative(g, out=g)
        posture_acc = cfg.posture_kp * t.posture_error(self.stand_q) - cfg.posture_kd * t.v[6:]
        posture_acc *= self.posture_weights
        g[6:] -= posture_acc
        self._joint_limit_bounds()

    def _joint_limit_bounds(self) -> None:
        """q̈ bounds keeping q + v h + ½ q̈ h² inside [q_min, q_max] (h = joint_limit_horizon)."""
        h = self.config.joint_limit_horizon
        q, v = self.terms.q[7:], self.terms.v[6:]
        lo, hi, work = self._limit_l, self._limit_u, self._limit_work
        np.multiply(v, h, out=work)
        work += q  # q + v h
        np.subtract(self.joint_min, work, out=lo)
        np.subtract(self.joint_max, work, out=hi)
        lo *= 2.0 / h**2
        hi *= 2.0 / h**2
        np.minimum(lo, hi, out=lo)  # beyond a limit already: the bound pulls back, stays feasible
        lo[~self._limited] = -NO_BOUND
        hi[~self._limited] = NO_BOUND

    def _set_structure(self, k: int, in_contact: bool) -> None:
        """Rows of foot k for a contact (sole acceleration, active cone) or a swing (λ_k = 0)."""
        blocks = self._feet[k]
        blocks.rows_wrench.fill(0.0)
        if in_contact:
            blocks.cone_l[1:] = -NO_BOUND
            blocks.cone_u[1:] = 0.0
            blocks.task.fill(0.0)
            blocks.target.fill(0.0)
        else:
            blocks.rows_q.fill(0.0)
            blocks.rows_wrench[:, WRENCH * k : WRENCH * (k + 1)] = np.eye(WRENCH)
            blocks.rows_b.fill(0.0)
            blocks.cone_l.fill(-1.0)  # slack: λ_k = 0 by the equality rows
            blocks.cone_u.fill(1.0)
        self._structure[k] = in_contact

    def _swing_rows(self, k: int, foot: FootTarget, blocks: _FootBlocks) -> None:
        """Swing-foot task: feed-forward acceleration + PD on the sole's position and yaw."""
        cfg, side = self.config, SIDES[k]
        J, velocity, drift = self.terms.swing_terms(side)
        frame = self.terms.frames[side]
        acceleration, yaw_acceleration = foot.acceleration, foot.yaw_acceleration
        last = self._last_swing_feedforward[k]
        self._last_swing_feedforward[k] = (acceleration.copy(), yaw_acceleration)
        if last is not None:  # zero-order hold compensation (WbcConfig.swing_feedforward_lead)
            lead = cfg.swing_feedforward_lead
            acceleration = acceleration + lead * (acceleration - last[0])
            yaw_acceleration = yaw_acceleration + lead * (yaw_acceleration - last[1])
        position = foot.position
        np.copyto(blocks.task, J)
        y = blocks.target
        y[:3] = (
            acceleration
            + cfg.swing_kp * (position - frame.position)
            + cfg.swing_kd * (foot.velocity - velocity[:3])
            - drift[:3]
        )
        y[3:] = cfg.swing_kp * rotation_error(frame.rotation, yaw_rotation(foot.yaw))
        y[3:] -= cfg.swing_kd * velocity[3:] + drift[3:]
        y[5] += yaw_acceleration + cfg.swing_kd * foot.yaw_rate

    def solve(self) -> WbcSolution:
        """Solve the built QP (raises :class:`~humanoid_rmpc.errors.SolverError`) → torques."""
        self.qp.solve()
        return self.solution()

    def solution(self) -> WbcSolution:
        """The last solve's accelerations, wrenches and the torques of the actuated rows."""
        x = self.qp.solution
        nv = self.nv
        qdd = x[:nv].copy()
        wrenches = x[nv:].reshape(2, WRENCH) * WRENCH_SCALE
        wrenches[~self._in_contact] = 0.0  # zero to the solver's tolerance: make it exact
        # τ = M_a q̈ + h_a − Σ J_a,kᵀ λ_k: the torque rows of C applied to x, plus h_a
        tau = self.torques
        np.matmul(self._torque_rows, x, out=tau)
        tau += self.terms.bias[6:]
        return WbcSolution(qdd, wrenches, tau.copy(), self.qp.iterations)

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
