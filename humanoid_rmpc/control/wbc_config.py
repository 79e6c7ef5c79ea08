"""Gains, weights and contact parameters of the whole-body QP (:mod:`humanoid_rmpc.control.wbc`),
with the reasons for their values."""

from __future__ import annotations

from dataclasses import dataclass

from humanoid_rmpc.control.qp_proxsuite import ProxQpSettings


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
    # Beyond W (a push the margins do not cover: footstep adaptation leaving the planned
    # footsteps' QP, or with [plant] momentum_recovery = "push" on one sole the plant's force
    # estimate beyond W; sim.humanoid_plant decides) the CoP is at the edge of the sole and the
    # guarantee is gone; what keeps the robot up is the capture point, which follows the CoM.
    # The horizontal L̇ rows are then priced at this weight: 1 mm of CoP-equivalent L̇ costs
    # 0.32 against c̈'s 15, so the CoM follows the LIPM and the angular momentum takes what the
    # sole cannot (the hip strategy: the centroidal moment pivot leaves the sole while the CoP
    # stays in it). Within W the QP is the one above.
    recovery_angular_momentum_weight: float = 1.0  # on (N·m)²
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
    # the QP solver: "proxsuite" (the default) or "daqp" (dual active set; the same torques to
    # 1e-3 N·m, tests/test_wbc_solvers.py; its speed: benchmarks/bench_wbc_qp.py)
    solver: str = "proxsuite"
    qp: ProxQpSettings = ProxQpSettings()
