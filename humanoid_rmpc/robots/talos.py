"""PAL Robotics' TALOS from example-robot-data's ``talos_reduced.urdf`` (torque-controlled, 90 kg).

Everything is read from the installed example-robot-data wheel: the URDF (links, inertias,
joint ranges, effort limits) and the SRDF's ``half_sitting`` posture. What this file adds:

- Soles. The URDF's foot (``leg_*_6_link``) collides through a mesh; its frame
  ``left_sole_link`` lies 0.107 m below the ankle, 0.4 mm above the mesh's lowest point. The
  sole rectangle is the largest one centred 5 mm behind that frame that fits in the foot mesh's
  footprint (its lowest 2 mm span x −0.108…+0.097 m, y ±0.062 m in the foot frame, with
  rounded corners; tests/test_robots.py checks the fit): 0.19 × 0.12 m.
- Grippers locked. ``gripper_*_joint`` is position-controlled only (its URDF transmission has no
  effort interface, 1 N m limit) and moves no mass that matters to balance: both libraries see it
  fixed at 0, its links welded to the wrist.
- Stand: SRDF ``half_sitting`` (knees at 0.86 rad, CoM 0.88 m high), soles 0.17 m apart as in
  that posture, then levelled and centred by the loader (``StandDescription``).
"""

from __future__ import annotations

from humanoid_rmpc.robots.description import (
    RobotDescription,
    SoleDescription,
    StandDescription,
    UrdfSource,
)

DESCRIPTION = RobotDescription(
    name="talos",
    source=UrdfSource(
        distribution="example-robot-data",
        package_dir="cmeel.prefix/share/example-robot-data/robots",
        package_uri="package://example-robot-data/robots/",
        urdf="talos_data/robots/talos_reduced.urdf",
        srdf="talos_data/srdf/talos.srdf",
    ),
    base_frame="base_link",
    torso_frame="torso_2_link",
    leg_joint_words=("leg_",),
    # [m] base_link stands 1.02 m high; at 0.6 m (59 % of that) the robot is sitting or lying,
    # as hrp2_like at 0.45 m (62 % of its 0.72 m)
    fall_base_height=0.6,
    soles=SoleDescription(
        links=("leg_left_6_link", "leg_right_6_link"),
        centre=(-0.005, 0.0, -0.107),
        length=0.19,
        width=0.12,
    ),
    stand=StandDescription(feet_half_distance=0.085, srdf_state="half_sitting"),
    locked_joints=("gripper_left_joint", "gripper_right_joint"),
)
