"""peg-in-hole and 6-D teaching and replay (scenes/): the peg tool, the frames of the recorded
orientation and torque, the loose grip, and the done-when in small: from tilted starts the
learned 6-D spec goes in where the 3-D spec's stiff wrist jams."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import learner
from learner.rotation import angular_velocity, quat_to_matrix, rotation_vector
from scenes.frames import (R_TOOL_DOWN, mat_to_quat_wxyz, quat_wxyz_to_mat, rotation_about,
                           tool_rotation_from_rpy)
from scenes.impedance import K_ROT_HOLD, ImpedanceController, ImpedanceParams
from scenes.registry import SCENES
from scenes.replay import place_at_start, run_replay, start_rotation
from scenes.robot import robot_spec
from scenes.sim import Simulator
from scenes.task_space import rotation_error_map, rotation_error_map_reference
from scenes.teacher import rerun_anchor_path, scripted_batch, scripted_demonstration
from scenes.teaching import SOFT_HOLD, SpringController
from scenes.world import build_world

PEG = "peg-in-hole"


@pytest.fixture(scope="module")
def peg():
    return build_world(PEG)


@pytest.fixture(scope="module")
def taught(peg):
    demos = scripted_batch(peg, 4, seed=5, tilt_start_deg=15)
    return demos, learner.learn(demos), learner.learn(demos, dof=6)


ROTATIONAL = {PEG, "blade-in-slot"}


def test_the_registry_says_which_scenes_need_rotational_compliance():
    for name, info in SCENES.items():
        d = info.to_dict()
        assert d["rotational"] is (name in ROTATIONAL)
        assert ("expected_rotational_compliant_axes" in d) is (name in ROTATIONAL)
    blade = SCENES["blade-in-slot"].to_dict()
    assert blade["tool"] == "blade" and blade["expected_rotational_compliant_axes"] == 1
    assert blade["rotational_axis"] == [1.0, 0.0, 0.0] == blade["start_tilt_axis"]
    assert SCENES[PEG].to_dict()["start_tilt_axis"] is None
    info = SCENES[PEG]
    assert info.tool == "peg" and info.expected_rotational_compliant_axes == 2
    assert info.tolerance < info.geometry["hole_depth"] / 4
    clearance = 2 * (info.geometry["hole_radius"] - info.geometry["peg_radius"])
    assert 0.0002 <= clearance <= 0.001  # fractions of a mm


def test_the_peg_has_the_pens_mass_and_inertia_so_one_pinocchio_model_serves_both(peg):
    pen = build_world("funnel")
    for a, b in ((peg.model, pen.model), (peg.model, robot_spec(tool="pen").compile())):
        ta, tb = peg.ids.tool_body, int(b.body("tool").id)
        np.testing.assert_array_equal(a.body_mass[ta], b.body_mass[tb])
        np.testing.assert_array_equal(a.body_ipos[ta], b.body_ipos[tb])
        np.testing.assert_array_equal(a.body_inertia[ta], b.body_inertia[tb])
    assert peg.pin_model is pen.pin_model
    names = {peg.model.geom(g).name for g in peg.ids.tool_geoms}
    assert names == {"tool_tip", "tool_shaft"}
    assert all(peg.model.geom(n).type[0] == 5 for n in names)  # mjGEOM_CYLINDER


def test_rotation_error_map_closed_form_is_the_reference():
    for seed in range(5):
        R = tool_rotation_from_rpy(np.random.default_rng(seed).uniform(-60, 60, 3))
        np.testing.assert_allclose(rotation_error_map(R), rotation_error_map_reference(R),
                                   atol=1e-15)
    np.testing.assert_array_equal(tool_rotation_from_rpy((0, 0, 0)), R_TOOL_DOWN)
    R = tool_rotation_from_rpy((10, 0, 0))  # roll 10° about world x
    assert np.degrees(np.arccos(-R[2, 2])) == pytest.approx(10.0)
    assert abs(R[0, 2]) < 1e-12


def _held(world, rpy):
    sim = Simulator(world)
    R0 = tool_rotation_from_rpy(rpy)
    place_at_start(sim, world.scene.opening_center + [0.0, 0.0, 0.08], R0)
    sim.set_controller(ImpedanceController(3000 * np.eye(3), [0, 0, -1.0], 1e-9, R_hold=R0,
                                           rotational_stiffness=200 * np.eye(3)))
    return sim


def test_a_known_torque_on_the_tool_reads_back_about_the_tip_and_a_push_through_the_tip_reads_none(
        peg):
    sim = _held(peg, (10, -5, 20))
    body, d = peg.ids.tool_body, sim.data
    tau = np.array([0.3, -0.2, 0.1])
    d.xfrc_applied[body, 3:] = tau  # a pure torque from the environment on the tool
    sim.step(3000)
    f, raw = sim.sensor_wrench()
    np.testing.assert_allclose(sim.tip_torque(), -tau, atol=2e-3)  # the tool's on the world
    np.testing.assert_allclose(f, 0.0, atol=2e-3)
    F = np.array([2.0, -1.0, 3.0])  # a force at the tip, as a wrench at the body's centre
    d.xfrc_applied[body, :3] = F
    d.xfrc_applied[body, 3:] = np.cross(sim.tip_position() - d.xipos[body], F)
    sim.step(3000)
    f, raw = sim.sensor_wrench()
    np.testing.assert_allclose(f, -F, atol=2e-3)
    np.testing.assert_allclose(sim.tip_torque(), 0.0, atol=2e-3)
    assert np.linalg.norm(raw) > 0.1  # the sensor's own torque, about its site, is not zero


def test_the_recorded_quaternion_is_the_tip_rotation_and_turns_as_the_tool_turns(peg):
    sim = _held(peg, (0, 8, 0))
    ctrl = sim.controller
    sim.start_recording()
    R_goal = tool_rotation_from_rpy((0, 0, 0))
    ctrl.R_target = R_goal
    ctrl._rot_map = rotation_error_map(R_goal)  # turn toward pointing down
    sim.step(1500)
    np.testing.assert_allclose(quat_wxyz_to_mat(sim.state().tip_quat_wxyz), sim.tip_rotation(),
                               atol=1e-12)
    mujoco.mj_forward(sim.model, sim.data)  # after a step, site_xmat is the step's start's
    np.testing.assert_allclose(sim.kin.forward(sim.q)[1], sim.tip_rotation(), atol=1e-9)
    demo = sim.stop_recording()
    q = demo.channels["quat_tool"]
    np.testing.assert_allclose(quat_to_matrix(q), [quat_wxyz_to_mat(a) for a in q], atol=1e-12)
    turn = rotation_vector(quat_to_matrix(q[-1]) @ quat_to_matrix(q[0]).T)
    assert np.degrees(np.linalg.norm(turn)) == pytest.approx(8.0, abs=0.3)
    assert abs(turn[1]) > 0.95 * np.linalg.norm(turn)  # about the world y axis it was tilted
    w = angular_velocity(q, demo.t)
    np.testing.assert_allclose(w.sum(axis=0) * 0.01, turn, atol=2e-3)


def test_the_spring_turns_the_tool_to_its_orientation_anchor(peg):
    sim = Simulator(peg)
    place_at_start(sim, peg.scene.opening_center + [0.0, 0.0, 0.08])
    ctrl = SpringController()
    sim.set_controller(ctrl)
    np.testing.assert_allclose(ctrl.orientation_anchor, R_TOOL_DOWN)
    target = rotation_about([1.0, 0, 0], np.radians(12)) @ R_TOOL_DOWN
    ctrl.set_orientation_anchor(target)
    sim.step(10)
    assert np.linalg.norm(ctrl.cartesian_torque) > 1.0  # 40 N·m/rad × 12°
    sim.step(2000)
    err = rotation_vector(target @ sim.tip_rotation().T)
    assert np.degrees(np.linalg.norm(err)) < 0.5
    with pytest.raises(ValueError, match="rotation matrix"):
        ctrl.set_orientation_anchor(2 * np.eye(3))


def test_a_rotational_direction_turns_the_tool_about_it_at_its_speed(peg):
    sim = Simulator(peg)
    place_at_start(sim, peg.scene.opening_center + [0.0, 0.0, 0.08])
    ctrl = ImpedanceController(500 * np.eye(3), [0, 0, -1.0], 1e-6, ImpedanceParams(c_rot=1.0),
                               rotational_stiffness=60 * np.eye(3),
                               rotational_direction=[0, 0, 1.0], rotational_speed=0.2)
    sim.set_controller(ctrl)
    R0 = sim.tip_rotation()
    sim.step(2000)
    turn = rotation_vector(sim.tip_rotation() @ R0.T)
    assert turn[2] == pytest.approx(0.2 * 2.0, rel=0.1)  # 2 s at 0.2 rad/s about +z
    assert np.linalg.norm(turn[:2]) < 0.01


def test_tilted_starts_are_held_loosely_and_reach_the_bottom(taught):
    demos, _, _ = taught
    assert sum(d.meta["reached_goal"] for d in demos) >= 3
    for d in demos:
        assert d.meta["hold"] == "loose" and 5 <= d.meta["start_tilt_deg"] <= 15
        R0 = quat_wxyz_to_mat(d.channels["quat_tool"][0])
        tilt0 = np.degrees(np.arccos(np.clip(-R0[2, 2], -1, 1)))
        assert tilt0 == pytest.approx(d.meta["start_tilt_deg"], abs=0.1)
        for key, width in (("torque_tip", 3), ("anchor_quat", 4)):
            assert d.channels[key].shape == (d.n_samples, width)
    # the fixture righted them
    ends = [np.degrees(np.arccos(np.clip(-quat_wxyz_to_mat(d.channels["quat_tool"][-1])[2, 2],
                                         -1, 1))) for d in demos if d.meta["reached_goal"]]
    assert max(ends) < 3.0


def test_a_pen_demonstration_without_tilt_is_the_one_it_always_was():
    world = build_world("funnel")
    a = scripted_demonstration(world, np.random.default_rng(1), side=1)
    b = scripted_demonstration(world, np.random.default_rng(1), side=1, tilt_start_deg=0.0)
    np.testing.assert_array_equal(a.x, b.x)
    assert "hold" not in a.meta
    np.testing.assert_allclose(quat_wxyz_to_mat(a.channels["anchor_quat"][0]), R_TOOL_DOWN)


def test_a_loosely_held_recording_reruns(taught, peg):
    demo = taught[0][0]
    again = rerun_anchor_path(peg, demo)
    n = min(demo.n_samples, again.n_samples)
    assert np.abs(again.x[:n] - demo.x[:n]).max() < 1e-3
    assert SOFT_HOLD.k_twist > 10 * SOFT_HOLD.k_rot


def test_the_6d_spec_learns_the_horizontal_rotational_axes_from_the_teacher(taught):
    _, spec3, spec6 = taught
    rot = spec6.rotational
    assert rot.direction is None and not any(rot.torque_applied)
    assert rot.n_compliant_axes == 2
    stiff_axis = rot.rotation[:, 2]
    assert abs(stiff_axis[2]) > np.cos(np.radians(10))  # stiff about the vertical only
    np.testing.assert_array_equal(spec6.stiffness, spec3.stiffness)


@pytest.mark.slow
def test_from_tilted_starts_the_6d_spec_goes_in_and_the_3d_spec_jams(taught, peg):
    _, spec3, spec6 = taught
    rng = np.random.default_rng(2)
    for rpy in ((9.0, -4.0, 0.0), (0.0, 13.0, 0.0)):
        start = peg.scene.sample_starts(rng, 1)[0]
        six = run_replay(peg, spec6, start, start_rpy_deg=rpy)
        three = run_replay(peg, spec3, start, start_rpy_deg=rpy)
        assert six.success and six.final_tilt_deg < 2.0, (start, rpy, six)
        assert not three.success and three.goal_distance > 0.006, (start, rpy, three)
        assert three.final_tilt_deg > 0.8 * np.linalg.norm(rpy)  # held stiffly at its tilt
    assert K_ROT_HOLD == learner.spec6.DEFAULT_K_ROT


def test_bad_tilted_starts_are_user_errors(peg):
    from learner.errors import ComplyError
    with pytest.raises(ComplyError, match="start-rpy"):
        start_rotation((0, float("nan"), 0))
    with pytest.raises(ComplyError, match="start-rpy"):
        start_rotation((95, 0, 0))
    from scenes.kinematics import UnreachableStart
    with pytest.raises(UnreachableStart, match="tilted 90°"):
        place_at_start(Simulator(peg), peg.scene.opening_center + [0, 0, 0.02],
                       start_rotation((0, 90, 0)))
    from scenes.teacher_hand import TeacherError
    with pytest.raises(TeacherError, match="tilt-start-deg"):
        scripted_batch(peg, 1, tilt_start_deg=60)
    with pytest.raises(TeacherError, match="tilt-start-deg"):
        scripted_batch(peg, 1, tilt_start_deg=60, teacher="human")


def test_the_recorded_torque_about_the_tip_opposes_the_turn_the_chamfer_makes(taught):
    from learner.single import demo_features
    from learner.spec6 import rotational_means
    for d in taught[0]:
        w, t, _ = rotational_means(d, demo_features(d))
        if np.degrees(np.linalg.norm(w)) > 1.0:
            assert w @ t < 0  # the wrist resists: the environment turns the tool


def test_the_quaternion_helpers_of_both_rooms_agree():
    from learner.rotation import matrix_to_quat
    for seed in range(10):
        R = tool_rotation_from_rpy(np.random.default_rng(seed).uniform(-80, 80, 3))
        q = mat_to_quat_wxyz(R)
        np.testing.assert_allclose(matrix_to_quat(R), q if q[0] >= 0 else -q, atol=1e-12)


# ---- issue 24: the blade in its slot, and the human-like teacher holding a tool loosely -------
def test_the_blades_slot_is_as_tight_as_the_peg_hole_and_its_ramps_slide():
    info = SCENES["blade-in-slot"]
    g = info.geometry
    assert 2 * (g["half_x"] - g["blade_half_width"]) == pytest.approx(0.0006)
    assert 2 * (g["half_y"] - g["blade_half_thickness"]) == pytest.approx(0.0006)
    assert np.tan(np.radians(g["ramp_deg"])) > info.friction  # Eq. 13: the ramps slide
    world = build_world("blade-in-slot")
    names = {world.model.geom(i).name for i in world.ids.tool_geoms}
    assert names == {"tool_tip", "tool_shaft"}
    assert world.model.geom("tool_tip").type[0] == mujoco.mjtGeom.mjGEOM_BOX


def test_from_a_tilted_start_only_the_wrist_compliant_about_the_slot_goes_in():
    # the done-when of issue 24 in small, on a start picked from the bench's kind: the blade
    # 9 mm along the slot, leaning 12° across it; the learned wrist (free about x, 60 N·m/rad
    # about y and z) goes in, uniform ones at 0.5 and 0.1 N·m/rad tip in the blade's plane
    from types import SimpleNamespace

    from scenes.impedance import rotational_damping_for
    from scenes.replay import ReplayRun
    world = build_world("blade-in-slot")
    spec = SimpleNamespace(stiffness=500 * np.diag([0, 0, 1.0]),
                           direction=np.array([0, 0, -1.0]), speed=0.03)
    start = world.scene.start_region.center + [-0.009, 0.0, 0.015]

    def goes_in(K_rot, c_rot) -> tuple[bool, float]:
        run = ReplayRun(world, spec, start, start_rpy_deg=(12.0, 0.0, 0.0))
        run.controller = ImpedanceController(spec.stiffness, spec.direction, spec.speed,
                                             ImpedanceParams(c_rot=c_rot),
                                             run.controller.R_hold,
                                             rotational_stiffness=K_rot)
        run.sim.set_controller(run.controller)
        while not run.done:
            run.tick()
        r = run.result()
        return r.success, r.goal_distance

    assert goes_in(np.diag([0.0, K_ROT_HOLD, K_ROT_HOLD]), 1.0)[0]
    for k in (0.5, 0.1):
        ok, dist = goes_in(k * np.eye(3), rotational_damping_for(k))
        assert not ok and dist > 0.005, (k, dist)


def test_the_human_like_teacher_starts_tilted_and_holds_the_tool_loosely(peg):
    from scenes.human_peg_teacher import GripParams
    demos = scripted_batch(build_world("blade-in-slot"), 2, seed=3, teacher="human",
                           tilt_start_deg=15)
    for d in demos:
        m = d.meta
        assert m["teacher"] == "human" and m["hold"] == "loose"
        assert 5.0 <= m["start_tilt_deg"] <= 15.0
        assert abs(abs(m["start_tilt_axis"][0]) - 1.0) < 1e-12  # the slot's length, either way
        lo, hi = GripParams().pivot_k
        assert lo <= m["spring_k_rot"] <= hi and m["spring_k_twist"] == 40.0
        R0 = quat_wxyz_to_mat(m["start_quat_tool"])
        assert np.degrees(np.arccos(-R0[2, 2])) == pytest.approx(m["start_tilt_deg"])
        assert "turning" not in m and m["grip"]["tilt_deg"] == m["start_tilt_deg"]
    upright = scripted_batch(peg, 1, seed=3, teacher="human")[0]  # a rotational scene: loose
    assert upright.meta["hold"] == "loose" and upright.meta["start_tilt_deg"] == 0.0


def test_the_grip_yields_toward_upright_and_turns_back_a_tip_over():
    from scenes.frames import orientation_error
    from scenes.human_peg_teacher import GripParams, GripPlan, LooseGrip, tilt_from_upright

    class FakeSim:
        R = R_TOOL_DOWN

        def tip_rotation(self):
            return self.R

    class FakeSpring:
        R = None

        def set_orientation_anchor(self, R):
            self.R = R

    plan = GripPlan(10.0, (1.0, 0.0, 0.0), 5.0, 0.0, 0.1, 0.5)
    tilted = rotation_about([1.0, 0, 0], np.radians(10.0)) @ R_TOOL_DOWN
    grip = LooseGrip(plan, tilted, np.random.default_rng(0),
                     GripParams(wander_deg=0.0, twist_wander_deg=0.0))
    sim, spring = FakeSim(), FakeSpring()
    grip.tick(sim, spring, "press", 0.05)  # the tool stands upright: the hand straightens half
    assert np.degrees(tilt_from_upright(grip.R_hand)) == pytest.approx(5.0, abs=1e-6)
    grip.tick(sim, spring, "approach", 0.05)  # before the touch it keeps its hold
    assert np.degrees(tilt_from_upright(grip.R_hand)) == pytest.approx(5.0, abs=1e-6)
    sim.R = rotation_about([0, 1.0, 0], np.radians(8.0)) @ grip.R_hand  # tipped over about y
    before = grip.R_hand.copy()
    grip.tick(sim, spring, "press", 0.05)  # the hand turns the other way, a tenth of it
    turned = orientation_error(grip.R_hand, before)
    assert turned[1] == pytest.approx(-np.radians(0.8), rel=0.02) and grip.turning

