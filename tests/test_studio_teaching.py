"""Teaching by hand in the studio, without a browser (issue 9): every demonstration judged at Stop,
learning by ``comply learn``'s rule, guiding modes and nudges, one gizmo at a time, what a new
world or session clears, what the scene shows. The loop is driven by the test (``tick``); the
widgets' callbacks fire when their ``.value`` is set from Python, as a click would."""

from __future__ import annotations

import time
from types import SimpleNamespace

import numpy as np
import pytest

from app.studio.intents import HandMove, Intent, Kind, Nudge, ToolDrag, vec3
from learner.synthetic import funnel_demo
from studio_loop import drive, run_for


@pytest.fixture
def studio(tmp_path):
    from app.studio import Studio

    s = Studio(port=0, sessions_dir=tmp_path / "sessions", examples_dir=None, start_loop=False)
    yield s
    s.stop()


def hand_to(studio, p) -> None:
    studio.submit(Intent(Kind.ANCHOR, HandMove(vec3(p))))


def glide(studio, a, b, seconds: float) -> None:
    """The hand from ``a`` to ``b`` in ``seconds`` of simulated time (60 steps a second)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    n = max(1, int(seconds * 60))
    for k in range(1, n + 1):
        hand_to(studio, a + (k / n) * (b - a))
        studio.tick(1 / 60)


def teach_one(studio, offset_xy=(0.025, 0.0), rest_s: float = 2.0) -> None:
    """Record, push down into the funnel from over the opening off its middle, rest, Stop."""
    w = studio.world
    top = w.hand_start() + [offset_xy[0], offset_xy[1], 0.0]
    glide(studio, w.anchor(), top, 0.5)
    run_for(studio, 0.3)
    n = len(studio.state.store)
    studio.gui.teach.record.value = True
    drive(studio, lambda: studio.state.recording is not None)
    glide(studio, top, [top[0], top[1], w.goal()[2] - 0.06], 3.0)
    run_for(studio, rest_s)
    studio.gui.teach.stop.value = True
    drive(studio, lambda: len(studio.state.store) == n + 1)


def synthetic(n: int = 4):
    rng = np.random.default_rng(0)
    return [funnel_demo(rng, azimuth=2 * np.pi * i / n).with_name(f"syn{i}") for i in range(n)]


# ---- the hand starts over the opening, and sees the tip ------------------------------------
def test_the_hand_starts_and_resets_over_the_middle_of_the_opening(studio):
    w = studio.world
    opening = w.info.opening_center
    np.testing.assert_allclose(w.tool_position()[:2], opening[:2], atol=1e-3)
    assert w.tool_position()[2] > opening[2] + 0.05
    glide(studio, w.anchor(), w.anchor() + [0.05, 0.05, 0.0], 0.5)
    studio.gui.world.reset.value = True
    drive(studio, lambda: np.linalg.norm(w.tool_position()[:2] - opening[:2]) < 1e-3)
    np.testing.assert_allclose(studio.hand.gizmo.position, w.tool_position(), atol=1e-6)


def test_the_readouts_give_the_tip_the_goal_and_contact_read_from_the_force(studio):
    teach_one(studio, rest_s=0.5)
    studio.draw()
    text = studio.gui.world.readouts.content
    assert "from the goal" in text and "<b>in contact</b>" in text and "simulator: touching" in text
    d = studio.world.goal_distance(studio.world.tool_position())
    assert f"<b>{1e3 * d:.1f} mm</b> from the goal" in text


def test_the_readouts_box_has_one_place_and_height_whatever_the_values():
    """The box is fixed over the scene (out of the panel's flow: no button below it moves), and
    always holds the same number of one-line rows, whatever the values say (issue 25)."""
    import re

    from app.studio import hud
    from app.studio.tabs.world import Readouts, format_readouts
    big = np.array([1234.5, -999.9, 88.8])
    cases = [None,
             Readouts(np.zeros(3), np.zeros(3), np.zeros(3)),
             Readouts(big, big, big, tip_m=big, goal_distance_m=12.345, contact_by_force=True,
                      contact_simulator=True, hand_torque_Nm=big, tilt_deg=123.4)]
    for r in cases:
        html = hud.box(["<b>Comply</b> · a scene with a long title · teaching"]
                       + format_readouts(r))
        assert html.startswith('<div id="comply-readouts" style="position:fixed;')
        assert "pointer-events:none" in html and f"height:{hud.LINES * hud.LINE_PX}px" in html
        rows = re.findall(r'<div style="height:18px;white-space:nowrap;overflow:hidden', html)
        assert len(rows) == hud.LINES, html


def test_xray_draws_the_fixture_see_through_and_back(studio):
    nodes = studio.drawing.nodes_of(["fixture"])
    assert nodes and all(n.opacity is None for n in nodes)
    studio.gui.world.xray.value = True
    drive(studio, lambda: studio.state.xray)
    studio.draw()
    assert all(0 < n.opacity < 0.5 for n in nodes)
    studio.gui.world.xray.value = False
    drive(studio, lambda: not studio.state.xray)
    studio.draw()
    assert all(n.opacity is None for n in nodes)


def test_a_drop_line_runs_from_the_tip_to_the_fixture_below(studio):
    w = studio.world
    foot = w.surface_below(w.tool_position())
    assert foot is not None and abs(foot[2] - (w.goal()[2] - 0.004)) < 0.002  # the funnel floor
    studio.draw()
    assert studio.overlays.drop_line._line.visible


def test_frame_fixture_aims_the_asking_tab_at_the_fixture(studio):
    from app.studio.tabs.world import on_frame

    camera = SimpleNamespace(position=None, look_at=None, up_direction=None, fov=None)
    on_frame(studio, Intent(Kind.FRAME, client=SimpleNamespace(camera=camera)))
    position, look_at = studio.world.camera()
    assert camera.position == position and camera.look_at == look_at
    assert np.linalg.norm(np.array(look_at) - studio.world.goal()) < 0.1  # at the fixture
    assert camera.up_direction == (0.0, 0.0, 1.0)


# ---- judged at Stop ---------------------------------------------------------------------------
def test_a_good_demonstration_is_judged_with_its_rest_left_out_and_a_hint(studio):
    teach_one(studio, rest_s=2.0)
    v = studio.state.store.verdicts[0]
    assert v.verdict == "good" and studio.state.store.kept[0]
    assert v.report.rest_end_s > 1.5 and v.goal_distance_m < 0.006
    table = studio.gui.teach.demos.content
    assert "| ✓ | demo01 |" in table and "good, rest" in table and "left out" in table
    assert "mm/s" in table and "end to goal" in table
    assert "demo01 is good" in studio.gui.teach.state.content
    assert "1 of 4 good ones" in studio.gui.teach.state.content


def test_a_demonstration_without_contact_starts_unkept_and_the_hint_says_why(studio):
    studio.gui.teach.record.value = True
    drive(studio, lambda: studio.state.recording is not None)
    run_for(studio, 0.5)  # the hand never moves
    studio.gui.teach.stop.value = True
    drive(studio, lambda: len(studio.state.store) == 1)
    assert studio.state.store.verdicts[0].verdict == "no contact"
    assert not studio.state.store.kept[0]
    assert "| ✗ | demo01 |" in studio.gui.teach.demos.content
    assert "no contact" in studio.gui.teach.state.content


def test_a_demonstration_that_ends_stuck_on_the_wall_did_not_reach_the_goal(studio):
    studio.gui.world.friction.value = 1.0  # μ = 1 on 45° walls: it sticks (Eq. 13)
    drive(studio, lambda: studio.world.params["friction"] == 1.0)
    teach_one(studio, offset_xy=(0.035, 0.0), rest_s=0.5)
    v = studio.state.store.verdicts[0]
    assert v.verdict == "did not reach the goal" and v.goal_distance_m > 0.006
    assert studio.state.store.kept[0]  # kept, with the verdict shown
    assert "did not reach the goal" in studio.gui.teach.state.content


# ---- learn ------------------------------------------------------------------------------------
def test_learning_leaves_out_unusable_demonstrations_like_comply_learn(studio):
    from learner import learn

    demos = synthetic(4)
    for d in demos:
        studio.state.store.add(d)
    still = funnel_demo(np.random.default_rng(5)).with_name("still")
    still = type(still)(still.t, np.repeat(still.x[:1], still.n_samples, 0), still.f,
                        None, {}, "still", {})  # pushes but never moves
    studio.state.store.add(still, kept=True)  # kept by hand: the learner still leaves it out
    studio.gui.learn.learn.value = True
    drive(studio, lambda: studio.state.spec is not None)
    spec = studio.state.spec
    same = learn(demos + [still], skip_unusable=True)
    assert spec.demonstrations == same.demonstrations == tuple(d.name for d in demos)
    assert spec.warnings == same.warnings and any("still" in w for w in spec.warnings)
    assert "warning" in studio.gui.learn.warnings.content
    assert "still" in studio.gui.learn.warnings.content


def test_the_v_des_field_overrides_the_learned_speed_and_zero_gives_it_back(studio):
    for d in synthetic(4):
        studio.state.store.add(d)
    studio.gui.learn.learn.value = True
    drive(studio, lambda: studio.state.spec is not None)
    learned = studio.state.spec.speed
    studio.gui.learn.v_des_mm_per_s.value = 30.0
    drive(studio, lambda: studio.state.spec.speed_source == "given")
    assert studio.state.spec.speed == pytest.approx(0.030)
    assert "30.0 mm/s (given)" in studio.gui.learn.theta.content
    studio.gui.learn.v_des_mm_per_s.value = 0.0
    drive(studio, lambda: studio.state.spec.speed_source == "demonstrations")
    assert studio.state.spec.speed == pytest.approx(learned)


def test_taught_demonstrations_with_a_rest_learn_a_speed_near_their_sliding_speed(studio):
    from learner import judge

    for i in range(4):
        a = np.pi / 4 + i * np.pi / 2
        teach_one(studio, offset_xy=(0.03 * np.cos(a), 0.03 * np.sin(a)), rest_s=2.0)
        drive(studio, lambda: True)
        glide(studio, studio.world.anchor(), studio.world.hand_start(), 1.0)
    assert all(v.verdict == "good" for v in studio.state.store.verdicts)
    studio.gui.learn.learn.value = True
    drive(studio, lambda: studio.state.spec is not None)
    spec = studio.state.spec
    sliding = np.mean([judge(d).sliding_speed_m_per_s for d in studio.state.store.demos])
    assert 0.5 * sliding <= spec.speed <= 2.0 * sliding
    assert spec.n_compliant_axes == 2 and spec.direction[2] < -0.95


def test_overlays_are_scaled_to_the_fixture_not_the_data(studio):
    from app.studio.draw.spec_view import SpecView

    for d in synthetic(4):
        studio.state.store.add(d)
    studio.gui.learn.learn.value = True
    drive(studio, lambda: studio.state.spec is not None)
    spec = studio.state.spec
    size = studio.world.fixture_size_m()
    s = SpecView.velocity_scale(spec, size)
    longest = np.max(np.linalg.norm(np.concatenate([spec.v_f, spec.v_c]), axis=1))
    assert s * longest <= size + 1e-9
    # a demonstration whose v_c is 50 times the others' (a rest-polluted v_f makes such ratios)
    huge = SimpleNamespace(v_f=spec.v_f, v_c=np.asarray(spec.v_c) * 50,
                           eigenvalues_direction=spec.eigenvalues_direction, mean_vf=spec.mean_vf,
                           eigenvalues_compliant=np.asarray(spec.eigenvalues_compliant) * 2500,
                           mean_vc=np.asarray(spec.mean_vc) * 50)
    s_huge = SpecView.velocity_scale(huge, size)
    assert s_huge * 50 * np.max(np.linalg.norm(spec.v_c, axis=1)) <= size + 1e-9
    sigma = np.sqrt(np.max(huge.eigenvalues_compliant))
    assert s_huge * (np.linalg.norm(huge.mean_vc) + 2 * sigma) <= size + 1e-9


# ---- the hand: guiding modes, nudges, the tool -----------------------------------------------
def test_vertical_only_keeps_the_hand_on_its_line_and_shows_only_the_z_arrow(studio):
    a0 = studio.world.anchor().copy()
    studio.gui.teach.guiding.value = "vertical only"
    drive(studio, lambda: studio.state.guiding.mode == "vertical only")
    assert tuple(studio.hand.gizmo.active_axes) == (False, False, True)
    hand_to(studio, a0 + [0.03, -0.02, -0.05])
    studio.tick(1 / 60)
    np.testing.assert_allclose(studio.world.anchor(), a0 + [0, 0, -0.05], atol=1e-12)
    np.testing.assert_allclose(studio.hand.gizmo.position, a0 + [0, 0, -0.05], atol=1e-12)
    n = len(studio.state.notifications)
    studio.gui.teach.nudge.value = "+x"  # a click on a button the mode does not allow
    drive(studio, lambda: len(studio.state.notifications) > n)
    assert "vertical only" in studio.state.notifications[-1][1]
    np.testing.assert_allclose(studio.world.anchor(), a0 + [0, 0, -0.05], atol=1e-12)


def test_nudges_move_the_hand_one_step_along_an_axis(studio):
    a0 = studio.world.anchor().copy()
    studio.gui.teach.nudge_step_mm.value = 2.0
    studio.gui.teach.nudge.value = "−z"
    drive(studio, lambda: studio.world.anchor()[2] < a0[2] - 1e-4)
    np.testing.assert_allclose(studio.world.anchor(), a0 + [0, 0, -0.002], atol=1e-12)
    studio.submit(Intent(Kind.NUDGE, Nudge(1, 1, 0.004)))  # what the K/I keys submit
    drive(studio, lambda: studio.world.anchor()[1] > a0[1] + 1e-4)
    np.testing.assert_allclose(studio.world.anchor(), a0 + [0, 0.004, -0.002], atol=1e-12)


def test_the_tool_dragged_in_the_horizontal_plane_follows_the_pointer_ray_onto_it(studio):
    studio.gui.teach.guiding.value = "horizontal plane"
    drive(studio, lambda: studio.state.guiding.mode == "horizontal plane")
    assert tuple(studio.hand.gizmo.active_axes) == (True, True, False)
    tip = studio.world.tool_position()
    grab = tip + [0.0, 0.0, 0.06]  # on the pen, 6 cm above the tip
    camera = np.array(studio.world.camera()[0])
    target = grab + [0.02, 0.01, 0.0]  # where the person wants the grabbed point to go
    pointer = camera + 0.8 * (target - camera)  # the drag plane's point on that ray
    for phase, p in (("start", grab), ("update", pointer), ("end", pointer)):
        studio.submit(Intent(Kind.TOOL_DRAG, ToolDrag(phase, vec3(grab), vec3(p),
                                                      vec3(camera))))
        studio.tick(1 / 60)
    anchor = studio.world.anchor()
    assert anchor[2] == pytest.approx(studio.state.guiding.origin_m[2], abs=1e-12)
    np.testing.assert_allclose(anchor[:2] - tip[:2], [0.02, 0.01], atol=2e-3)


def test_a_click_on_the_tool_lets_go(studio):
    hand_to(studio, studio.world.anchor() + [0, 0, -0.03])
    run_for(studio, 0.05)
    assert np.linalg.norm(studio.world.anchor() - studio.world.tool_position()) > 0.01
    tip = studio.world.tool_position()
    studio.submit(Intent(Kind.TOOL_CLICK))
    studio.tick(0.0)  # the click is handled before any physics runs
    np.testing.assert_allclose(studio.world.anchor(), tip, atol=1e-12)
    np.testing.assert_allclose(studio.hand.gizmo.position, tip, atol=1e-12)


# ---- one gizmo at a time; what a new world or session clears ---------------------------------
def test_the_start_gizmo_shows_only_while_placing_it_and_record_puts_it_away(studio):
    studio.draw()
    assert studio.hand.gizmo.visible and not studio.start_gizmo.visible
    studio.gui.replay.place.value = True
    drive(studio, lambda: studio.state.placing_start)
    studio.draw()
    assert studio.start_gizmo.visible and not studio.hand.gizmo.visible
    studio.gui.teach.record.value = True
    drive(studio, lambda: studio.state.recording is not None)
    studio.draw()
    assert studio.hand.gizmo.visible and not studio.start_gizmo.visible
    assert studio.gui.replay.place.value is False


@pytest.mark.slow
def test_a_replay_shows_its_progress_and_a_new_world_clears_its_outcomes(studio):
    for d in synthetic(4):
        studio.state.store.add(d)
    studio.gui.learn.learn.value = True
    drive(studio, lambda: studio.state.spec is not None)
    studio.gui.replay.replay.value = True
    drive(studio, lambda: studio.state.replay is not None)
    run_for(studio, 0.5, dt=0.05)
    for _ in range(12):
        studio.draw()
    text = studio.gui.replay.outcome.content
    assert "s of at most" in text and "mm** from the goal" in text
    assert not studio.hand.gizmo.visible  # the replay drives the arm, not the hand
    drive(studio, lambda: studio.state.outcomes, timeout_s=120.0, dt=0.25)
    studio.draw()
    assert studio.hand.gizmo.visible
    np.testing.assert_allclose(studio.hand.gizmo.position, studio.world.tool_position(),
                               atol=1e-6)
    studio.gui.world.scene.value = "valley"
    drive(studio, lambda: studio.world.name == "valley")
    assert not studio.state.outcomes and "No replay yet" in studio.gui.replay.outcome.content
    assert studio.gui.world.tilt.visible is False  # funnels only
    studio.gui.world.scene.value = "funnel-tilted"
    drive(studio, lambda: studio.world.name == "funnel-tilted")
    assert studio.gui.world.tilt.visible is True


def test_loading_a_session_clears_the_old_outcomes_and_messages(studio):
    import shutil
    import time

    from app.studio import EXAMPLES_DIR
    from app.studio.intents import SessionChoice
    from app.studio.state import ReplayOutcome
    from app.studio.session_list import refresh_session_list

    s = studio.state
    s.outcomes.append(ReplayOutcome(True, False, "old", np.zeros(3), np.zeros((2, 3))))
    s.teach_message = "Saved demo07 (old)."
    shutil.copytree(EXAMPLES_DIR / "funnel", studio.sessions_dir / "funnel")
    refresh_session_list(studio, select="funnel")
    studio.submit(Intent(Kind.LOAD, SessionChoice("funnel")))
    deadline = time.monotonic() + 120  # read and learned off the loop (session_reader)
    while time.monotonic() < deadline and len(s.store) != 30:
        studio.tick(1 / 60, draw=False)
        time.sleep(0.02)
    studio.refresh_panels()
    assert len(s.store) == 30
    assert not s.outcomes and s.teach_message == "Not recording."
    assert "No replay yet" in studio.gui.replay.outcome.content
    assert all(v.verdict == "good" for v in s.store.verdicts)  # judged in their own scene
