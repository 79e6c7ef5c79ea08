"""The full-body plant: the HRP-2-like model in MuJoCo, driven by the whole-body QP.

One :meth:`HumanoidPlant.step` per tracking period τ: the whole-body QP of
:mod:`humanoid_rmpc.control.wbc` turns the tick's CoP command into joint torques at the start of
the tick (from the state measured at the end of the previous one); the torques are held for the
τ / dt MuJoCo steps of the tick (dt = the model's timestep, 1 ms).

Inner loop. After every MuJoCo step a momentum observer
(:class:`~humanoid_rmpc.robot.external_force.ExternalForceObserver`) estimates the external
force; the QP takes the latest estimate f̂ into its dynamics and its CoM task (so the CoM follows
the LIPM (7) with the push and the CoP stays where the tracking law puts it). When, inside a
tick, the estimate moves by more than ``resolve_force_change`` or a landing sole touches the
floor, the QP is solved again at once from the state of that MuJoCo step and its torques are held
for the rest of the tick (the CoP command of the tick is kept): an event-driven 1 kHz update that
costs one extra QP per push change or touchdown. The push f [N] is applied at the
whole-body CoM on every MuJoCo step with ``mj_applyFT`` (a pure force through the CoM: no moment
about it). After the last step the state is read back, converted to Pinocchio's conventions and
evaluated once; the measurement and the next tick's QP both use that evaluation.

Measured CoP: from MuJoCo's contact forces of the last MuJoCo step of the tick
(:func:`humanoid_rmpc.robot.contact.measured_cop`). A fall (latched): the base below
``fall_base_height``, or a robot geom other than a sole touching the ground.
A failed QP is counted in :attr:`HumanoidPlant.stats` and the previous torques are held; the
first failure of a run is logged as a warning, later ones at debug level (the count is in the
summary).

Sensors. The plant reads its measurements from the MuJoCo state and the contact forces, none
from the model's sensors, so by default it simulates a copy of the model with sensor evaluation
off (``mjDSBL_SENSOR``; ``HumanoidPlantConfig.sensors`` keeps it on): the dynamics do not depend
on sensors (tested: the same run bit for bit), and hrp2_like's accelerometer and ankle
force/torque sensors made every MuJoCo step run ``mj_rnePostConstraint`` (~2 µs of its ~18 µs).

Blow-up. MuJoCo's blow-up warnings (:mod:`humanoid_rmpc.sim.blow_up`) are checked after every
MuJoCo step, before the observer and any re-solve: on one the tick stops there (no observer
update, no QP solved again) and its measurement carries the failure and the time of that step,
so the run stops with it instead of reading the reset state (which looked like a fall at t ≈ 0).

Touchdown. The swing sole is aimed slightly below its target as it lands
(``WbcConfig.landing_depth``), so it meets the floor a few ms before the planned touchdown. Once
the floor carries it (measured normal force above ``touchdown_force``) and until the plan makes
it a support, the QP gets it as a contact that may carry at most ``touchdown_weight`` of the
weight: the sole is held still on the floor instead of being driven by swing torques the floor
now resists (they bounced it off), and at the planned touchdown it is already in contact, so
the load moves onto it within the tick. Switching a sole still 0.02 mm above the floor to a full
contact slammed it down: tens of mm of CoP error for that tick.
"""

from __future__ import annotations

