"""The scene registry and its fixtures: every scene compiles and matches its published geometry."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from scenes.fixtures import add_fixture, add_floor_and_light
from scenes.kinematics import Kinematics
from scenes.registry import SCENES, SceneError, scene_info
from scenes.robot import (FIXTURE_CONTYPE, PEG_RADIUS, TIP_RADIUS, TOOL_CONAFFINITY,
                          TOOL_CONTYPE)
from scenes.world import build_world

FIXTURE_GROUP = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)  # fixtures are geom group 0


def test_registry_is_sorted_and_holds_the_papers_scenes():
    assert list(SCENES) == sorted(SCENES)
    assert {"valley", "funnel", "funnel-tilted"} <= set(SCENES)
    assert len(SCENES) >= 5


@pytest.mark.parametrize("name", sorted(SCENES))
def test_every_scene_compiles_with_unit_direction(name):
    world = build_world(name)
    info = world.scene
    assert world.model.nu == 7 and world.model.nq == 7
    assert np.isclose(np.linalg.norm(info.expected_direction), 1.0)
    assert info.expected_compliant_axes in (1, 2)
    d = info.to_dict()
    for key in ("name", "goal", "expected_direction", "expected_compliant_axes"):
        assert key in d
    if info.kind == "funnel":
        assert len(d["opening_center"]) == 3 and d["opening_radius"] > 0


def _ray(world, origin, direction):
    data = mujoco.MjData(world.model)
    mujoco.mj_forward(world.model, data)
    geom = np.array([-1], dtype=np.int32)
    dist = mujoco.mj_ray(world.model, data, np.asarray(origin, float),
                         np.asarray(direction, float), FIXTURE_GROUP, 1, -1, geom)
    return dist, int(geom[0])


@pytest.mark.parametrize("name", sorted(SCENES))
def test_ray_along_expected_direction_hits_the_bottom_below_the_goal(name):
    world = build_world(name)
    info = world.scene
    d = info.expected_direction
    target = info.goal
    if info.kind == "crested_valley":  # its goal line meets the floor's roof half-way out
        target = info.goal + 0.5 * info.goal_half_length * info.goal_axis
    origin = target - 0.1 * d
    dist, geom = _ray(world, origin, d)
    assert geom >= 0
    hit = origin + dist * d
    # the ball rests one radius (point goals) or up to r/cos(wall) (V goals) above the surface
    gap = np.linalg.norm(target - hit)
    if info.kind in ("peg_hole", "slot"):  # the goal: the peg's (blade's) flat end on the floor
        assert gap < 1e-4
        return
    if info.kind == "hole":  # the ball seats on the edge of a hole narrower than itself
        g = info.geometry
        assert gap == pytest.approx(g["hole_depth"] + np.sqrt(TIP_RADIUS**2 - g["hole_radius"]**2),
                                    abs=1e-4)
        assert g["hole_radius"] < TIP_RADIUS
        return
    assert TIP_RADIUS * 0.99 <= gap <= TIP_RADIUS / np.cos(np.deg2rad(info.wall_angle_deg)) + 1e-3


@pytest.mark.parametrize("name", ["funnel", "funnel-tilted"])
def test_funnel_rim_lies_at_the_published_radius(name):
    world = build_world(name)
    info = world.scene
    axis = -info.expected_direction
    inside = info.opening_center - 0.002 * axis  # just below the rim, inside the cone
    for side in (np.cross(axis, [1.0, 0, 0]), np.cross(axis, [0, 1.0, 0])):
        side /= np.linalg.norm(side)
        dist, geom = _ray(world, inside, side)
        assert geom >= 0
        assert abs(dist - info.opening_radius) < 0.004  # 24-sided polygon + 2 mm below the rim


PEG_DROP_HALF_LENGTH = 0.02  # [m] the dropped peg: 40 mm of the tool's peg


def _drop_model(info, start):
    """The fixture alone plus a free ball of the tool tip's radius at ``start`` or, for a scene
    whose tool is the peg, a free upright peg whose flat end's centre is at ``start``."""
    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    spec.option.timestep = 0.001
    add_floor_and_light(spec)
    add_fixture(spec, info)
    common = dict(friction=[info.friction, 0.005, 0.0001], contype=TOOL_CONTYPE,
                  conaffinity=TOOL_CONAFFINITY, mass=0.05)
    if info.tool == "blade":  # the blade, upright, its long side along the slot
        body = spec.worldbody.add_body(name="ball", pos=list(start))
        body.add_freejoint().damping = [0.1, 0.0, 0.0]
        g = info.geometry
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX,
                      size=[g["blade_half_width"], g["blade_half_thickness"],
                            PEG_DROP_HALF_LENGTH], pos=[0, 0, PEG_DROP_HALF_LENGTH], **common)
        return spec.compile()
    if info.tool == "peg":
        body = spec.worldbody.add_body(name="ball", pos=list(start))
        body.add_freejoint().damping = [0.1, 0.0, 0.0]
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                      size=[PEG_RADIUS, PEG_DROP_HALF_LENGTH, 0],
                      pos=[0, 0, PEG_DROP_HALF_LENGTH], **common)
        return spec.compile()
    ball = spec.worldbody.add_body(name="ball", pos=list(start))
    # damped like a tip held by a damped arm (a free ball would roll to and fro in a V forever)
    ball.add_freejoint().damping = [0.1, 0.0, 0.0]
    ball.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[TIP_RADIUS, 0, 0], **common)
    return spec.compile()


