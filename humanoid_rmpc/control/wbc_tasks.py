"""Pinocchio terms of one robot state that the whole-body QP reads, and its task targets.

:class:`RobotTerms` evaluates, for a state (q, v) in Pinocchio's conventions, everything the QP of
:mod:`humanoid_rmpc.control.wbc` needs: the joint-space inertia M and the bias forces h of
M q̈ + h = Sᵀτ + Σ Jᵀλ, the centroidal momentum matrix A_g with its drift Ȧ_g v, the sole, base
and torso Jacobians with their drifts J̇ v, and the CoM. :meth:`RobotTerms.update` runs the
whole-body algorithms once per state: ``computeAllTerms`` (kinematics with q̈ = 0, M, h, joint
Jacobians, CoM, ``ccrba``), ``computeCentroidalMomentumTimeVariation`` on the same pass (drift of
h_g), frame placements. The frame terms are then read from that pass when first asked for, and
only those asked for: a sole in contact needs its LOCAL terms, a swinging sole its world-aligned
ones, never both (each read once per state).

Frames and velocities: a sole's Jacobian and drift are LOCAL (the contact wrench is expressed in
the sole frame at the sole centre); orientation and swing-foot tasks use world-aligned terms. An
orientation frame on the free-flyer's own body needs no Pinocchio call: its world angular
Jacobian is R on the base's angular columns, its angular velocity R v_ω and its drift zero.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping

import numpy as np
import pinocchio as pin

from humanoid_rmpc.aligned import aligned_zeros

LOCAL = pin.ReferenceFrame.LOCAL
WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
# joints whose configuration difference is the plain difference of coordinates (Pinocchio's
# difference for them is q₁ − q₀): one-dof revolute and prismatic joints with bounds
_LINEAR_JOINTS = {f"JointModel{kind}{axis}" for kind in ("R", "P") for axis in ("X", "Y", "Z")} | {
    "JointModelRevoluteUnaligned",
    "JointModelPrismaticUnaligned",
}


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


class _Soles(Mapping):
    """``RobotTerms.frames``: side → :class:`FrameTerms`, read from the current pass on access."""

    def __init__(self, terms: RobotTerms) -> None:
        self._terms = terms

    def __getitem__(self, side: str) -> FrameTerms:
        return self._terms.sole(side)

    def __iter__(self) -> Iterator[str]:
        return iter(self._terms.sides)

    def __len__(self) -> int:
        return len(self._terms.sides)


class RobotTerms:
    """Model terms of the current state, refreshed by :meth:`update`.

    ``inertia``, ``centroidal_map``, ``centroidal_drift``, ``centroidal_momentum``, ``com`` and
    the frames' poses are views of Pinocchio's data (Pinocchio's Python bindings return references
    into its data, taken once here: reading one costs a microsecond of binding per access): they
    change at the next :meth:`update`, and so do the arrays of the frame terms.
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
        self._sole_ids = {side: int(sole_frame_ids[side]) for side in self.sides}
        self._orientation_ids = [("base", int(base_frame_id))]
        if torso_frame_id is not None:
            self._orientation_ids.append(("torso", int(torso_frame_id)))
        self.frames: Mapping[str, FrameTerms] = _Soles(self)
        self._soles = {side: FrameTerms(self.nv) for side in self.sides}
        self.orientations = {name: OrientationTerms(self.nv) for name, _ in self._orientation_ids}
        # orientation frames on the free flyer's own body (joint 1)
        free_flyer = model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer"
        self._on_base = {
            name
            for name, fid in self._orientation_ids
            if free_flyer and model.frames[fid].parentJoint == 1
        }
        base_v = model.joints[1].idx_v if self._on_base else 0
        self._base_angular = slice(base_v + 3, base_v + 6)  # the free flyer's ω in v
        self.joint_damping = (
            np.zeros(self.nv) if joint_damping is None else np.asarray(joint_damping, float).copy()
        )
        names = {model.joints[j].shortname() for j in range(2, model.njoints)}
        self._linear_posture = model.nq == self.nv + 1 and names <= _LINEAR_JOINTS
        self.q = aligned_zeros(model.nq)  # Pinocchio's inputs on a fixed alignment (see aligned)
        self.q[:] = pin.neutral(model)
        self.v = aligned_zeros(self.nv)
        pin.computeAllTerms(model, data, self.q, self.v)
        pin.computeCentroidalMomentumTimeVariation(model, data)
        self.inertia = data.M  # M [kg, kg·m, kg·m²], full symmetric
        self.bias = np.zeros(self.nv)  # h = C(q, v) v + g(q) + D v [N, N·m]
        self.centroidal_map = data.Ag  # A_g (6, nv), linear rows first
        self.centroidal_drift = data.dhg.vector  # Ȧ_g v [N, N·m]
        self.centroidal_momentum = data.hg.vector  # h_g = [m ċ, L] [kg·m/s, kg·m²/s]
        self.com = data.com[0]  # [m]
        self.com_velocity = np.zeros(3)  # [m/s]
        self._nle = data.nle
        self._linear_momentum = self.centroidal_momentum[:3]
        placements = data.oMf
        self._sole_poses = {
            side: (placements[fid].rotation, placements[fid].translation)
            for side, fid in self._sole_ids.items()
        }
        self._orientation_rotations = {
            name: placements[fid].rotation for name, fid in self._orientation_ids
        }
        root = data.oMi[1] if model.njoints > 1 else data.oMi[0]
        self._root_pose = (root.rotation, root.translation)
        self._fresh: set[str] = set()  # soles and orientations read since the last update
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
        self.bias += self._nle
        np.multiply(self._linear_momentum, 1.0 / self.mass, out=self.com_velocity)
        self._fresh.clear()

    def sole(self, side: str) -> FrameTerms:
        """The LOCAL terms of a sole at the current state (read from Pinocchio once per state)."""
        frame = self._soles[side]
        if side not in self._fresh:
            model, data, fid = self.model, self.data, self._sole_ids[side]
            frame.rotation, frame.position = self._sole_poses[side]
            frame.jacobian = pin.getFrameJacobian(model, data, fid, LOCAL)
            frame.velocity = pin.getFrameVelocity(model, data, fid, LOCAL).vector
            frame.drift = pin.getFrameAcceleration(model, data, fid, LOCAL).vector
            self._fresh.add(side)
        return frame

    def sole_pose(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """(rotation (3, 3), position (3,) [m]) of a sole in the world (views, see the class)."""
        return self._sole_poses[side]

    def orientation(self, name: str) -> OrientationTerms | None:
        """The world-aligned angular terms of the ``base`` or ``torso`` frame (None: no torso)."""
        terms = self.orientations.get(name)
        if terms is None or name in self._fresh:
            return terms
        model, data = self.model, self.data
        fid = dict(self._orientation_ids)[name]
        terms.rotation = self._orientation_rotations[name]
        if name in self._on_base:  # a frame of the free flyer's body: ω = R_joint v_ω
            joint_rotation = self._root_pose[0]
            terms.jacobian[:, self._base_angular] = joint_rotation
            terms.angular_velocity = joint_rotation @ self.v[self._base_angular]
            terms.drift.fill(0.0)  # the free flyer's bias acceleration is zero
        else:
            terms.jacobian = pin.getFrameJacobian(model, data, fid, WORLD_ALIGNED)[3:]
            terms.angular_velocity = pin.getFrameVelocity(model, data, fid, WORLD_ALIGNED).angular
            terms.drift = pin.getFrameAcceleration(model, data, fid, WORLD_ALIGNED).angular
        self._fresh.add(name)
        return terms

    def base_force(self, force: np.ndarray, point: np.ndarray, out: np.ndarray) -> None:
        """Generalised force (6,) on the free flyer of a world ``force`` [N] applied to the base
        body at the world ``point`` [m] (the joints get none): [Rᵀf, r × Rᵀf] with r = Rᵀ(point −
        base origin), Pinocchio's LOCAL convention."""
        rotation, origin = self._root_pose
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation.tolist()
        gx, gy, gz = force.tolist()
        ox, oy, oz = origin.tolist()
        px, py, pz = point.tolist()
        px, py, pz = px - ox, py - oy, pz - oz
        fx, fy, fz = (
            r00 * gx + r10 * gy + r20 * gz,
            r01 * gx + r11 * gy + r21 * gz,
            r02 * gx + r12 * gy + r22 * gz,
        )  # Rᵀ f
        rx, ry, rz = (
            r00 * px + r10 * py + r20 * pz,
            r01 * px + r11 * py + r21 * pz,
            r02 * px + r12 * py + r22 * pz,
        )  # Rᵀ (point − origin)
        out[:] = (fx, fy, fz, ry * fz - rz * fy, rz * fx - rx * fz, rx * fy - ry * fx)

    def swing_terms(self, side: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World-aligned (J (6, nv), velocity (6,), classical drift (6,)) of a sole (linear 1st)."""
        model, data = self.model, self.data
        fid = self._sole_ids[side]
        return (
            pin.getFrameJacobian(model, data, fid, WORLD_ALIGNED),
            pin.getFrameVelocity(model, data, fid, WORLD_ALIGNED).vector,
            pin.getFrameClassicalAcceleration(model, data, fid, WORLD_ALIGNED).vector,
        )

    def posture_error(self, q_target: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """q_target ⊖ q on the actuated joints (nv − 6,) [rad]."""
        if self._linear_posture:  # Pinocchio's difference of these joints is q_target − q
            return np.subtract(q_target[7:], self.q[7:], out=out)
        error = pin.difference(self.model, self.q, q_target)[6:]
        if out is None:
            return error
        out[:] = error
        return out
