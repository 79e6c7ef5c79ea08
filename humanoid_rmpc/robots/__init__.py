"""The robots a scenario can name (``robot.model``): one description module per robot.

Like robot_descriptions.py, each module (``hrp2_like``, ``talos``, ``g1``) exposes one
``DESCRIPTION`` with what the loader needs; :func:`description` looks one up by name.
"""

from __future__ import annotations

from humanoid_rmpc.errors import ModelError
from humanoid_rmpc.robots import g1, hrp2_like, talos
from humanoid_rmpc.robots.description import RobotDescription

DEFAULT_ROBOT = "hrp2_like"
ROBOTS: dict[str, RobotDescription] = {
    module.DESCRIPTION.name: module.DESCRIPTION for module in (hrp2_like, talos, g1)
}
ROBOT_NAMES = tuple(ROBOTS)


def description(name: str) -> RobotDescription:
    """The description of the robot ``name``; :class:`ModelError` lists the known names."""
    try:
        return ROBOTS[name]
    except KeyError:
        raise ModelError(f"unknown robot {name!r} (known: {', '.join(ROBOT_NAMES)})") from None
