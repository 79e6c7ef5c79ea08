"""The robot model shared by MuJoCo and Pinocchio.

``loading`` loads a robot of :mod:`humanoid_rmpc.robots` into both libraries (an MJCF scene, or a
URDF completed for MuJoCo by ``urdf_scene``, standing in the configuration ``stand`` computes)
and checks they agree; ``joint_map`` owns every conversion of state vectors between them;
``model`` adds actuators, soles, contact geoms and the keyframe; ``dimensions`` the numbers a
scenario takes from the model; ``contact`` measures the Center of Pressure and the fall flag
from MuJoCo contact forces.
"""
