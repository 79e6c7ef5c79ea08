"""What the controller and the loader need to know about one robot, as frozen data.

A :class:`RobotDescription` names the model's source (an MJCF scene in this repository, or a URDF
of an installed package), the soles (foot links, sole rectangle, contact points), the stand
posture, the joint groups of the whole-body QP's posture and angular-momentum tasks, the base
and torso frames and the fall threshold. It holds no MuJoCo or Pinocchio object:
:func:`humanoid_rmpc.robot.loading.load_robot` turns it into a model for both libraries, and
the scenario schema only needs its name.

Descriptions are Python modules, one per robot (``hrp2_like.py``, ``talos.py``, ``g1.py``), not
TOML files: a URDF robot's files are found through its installed distribution (code, not a
path), every number sits next to the comment that says where it comes from, and a typo in a
field name fails at import instead of at a run.
"""

from __future__ import annotations

import importlib.metadata
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from humanoid_rmpc.errors import ModelError

SIDES = ("left", "right")


@dataclass(frozen=True)
class MjcfSource:
    """An MJCF scene of this repository (robot file included by a scene with the floor).

    The robot file carries its own soles (sites ``left_sole`` / ``right_sole`` and their contact
    geoms), actuators and ``stand`` keyframe."""

    scene: Path  # [path] the scene file; Pinocchio reads the one robot file it includes

    def path(self) -> Path:
        return self.scene


@dataclass(frozen=True)
class UrdfSource:
    """A URDF shipped by an installed Python distribution (e.g. example-robot-data's wheel).

    ``package_uri`` is the prefix of the URDF's ``package://`` mesh URIs; it stands for
    ``package_dir`` inside the distribution."""

    distribution: str  # e.g. "example-robot-data"
    package_dir: str  # distribution-relative folder that package_uri stands for
    package_uri: str  # e.g. "package://example-robot-data/robots/"
    urdf: str  # the URDF, relative to package_dir
    srdf: str | None = None  # an SRDF with reference postures, relative to package_dir

    def root(self) -> Path:
        """The installed folder that ``package_uri`` stands for."""
        try:
            dist = importlib.metadata.distribution(self.distribution)
        except importlib.metadata.PackageNotFoundError:
            raise ModelError(
                f"the Python distribution {self.distribution!r} is not installed "
                f"(pip install {self.distribution})"
            ) from None
        root = Path(str(dist.locate_file(self.package_dir)))
        if not root.is_dir():
            raise ModelError(f"{self.distribution}: no folder {self.package_dir!r} in its install")
        return root

    def path(self) -> Path:
        return self.root() / self.urdf


@dataclass(frozen=True)
class SoleDescription:
    """A URDF robot's soles: which links are the feet and where the sole rectangle lies.

    The rectangle is flat, centred at ``centre`` in the foot link's frame and aligned with its
    x (length) and y (width) axes; the right foot's centre is the left one mirrored in y. The
    loader replaces the feet's collision meshes by ``contact_radius`` spheres on the rectangle's
    corners (their lowest points on the sole plane) and adds the sites ``left_sole`` and
    ``right_sole`` at the centres."""

    links: tuple[str, str]  # (left, right) foot links
    centre: tuple[float, float, float]  # [m] sole centre in the left foot link's frame
    length: float  # [m] along the foot's x axis
    width: float  # [m] along the foot's y axis
    contact_radius: float = 0.005  # [m] corner spheres


@dataclass(frozen=True)
class StandDescription:
    """How a URDF robot stands: the loader computes its ``stand`` keyframe from this.

    Starting from ``posture`` (joint angles by name [rad], unlisted joints at 0, or the SRDF
    ``srdf_state`` when given), it moves the base and the leg joints as little as possible
    (least squares in joint space) so that both soles lie flat on the floor at
    (0, ±feet_half_distance, 0) with the base upright and the CoM above their midpoint."""

    feet_half_distance: float  # [m] lateral distance of each sole centre from the midpoint
    posture: Mapping[str, float] = field(default_factory=dict)  # [rad] by joint name
    srdf_state: str | None = None  # a <group_state> of the source's SRDF, overriding posture


@dataclass(frozen=True)
class RobotDescription:
    """One robot, as the loader and the controller need it (see the module docstring)."""

    name: str
    source: MjcfSource | UrdfSource
    base_frame: str  # the base whose orientation the whole-body QP keeps upright
    torso_frame: str | None  # a second frame kept upright (None: none)
    # Joints whose name contains one of these words are the legs: a low posture weight (the
    # posture must not fight the CoM task); all others are the upper body, held near the stand
    # posture with a higher weight so that L̇ ≈ 0 is reached without flailing arms.
    leg_joint_words: tuple[str, ...]
    fall_base_height: float  # [m] the base below this height: a fall
    soles: SoleDescription | None = None  # URDF robots (an MJCF robot carries its own)
    stand: StandDescription | None = None  # URDF robots (an MJCF robot has a keyframe)
    # URDF joints held fixed at 0 (both libraries see the robot without them), with the reason
    # in the robot's module
    locked_joints: tuple[str, ...] = ()
