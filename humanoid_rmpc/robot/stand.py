"""The ``stand`` configuration of a URDF robot, from a posture (:class:`StandDescription`).

Unknowns: the base pose and the joints of both legs (the joints supporting the two sole frames);
every other joint keeps the posture's angle. Constraints (17): each sole frame at
(0, ±d, 0) [m] and aligned with the world axes (6 + 6), the base upright and facing x (3), the
CoM above the midpoint of the soles (2). With 6 + 12 unknowns one direction is left (the
height): Gauss-Newton steps solve the constraints in the least-squares sense while the posture
pulls in their null space, so the result is the posture's nearest configuration (in joint
space) that satisfies them — for TALOS' half-sitting a change of at most 1.2° (hip and ankle pitch).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from humanoid_rmpc.errors import ModelError

WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
TOLERANCE = 1e-12  # [m], [rad] residual of the constraints
MAX_ITERATIONS = 200


def posture_configuration(model: pin.Model, posture: dict[str, float]) -> np.ndarray:
    """Pinocchio q with the named joint angles [rad], every other joint at its neutral value."""
    q = pin.neutral(model)
    for name, angle in posture.items():
        if not model.existJointName(name):
            raise ModelError(f"stand posture: the model has no joint {name!r}")
        q[model.joints[model.getJointId(name)].idx_q] = angle
    return q


def _leg_dofs(model: pin.Model, frame_ids: list[int]) -> np.ndarray:
    """Velocity indices of the base (0…5) and of every joint supporting a sole frame."""
    dofs = set(range(6))
    for fid in frame_ids:
        for joint in model.supports[model.frames[fid].parentJoint]:
            if joint > 1:  # 0: universe, 1: the free flyer
                dofs.add(int(model.joints[joint].idx_v))
    return np.array(sorted(dofs))


def stand_configuration(
    model: pin.Model,
    sole_frames: tuple[int, int],
    base_frame: int,
    posture_q: np.ndarray,
    feet_half_distance: float,
) -> np.ndarray:
    """The configuration of the module docstring (left sole at +d, right at −d)."""
    data = model.createData()
    free = _leg_dofs(model, list(sole_frames))
    targets = [pin.SE3(np.eye(3), np.array([0.0, s * feet_half_distance, 0.0])) for s in (1, -1)]
    q = posture_q.copy()
    for _ in range(MAX_ITERATIONS):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        rows, jac = [], []
        for fid, target in zip(sole_frames, targets, strict=True):
            placement = data.oMf[fid]
            rows.append(placement.translation - target.translation)
            rows.append(pin.log3(placement.rotation))
            J = pin.getFrameJacobian(model, data, fid, WORLD)
            jac += [J[:3], pin.Jlog3(placement.rotation) @ placement.rotation.T @ J[3:]]
        base = data.oMf[base_frame].rotation
        rows.append(pin.log3(base))
        J = pin.getFrameJacobian(model, data, base_frame, WORLD)
        jac.append(pin.Jlog3(base) @ base.T @ J[3:])
        com = pin.centerOfMass(model, data, q)
        rows.append(com[:2])
        jac.append(pin.jacobianCenterOfMass(model, data, q)[:2])
        residual = np.concatenate(rows)
        if np.max(np.abs(residual)) < TOLERANCE:
            break
        A = np.vstack(jac)[:, free]
        A_pinv = np.linalg.pinv(A)
        pull = pin.difference(model, q, posture_q)[free]
        pull[:6] = 0.0  # the posture says nothing about the base
        step = -A_pinv @ residual + (np.eye(len(free)) - A_pinv @ A) @ pull
        dv = np.zeros(model.nv)
        dv[free] = step
        q = pin.integrate(model, q, dv)
    else:
        raise ModelError(
            f"stand: no configuration puts both soles flat at ±{feet_half_distance} m with the "
            f"CoM between them (residual {np.max(np.abs(residual)):.2e} after "
            f"{MAX_ITERATIONS} iterations)"
        )
    out_of_range = (q < model.lowerPositionLimit - 1e-9) | (q > model.upperPositionLimit + 1e-9)
    out_of_range[:7] = False
    if out_of_range.any():
        names = [model.names[j] for j in range(2, model.njoints) if out_of_range[model.idx_qs[j]]]
        raise ModelError(f"stand: joints {names} end outside their ranges")
    return q
