"""A URDF robot for MuJoCo and Pinocchio, both from the same file of an installed package.

Pinocchio reads the URDF with a free-flyer root (``buildModelFromUrdf``). MuJoCo reads the same
text through ``mujoco.MjSpec.from_string``, and the spec is then completed in code — the
package's files are never edited or copied. Each change, and why:

- ``package://`` URIs point at the installed folder (MuJoCo's URDF import does not resolve them),
  and a ``<mujoco><compiler discardvisual="false"/></mujoco>`` element (MuJoCo's URDF extension)
  keeps the ``<visual>`` meshes, which the import drops by default: they are the pictures.
- The root link gets a free joint: the import welds it to the world, and with it fuses its
  inertia into the world body (TALOS compiled to 76.7 kg against Pinocchio's 90.3 kg).
- Inertias come from the URDF only (``inertiafromgeom`` off): a link without ``<inertial>`` is
  massless in Pinocchio, and must be in MuJoCo too.
- Coulomb joint friction (URDF ``<dynamics friction>``, MuJoCo ``frictionloss``) is removed:
  Pinocchio's dynamics, hence the whole-body QP, have no term for it, so a torque-controlled
  robot would meet an unmodelled dry friction on every joint. Viscous damping is kept (both
  libraries and the QP model it).
- Joints the description locks are removed in both (their child links welded to the parent at
  q = 0, ``buildReducedModel`` in Pinocchio).
- Every hinge gets a motor (gear 1) whose control and force ranges are the URDF's effort limit;
  a joint without one is refused.
- The feet's collision geometry is replaced by spheres at the sole rectangle's corners with the
  sole-floor contact of ``models/hrp2_like`` (its ``sole`` default class), and the sites
  ``left_sole`` / ``right_sole`` mark the sole centres (Pinocchio gets operational frames of the
  same names and placements).
- Every other collision geom may touch the floor, never another link (the fall detection of
  :mod:`humanoid_rmpc.robot.contact` reads those contacts); collision geoms and sole spheres are
  in geom group 3, hidden by MuJoCo's renderer by default, the visual meshes in group 2.
- A floor, a light, the simulation options of ``models/hrp2_like`` (1 ms, elliptic cones,
  MuJoCo's Euler integrator where a hinge is damped — it then integrates the joint damping
  implicitly, factoring M + h D as implicitfast does, and takes implicitfast's step bit for bit
  at a little less cost — and implicitfast where none is: without damping Euler's step is explicit,
  ~1e-5 rad/s from implicitfast's in a step in contact on G1) and a ``stand``
  keyframe (computed by :mod:`humanoid_rmpc.robot.stand`; the placeholder written here is
  replaced by the loader).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pinocchio as pin

from humanoid_rmpc.errors import ModelError
from humanoid_rmpc.robots.description import SIDES, RobotDescription, UrdfSource

ROOT_JOINT = "root_joint"  # Pinocchio's name of the free flyer; MuJoCo's free joint gets it too
TIMESTEP = 0.001  # [s] as models/hrp2_like
# The sole-floor contact of models/hrp2_like's `sole` class: priority 1 makes the sphere's
# friction, solref and solimp those of the pair (tests/test_robots.py compares them). The same
# numbers hold for any robot: solref's time constant (0.002 s, twice the 1 ms timestep, the
# stiffest MuJoCo advises) sets how fast a contact force follows a change of the commanded CoP,
# and MuJoCo scales the contact's impedance by the effective mass it acts on, so that response
# time does not depend on the robot's mass.
SOLE_CONTACT = {
    "condim": 3,
    "priority": 1,
    "friction": (1.0, 0.005, 0.0001),
    "solref": (0.002, 1.0),
    "solimp": (0.95, 0.99, 0.001, 0.5, 2.0),
}
VISUAL_GROUP, COLLISION_GROUP = 2, 3  # geom groups (MuJoCo renders 0-2 by default)
SITE_GROUP = 4  # hidden, as models/hrp2_like's sites
_KEEP_VISUALS = '<mujoco><compiler discardvisual="false"/></mujoco>\n'


def sole_centres(desc: RobotDescription) -> dict[str, np.ndarray]:
    """Sole centre [m] in each foot link's frame (the right one mirrored in y)."""
    centre = np.array(desc.soles.centre, dtype=float)
    return {"left": centre, "right": centre * [1.0, -1.0, 1.0]}


