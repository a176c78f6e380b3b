"""The arm's and the pen's visual shells (:mod:`scenes.robot_shells`) change what the arm looks
like and nothing of how it moves: same masses and inertias, the same ``qfrc_bias``, and a replay
bit for bit the same as on the model without them."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from scenes.replay import run_replay
from scenes.robot_shells import SHELL_GROUP, lathe, link_shells, pen_shells
from scenes.world import (NAMES, PIN_TIP_FRAME, WorldIds, _geoms_of, build_world,
                          robot_pin_model, world_spec)


def bare_world(world):
    """``world`` compiled again without the shells (the kinematic chain's colliding geoms,
    masses and inertias as they are)."""
    spec = world_spec(world.scene, contact=world.contact)
    for g in [g for g in spec.geoms if g.name.startswith("shell_")]:
        spec.delete(g)
    for m in list(spec.meshes):
        spec.delete(m)
    model = spec.compile()
    bid = lambda n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n)  # noqa: E731
    sid = lambda n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, n)  # noqa: E731
    adr = lambda n: int(model.sensor_adr[mujoco.mj_name2id(  # noqa: E731
        model, mujoco.mjtObj.mjOBJ_SENSOR, n)])
    tool = bid(NAMES.tool_body)
    ids = WorldIds(sid(NAMES.tip_site), sid(NAMES.ft_site), bid(NAMES.flange_body), tool,
                   adr(NAMES.force_sensor), adr(NAMES.torque_sensor),
                   _geoms_of(model, {tool}), _geoms_of(model, {0, bid("table"), bid("fixture")}),
                   robot_pin_model().getFrameId(PIN_TIP_FRAME))
    return dataclasses.replace(world, model=model, ids=ids)


@pytest.fixture(scope="module")
def worlds():
    world = build_world("funnel")
    return world, bare_world(world)


def test_the_shells_are_visual_geoms_that_collide_with_nothing_and_weigh_nothing(worlds):
    world, bare = worlds
    m = world.model
    shells = [g for g in range(m.ngeom)
              if (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or "").startswith("shell_")]
    assert len(shells) >= 10 and m.ngeom == bare.model.ngeom + len(shells)
    for g in shells:
        assert m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0
        assert m.geom_group[g] == SHELL_GROUP and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH
    for field in ("body_mass", "body_inertia", "body_ipos", "body_iquat", "body_subtreemass",
                  "dof_armature", "dof_damping", "jnt_range", "geom_size", "geom_friction"):
        a, b = getattr(m, field), getattr(bare.model, field)
        if field.startswith("geom"):  # the colliding geoms only, in the same order
            a = a[sorted(world.ids.tool_geoms | world.ids.fixture_geoms)]
            b = b[sorted(bare.ids.tool_geoms | bare.ids.fixture_geoms)]
        assert np.array_equal(a, b), field


def test_the_same_bias_forces_at_any_state(worlds):
    world, bare = worlds
    rng = np.random.default_rng(3)
    da, db = mujoco.MjData(world.model), mujoco.MjData(bare.model)
    for _ in range(20):
        q, v = rng.uniform(-1.5, 1.5, 7), rng.normal(0, 1.0, 7)
        for d in (da, db):
            d.qpos[:7], d.qvel[:7] = q, v
        mujoco.mj_forward(world.model, da)
        mujoco.mj_forward(bare.model, db)
        assert np.array_equal(da.qfrc_bias, db.qfrc_bias)


def test_a_replay_is_bit_for_bit_the_same_with_and_without_the_shells(worlds):
    from learner.synthetic import funnel_demo
    from learner import learn

    world, bare = worlds
    rng = np.random.default_rng(0)
    spec = learn([funnel_demo(rng, azimuth=a) for a in np.linspace(0, 6, 4)])
    start = world.scene.start_region.center + [0.02, 0.01, 0.03]
    a = run_replay(world, spec, start, max_duration=3.0)
    b = run_replay(bare, spec, start, max_duration=3.0)
    assert a.trajectory.shape == b.trajectory.shape and len(a.trajectory) > 100
    assert np.array_equal(a.trajectory, b.trajectory)
    assert a.max_contact_force == b.max_contact_force > 0  # it touched the funnel


def test_every_shell_is_a_closed_surface_with_outward_normals():
    parts = [mesh for i in range(7) for _, mesh, _ in link_shells(i)]
    parts += [mesh for _, mesh, _ in pen_shells()]
    for mesh in parts:
        assert mesh.is_watertight and mesh.volume > 0
    with pytest.raises(AssertionError):
        lathe([(0.01, 0.0), (0.0, 0.1)])  # a profile must start and end on the axis
