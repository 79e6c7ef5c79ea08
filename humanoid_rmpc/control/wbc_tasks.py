"""Pinocchio terms of one robot state that the whole-body QP reads, and its task targets.

:class:`RobotTerms` evaluates, for a state (q, v) in Pinocchio's conventions, everything the QP of
:mod:`humanoid_rmpc.control.wbc` needs: the joint-space inertia M and the bias forces h of
M q̈ + h = Sᵀτ + Σ Jᵀλ, the centroidal momentum matrix A_g with its drift Ȧ_g v, the sole, base
and torso Jacobians with their drifts J̇ v, and the CoM. One :meth:`RobotTerms.update` per control
tick, in this order: ``computeAllTerms`` (kinematics with q̈ = 0, M, h, joint Jacobians, CoM,
``ccrba``), ``computeCentroidalMomentumTimeVariation`` on the same pass (drift of h_g), frame
placements.

Frames and velocities: a sole's Jacobian and drift are LOCAL (the contact wrench is expressed in
the sole frame at the sole centre); orientation and swing-foot tasks rotate them to the world.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

LOCAL = pin.ReferenceFrame.LOCAL
WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def find_frame(model: pin.Model, name: str) -> int:
    """Id of the frame ``name``, the site (operational frame) when a body has the same name."""
    for frame_type in (pin.FrameType.OP_FRAME, pin.FrameType.BODY):
        if model.existFrame(name, frame_type):
            return int(model.getFrameId(name, frame_type))
    raise KeyError(f"the Pinocchio model has no site or body frame named {name!r}")


def rotation_error(rotation: np.ndarray, target: np.ndarray) -> np.ndarray:
    """log₃(R_target Rᵀ): world-frame rotation vector from ``rotation`` to ``target`` [rad]."""
    return pin.log3(target @ rotation.T)


def yaw_rotation(yaw: float) -> np.ndarray:
    """Rotation about world z by ``yaw`` [rad]."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def mean_yaw(yaws: tuple[float, ...]) -> float:
    """Circular mean of headings [rad] (the base follows the feet)."""
    return math.atan2(sum(math.sin(y) for y in yaws), sum(math.cos(y) for y in yaws))


