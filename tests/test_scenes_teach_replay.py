"""Scripted teaching and reproduction: the learner recovers each scene's ground truth from the
scripted teacher, and the learned spec reproduces the motion from starts inside the opening."""

from __future__ import annotations

import numpy as np
import pytest

import learner
from scenes.registry import SCENES
from scenes.replay import run_replay
from scenes.teacher import scripted_batch, scripted_demonstration
from scenes.world import build_world

# one spec a scene: the multi-phase tasks learn and replay a chain (tests/test_learner_phases.py,
# tests/test_cli_phases.py); one spec of trough-notch follows its first phase only (0/24 in the
# bench's phases section); blade-in-slot is a 6-D task whose rotation is the point (a 3-D scripted
# push jams on its ramps: tests/test_scenes_six_d.py teaches it tilted, as a hand does)
SINGLE = sorted(name for name, info in SCENES.items()
                if len(info.task_phases) == 1 and info.rotational_axis is None)
#: issue 19's open defect: on the crested valley θ⊥ (15.0 and 17.8 here, threshold 21.8) counts two
#: axes where one is right, and the two-axis spec runs past the goal to a stop; strict, so a fix
#: shows as a pass to be turned into a plain test
CRESTED = pytest.mark.xfail(strict=True, reason="θ⊥ counts two axes on the crested valley "
                                                "(issue 19, open)")
CASES = [(name, "direct") for name in SINGLE] + [("valley", "indirect")]


def _marked(cases):
    return [pytest.param(c, marks=CRESTED) if "crested-valley" in c else c for c in cases]


EXPECTED_AXES = {("valley", "indirect"): 2}
MAX_DIRECTION_ERROR_DEG = 15.0


@pytest.fixture(scope="module")
def specs():
    out = {}
    for name, style in CASES:
        world = build_world(name)
        demos = scripted_batch(world, 8, seed=0, style=style)
        out[name, style] = (world, demos, learner.learn(demos))
    return out


def _angle_deg(a, b) -> float:
    return float(np.degrees(np.arccos(np.clip(a @ b, -1.0, 1.0))))


def test_a_demonstration_holds_the_learner_record_at_100_hz():
    world = build_world("funnel")
    demo = scripted_demonstration(world, np.random.default_rng(5), noise_deg=5.0, side=1,
                                  name="one")
    assert np.allclose(np.diff(demo.t), 0.01)
    assert demo.contact is not None and demo.contact.any() and not demo.contact[0]
    for key, width in (("spring_force", 3), ("anchor", 3), ("q", 7), ("quat_tool", 4),
                       ("torque", 3)):
        assert demo.channels[key].shape == (demo.n_samples, width)
    assert np.allclose(np.linalg.norm(demo.channels["quat_tool"], axis=1), 1.0)
    assert demo.meta["scene"] == "funnel" and demo.meta["reached_goal"]
    # pushing down into the funnel at the end: the tool exerts f_z < 0 on the world
    assert demo.f[-1, 2] < -2.0
    assert world.scene.goal_distance(demo.x[-1]) < world.scene.tolerance


def test_noise_changes_the_demonstrations_and_seeds_repeat_them():
    world = build_world("valley")
    a = scripted_demonstration(world, np.random.default_rng(1), side=-1)
    b = scripted_demonstration(world, np.random.default_rng(1), side=-1)
    c = scripted_demonstration(world, np.random.default_rng(2), side=-1)
    assert np.array_equal(a.x, b.x)
    assert a.n_samples != c.n_samples or not np.allclose(a.x, c.x)
    assert a.x[0, 0] < world.scene.goal[0]  # side -1 starts on the -x plate


@pytest.mark.parametrize("case", _marked(CASES), ids=lambda c: "-".join(c))
def test_the_learned_spec_gives_the_scenes_direction_and_axes(specs, case):
    world, demos, spec = specs[case]
    info = world.scene
    assert sum(d.meta["reached_goal"] for d in demos) >= 7
    assert _angle_deg(spec.direction, info.expected_direction) < MAX_DIRECTION_ERROR_DEG
    assert spec.n_compliant_axes == EXPECTED_AXES.get(case, info.expected_compliant_axes)
    if spec.n_compliant_axes == 1 and info.goal_axis is not None:
        # the compliant axis lies across the groove, not along it
        across = np.cross(info.goal_axis, info.expected_direction)
        assert abs(spec.compliant_axes[0] @ across) > 0.9


@pytest.mark.slow
@pytest.mark.parametrize("name", _marked(SINGLE))
def test_replay_from_inside_the_opening_reaches_the_goal_and_from_outside_does_not(specs, name):
    world, _, spec = specs[name, "direct"]
    rng = np.random.default_rng(11)
    for start in world.scene.sample_starts(rng, 2, valid=True):
        r = run_replay(world, spec, start)
        assert r.success, (start, r)
        assert r.goal_distance <= world.scene.tolerance and r.settled
    for start in world.scene.sample_starts(rng, 1, valid=False):
        r = run_replay(world, spec, start)
        assert not r.success, (start, r)


