"""The KUKA LWR4+ arm, the ATI mini45 wrist sensor and the pen-like tool, built with MjSpec.

Kinematics follow the LWR4+'s published geometry: joint axes alternate z, y, z, -y, z, y, z (the
arm stands straight up at q = 0); the shoulder (joint 2) is 0.31 m above the base, the elbow
(joint 4) 0.40 m above the shoulder, the wrist (joint 6) 0.39 m above the elbow, and the flange
0.078 m above the wrist. Joint limits, link masses and torque limits are the published values
(masses rounded from the identification of Jubien et al. 2014, which sums to ~15 kg).

Below the flange hang, in order:

- ``ft_sensor``: the ATI mini45 (45 mm diameter, 15.7 mm thick, 92 g);
- ``tool``: a pen (mount + 120 mm shaft of 5 mm radius + a 4 mm ball tip), 100 g; or, for the
  ``peg-in-hole`` scene (``tool="peg"``), a cylindrical peg of 5 mm radius with a flat end, as
  long and as heavy as the pen, so that both tools have the same mass, centre of mass and inertia
  and one pinocchio model serves both (a test holds that).

The force/torque sensors ``ft_force``/``ft_torque`` sit on site ``ft`` at the sensor's tool-side
face; MuJoCo reports the wrench that the sensor body exerts on the tool subtree, in the site frame.
Site ``tip`` is the centre of the ball tip (pen) or of the peg's flat end (peg): the "tool tip"
everywhere in Comply.

All angles here are radians (``spec.compiler.degree = False``). The arm is torque-controlled:
one ``motor`` actuator per joint, ``ctrlrange`` = the torque limit [N·m].
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

N_JOINTS = 7
JOINT_NAMES = tuple(f"j{i}" for i in range(1, N_JOINTS + 1))
#: Joint axes in the parent frame at q = 0.
JOINT_AXES = ((0, 0, 1), (0, 1, 0), (0, 0, 1), (0, -1, 0), (0, 0, 1), (0, 1, 0), (0, 0, 1))
#: Position of each joint's body in its parent [m]; the 0.31/0.40/0.39 offsets are split at
#: the roll joints (3, 5) so that every link gets a body of its own.
JOINT_OFFSETS = ((0, 0, 0.0), (0, 0, 0.31), (0, 0, 0.20), (0, 0, 0.20), (0, 0, 0.20),
                 (0, 0, 0.19), (0, 0, 0.0))
FLANGE_OFFSET = 0.078  # [m] wrist (joint 6) to flange
JOINT_LIMITS_DEG = (170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 170.0)
TORQUE_LIMITS = (176.0, 176.0, 100.0, 100.0, 100.0, 38.0, 38.0)  # [N·m]
LINK_MASSES = (2.7, 2.7, 2.7, 2.7, 1.7, 1.6, 0.3)  # [kg]
JOINT_DAMPING = 0.5  # [N·m·s/rad], viscous friction of the harmonic drives
JOINT_ARMATURE = 0.05  # [kg·m²], reflected rotor inertia

SENSOR_RADIUS, SENSOR_LENGTH, SENSOR_MASS = 0.0225, 0.0157, 0.0917  # ATI mini45 [m, m, kg]
TOOL_MOUNT_LENGTH = 0.015  # [m]
TOOL_SHAFT_LENGTH = 0.12  # [m]
TOOL_SHAFT_RADIUS = 0.005  # [m]
TIP_RADIUS = 0.004  # [m]
TOOL_MASS = 0.1  # [kg]
#: Tip centre below the sensor's tool-side face, along the flange z axis [m].
TIP_OFFSET = TOOL_MOUNT_LENGTH + TOOL_SHAFT_LENGTH
#: The peg (``tool="peg"``): a cylinder from the mount to the tip, its flat end at the tip [m].
PEG_RADIUS = 0.005
#: The peg's lower part, the one that enters the hole, is its own geom (``tool_tip``, which
#: touches the fixtures through explicit pairs, scenes/world.py); above it ``tool_shaft``.
PEG_TIP_LENGTH = 0.045
#: The blade (``tool="blade"``, the ``blade-in-slot`` scene): a flat blade 60 mm wide (along the
#: tool's x axis) and 6 mm thick, its lower :data:`PEG_TIP_LENGTH` a box (``tool_tip``, its flat
#: end at site ``tip``) on the peg's round shaft (``tool_shaft``) [m].
BLADE_HALF_WIDTH = 0.03
BLADE_HALF_THICKNESS = 0.003
#: The tools :func:`add_robot` can mount.
TOOLS = ("pen", "peg", "blade")

#: Collision classes: tool geoms (2) touch fixtures and floor (1); the arm touches nothing.
TOOL_CONTYPE, TOOL_CONAFFINITY = 2, 1
FIXTURE_CONTYPE, FIXTURE_CONAFFINITY = 1, 2

KUKA_ORANGE = (0.95, 0.45, 0.05, 1.0)
KUKA_GREY = (0.75, 0.75, 0.78, 1.0)


@dataclass(frozen=True)
class RobotNames:
    """Names of the MuJoCo elements the controllers look up."""

    joints: tuple[str, ...] = JOINT_NAMES
    flange_body: str = "link7"
    sensor_body: str = "ft_sensor"
    tool_body: str = "tool"
    ft_site: str = "ft"
    tip_site: str = "tip"
    force_sensor: str = "ft_force"
    torque_sensor: str = "ft_torque"


NAMES = RobotNames()


def _cylinder_inertia(mass: float, radius: float, length: float) -> list[float]:
    """Diagonal inertia [kg·m²] of a solid cylinder along z."""
    ixx = mass * (3 * radius**2 + length**2) / 12.0
    return [ixx, ixx, 0.5 * mass * radius**2]


def add_robot(parent_body, base_pos=(0.0, 0.0, 0.0), tool: str = "pen") -> None:
    """Append the LWR4+ with sensor and ``tool`` (:data:`TOOLS`) under ``parent_body`` (an
    MjSpec body). What the links look like is :func:`scenes.robot_shells.add_visual_shells`
    (visual geoms only)."""
    if tool not in TOOLS:
        raise ValueError(f"tool: expected one of {', '.join(TOOLS)}, got {tool!r}")
    kind = tool
    parent = parent_body.add_body(name="base", pos=list(base_pos))
    parent.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.09, 0.05, 0], pos=[0, 0, 0.05],
                    rgba=KUKA_GREY, contype=0, conaffinity=0, group=1)
    for i in range(N_JOINTS):
        next_len = JOINT_OFFSETS[i + 1][2] if i + 1 < N_JOINTS else FLANGE_OFFSET
        body = parent.add_body(name=f"link{i + 1}", pos=list(JOINT_OFFSETS[i]))
        body.explicitinertial = True
        body.mass = LINK_MASSES[i]
        body.ipos = [0, 0, 0.5 * next_len]
        body.inertia = _cylinder_inertia(LINK_MASSES[i], 0.06, max(next_len, 0.05))
        limit = np.deg2rad(JOINT_LIMITS_DEG[i])
        body.add_joint(name=JOINT_NAMES[i], type=mujoco.mjtJoint.mjJNT_HINGE,
                       axis=list(JOINT_AXES[i]), range=[-limit, limit], limited=True,
                       damping=JOINT_DAMPING, armature=JOINT_ARMATURE)
        parent = body
    flange = parent
    flange.add_site(name="flange", pos=[0, 0, FLANGE_OFFSET], size=[0.005, 0, 0])

    sensor = flange.add_body(name="ft_sensor", pos=[0, 0, FLANGE_OFFSET])
    sensor.explicitinertial = True
    sensor.mass = SENSOR_MASS
    sensor.ipos = [0, 0, SENSOR_LENGTH / 2]
    sensor.inertia = _cylinder_inertia(SENSOR_MASS, SENSOR_RADIUS, SENSOR_LENGTH)
    sensor.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, pos=[0, 0, SENSOR_LENGTH / 2],
                    size=[SENSOR_RADIUS, SENSOR_LENGTH / 2, 0], rgba=(0.2, 0.2, 0.22, 1),
                    contype=0, conaffinity=0, group=1)

    tool = sensor.add_body(name="tool", pos=[0, 0, SENSOR_LENGTH])  # the body, from here on
    tool.explicitinertial = True
    tool.mass = TOOL_MASS
    tool.ipos = [0, 0, 0.5 * TIP_OFFSET]
    tool.inertia = _cylinder_inertia(TOOL_MASS, TOOL_SHAFT_RADIUS, TIP_OFFSET)
    tool.add_site(name="ft", pos=[0, 0, 0], size=[0.004, 0, 0])
    tool.add_site(name="tip", pos=[0, 0, TIP_OFFSET], size=[0.002, 0, 0], rgba=(1, 0, 0, 1))
    tool.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, pos=[0, 0, TOOL_MOUNT_LENGTH / 2],
                  size=[0.012, TOOL_MOUNT_LENGTH / 2, 0], rgba=KUKA_GREY,
                  contype=0, conaffinity=0, group=1)
    if kind in ("peg", "blade"):
        _add_peg(tool, blade=kind == "blade")
        return
    tool.add_geom(name="tool_shaft", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                  size=[TOOL_SHAFT_RADIUS, 0, 0],
                  fromto=[0, 0, TOOL_MOUNT_LENGTH + TOOL_SHAFT_RADIUS,
                          0, 0, TIP_OFFSET - TIP_RADIUS - TOOL_SHAFT_RADIUS],
                  rgba=(0.1, 0.3, 0.8, 1), contype=TOOL_CONTYPE,
                  conaffinity=TOOL_CONAFFINITY, group=1)
    tool.add_geom(name="tool_tip", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[TIP_RADIUS, 0, 0],
                  pos=[0, 0, TIP_OFFSET], rgba=(0.9, 0.9, 0.9, 1), contype=TOOL_CONTYPE,
                  conaffinity=TOOL_CONAFFINITY, group=1)


def _add_peg(tool, blade: bool = False) -> None:
    """The peg's collision geoms on the ``tool`` body: two coaxial cylinders of
    :data:`PEG_RADIUS` from the mount to the tip, the lower :data:`PEG_TIP_LENGTH` of it
    ``tool_tip`` (its flat end at site ``tip``), the rest ``tool_shaft``; ``blade``: the lower
    part a box :data:`BLADE_HALF_WIDTH` × :data:`BLADE_HALF_THICKNESS` instead."""
    common = dict(contype=TOOL_CONTYPE, conaffinity=TOOL_CONAFFINITY, group=1)
    split = TIP_OFFSET - PEG_TIP_LENGTH
    tool.add_geom(name="tool_shaft", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                  size=[PEG_RADIUS, 0.5 * (split - TOOL_MOUNT_LENGTH), 0],
                  pos=[0, 0, 0.5 * (split + TOOL_MOUNT_LENGTH)], rgba=(0.55, 0.57, 0.62, 1),
                  **common)
    if blade:
        tool.add_geom(name="tool_tip", type=mujoco.mjtGeom.mjGEOM_BOX,
                      size=[BLADE_HALF_WIDTH, BLADE_HALF_THICKNESS, 0.5 * PEG_TIP_LENGTH],
                      pos=[0, 0, TIP_OFFSET - 0.5 * PEG_TIP_LENGTH],
                      rgba=(0.80, 0.66, 0.30, 1), **common)
        return
    tool.add_geom(name="tool_tip", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                  size=[PEG_RADIUS, 0.5 * PEG_TIP_LENGTH, 0],
                  pos=[0, 0, TIP_OFFSET - 0.5 * PEG_TIP_LENGTH], rgba=(0.72, 0.74, 0.78, 1),
                  **common)


def add_actuators_and_sensors(spec: mujoco.MjSpec) -> None:
    """One torque motor per joint (ctrlrange = torque limit) and the wrist F/T sensor."""
    for name, limit in zip(JOINT_NAMES, TORQUE_LIMITS):
        act = spec.add_actuator(name=f"motor_{name}", target=name,
                                trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_motor()
        act.ctrlrange = [-limit, limit]
        act.ctrllimited = True
    spec.add_sensor(name="ft_force", type=mujoco.mjtSensor.mjSENS_FORCE,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname="ft")
    spec.add_sensor(name="ft_torque", type=mujoco.mjtSensor.mjSENS_TORQUE,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname="ft")


def robot_spec(timestep: float = 0.001, tool: str = "pen") -> mujoco.MjSpec:
    """A spec holding only the robot (for pinocchio, and the base of every world)."""
    spec = mujoco.MjSpec()
    spec.modelname = "lwr4plus"
    spec.compiler.degree = False
    spec.option.timestep = timestep
    spec.option.gravity = [0, 0, -9.81]
    add_robot(spec.worldbody, tool=tool)
    add_actuators_and_sensors(spec)
    return spec


#: A comfortable posture [rad]: elbow bent, tool pointing down in front of the base.
HOME_Q = np.array([0.0, 0.5, 0.0, -1.6, 0.0, 1.04, 0.0])
