"""Unitree G1 (29 dof), from example-robot-data's ``g1_29dof_rev_1_0.urdf`` (~33 kg, small feet).

Everything is read from the installed example-robot-data wheel: links, inertias, joint ranges
and effort limits. What this file adds:

- Soles. The URDF gives each foot (``*_ankle_roll_link``) four 5 mm contact spheres, at
  x −0.05 and +0.12 m, y ±0.025 m (heel) and ±0.03 m (toe), 0.03 m below the ankle. The sole
  rectangle is the one the heel points span in width and all four in length, on the spheres'
  lowest plane: 0.17 × 0.05 m centred at (0.035, 0, −0.035) m. It lies inside the foot mesh's
  footprint (tests/test_robots.py checks it).
- Stand posture (no SRDF ships with the G1): hips pitched −0.3 rad, knees 0.6 rad, ankles
  −0.3 rad (knees at TALOS' half-sitting: 0.86 rad, hrp2_like's stand: 0.78 rad), so that the
  legs stay clear of the stretched-knee singularity while the CoM height is held over a stride;
  arms slightly abducted (shoulder roll ±0.2 rad) and elbows bent 0.6 rad, clear of the hips.
  Soles 0.236 m apart: the legs' own separation at zero hip roll (0.237 m).
"""

from __future__ import annotations

from humanoid_rmpc.robots.description import (
    RobotDescription,
    SoleDescription,
    StandDescription,
    UrdfSource,
)

_POSTURE = {
    **{f"{side}_hip_pitch_joint": -0.3 for side in ("left", "right")},
    **{f"{side}_knee_joint": 0.6 for side in ("left", "right")},
    **{f"{side}_ankle_pitch_joint": -0.3 for side in ("left", "right")},
    "left_shoulder_roll_joint": 0.2,
    "right_shoulder_roll_joint": -0.2,
    **{f"{side}_elbow_joint": 0.6 for side in ("left", "right")},
}

DESCRIPTION = RobotDescription(
    name="g1",
    source=UrdfSource(
        distribution="example-robot-data",
        package_dir="cmeel.prefix/share/example-robot-data/robots",
        package_uri="package://example-robot-data/robots/",
        urdf="g1_description/urdf/g1_29dof_rev_1_0.urdf",
    ),
    base_frame="pelvis",
    torso_frame="torso_link",
    leg_joint_words=("hip", "knee", "ankle"),
    # [m] the pelvis stands 0.76 m high; at 0.4 m (52 % of that) the robot is sitting or lying,
    # as hrp2_like at 0.45 m (62 % of its 0.72 m)
    fall_base_height=0.4,
    soles=SoleDescription(
        links=("left_ankle_roll_link", "right_ankle_roll_link"),
        centre=(0.035, 0.0, -0.035),
        length=0.17,
        width=0.05,
    ),
    stand=StandDescription(feet_half_distance=0.118, posture=_POSTURE),
)