@pytest.mark.parametrize("name", sorted(SCENES))
def test_a_tip_dropped_into_the_fixture_rests_at_the_goal_not_on_a_hull(name):
    info = scene_info(name)
    rng = np.random.default_rng(3)
    for start in info.sample_starts(rng, 2, valid=True):
        model = _drop_model(info, start)
        data = mujoco.MjData(model)
        mujoco.mj_step(model, data, 3000)
        rest, v = data.qpos[:3], data.qvel[:3]
        if info.goal_axis is not None:  # a ball may roll on along a groove's bottom line
            v = v - (v @ info.goal_axis) * info.goal_axis
        assert np.linalg.norm(v) < 1e-2
        if info.runout is not None:  # free along the floor, the ball runs out to a stop
            assert np.linalg.norm(info.runout - rest, axis=1).min() < info.tolerance, (start, rest)
            assert info.goal_distance(rest) > info.tolerance
            continue
        if info.phases:  # a multi-phase task: dropped, it rests where its first phase ends
            g = info.geometry  # (the trough's floor, between its walls: the notch is phase 2's)
            assert rest[2] == pytest.approx(info.goal[2], abs=1e-3), (start, rest)
            assert abs(rest[1]) <= g["half_width"] + TIP_RADIUS, (start, rest)
            continue
        assert info.goal_distance(rest) < info.tolerance, (start, rest)


def test_a_tip_dropped_outside_the_funnel_does_not_reach_the_goal():
    info = scene_info("funnel")
    start = info.sample_starts(np.random.default_rng(0), 1, valid=False)[0]
    model = _drop_model(info, start)
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, 3000)
    assert info.goal_distance(data.qpos[:3]) > 0.03


@pytest.mark.parametrize("name", sorted(SCENES))
def test_start_sampler_gives_valid_and_invalid_starts(name):
    info = scene_info(name)
    rng = np.random.default_rng(1)
    good = info.sample_starts(rng, 5, valid=True)
    bad = info.sample_starts(rng, 5, valid=False)
    assert all(info.start_region.contains(p) for p in good)
    assert not any(info.start_region.contains(p) for p in bad)
    world = build_world(name)
    kin = Kinematics(world.pin_model, world.ids.pin_tip_frame)
    for p in np.vstack([good, bad]):
        q = kin.solve_ik(p)
        assert np.allclose(kin.forward(q)[0], p, atol=2e-4)


def test_tilt_turns_the_funnel_and_its_ground_truth():
    flat, tilted = scene_info("funnel"), scene_info("funnel", tilt_deg=19.0)
    angle = np.degrees(np.arccos(flat.expected_direction @ tilted.expected_direction))
    assert angle == pytest.approx(19.0, abs=1e-6)
    assert np.allclose(scene_info("funnel-tilted").expected_direction, tilted.expected_direction)
    assert np.linalg.norm(flat.opening_center - tilted.opening_center) > 0.01


def test_parameters_reach_the_compiled_model():
    world = build_world("valley", friction=0.6)
    fixture = [g for g in range(world.model.ngeom)
               if world.model.geom_contype[g] == FIXTURE_CONTYPE]
    assert np.allclose(world.model.geom_friction[fixture, 0], 0.6)
    assert world.scene.friction == 0.6


def test_bad_scene_names_and_parameters_are_user_errors():
    with pytest.raises(SceneError, match="unknown scene"):
        scene_info("teapot")
    with pytest.raises(SceneError, match="tilt"):
        scene_info("valley", tilt_deg=10)
    with pytest.raises(SceneError, match="friction"):
        scene_info("funnel", friction=-1)
