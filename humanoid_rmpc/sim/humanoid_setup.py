"""Building the humanoid plant of a scenario, with the checks that tie the two together.

The scenario's LIPM constants and plan must describe the robot that is simulated: the model's
timestep is the scenario's sim_dt, and the plan's initial soles are where the model's ``stand``
keyframe puts them (its mass, CoM height and soles were checked when the run was set up,
``app.robot_params``). Each mismatch is a one-line :class:`ScenarioError` naming the field. The
robot's description gives the plant its base and torso frames, its leg joints and its fall
height.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from humanoid_rmpc.control.force_prediction import ForcePrediction
from humanoid_rmpc.control.wbc import WbcConfig
from humanoid_rmpc.errors import ModelError, ScenarioError
from humanoid_rmpc.plan.contacts import ContactTargets, standing_foot
from humanoid_rmpc.robot.loading import load_robot
from humanoid_rmpc.sim.humanoid_plant import HumanoidPlant, HumanoidPlantConfig
from humanoid_rmpc.sim.plant import Measurement, TickCommand
from humanoid_rmpc.sim.recovery import RecoveryTrigger

FOOT_TOLERANCE = 1e-3  # [m]


class RecordedHumanoidPlant(HumanoidPlant):
    """The humanoid plant, plus the per-tick record the run log keeps: the MuJoCo configuration
    (for the 3-D recording), the wall times of the whole-body QP and of the whole tick, the
    running counts of failed QPs and of held touchdowns, each sole's measured contact wrench and
    CoP, the actuated joints' positions and torques (``robot.joint_names`` order), and the
    momentum observer's external force, the estimate the next whole-body QP starts from, and
    whether the QP was recovering (beyond W).

    :meth:`record_columns` allocates the record's arrays for a run once; :meth:`record` writes
    the tick just stepped into row k of each, in place."""

    _wbc_us = 0.0
    _tick_us = 0.0

    def _apply_torques(self, command: TickCommand, hold: float) -> None:
        start = time.perf_counter()
        super()._apply_torques(command, hold)
        self._wbc_us = (time.perf_counter() - start) * 1e6

    def step(self, command: TickCommand, push_force: np.ndarray) -> Measurement:
        start = time.perf_counter()
        out = super().step(command, push_force)
        self._tick_us = (time.perf_counter() - start) * 1e6
        return out

    def record_columns(self, ticks: int) -> dict[str, np.ndarray]:
        """The record's arrays for ``ticks`` ticks (zeros), kept for :meth:`record`."""
        na = len(self.robot.actuated_q_indices)
        columns = {
            "qpos": np.zeros((ticks, self.model.nq)),
            "wbc_solve_us": np.zeros(ticks),  # the whole-body QP: build, solve, torques
            "plant_tick_us": np.zeros(ticks),  # QP + physics + measurement
            "wbc_failed_solves": np.zeros(ticks, dtype=int),  # running count
            "held_touchdowns": np.zeros(ticks, dtype=int),  # running count of ticks
            "sole_normal_force": np.zeros((ticks, 2)),  # [N] (left, right)
            "sole_force": np.zeros((ticks, 2, 3)),  # [N] world
            "sole_moment_z": np.zeros((ticks, 2)),  # [N m] about each CoP
            "sole_cop": np.zeros((ticks, 2, 2)),  # [m], NaN where a sole is unloaded
            "joint_positions": np.zeros((ticks, na)),  # [rad]
            "joint_torques": np.zeros((ticks, na)),  # [N m] applied (clipped to the limits)
            "external_force": np.zeros((ticks, 3)),  # [N] f̂, world, last MuJoCo step
            "wbc_recovering": np.zeros(ticks),  # 1: beyond W, angular momentum free
        }
        self._column_rows = tuple(columns.values())  # record's order: the dict's
        return columns

    def record(self, k: int) -> None:
        """Row k of the record (:meth:`record_columns`): the tick just stepped."""
        (
            qpos,
            wbc_us,
            tick_us,
            failed,
            held,
            normal,
            force,
            moment,
            cop,
            joints,
            torques,
            external,
            recovering,
        ) = self._column_rows
        qpos[k] = self.data.qpos
        wbc_us[k] = self._wbc_us
        tick_us[k] = self._tick_us
        failed[k] = self.stats.failed_solves
        held[k] = self.stats.held_touchdowns
        feet = self.contact.feet
        for i, side in enumerate(("left", "right")):
            foot = feet[side]
            force[k, i] = foot.force
            normal[k, i] = foot.force[2]
            moment[k, i] = foot.moment_z
            cop[k, i] = foot.cop if foot.cop is not None else np.nan
        joints[k] = self.q[self.robot.actuated_q_indices]
        torques[k] = self._torques
        external[k] = self.observer.force
        recovering[k] = float(self.wbc.recovering)