def test_the_stiff_baseline_jams_where_compliance_succeeds(specs):
    world, _, spec = specs["funnel", "direct"]
    start = world.scene.opening_center + [0.03, 0.015, 0.03]  # well off the axis, inside
    compliant = run_replay(world, spec, start)
    stiff = run_replay(world, spec, start, baseline="stiff")
    assert compliant.success
    assert not stiff.success and stiff.goal_distance > 0.01
    assert stiff.max_contact_force > 5.0  # it pushed, and stuck on the wall


def test_the_stopping_rule_keeps_the_push_bounded(specs):
    world, _, spec = specs["funnel", "direct"]
    start = world.scene.opening_center + [0.0, 0.0, 0.03]
    r = run_replay(world, spec, start, max_duration=6.0)
    assert r.success and r.settled and r.duration < 6.0
    assert r.max_contact_force < 40.0


def test_a_recorded_anchor_path_reruns_exactly_and_feels_a_new_friction():
    from scenes.teacher import rerun_anchor_path

    world = build_world("funnel")
    demo = scripted_demonstration(world, np.random.default_rng(4), side=1)
    again = rerun_anchor_path(world, demo)
    assert np.array_equal(again.x, demo.x) and np.array_equal(again.f, demo.f)
    sticky = rerun_anchor_path(build_world("funnel", friction=0.9), demo)
    assert np.abs(sticky.x - demo.x).max() > 1e-3


def test_a_replay_can_be_stepped_incrementally(specs):
    from scenes.replay import ReplayRun

    world, _, spec = specs["funnel", "direct"]
    start = world.scene.opening_center + [0.02, -0.01, 0.03]
    run = ReplayRun(world, spec, start)
    targets = []
    while not run.done:
        run.tick()
        targets.append(run.controller.anchor.copy())
        state = run.sim.state()
        assert state.tip_position.shape == (3,) and state.force.shape == (3,)
    steps = np.diff(np.array(targets), axis=0)
    # x* moves along d by v_des per 10 ms, or waits (the stopping rule), never elsewhere
    moving = np.linalg.norm(steps, axis=1) > 0
    assert moving.any() and (~moving).any()
    assert np.allclose(steps[moving] @ spec.direction, spec.speed * 0.01)
    assert run.result().success
    assert run.result().goal_distance == pytest.approx(run_replay(world, spec, start).goal_distance)


def test_bad_teacher_settings_are_user_errors(tmp_path):
    from learner.errors import ComplyError
    from scenes.teacher import TeacherError, teach_session
    world = build_world("valley")
    for kwargs, word in (({"style": "sideways"}, "style"), ({"aim": "nowhere"}, "aim")):
        with pytest.raises(TeacherError, match=word):
            scripted_demonstration(world, np.random.default_rng(0), **kwargs)
    with pytest.raises(ComplyError, match="at least one"):
        teach_session("valley", 0, tmp_path / "none")


def test_a_replay_on_a_used_simulator_is_the_same_replay(specs):
    """The studio replays on its live simulator (ReplayRun(..., sim=...)): same judge, same run."""
    from scenes.replay import ReplayRun
    from scenes.sim import Simulator
    from scenes.teaching import SpringController

    world, _, spec = specs["funnel", "direct"]
    start = world.scene.opening_center + [0.02, -0.01, 0.03]
    live = Simulator(world, SpringController())
    live.step(777)  # it has been teaching for a while
    run = ReplayRun(world, spec, start, sim=live)
    assert run.sim is live and run.steps_per_tick == 10
    while not run.done:
        run.tick()
    mine, fresh = run.result(), run_replay(world, spec, start)
    assert mine.to_dict() == fresh.to_dict()
    assert np.array_equal(mine.trajectory, fresh.trajectory)


def test_the_recording_so_far_is_what_stop_recording_returns():
    from scenes.sim import CHANNELS, Simulator
    from scenes.teaching import SpringController

    world = build_world("funnel")
    spring = SpringController()
    sim = Simulator(world, spring)
    sim.step(123)  # the recording starts mid-run: its time counts from its first sample
    sim.start_recording()
    for k in range(30):
        spring.set_anchor(spring.anchor + [0.0, 0.0, -0.001])
        sim.step(10)
    x_live, contact_live = sim.recorded("x"), sim.recorded("contact")
    assert sim.recording and sim.n_recorded == 30 and x_live.shape == (30, 3)
    demo = sim.stop_recording("live")
    assert not sim.recording and sim.n_recorded == 0
    assert np.array_equal(demo.x, x_live) and np.array_equal(demo.contact, contact_live)
    assert demo.t[0] == 0.0 and demo.t[-1] == pytest.approx(0.29)
    assert set(demo.channels) == set(CHANNELS)


def test_a_recording_keeps_its_samples_before_the_first_non_finite_one():
    from scenes.sim import SimulationUnstable, Simulator
    from scenes.teaching import SpringController

    sim = Simulator(build_world("funnel"), SpringController())
    sim.start_recording()
    sim.step(100)
    sim.data.qvel[:] = np.nan  # what a diverging integrator leaves behind
    with pytest.raises(SimulationUnstable):
        sim.step(10)
    demo = sim.stop_recording()
    assert demo.n_samples == 10 and np.isfinite(demo.channels["spring_force"]).all()
