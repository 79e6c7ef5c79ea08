"""The HRP-2-like humanoid of this repository (``models/hrp2_like``): the default robot.

58 kg, 1.54 m, 30 actuated hinges, 0.24 × 0.14 m soles; every number and its source is in
``models/hrp2_like/README.md``. The MJCF carries its soles, actuators and ``stand`` keyframe.
"""

from __future__ import annotations

from pathlib import Path

from humanoid_rmpc.robots.description import MjcfSource, RobotDescription

MODELS = Path(__file__).resolve().parents[2] / "models"

DESCRIPTION = RobotDescription(
    name="hrp2_like",
    source=MjcfSource(scene=MODELS / "hrp2_like" / "scene.xml"),
    base_frame="pelvis",
    torso_frame="torso",
    leg_joint_words=("hip", "knee", "ankle"),
    fall_base_height=0.45,  # [m] the pelvis stands at 0.72 m; below 0.45 m it is sitting down
)