import copy
import logging
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from humanoid_rmpc.control.wbc import WbcConfig, WbcSolution, WholeBodyController
from humanoid_rmpc.control.wbc_tasks import RobotTerms, find_frame
from humanoid_rmpc.errors import ScenarioError, SolverError
from humanoid_rmpc.plan.contacts import SIDES, ContactTargets, standing_foot
from humanoid_rmpc.robot.contact import ContactMeasurement, measured_cop, normal_forces
from humanoid_rmpc.robot.external_force import ExternalForceObserver
from humanoid_rmpc.robot.model import RobotModel
from humanoid_rmpc.robot.state import StateExchange
from humanoid_rmpc.sim.blow_up import BlowUpWatch
from humanoid_rmpc.sim.plant import Measurement, TickCommand
from humanoid_rmpc.sim.recovery import RecoveryTrigger

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class HumanoidPlantConfig:
    """Rates, fall thresholds and the whole-body QP's settings of the humanoid plant."""

    tau: float = 0.005  # [s] tracking / whole-body QP period, a multiple of the MuJoCo timestep
    fall_base_height: float = 0.45  # [m] base below this height: fallen (stand: 0.72 m)
    base_frame: str = "pelvis"
    torso_frame: str | None = "torso"
    # joints whose name holds one of these words are legs (low posture weight); the others
    # are the upper body (robots.description.RobotDescription.leg_joint_words)
    leg_joint_words: tuple[str, ...] = ("hip", "knee", "ankle")
    touchdown_force: float = 0.05  # [N] a landing sole carrying more is on the floor
    touchdown_weight: float = 0.003  # [-] its load share until its planned touchdown (~2 N)
    touchdown_min_force: float = 1.0  # [N] ... and the least it carries: pressed, not floating
    # [N] a change of the external-force estimate inside a tick that triggers a new QP solve:
    # 2 N is 2.8 mm of CoP-equivalent v = f/(mω²) on HRP-2, of which the held torques leave a
    # tenth or so unrealised over the ≤ 4 ms left in the tick (measured: ~0.3 mm)
    resolve_force_change: float = 2.0
    sensors: bool = False  # evaluate the model's sensors (``data.sensordata``) every step
    wbc: WbcConfig = field(default_factory=WbcConfig)


@dataclass
class PlantStats:
    """Counters of one run (mutable, owned by the plant)."""

    ticks: int = 0
    failed_solves: int = 0  # QPs that raised SolverError; the previous torques were held
    qp_retries: int = 0  # warm solves that failed and were solved again from scratch
    qp_iterations: int = 0  # total ProxSuite iterations
    max_qp_iterations: int = 0
    last_failure: str = ""
    first_failure_time: float | None = None  # [s] of the first failed QP
    held_touchdowns: int = 0  # ticks a landing sole was held on the floor before its touchdown
    resolves: int = 0  # QPs solved again inside a tick (push change or touchdown)


