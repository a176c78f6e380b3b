"""A compiled world: the arm, the table and one scene's fixture in MuJoCo, the arm in pinocchio.

MuJoCo is the world (contacts, sensor); pinocchio is the controller's model of the robot
(kinematics and gravity), loaded from the very same MjSpec as the MuJoCo arm so both agree.
Physics runs at 1 kHz (``TIMESTEP``); recordings are made at 100 Hz, the paper's FRI rate.

**Contact** (:class:`ContactModel`; the measurements are in docs/scenes.md). MuJoCo's contacts
are soft and convex: while a contact slides, the friction rows' reference acceleration
``-b v_slip`` (``b = 2 / (d_width · timeconst)``) spills into the normal through the friction cone
and pushes the surfaces apart at a rate that grows with μ · b · v_slip. With MuJoCo's default time
constant (0.02 s) on every row, the sliding ball tip hopped off the plates every few milliseconds
and 21-34 % of the in-contact samples of a scripted demonstration read |f| < 0.5 N. So the ball
tip (on ``peg-in-hole``, the peg's lower 45 mm, the geom of the same name) touches the fixtures
through explicit contact pairs whose friction rows have their own, slower
time constant (0.2 s) while the normal keeps MuJoCo's default (stiff: ~0.1 mm under 10 N), and
MuJoCo's no-slip post-pass (20 iterations) makes friction hard inside the cone, so a tool sticks
where Coulomb says (Eq. 13) instead of creeping at 2 mm/s. The shaft keeps ordinary contacts
(it rarely touches; explicit pairs skip the broad phase and would cost ~30 % of a step).
``LEGACY_CONTACT`` is the model before, kept to measure one against the other.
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
from .registry import SceneError, SceneInfo, scene_info
from .robot import (FIXTURE_CONAFFINITY, FIXTURE_CONTYPE, NAMES, N_JOINTS, TIP_OFFSET,
                    add_actuators_and_sensors, add_robot, robot_spec)
from .robot_shells import add_visual_shells

TIMESTEP = 0.001  # [s] physics step (1 kHz)
RECORD_HZ = 100.0  # [Hz] sensor and pose recording rate (FRI)
TIP_GEOM = "tool_tip"


@dataclass(frozen=True)
class ContactModel:
    """How the tool tip touches the fixtures (module docstring).

    ``solref`` (time constant [s], damping ratio) and ``solimp`` are the normal direction's
    MuJoCo parameters; ``friction_solref`` the friction rows' (only the time constant [s] of the
    slip-velocity decay counts there); None: the tip collides like any geom, every row at
    ``solref``. ``noslip_iterations`` of MuJoCo's no-slip pass (0: none), ``impratio`` the
    friction-to-normal impedance ratio, ``cone`` the friction cone (elliptic, as MuJoCo advises
    for ``impratio > 1``, or pyramidal)."""

    solref: tuple[float, float] = (0.02, 1.0)  # MuJoCo's default
    solimp: tuple[float, ...] = (0.9, 0.95, 0.001, 0.5, 2.0)  # MuJoCo's default
    friction_solref: tuple[float, float] | None = (0.2, 1.0)
    noslip_iterations: int = 20
    impratio: float = 1.0
    cone: str = "elliptic"  # or "pyramidal"


#: The contact of every world (measured in docs/scenes.md).
CONTACT = ContactModel()
#: The contact before: default parameters on every row, no explicit pairs, no no-slip pass.
LEGACY_CONTACT = ContactModel(friction_solref=None, noslip_iterations=0)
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
    contact: ContactModel = CONTACT  # how the tool tip touches the fixtures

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


def world_spec(info: SceneInfo, timestep: float = TIMESTEP,
               contact: ContactModel = CONTACT) -> mujoco.MjSpec:
    """The full MjSpec: floor, light, table, fixture, arm, actuators, sensors, and the tip's
    contacts (``contact``)."""
    spec = mujoco.MjSpec()
    spec.modelname = f"comply_{info.name}"
    spec.compiler.degree = False
    spec.option.timestep = timestep
    spec.option.gravity = [0, 0, -9.81]
    spec.option.cone = (mujoco.mjtCone.mjCONE_PYRAMIDAL if contact.cone == "pyramidal"
                        else mujoco.mjtCone.mjCONE_ELLIPTIC)
    spec.option.impratio = contact.impratio
    spec.option.noslip_iterations = contact.noslip_iterations
    add_floor_and_light(spec, info.friction)
    add_fixture(spec, info)
    add_robot(spec.worldbody, tool=info.tool)
    add_visual_shells(spec, info.tool)  # what the arm looks like: visual geoms only
    add_actuators_and_sensors(spec)
    for geom in ("tool_shaft", TIP_GEOM):
        g = spec.geom(geom)
        g.friction = [info.friction, 0.005, 0.0001]
    for g in spec.geoms:  # the ordinary contacts (the shaft's; all of them without pairs)
        if g.contype or g.conaffinity:
            g.solref, g.solimp = list(contact.solref), list(contact.solimp)
    if contact.friction_solref is not None:
        add_tip_contacts(spec, info.friction, contact)
    return spec


def add_tip_contacts(spec: mujoco.MjSpec, friction: float,
                     contact: ContactModel = CONTACT) -> None:
    """The ball tip touches every fixture geom (table and floor included) through an explicit
    pair: friction μ, the normal at ``contact.solref``, the friction rows at
    ``contact.friction_solref`` (module docstring). The tip leaves the dynamic collision
    mechanism (contype 0), so each of its contacts is generated once, by its pair."""
    tip = spec.geom(TIP_GEOM)
    tip.contype, tip.conaffinity = 0, 0
    fixtures = [g.name for g in spec.geoms
                if g.contype == FIXTURE_CONTYPE and g.conaffinity == FIXTURE_CONAFFINITY]
    for name in fixtures:
        if not name:
            raise SceneError("add_tip_contacts: every fixture geom needs a name (a pair names it)")
        p = spec.add_pair(name=f"tip_{name}", geomname1=TIP_GEOM, geomname2=name)
        p.condim = 3
        p.friction = [friction, friction, 0.005, 0.0001, 0.0001]
        p.solref = list(contact.solref)
        p.solimp = list(contact.solimp)
        p.solreffriction = list(contact.friction_solref)


def _geoms_of(model: mujoco.MjModel, bodies: set[int]) -> frozenset[int]:
    """The geoms of ``bodies`` that collide, dynamically or through an explicit pair."""
    paired = set(model.pair_geom1.tolist()) | set(model.pair_geom2.tolist())
    return frozenset(int(g) for g in range(model.ngeom)
                     if model.geom_bodyid[g] in bodies
                     and (model.geom_contype[g] != 0 or g in paired))


@functools.lru_cache(maxsize=32)
def _build(name: str, friction: float | None, tilt_deg: float | None,
           contact: ContactModel = CONTACT,
           fixture_offset: tuple[float, float, float] | None = None) -> World:
    info = scene_info(name, friction, tilt_deg, fixture_offset)
    spec = world_spec(info, contact=contact)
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
    return World(info, model, pm, ids, tool_mass, spec.to_xml(), contact)


def build_world(scene_name: str, friction: float | None = None,
                tilt_deg: float | None = None, contact: ContactModel | None = None,
                fixture_offset=None) -> World:
    """Compile scene ``scene_name`` (see :mod:`scenes.registry`) with optional parameters:
    ``friction`` μ (tool and fixture), ``tilt_deg`` (funnels), the tip's ``contact`` model
    (default :data:`CONTACT`) and ``fixture_offset`` (3,) [m], the fixture displaced from its
    published pose (default none). Cached per process."""
    offset = None
    if fixture_offset is not None:
        offset = tuple(float(x) for x in np.asarray(fixture_offset, dtype=float).reshape(-1))
        offset = None if not any(offset) else offset  # zero: the very same world
    return _build(scene_name, None if friction is None else float(friction),
                  None if tilt_deg is None else float(tilt_deg),
                  CONTACT if contact is None else contact, offset)


__all__ = ["World", "WorldIds", "ContactModel", "CONTACT", "LEGACY_CONTACT", "build_world",
           "world_spec", "add_tip_contacts", "robot_pin_model", "TIMESTEP", "RECORD_HZ",
           "TIP_OFFSET"]