class FrameTerms:
    """A sole frame: pose, LOCAL Jacobian (6, nv), LOCAL velocity, LOCAL drift J̇ v (q̈ = 0)."""

    def __init__(self, nv: int) -> None:
        self.rotation = np.eye(3)
        self.position = np.zeros(3)  # [m]
        self.jacobian = np.zeros((6, nv))
        self.velocity = np.zeros(6)  # [m/s, rad/s] LOCAL, linear first
        self.drift = np.zeros(6)  # [m/s², rad/s²] LOCAL spatial acceleration at q̈ = 0

    def world_angular(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(J_ω (3, nv), ω (3,), drift (3,)) of the angular motion, in the world frame."""
        R = self.rotation
        return R @ self.jacobian[3:], R @ self.velocity[3:], R @ self.drift[3:]

    def world_linear(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(J_p (3, nv), ṗ (3,), classical drift (3,)) of the origin's motion, world frame."""
        R = self.rotation
        lin, ang = self.velocity[:3], self.velocity[3:]
        classical = self.drift[:3] + np.cross(ang, lin)
        return R @ self.jacobian[:3], R @ lin, R @ classical


class OrientationTerms:
    """A frame whose orientation is regulated: world-frame angular Jacobian, velocity, drift."""

    def __init__(self, nv: int) -> None:
        self.rotation = np.eye(3)
        self.jacobian = np.zeros((3, nv))  # ω_world = J v
        self.angular_velocity = np.zeros(3)  # [rad/s] world
        self.drift = np.zeros(3)  # [rad/s²] world, at q̈ = 0


class RobotTerms:
    """Model terms of the current state, refreshed by :meth:`update`.

    ``inertia``, ``centroidal_map``, ``centroidal_drift``, ``centroidal_momentum`` and ``com`` are
    views of Pinocchio's data (no copy per tick): they change at the next :meth:`update`.
    """

    def __init__(
        self,
        model: pin.Model,
        sole_frame_ids: dict[str, int],
        base_frame_id: int,
        torso_frame_id: int | None = None,
        joint_damping: np.ndarray | None = None,
    ) -> None:
        self.model = model
        self.data = data = model.createData()
        self.nv = model.nv
        self.mass = float(pin.computeTotalMass(model))  # [kg]
        self.sides = ("left", "right")
        self._sole_ids = tuple((side, int(sole_frame_ids[side])) for side in self.sides)
        self._orientation_ids = [("base", int(base_frame_id))]
        if torso_frame_id is not None:
            self._orientation_ids.append(("torso", int(torso_frame_id)))
        self.frames: dict[str, FrameTerms] = {side: FrameTerms(self.nv) for side in self.sides}
        self.orientations = {name: OrientationTerms(self.nv) for name, _ in self._orientation_ids}
        self.joint_damping = (
            np.zeros(self.nv) if joint_damping is None else np.asarray(joint_damping, float).copy()
        )
        self.q = pin.neutral(model)
        self.v = np.zeros(self.nv)
        pin.computeAllTerms(model, data, self.q, self.v)
        self.inertia = data.M  # M [kg, kg·m, kg·m²], full symmetric
        self.bias = np.zeros(self.nv)  # h = C(q, v) v + g(q) + D v [N, N·m]
        self.centroidal_map = data.Ag  # A_g (6, nv), linear rows first
        self.centroidal_drift = np.zeros(6)  # Ȧ_g v [N, N·m]
        self.centroidal_momentum = np.zeros(6)  # h_g = [m ċ, L] [kg·m/s, kg·m²/s]
        self.com = data.com[0]  # [m]
        self.com_velocity = np.zeros(3)  # [m/s]
        self.update(self.q, self.v)

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Evaluate every term at (q, v) (Pinocchio configuration and local velocity)."""
        model, data = self.model, self.data
        self.q[:] = q
        self.v[:] = v
        pin.computeAllTerms(model, data, self.q, self.v)
        pin.computeCentroidalMomentumTimeVariation(model, data)
        pin.updateFramePlacements(model, data)
        np.multiply(self.joint_damping, self.v, out=self.bias)
        self.bias += data.nle
        self.centroidal_drift[:] = data.dhg.vector
        self.centroidal_momentum[:] = data.hg.vector
        np.multiply(self.centroidal_momentum[:3], 1.0 / self.mass, out=self.com_velocity)
        frame_jacobian, frame_velocity = pin.getFrameJacobian, pin.getFrameVelocity
        frame_acceleration = pin.getFrameAcceleration
        for side, fid in self._sole_ids:
            frame = self.frames[side]
            placement = data.oMf[fid]
            frame.rotation = placement.rotation
            frame.position = placement.translation
            frame.jacobian = frame_jacobian(model, data, fid, LOCAL)
            frame.velocity = frame_velocity(model, data, fid, LOCAL).vector
            frame.drift = frame_acceleration(model, data, fid, LOCAL).vector
        for name, fid in self._orientation_ids:
            orientation = self.orientations[name]
            orientation.rotation = data.oMf[fid].rotation
            orientation.jacobian = frame_jacobian(model, data, fid, WORLD_ALIGNED)[3:]
            orientation.angular_velocity = frame_velocity(model, data, fid, WORLD_ALIGNED).angular
            orientation.drift = frame_acceleration(model, data, fid, WORLD_ALIGNED).angular

    def base_force(self, force: np.ndarray, point: np.ndarray, out: np.ndarray) -> None:
        """Generalised force (6,) on the free flyer of a world ``force`` [N] applied to the base
        body at the world ``point`` [m] (the joints get none): [Rᵀf, r × Rᵀf] with r = Rᵀ(point −
        base origin), Pinocchio's LOCAL convention."""
        placement = self.data.oMi[1]
        R = placement.rotation
        local_force = R.T @ force
        arm = R.T @ (point - placement.translation)
        out[:3] = local_force
        out[3:] = np.cross(arm, local_force)

    def swing_terms(self, side: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World-aligned (J (6, nv), velocity (6,), classical drift (6,)) of a sole (linear 1st)."""
        model, data = self.model, self.data
        fid = dict(self._sole_ids)[side]
        return (
            pin.getFrameJacobian(model, data, fid, WORLD_ALIGNED),
            pin.getFrameVelocity(model, data, fid, WORLD_ALIGNED).vector,
            pin.getFrameClassicalAcceleration(model, data, fid, WORLD_ALIGNED).vector,
        )

    def posture_error(self, q_target: np.ndarray) -> np.ndarray:
        """q_target ⊖ q on the actuated joints (nv − 6,) [rad]."""
        return pin.difference(self.model, self.q, q_target)[6:]