def urdf_text(source: UrdfSource) -> str:
    """The URDF's text with its ``package://`` URIs pointing at the installed folder."""
    path = source.path()
    if not path.is_file():
        raise ModelError(f"{source.distribution}: URDF not found at {path}")
    text = path.read_text(encoding="utf-8")
    text = text.replace(source.package_uri, f"{source.root()}/")
    if "package://" in text:
        raise ModelError(f"{path}: package:// URIs outside {source.package_uri!r} remain")
    end = text.rindex("</robot>")
    return text[:end] + _KEEP_VISUALS + text[end:]


def build_pinocchio(desc: RobotDescription) -> pin.Model:
    """Pinocchio's model: the URDF with a free flyer, locked joints removed, sole frames added."""
    path = desc.source.path()
    try:
        full = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError) as exc:
        raise ModelError(f"Pinocchio cannot load {path}: {exc}") from exc
    missing = [name for name in desc.locked_joints if not full.existJointName(name)]
    if missing:
        raise ModelError(f"{desc.name}: locked joints {missing} are not in the URDF")
    locked = [full.getJointId(name) for name in desc.locked_joints]
    model = pin.buildReducedModel(full, locked, pin.neutral(full)) if locked else full
    for side, centre in sole_centres(desc).items():
        link = desc.soles.links[SIDES.index(side)]
        if not model.existFrame(link, pin.FrameType.BODY):
            raise ModelError(f"{desc.name}: the URDF has no link {link!r}")
        parent = model.frames[model.getFrameId(link, pin.FrameType.BODY)]
        placement = parent.placement * pin.SE3(np.eye(3), centre)
        model.addFrame(
            pin.Frame(
                f"{side}_sole",
                parent.parentJoint,
                model.getFrameId(link, pin.FrameType.BODY),
                placement,
                pin.FrameType.OP_FRAME,
            )
        )
    return model


def _root_inertial_is_explicit(text: str, root: str) -> bool:
    link = ET.fromstring(text).find(f"link[@name='{root}']")
    return link is not None and link.find("inertial") is not None


def build_mujoco(desc: RobotDescription, nq: int) -> mujoco.MjModel:
    """MuJoCo's model of the same URDF, completed as the module docstring says.

    ``nq`` sizes the placeholder ``stand`` keyframe (Pinocchio's nq; the loader checks that the
    two models have the same joints)."""
    text = urdf_text(desc.source)
    try:
        spec = mujoco.MjSpec.from_string(text)
    except ValueError as exc:
        raise ModelError(f"MuJoCo cannot read {desc.source.path()}: {exc}") from exc
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.discardvisual = False  # keep the visual meshes (no contact) at compile time
    spec.option.timestep = TIMESTEP
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    root = spec.worldbody.first_body()
    if not _root_inertial_is_explicit(text, root.name):
        raise ModelError(f"{desc.name}: the root link {root.name!r} has no <inertial>")
    root.add_freejoint(name=ROOT_JOINT)
    for name in desc.locked_joints:
        joint = spec.joint(name)
        if joint is None:
            raise ModelError(f"{desc.name}: locked joint {name!r} is not in the URDF")
        spec.delete(joint)
    _add_motors(spec, desc)
    hinges = [j for j in spec.joints if j.type != mujoco.mjtJoint.mjJNT_FREE]
    damped = any(float(np.max(j.damping)) > 0.0 for j in hinges)
    spec.option.integrator = (
        mujoco.mjtIntegrator.mjINT_EULER if damped else mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    )
    _set_contacts(spec, desc)
    _add_world(spec)
    placeholder = np.zeros(nq)
    placeholder[3] = 1.0  # identity quaternion (w first) of the free joint
    spec.add_key(name="stand", qpos=placeholder)
    try:
        return spec.compile()
    except ValueError as exc:
        raise ModelError(f"MuJoCo cannot compile {desc.name}: {exc}") from exc