class HumanoidPlant:
    """The :class:`~humanoid_rmpc.sim.plant.Plant` of the full-body humanoid in MuJoCo."""

    def __init__(
        self,
        robot: RobotModel,
        config: HumanoidPlantConfig | None = None,
        initial_qpos: np.ndarray | None = None,
    ) -> None:
        self.robot = robot
        self.config = cfg = config or HumanoidPlantConfig()
        m = robot.mj_model
        if m.nsensor and not cfg.sensors:  # none is read (module docstring): not evaluated
            m = copy.deepcopy(m)
            m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
        self.model = m
        self.data = mujoco.MjData(m)
        self.dt = float(m.opt.timestep)  # [s]
        substeps = cfg.tau / self.dt
        if substeps < 1 or abs(substeps - round(substeps)) > 1e-9:
            raise ScenarioError("tau", cfg.tau, f"a multiple of the MuJoCo timestep {self.dt} s")
        self.substeps = int(round(substeps))
        self.mass = robot.mass  # [kg]
        torso = cfg.torso_frame
        self.terms = RobotTerms(
            robot.pin_model,
            robot.sole_frame_ids,
            find_frame(robot.pin_model, cfg.base_frame),
            find_frame(robot.pin_model, torso) if torso is not None else None,
            joint_damping=robot.dof_damping,
        )
        legs = cfg.leg_joint_words
        upper_body = np.array([not any(w in name for w in legs) for name in robot.joint_names])
        self.wbc = WholeBodyController(
            self.terms,
            robot.stand_q,
            robot.torque_limits,
            robot.sole_half_extents,
            cfg.wbc,
            joint_limits=(robot.joint_lower, robot.joint_upper),
            upper_body=upper_body,
        )
        self.stats = PlantStats()
        self.last_solution: WbcSolution | None = None
        self._root_body = int(robot.mj_model.body(robot.base_body_name).id)
        self._base_qadr = 0  # the free joint's position comes first in qpos
        self._torques = np.zeros(robot.nu)  # [N·m] actuated-dof order
        self._torque_max = np.asarray(robot.torque_limits, dtype=float).copy()  # [N·m]
        self._torque_min = -self._torque_max
        self.state = StateExchange(robot, self.data)
        self.contact: ContactMeasurement | None = None  # of the last MuJoCo step
        self.observer = ExternalForceObserver(m)
        self._touched_sides = [False, False]  # landing soles that met the floor this swing
        self._push = np.zeros(3)
        self._zero3 = np.zeros(3)
        # MjData keeps its buffers for its lifetime: the views the inner loop uses, taken once
        self._qfrc_applied = self.data.qfrc_applied
        self._push_point = self.data.subtree_com[self._root_body]
        self._fell = False
        self.blow_up = BlowUpWatch(self.data)  # .failure: what MuJoCo reported, if it blew up
        # when the whole-body QP recovers with its angular momentum, beyond W (``[plant]
        # momentum_recovery``, :mod:`humanoid_rmpc.sim.recovery`); None: never
        self.recovery: RecoveryTrigger | None = None
        self.reset(robot.stand_qpos if initial_qpos is None else initial_qpos)

    # ---- state -------------------------------------------------------------------------------

    def reset(self, qpos: np.ndarray, qvel: np.ndarray | None = None) -> Measurement:
        """Put the robot at ``qpos`` (MuJoCo order) at rest (or ``qvel``) and time 0."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[:] = qpos
        if qvel is not None:
            d.qvel[:] = qvel
        mujoco.mj_forward(m, d)
        self._fell = False
        self.observer.reset()
        self._touched_sides = [False, False]
        self.blow_up.reset()
        self.stats = PlantStats()
        self._torques[:] = 0.0
        self._measurement = self._read()
        return self._measurement

    def measure(self) -> Measurement:
        return self._measurement

    def external_force(self) -> np.ndarray:
        """f̂ (2,) [N], horizontal, world: the momentum observer's estimate of the last step."""
        return self.observer.force[:2].copy()

    @property
    def q(self) -> np.ndarray:
        """Pinocchio configuration of the last measurement."""
        return self.terms.q

    @property
    def v(self) -> np.ndarray:
        return self.terms.v

    # ---- one tick ----------------------------------------------------------------------------

    def step(self, command: TickCommand, push_force: np.ndarray) -> Measurement:
        """Solve the whole-body QP; hold its torques for τ, ``push_force`` (2,) [N] at the CoM."""
        m, d, dt, substeps = self.model, self.data, self.dt, self.substeps
        self._apply_torques(command, substeps * dt)
        push_x, push_y = float(push_force[0]), float(push_force[1])  # [N]
        self._push[0], self._push[1] = push_x, push_y
        pushed = push_x != 0.0 or push_y != 0.0
        landing = self._landing(command.contacts)
        start = self.stats.ticks * substeps * dt  # [s] (d.time resets on a blow-up)
        observer, estimate = self.observer, self.wbc.external_force
        threshold = self.config.resolve_force_change
        step, check = mujoco.mj_step, self.blow_up.check
        for j in range(substeps):
            if pushed:
                self.apply_push()
            step(m, d)
            if check(start + (j + 1) * dt):
                break  # the state is no longer the model's: no observer update, no re-solve
            fx, fy, fz = observer.update(d).tolist()
            left = substeps - 1 - j
            if not left:
                break
            ex, ey, ez = estimate.tolist()
            changed = max(abs(fx - ex), abs(fy - ey), abs(fz - ez))
            touched = landing and self._touched(command.contacts)
            if changed > threshold or touched:
                self._resolve(command, left * dt)
                landing = landing and not touched
        if pushed:
            self._qfrc_applied.fill(0.0)
        self.stats.ticks += 1
        if self.blow_up.failure is not None:
            self._measurement = replace(self._measurement, failure=self.blow_up.failure)
            return self._measurement
        self._measurement = self._read()
        return self._measurement

    def apply_push(self) -> None:
        """qfrc_applied ← the generalised force of the push at the current whole-body CoM."""
        qfrc = self._qfrc_applied
        qfrc.fill(0.0)
        mujoco.mj_applyFT(
            self.model, self.data, self._push, self._zero3, self._push_point, self._root_body, qfrc
        )

    def _landing(self, contacts: ContactTargets) -> bool:
        """Whether a swing sole is coming down within ``landing_height`` of the floor."""
        landing_height = self.wbc.config.landing_height
        for foot in (contacts.left, contacts.right):
            if not foot.in_contact and foot.velocity[2] < 0.0 and foot.position[2] < landing_height:
                return True
        return False

    def _touched(self, contacts: ContactTargets) -> bool:
        """Whether a landing sole not yet held has just met the floor (this MuJoCo step)."""
        forces = normal_forces(self.model, self.data, self.robot)  # the feet's f_z only
        for k, side in enumerate(SIDES):
            foot = contacts.foot(side)
            if foot.in_contact or self.wbc.in_contact[k]:
                continue
            if forces is None or forces[k] > self.config.touchdown_force:
                contact = measured_cop(self.model, self.data, self.robot)
                if contact.feet[side].force[2] > self.config.touchdown_force:
                    self.contact = contact
                    return True
        return False

    def _resolve(self, command: TickCommand, hold: float) -> None:
        """Solve the QP again from the state of this MuJoCo step, torques held for ``hold``."""
        self.wbc.update(*self.state.read())
        self._apply_torques(command, hold)
        self.stats.resolves += 1

    def _held_touchdowns(self, contacts: ContactTargets) -> ContactTargets:
        """``contacts`` with each landing sole that the floor already carries made a contact of
        load share ``touchdown_weight`` at its measured pose (module docstring)."""
        measured, feet, held = self.contact, [contacts.left, contacts.right], False
        if measured is None:
            return contacts
        landing_height = self.wbc.config.landing_height
        for k, side in enumerate(SIDES):
            foot = feet[k]
            landing = foot.velocity[2] < 0.0 and foot.position[2] < landing_height
            if foot.in_contact or not landing:
                self._touched_sides[k] = False
                continue
            # once touched, held until the planned touchdown: a sole carrying ~1 N on a stiff
            # contact bounces (0-15 N from one MuJoCo step to the next), and releasing it when
            # the force read 0 let the swing torques slam it back (a 23 N, 18 mm CoP spike)
            touched = self._touched_sides[k] or measured.feet[side].force[2] > (
                self.config.touchdown_force
            )
            self._touched_sides[k] = touched
            if touched:
                sole = self.terms.frames[side].position
                feet[k] = standing_foot(
                    sole, foot.yaw, self.config.touchdown_weight, self.config.touchdown_min_force
                )
                held = True
        if not held:
            return contacts
        self.stats.held_touchdowns += 1
        return ContactTargets(left=feet[0], right=feet[1])

    def _apply_torques(self, command: TickCommand, hold: float) -> None:
        """Torques of the QP for ``command``, to be held for ``hold`` [s]."""
        retries = self.wbc.retries
        contacts = self._held_touchdowns(command.contacts)
        self.wbc.external_force[:] = self.observer.force
        recovery = self.recovery
        if recovery is not None:
            m = self._measurement
            force = self.observer.force
            start = self.stats.ticks * self.substeps * self.dt  # [s] of the tick (mid-tick too)
            self.wbc.recovering = recovery(start, command, contacts, force, m.com, m.com_velocity)
        try:
            sol = self.wbc.compute(command.cop, command.com_height, command.omega, contacts, hold)
        except SolverError as err:
            self.stats.failed_solves += 1
            self.stats.last_failure = str(err)
            if self.stats.failed_solves == 1:
                self.stats.first_failure_time = float(self.data.time)
                log.warning(
                    "t = %.3f s: %s; holding the previous torques (later failures are only "
                    "counted)",
                    self.data.time,
                    err,
                )
            else:
                log.debug("t = %.3f s: %s; holding the previous torques", self.data.time, err)
        else:
            self.last_solution = sol
            self.stats.qp_iterations += sol.iterations
            self.stats.max_qp_iterations = max(self.stats.max_qp_iterations, sol.iterations)
            np.minimum(sol.joint_torques, self._torque_max, out=self._torques)
            np.maximum(self._torques, self._torque_min, out=self._torques)
        self.stats.qp_retries += self.wbc.retries - retries
        self.state.write_torques(self._torques)

    # ---- measurement -------------------------------------------------------------------------

    def _read(self) -> Measurement:
        d = self.data
        self.wbc.update(*self.state.read())
        self.contact = measured_cop(self.model, d, self.robot)
        low = d.qpos[self._base_qadr + 2] < self.config.fall_base_height
        self._fell = self._fell or low or self.contact.other_contact
        return Measurement(
            time=float(d.time),
            com=self.terms.com.copy(),
            com_velocity=self.terms.com_velocity.copy(),
            cop=self.contact.cop,
            fell=self._fell,
        )

    @property
    def fell(self) -> bool:
        return self._fell
