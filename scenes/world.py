"""A compiled world: the arm, the table and one scene's fixture in MuJoCo, the arm in pinocchio.

MuJoCo is the world (contacts, sensor); pinocchio is the controller's model of the robot
(kinematics and gravity), loaded from the very same MjSpec as the MuJoCo arm so both agree.
Physics runs at 1 kHz (``TIMESTEP``); recordings are made at 100 Hz, the paper's FRI rate.
"""

from __future__ import annotations

import functools
import os
import tempfile
from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin

from .fixtures import add_fixture, add_floor_and_light
from .registry import SceneInfo, scene_info
from .robot import NAMES, N_JOINTS, TIP_OFFSET, add_actuators_and_sensors, add_robot, robot_spec

TIMESTEP = 0.001  # [s] physics step (1 kHz)
RECORD_HZ = 100.0  # [Hz] sensor and pose recording rate (FRI)
PIN_TIP_FRAME = "tool_tip_center"  # pinocchio frame of the tip (see robot_pin_model)


@dataclass(frozen=True)
class WorldIds:
    """Indices into MjModel/MjData that the simulator reads every step."""

    tip_site: int
    ft_site: int
    flange_body: int
    tool_body: int
    force_adr: int  # sensordata index of ft_force (3 values)
    torque_adr: int  # sensordata index of ft_torque (3 values)
    tool_geoms: frozenset[int]
    fixture_geoms: frozenset[int]
    pin_tip_frame: int  # pinocchio frame id of the tip


@dataclass(frozen=True, eq=False)
class World:
    """One scene, compiled. ``model`` is shared read-only; make one MjData per simulator."""

    scene: SceneInfo
    model: mujoco.MjModel
    pin_model: pin.Model
    ids: WorldIds
    tool_mass: float  # [kg] mass hanging below the F/T sensor (for taring)
    spec_xml: str

    def new_data(self) -> mujoco.MjData:
        return mujoco.MjData(self.model)


@functools.lru_cache(maxsize=1)
def robot_pin_model() -> pin.Model:
    """Pinocchio model of the arm (+ sensor + tool), parsed from the robot's MJCF."""
    xml = robot_spec(TIMESTEP).to_xml()
    fd, path = tempfile.mkstemp(suffix=".xml")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(xml)
        model = pin.buildModelFromMJCF(path)
    finally:
        os.unlink(path)
    assert model.nq == N_JOINTS, model.nq
    # pinocchio 4.1's MJCF parser misplaces sites inside nested fixed bodies (the tip came out
    # 0.078 m short), while body frames are right: add the tip as a frame of the tool body.
    tool = model.frames[model.getFrameId(NAMES.tool_body)]
    placement = tool.placement * pin.SE3(np.eye(3), np.array([0.0, 0.0, TIP_OFFSET]))
    model.addFrame(pin.Frame(PIN_TIP_FRAME, tool.parentJoint, model.getFrameId(NAMES.tool_body),
                             placement, pin.FrameType.OP_FRAME))
    return model


def world_spec(info: SceneInfo, timestep: float = TIMESTEP) -> mujoco.MjSpec:
    """The full MjSpec: floor, light, table, fixture, arm, actuators, sensors."""
    spec = mujoco.MjSpec()
    spec.modelname = f"comply_{info.name}"
    spec.compiler.degree = False
    spec.option.timestep = timestep
    spec.option.gravity = [0, 0, -9.81]
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 1.0
    add_floor_and_light(spec, info.friction)
    add_fixture(spec, info)
    add_robot(spec.worldbody)
    add_actuators_and_sensors(spec)
    for geom in ("tool_shaft", "tool_tip"):
        g = spec.geom(geom)
        g.friction = [info.friction, 0.005, 0.0001]
    return spec


def _geoms_of(model: mujoco.MjModel, bodies: set[int]) -> frozenset[int]:
    return frozenset(int(g) for g in range(model.ngeom)
                     if model.geom_bodyid[g] in bodies and model.geom_contype[g] != 0)


@functools.lru_cache(maxsize=32)
def _build(name: str, friction: float | None, tilt_deg: float | None) -> World:
    info = scene_info(name, friction, tilt_deg)
    spec = world_spec(info)
    model = spec.compile()
    pm = robot_pin_model()
    bid = lambda n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n)  # noqa: E731
    sid = lambda n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, n)  # noqa: E731
    sens = lambda n: model.sensor_adr[  # noqa: E731
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, n)]
    tool = bid(NAMES.tool_body)
    fixture_bodies = {0, bid("table"), bid("fixture")}
    ids = WorldIds(
        tip_site=sid(NAMES.tip_site), ft_site=sid(NAMES.ft_site),
        flange_body=bid(NAMES.flange_body), tool_body=tool,
        force_adr=int(sens(NAMES.force_sensor)), torque_adr=int(sens(NAMES.torque_sensor)),
        tool_geoms=_geoms_of(model, {tool}), fixture_geoms=_geoms_of(model, fixture_bodies),
        pin_tip_frame=pm.getFrameId(PIN_TIP_FRAME))
    tool_mass = float(model.body_subtreemass[tool])
    return World(info, model, pm, ids, tool_mass, spec.to_xml())


def build_world(scene_name: str, friction: float | None = None,
                tilt_deg: float | None = None) -> World:
    """Compile scene ``scene_name`` (see :mod:`scenes.registry`) with optional parameters:
    ``friction`` μ (tool and fixture) and ``tilt_deg`` (funnels). Cached per process."""
    return _build(scene_name, None if friction is None else float(friction),
                  None if tilt_deg is None else float(tilt_deg))


__all__ = ["World", "WorldIds", "build_world", "world_spec", "robot_pin_model", "TIMESTEP",
           "RECORD_HZ", "TIP_OFFSET"]
