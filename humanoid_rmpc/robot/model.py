"""A robot loaded into MuJoCo and Pinocchio: actuators, soles, contact geoms and the stand keyframe.

:class:`RobotModel` extends the joint maps of :mod:`humanoid_rmpc.robot.joint_map` with what the
controller needs to know about the robot:

- Actuation. MuJoCo's actuator order is not the dof order; ``ctrl`` is mapped through
  ``actuator_trnid`` and the gear. Joint torques elsewhere in the package are vectors in the
  *actuated-dof order*: the actuated dofs sorted by their Pinocchio velocity index.
- Frames. MuJoCo sites are Pinocchio operational frames of the same name; the soles are the sites
  ``left_sole`` and ``right_sole``.
- The ``stand`` keyframe.

Build one with :func:`humanoid_rmpc.robot.loading.load_robot`.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from humanoid_rmpc.errors import ModelError
from humanoid_rmpc.robot.joint_map import HINGE, SLIDE, JointMap
from humanoid_rmpc.robots.description import RobotDescription

SIDES = ("left", "right")
STAND_KEY = "stand"


class RobotModel(JointMap):
    """A humanoid loaded into MuJoCo (``mj_model``) and Pinocchio (``pin_model``), with index maps.

    Build it with :func:`~humanoid_rmpc.robot.loading.load_robot`. All sizes, names and limits are
    read from the model; ``description`` is the robot's entry of :mod:`humanoid_rmpc.robots`.
    """

    def __init__(
        self,
        mj_model: mujoco.MjModel,
        pin_model: pin.Model,
        scene_path: Path,
        description: RobotDescription | None = None,
    ) -> None:
        super().__init__(mj_model, pin_model)
        self.scene_path = scene_path
        self.description = description
        self.nu = int(mj_model.nu)
        self.mass = float(pin.computeTotalMass(pin_model))  # [kg]
        self._map_actuators()
        self._map_sites_and_geoms()
        self._read_stand()

    # ---- actuators ----------------------------------------------------------------------------

    def _map_actuators(self) -> None:
        m = self.mj_model
        pin_v, gears, lower, upper, names = [], [], [], [], []
        for a in range(self.nu):
            act = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"actuator {a}"
            if int(m.actuator_trntype[a]) != int(mujoco.mjtTrn.mjTRN_JOINT):
                raise ModelError(f"actuator {act!r}: only joint transmissions are supported")
            jid = int(m.actuator_trnid[a, 0])
            if int(m.jnt_type[jid]) not in (HINGE, SLIDE):
                raise ModelError(f"actuator {act!r} drives a joint that is not a hinge or slide")
            gear = float(m.actuator_gear[a, 0])
            lo, hi = -np.inf, np.inf  # [N m] joint torque bounds from this actuator
            if m.actuator_forcelimited[a]:
                lo, hi = m.actuator_forcerange[a]
            if m.actuator_ctrllimited[a]:
                c = sorted(m.actuator_ctrlrange[a] * gear)
                lo, hi = max(lo, c[0]), min(hi, c[1])
            if m.jnt_actfrclimited[jid]:
                lo, hi = max(lo, m.jnt_actfrcrange[jid, 0]), min(hi, m.jnt_actfrcrange[jid, 1])
            if not np.isclose(-lo, hi):
                raise ModelError(f"actuator {act!r}: torque range [{lo}, {hi}] is not symmetric")
            pin_v.append(self._pin_v_of_mj_joint[jid])
            gears.append(gear)
            upper.append(hi)
            lower.append(lo)
            names.append(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, jid))
        if len(set(pin_v)) != len(pin_v):
            raise ModelError("two actuators drive the same joint; one actuator per joint expected")
        order = np.argsort(pin_v)  # actuated-dof order: ascending Pinocchio velocity index
        #: Pinocchio velocity indices of the actuated dofs, in actuated-dof order
        self.actuated_v_indices = np.array(pin_v, dtype=int)[order]
        self.actuated_q_indices = np.array(
            [self.pin_model.idx_qs[self.pin_model.getJointId(names[a])] for a in order], dtype=int
        )
        self.joint_names: tuple[str, ...] = tuple(names[a] for a in order)
        self.torque_limits = np.array(upper)[order]  # [N m] |τ| bound per actuated dof
        self._ctrl_source = np.argsort(order)  # actuator a reads tau_joints[_ctrl_source[a]]
        self._gear = np.array(gears)
        jids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in self.joint_names]
        self.joint_lower = np.array([m.jnt_range[j, 0] for j in jids])  # [rad] or [m]
        self.joint_upper = np.array([m.jnt_range[j, 1] for j in jids])  # [rad] or [m]
        self.actuator_names: tuple[str, ...] = tuple(
            mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in range(self.nu)
        )

    def ctrl_from_joint_torques(self, tau_joints: np.ndarray) -> np.ndarray:
        """MuJoCo ``ctrl`` (nu,) applying joint torques given in actuated-dof order [N m]."""
        tau_joints = np.asarray(tau_joints, dtype=float)
        if tau_joints.shape != (self.nu,):
            raise ModelError(f"tau_joints must have shape ({self.nu},), got {tau_joints.shape}")
        return tau_joints[self._ctrl_source] / self._gear

    def joint_torques_from_ctrl(self, ctrl: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`ctrl_from_joint_torques`: joint torques [N m] in actuated-dof order."""
        tau = np.empty(self.nu)
        tau[self._ctrl_source] = np.asarray(ctrl, dtype=float) * self._gear
        return tau

    # ---- sites, frames, geoms -----------------------------------------------------------------

    def site_id(self, name: str) -> int:
        """MuJoCo id of a site, raising :class:`ModelError` if the model has none of that name."""
        sid = mujoco.mj_name2id(self.mj_model, mujoco.mjtObj.mjOBJ_SITE, name)
        if sid < 0:
            raise ModelError(f"the model has no site {name!r}")
        return int(sid)

    def frame_id(self, name: str) -> int:
        """Pinocchio frame id of the site (operational frame) of that name, else of the body."""
        for frame_type in (pin.FrameType.OP_FRAME, pin.FrameType.BODY):
            if self.pin_model.existFrame(name, frame_type):
                return int(self.pin_model.getFrameId(name, frame_type))
        raise ModelError(f"the Pinocchio model has no site or body frame {name!r}")

    def _map_sites_and_geoms(self) -> None:
        m = self.mj_model
        self.sole_site_ids = {side: self.site_id(f"{side}_sole") for side in SIDES}
        self.sole_frame_ids = {side: self.frame_id(f"{side}_sole") for side in SIDES}
        self.sole_geom_ids: dict[str, tuple[int, ...]] = {}
        extents = []
        for side, sid in self.sole_site_ids.items():
            body = int(m.site_bodyid[sid])
            geoms = [
                g
                for g in range(m.ngeom)
                if self._in_subtree(int(m.geom_bodyid[g]), body)
                and (m.geom_contype[g] or m.geom_conaffinity[g])
            ]
            if not geoms:
                raise ModelError(f"the {side} foot has no colliding geom")
            self.sole_geom_ids[side] = tuple(geoms)
            extents.append(self._sole_extent(sid, [g for g in geoms if m.geom_bodyid[g] == body]))
        if not np.allclose(extents[0], extents[1], atol=1e-9):
            raise ModelError(f"left and right soles differ: half extents {extents}")
        self.sole_half_extents = (float(extents[0][0]), float(extents[0][1]))  # [m] (x, y)
        self.floor_geom_id: int | None = None
        fid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        planes = [
            g for g in range(m.ngeom) if int(m.geom_type[g]) == int(mujoco.mjtGeom.mjGEOM_PLANE)
        ]
        if fid >= 0:
            self.floor_geom_id = int(fid)
        elif planes:
            self.floor_geom_id = int(planes[0])
        self._foot_geom_side = {g: side for side, gs in self.sole_geom_ids.items() for g in gs}
        self.robot_geom_ids = frozenset(
            g for g in range(m.ngeom) if self._in_subtree(int(m.geom_bodyid[g]), self._root_body())
        )
        # the robot's geoms off the feet (a contact of one with the world is a fall)
        self.link_geom_ids = self.robot_geom_ids - frozenset(self._foot_geom_side)
        # (2, nbody): 1 on the bodies of each foot's subtree (SIDES order), to sum per-body
        # quantities (e.g. the contact wrenches ``cfrc_ext``) per foot
        self.root_body_id = self._root_body()
        self.foot_body_weights = np.zeros((len(SIDES), m.nbody))
        for k, sid in enumerate(self.sole_site_ids.values()):
            foot = int(m.site_bodyid[sid])
            for b in range(m.nbody):
                self.foot_body_weights[k, b] = float(self._in_subtree(b, foot))
        self.foot_body_ids = np.flatnonzero(self.foot_body_weights.any(axis=0))

    def _root_body(self) -> int:
        body = int(self.mj_model.site_bodyid[self.sole_site_ids["left"]])
        while int(self.mj_model.body_parentid[body]) != 0:
            body = int(self.mj_model.body_parentid[body])
        return body

    def _in_subtree(self, body: int, root: int) -> bool:
        while body != 0 and body != root:
            body = int(self.mj_model.body_parentid[body])
        return body == root

    def _sole_extent(self, site: int, geoms: list[int]) -> np.ndarray:
        """Half extents (x, y) [m] of the contact points of a foot's geoms, in its sole frame."""
        m = self.mj_model
        site_rot = np.empty(9)
        mujoco.mju_quat2Mat(site_rot, m.site_quat[site])
        site_rot = site_rot.reshape(3, 3)
        points = []
        for g in geoms:
            centre = site_rot.T @ (m.geom_pos[g] - m.site_pos[site])
            gtype = int(m.geom_type[g])
            if gtype == int(mujoco.mjtGeom.mjGEOM_SPHERE):
                points.append(centre)
            elif gtype == int(mujoco.mjtGeom.mjGEOM_BOX):
                rot = np.empty(9)
                mujoco.mju_quat2Mat(rot, m.geom_quat[g])
                corners = np.array(
                    [[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
                )
                local = (corners * m.geom_size[g]) @ rot.reshape(3, 3).T
                points.extend(centre + site_rot.T @ c for c in local)
            else:
                raise ModelError(f"sole geom {g}: only spheres and boxes are supported on soles")
        xy = np.array(points)[:, :2]
        if not np.allclose(xy.max(axis=0), -xy.min(axis=0), atol=1e-9):
            raise ModelError("the sole site is not at the centre of the sole's contact points")
        return xy.max(axis=0)

    def foot_side_of_geom(self, geom_id: int) -> str | None:
        """'left' or 'right' when a MuJoCo geom belongs to that foot, else None."""
        return self._foot_geom_side.get(int(geom_id))

    # ---- keyframe ------------------------------------------------------------------------------

    def _read_stand(self) -> None:
        m = self.mj_model
        key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, STAND_KEY)
        if key < 0:
            raise ModelError(f"the model has no keyframe named {STAND_KEY!r}")
        self.stand_qpos = np.array(m.key_qpos[key])
        self.stand_q = self.q_from_mj(self.stand_qpos)