def make_humanoid_plant(setup) -> RecordedHumanoidPlant:
    s = setup.scenario
    try:
        robot = load_robot(s.robot.model)
    except ModelError as exc:
        raise ScenarioError("robot.model", s.robot.model, f"a loadable robot ({exc})") from None
    desc = robot.description
    timestep = float(robot.mj_model.opt.timestep)
    if abs(timestep - s.timing.sim_dt) > 1e-12:
        raise ScenarioError(
            "timing.sim_dt_s", s.timing.sim_dt, f"the model's timestep {timestep} s"
        )
    data = mujoco.MjData(robot.mj_model)
    data.qpos[:] = robot.stand_qpos
    mujoco.mj_kinematics(robot.mj_model, data)
    for side, planned in (("left", s.plan.left_foot), ("right", s.plan.right_foot)):
        actual = data.site_xpos[robot.sole_site_ids[side]][:2]
        if np.linalg.norm(actual - np.array(planned[:2])) > FOOT_TOLERANCE:
            raise ScenarioError(
                f"plan.{side}_foot",
                list(planned),
                f"the model's {side} sole at stand, ({actual[0]:.3f}, {actual[1]:.3f}) m",
            )
    config = HumanoidPlantConfig(
        tau=s.timing.tau,
        fall_base_height=(
            desc.fall_base_height if s.plant.fall_base_height is None else s.plant.fall_base_height
        ),
        base_frame=desc.base_frame,
        torso_frame=desc.torso_frame,
        leg_joint_words=desc.leg_joint_words,
        wbc=WbcConfig(friction=s.plant.friction, solver=s.plant.wbc_solver),
    )
    plant = RecordedHumanoidPlant(robot, config)
    settle(plant, setup, s.plant.settle)
    plant.recovery = RecoveryTrigger(  # from the run's start: settling never recovers
        s.plant.momentum_recovery,
        push_bound=ForcePrediction(setup.margins.W, s.robot.mass, setup.omega),
        tube=setup.margins if s.plan.adapt.enabled else None,
        period=s.timing.mpc_period,
    )
    return plant


def settle(plant: HumanoidPlant, setup, duration: float) -> None:
    """Hold the keyframe's stance for ``duration`` [s] under the whole-body QP (CoP command at
    the CoM's ground projection, both soles in contact), then restart the clock at 0: a run
    starts from a balanced robot, not from the keyframe's first, unbalanced instant."""
    if duration <= 0.0:
        return
    s = setup.scenario
    targets = setup.plan.contact_targets(0.0)
    both = ContactTargets(
        left=standing_foot(targets.left.position * [1, 1, 0], targets.left.yaw),
        right=standing_foot(targets.right.position * [1, 1, 0], targets.right.yaw),
    )
    com = plant.measure().com[:2].copy()
    zero = np.zeros(2)
    for _ in range(round(duration / s.timing.tau)):
        command = TickCommand(
            cop=com,
            cop_reference=com,
            com_reference=com,
            com_velocity_reference=zero,
            com_height=s.robot.com_height,
            omega=setup.omega,
            contacts=both,
        )
        plant.step(command, zero)
    plant.data.time = 0.0
    plant.stats.ticks = 0