def _add_world(spec: mujoco.MjSpec) -> None:
    """Floor, light, sky and headlight of models/hrp2_like/scene.xml."""
    spec.add_texture(
        name="skybox",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.3, 0.5, 0.7],
        rgb2=[0.0, 0.0, 0.0],
        width=512,
        height=3072,
    )
    spec.add_texture(
        name="groundplane",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        mark=mujoco.mjtMark.mjMARK_EDGE,
        rgb1=[0.2, 0.3, 0.4],
        rgb2=[0.1, 0.2, 0.3],
        markrgb=[0.8, 0.8, 0.8],
        width=300,
        height=300,
    )
    material = spec.add_material(
        name="groundplane", texuniform=True, texrepeat=[5.0, 5.0], reflectance=0.2
    )
    material.textures[int(mujoco.mjtTextureRole.mjTEXROLE_RGB)] = "groundplane"
    plane = mujoco.mjtGeom.mjGEOM_PLANE
    spec.worldbody.add_geom(name="floor", type=plane, size=[0.0, 0.0, 0.05], material="groundplane")
    spec.worldbody.add_light(
        pos=[0.0, 0.0, 3.5], dir=[0.0, 0.0, -1.0], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    )
    spec.visual.headlight.diffuse = [0.6, 0.6, 0.6]
    spec.visual.headlight.ambient = [0.3, 0.3, 0.3]
    spec.visual.headlight.specular = [0.0, 0.0, 0.0]


def _add_motors(spec: mujoco.MjSpec, desc: RobotDescription) -> None:
    for joint in spec.joints:
        if joint.type == mujoco.mjtJoint.mjJNT_FREE:
            continue
        joint.frictionloss = 0.0  # Coulomb friction: not in Pinocchio's dynamics (module doc)
        lo, hi = joint.actfrcrange
        if not joint.actfrclimited or hi <= 0.0 or not np.isclose(-lo, hi):
            raise ModelError(f"{desc.name}: joint {joint.name!r} has no symmetric effort limit")
        motor = spec.add_actuator(name=joint.name, target=joint.name)
        motor.trntype = mujoco.mjtTrn.mjTRN_JOINT
        motor.set_to_motor()
        motor.ctrllimited = motor.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        motor.ctrlrange = motor.forcerange = [-hi, hi]  # [N m], gear 1


def _set_contacts(spec: mujoco.MjSpec, desc: RobotDescription) -> None:
    feet = {spec.body(link).name: side for side, link in zip(SIDES, desc.soles.links, strict=True)}
    for link in feet:
        if spec.body(link) is None:
            raise ModelError(f"{desc.name}: the URDF has no link {link!r}")
    for geom in list(spec.geoms):
        if geom.contype == 0 and geom.conaffinity == 0:  # a <visual>
            geom.group = VISUAL_GROUP
        elif geom.parent.name in feet:
            spec.delete(geom)  # the foot's own collision geometry: replaced below
        else:
            geom.contype, geom.conaffinity, geom.group = 1, 0, COLLISION_GROUP
    half = np.array([desc.soles.length, desc.soles.width]) / 2.0  # [m]
    radius = desc.soles.contact_radius
    for side, centre in sole_centres(desc).items():
        body = spec.body(desc.soles.links[SIDES.index(side)])
        for fx, fy, tag in ((1, 1, "front_left"), (1, -1, "front_right")) + (
            (-1, 1, "back_left"),
            (-1, -1, "back_right"),
        ):
            body.add_geom(
                name=f"{side}_sole_{tag}",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[radius, 0.0, 0.0],
                pos=centre + [fx * half[0], fy * half[1], radius],
                contype=1,
                conaffinity=0,
                group=COLLISION_GROUP,
                rgba=[0.9, 0.2, 0.2, 1.0],
                **SOLE_CONTACT,
            )
        body.add_site(name=f"{side}_sole", pos=centre, size=[0.01, 0.0, 0.0], group=SITE_GROUP)
