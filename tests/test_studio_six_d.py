"""The studio in 6-D (issue 14), without a browser: the hand's rotation rings and its guiding mode,
the spring's orientation anchor and torque, the Replay tab's tilted start, the 6-D learn and its
θ panel. The loop is driven by the test (``tick``); widgets' callbacks fire when their ``.value``
is set from Python, as a click would; the gizmos' callbacks are called with the event a drag
gives."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from app.studio.guiding import TRANSLATION_ONLY, WITH_ROTATION
from app.studio.intents import HandMove, Intent, Kind, quat4, vec3
from app.studio.orientation import (ARROWS_WXYZ, GIZMO_WXYZ, gizmo_wxyz_from_tool,
                                    rpy_deg_from_gizmo, tilt_deg, tool_rotation_from_gizmo)
from learner.synthetic import funnel_demo, peg_demo
from scenes.frames import R_TOOL_DOWN, orientation_error, rotation_about, tool_rotation_from_rpy
from scenes.teaching import SOFT_HOLD
from studio_loop import drive, run_for


def _studio(tmp_path, scene: str):
    from app.studio import Studio

    return Studio(scene=scene, port=0, sessions_dir=tmp_path / "sessions", examples_dir=None,
                  start_loop=False)


@pytest.fixture
def peg(tmp_path):
    s = _studio(tmp_path, "peg-in-hole")
    yield s
    s.stop()


@pytest.fixture
def funnel(tmp_path):
    s = _studio(tmp_path, "funnel")
    yield s
    s.stop()


def drag_event(phase: str = "update", target=None):
    """What a gizmo drag from Python gives the callback (no client: a script)."""
    return SimpleNamespace(client=None, client_id=None, phase=phase, target=target)


# ---- the frames ------------------------------------------------------------------------------
def test_the_gizmo_at_rest_asks_for_the_tool_pointing_down_and_turns_it_as_it_turns():
    np.testing.assert_allclose(tool_rotation_from_gizmo(GIZMO_WXYZ), R_TOOL_DOWN, atol=1e-12)
    turn = rotation_about([1.0, 0.3, 0.0], np.radians(12.0))  # a turn about a world axis
    from scenes.frames import mat_to_quat_wxyz, quat_wxyz_to_mat
    wxyz = mat_to_quat_wxyz(turn @ quat_wxyz_to_mat(GIZMO_WXYZ))
    np.testing.assert_allclose(tool_rotation_from_gizmo(wxyz), turn @ R_TOOL_DOWN, atol=1e-12)
    R = tool_rotation_from_rpy((10.0, -4.0, 25.0))
    np.testing.assert_allclose(rpy_deg_from_gizmo(gizmo_wxyz_from_tool(R)), (10.0, -4.0, 25.0),
                               atol=1e-9)


# ---- the guiding mode: rotation on or off ----------------------------------------------------
def test_the_paper_scenes_guide_translation_only_and_peg_in_hole_with_rotation(funnel, peg):
    assert not funnel.state.guiding.rotation
    assert not funnel.hand.rings.visible and funnel.start_gizmo.disable_rotations
    assert funnel.gui.teach.rotation.value == TRANSLATION_ONLY
    assert funnel.state.learn_settings.dof == 3 and funnel.gui.learn.dof.value == "3"
    assert funnel.world.spring.params != SOFT_HOLD  # the firm hold, as before
    assert peg.state.guiding.rotation
    assert peg.hand.rings.visible and not peg.start_gizmo.disable_rotations
    assert peg.hand.gizmo.disable_rotations  # the arrows never turn: the push stays down
    assert peg.gui.teach.rotation.value == WITH_ROTATION
    assert peg.state.learn_settings.dof == 6 and peg.gui.learn.dof.value == "6"
    assert peg.world.spring.params == SOFT_HOLD  # held loosely: the chamfer can turn it
    assert tuple(peg.hand.rings.active_axes) == (True, True, True)  # the rings need them
    from app.studio.hand import HAND_GIZMO_SCALE, RINGS_LINE_WIDTH
    assert peg.hand.rings.scale > HAND_GIZMO_SCALE  # the arcs lie beyond the arrows
    assert peg.hand.rings.line_width >= 2 * peg.hand.gizmo.line_width == 2 * 2.5
    assert RINGS_LINE_WIDTH == peg.hand.rings.line_width


def test_the_guide_intent_switches_the_rotation_rings_on_and_off(funnel):
    teach = funnel.gui.teach
    teach.rotation.value = WITH_ROTATION  # the dropdown: a GUIDE intent
    drive(funnel, lambda: funnel.state.guiding.rotation)
    assert funnel.hand.rings.visible
    assert funnel.world.loose_grip
    teach.guiding.value = "vertical only"  # the set holds; the rings stay, a gizmo of their own
    drive(funnel, lambda: funnel.state.guiding.mode == "vertical only")
    assert funnel.state.guiding.rotation and funnel.hand.rings.visible
    assert tuple(funnel.hand.gizmo.active_axes) == (False, False, True)
    # turned, then back to translation only: the tool is brought back pointing down
    tilted = rotation_about([1.0, 0, 0], np.radians(8.0)) @ R_TOOL_DOWN
    funnel.hand.rings.wxyz = gizmo_wxyz_from_tool(tilted)
    funnel.hand._on_update(drag_event(target=funnel.hand.rings))
    run_for(funnel, 0.05)
    teach.rotation.value = TRANSLATION_ONLY
    drive(funnel, lambda: not funnel.state.guiding.rotation)
    assert not funnel.hand.rings.visible
    assert not funnel.world.loose_grip
    np.testing.assert_allclose(funnel.world.orientation_anchor(), R_TOOL_DOWN, atol=1e-12)
    np.testing.assert_allclose(funnel.hand.rings.wxyz, GIZMO_WXYZ, atol=1e-12)
    np.testing.assert_allclose(funnel.hand.gizmo.wxyz, ARROWS_WXYZ, atol=1e-12)
    assert tuple(funnel.hand.gizmo.active_axes) == (False, False, True)  # vertical only again


# ---- the hand turns the tool -----------------------------------------------------------------
def test_turning_the_rings_moves_the_springs_orientation_anchor_and_the_peg_follows(peg):
    R0 = peg.world.tool_rotation()
    turn = rotation_about([1.0, 0.0, 0.0], np.radians(10.0))
    wanted = turn @ R0
    peg.hand.rings.wxyz = gizmo_wxyz_from_tool(wanted)  # what the browser does in a drag
    peg.hand._on_update(drag_event("start", peg.hand.rings))
    peg.hand._on_update(drag_event("end", peg.hand.rings))
    peg.tick(1 / 60)
    np.testing.assert_allclose(peg.world.orientation_anchor(), wanted, atol=1e-9)
    run_for(peg, 0.02)
    tau = peg.world.hand_torque()
    assert np.linalg.norm(tau) > 0.1  # the loose grip's 2 N·m/rad over 10°: 0.35 N·m
    assert tau[0] > 0.9 * np.linalg.norm(tau)  # about +x, the way it was turned
    run_for(peg, 3.0)
    left = np.degrees(np.linalg.norm(orientation_error(wanted, peg.world.tool_rotation())))
    assert left < 3.0, left  # the peg turned after the hand
    assert tilt_deg(peg.world.tool_rotation()) > 7.0
    peg.state.frames_drawn = 0  # the readouts are written every 15th frame
    peg.draw()
    assert "hand torque (gold) |τ|" in peg.gui.world.readouts.content
    assert "tool tilted" in peg.gui.world.readouts.content
    from app.studio.tabs.world import Readouts, format_readouts
    text = format_readouts(Readouts(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), 0.0,
                                    hand_torque_Nm=np.array([0.3, 0.4, 0.0]), tilt_deg=9.5))
    assert "|τ| <b>0.50 N·m</b>" in " ".join(text) and "9.5°" in " ".join(text)


def test_translation_only_ignores_the_gizmos_orientation(funnel):
    tilted = rotation_about([0.0, 1.0, 0], np.radians(10.0)) @ R_TOOL_DOWN
    x = funnel.world.tool_position()
    funnel.submit(Intent(Kind.ANCHOR, HandMove(vec3(x), gizmo_wxyz=quat4(
        gizmo_wxyz_from_tool(tilted)))))
    run_for(funnel, 0.2)
    np.testing.assert_allclose(funnel.world.orientation_anchor(), R_TOOL_DOWN, atol=1e-12)
    assert tilt_deg(funnel.world.tool_rotation()) < 0.5


def test_the_torque_arrow_is_drawn_while_teaching(peg):
    turn = rotation_about([0.0, 1.0, 0.0], np.radians(10.0))
    peg.submit(Intent(Kind.ANCHOR, HandMove(vec3(peg.world.tool_position()),
                                            gizmo_wxyz=gizmo_wxyz_from_tool(
                                                turn @ peg.world.tool_rotation()))))
    run_for(peg, 0.05)
    peg.draw()
    handle = peg.overlays.torque_arrow._handle
    assert handle.visible
    from app.studio.studio import TORQUE_M_PER_NM
    length = float(np.linalg.norm(handle.points[0, 1] - handle.points[0, 0]))
    np.testing.assert_allclose(length, TORQUE_M_PER_NM * np.linalg.norm(peg.world.hand_torque()),
                               rtol=0.05)


# ---- the replay's tilted start ---------------------------------------------------------------
def _peg_demos(n: int = 8, seed: int = 3):
    rng = np.random.default_rng(seed)
    return [peg_demo(rng, azimuth=2 * np.pi * i / n, tilt_azimuth=np.pi / 2 * i,
                     name=f"peg{i}") for i in range(n)]


def test_the_6d_learn_path_shows_the_rotational_part(peg):
    for d in _peg_demos():
        peg.state.store.add(d)
    peg.gui.learn.learn.value = True
    drive(peg, lambda: peg.state.spec is not None)
    spec = peg.state.spec
    assert spec.dof == 6 and spec.rotational is not None
    assert spec.rotational.n_compliant_axes == 2  # the horizontal axes
    text = peg.gui.learn.theta.content
    assert "θ_r =" in text and "2 rotational compliant axes" in text
    assert "K_rot eig" in text
    # dof 3 from the same demonstrations: the paper's spec, no rotational part
    peg.gui.learn.dof.value = "3"
    drive(peg, lambda: peg.state.spec.dof == 3)
    assert "θ_r" not in peg.gui.learn.theta.content


def test_a_6d_learn_on_demonstrations_without_rotation_channels_is_one_notification(peg):
    rng = np.random.default_rng(0)
    for i in range(4):
        peg.state.store.add(funnel_demo(rng, azimuth=np.pi / 2 * i).with_name(f"flat{i}"))
    peg.gui.learn.learn.value = True
    drive(peg, lambda: peg.state.notifications)
    title, body = peg.state.notifications[-1]
    assert title == "Not done" and "quat_tool" in body and peg.state.spec is None


@pytest.mark.slow
def test_a_replay_from_a_tilted_start_on_peg_in_hole_runs_with_that_rpy(peg):
    for d in _peg_demos():
        peg.state.store.add(d)
    peg.gui.learn.learn.value = True
    drive(peg, lambda: peg.state.spec is not None)
    rpy = (8.0, -4.0, 0.0)
    g = peg.start_gizmo
    g.wxyz = gizmo_wxyz_from_tool(tool_rotation_from_rpy(rpy))  # its rings turned
    g.position = peg.world.default_start()
    peg.gui.replay.place.value = True
    peg.start_gizmo._impl_aux.update_cb[0](drag_event("end"))  # the gizmo reports its move
    drive(peg, lambda: peg.state.start_rpy_deg is not None
          and abs(peg.state.start_rpy_deg[0] - 8.0) < 1e-6)
    assert "tilted **8.9°** from down" in peg.gui.replay.start_pose.content
    assert "--start-rpy 8.0 -4.0 0.0" in peg.gui.replay.start_pose.content
    peg.gui.replay.replay.value = True  # a click
    drive(peg, lambda: peg.state.replay is not None)
    run = peg.state.replay.run
    np.testing.assert_allclose(run.start_rpy_deg, rpy, atol=1e-9)
    np.testing.assert_allclose(peg.state.replay.settings.start_rpy_deg, rpy, atol=1e-9)
    # the arm was put at the tilted start (IK with that orientation)
    assert abs(tilt_deg(peg.world.tool_rotation()) - tilt_deg(tool_rotation_from_rpy(rpy))) < 1.0
    drive(peg, lambda: peg.state.replay is None, timeout_s=240.0, dt=0.25)
    six = peg.state.outcomes[-1]
    assert "tilt 8.9° at the start" in six.message and "6-D spec" in six.message
    assert six.success, six.message  # the learned wrist lets the chamfer right the peg
    # the 3-D spec of the same demonstrations from the same start keeps its stiff hold: jams
    peg.gui.learn.dof.value = "3"
    drive(peg, lambda: peg.state.spec.dof == 3)
    peg.gui.replay.replay.value = True
    drive(peg, lambda: peg.state.replay is not None)
    assert peg.state.replay.run.start_rpy_deg == pytest.approx(rpy)
    drive(peg, lambda: peg.state.replay is None, timeout_s=240.0, dt=0.25)
    three = peg.state.outcomes[-1]
    assert "3-D spec: the orientation held stiffly" in three.message
    assert not three.success, three.message


# ---- issue 25 item 6 and issue 24: the Teach tab on a rotational scene, the typed tilt, the
# hand that yields toward upright, and Re-run anchor path with the recorded orientation ------
def test_a_rotational_scene_has_its_own_teach_text_and_a_typed_tilt(peg, funnel):
    from app.studio.teach_steps import OPENING, ROTATION
    peg.refresh_panels()
    teach = peg.gui.teach
    assert teach.steps.content == ROTATION and "rings" in ROTATION
    assert teach.tilt.visible and funnel.gui.teach.steps.content == OPENING
    assert not funnel.gui.teach.tilt.visible
    from app.studio.intents import Tilt
    peg.submit(Intent(Kind.TILT, Tilt(8.0, -4.0)))
    run_for(peg, 0.02)
    want = tool_rotation_from_rpy((8.0, -4.0, 0.0))
    np.testing.assert_allclose(peg.world.orientation_anchor(), want, atol=1e-9)
    np.testing.assert_allclose(tool_rotation_from_gizmo(peg.hand.rings.wxyz), want, atol=1e-9)
    np.testing.assert_allclose(peg.hand.gizmo.wxyz, ARROWS_WXYZ, atol=1e-12)  # never turned
    assert tuple(teach.tilt.value) == (8.0, -4.0)
    below = peg.hand.gizmo.position - np.array([0.0, 0.0, 0.02])
    peg.hand.gizmo.position = below  # the arrows dragged down in a tab: the rings follow
    peg.hand._on_update(drag_event("update", peg.hand.gizmo))
    run_for(peg, 0.02)
    np.testing.assert_allclose(peg.hand.rings.position, below, atol=1e-9)
    assert peg.hand.gizmo.disable_sliders  # no plane squares over the tool's tip
    n = len(peg.state.notifications)
    peg.submit(Intent(Kind.TILT, Tilt(80.0, 0.0)))  # beyond ±30°: one line, nothing turns
    run_for(peg, 0.02)
    assert "Tilt: expected roll and pitch within ±30" in peg.state.notifications[n][1]
    np.testing.assert_allclose(peg.world.orientation_anchor(), want, atol=1e-9)


def test_in_contact_the_hand_yields_as_the_tool_straightens_never_as_it_tips(peg):
    from app.studio.hand_moves import yield_to_upright
    tilted = tool_rotation_from_rpy((10.0, 0.0, 0.0))
    peg.world.set_orientation_anchor(tilted)
    peg.state.force_contact = True  # as the wrist's force says, pushing on the chamfer
    yield_to_upright(peg, 0.05)  # the tool stands upright: the hand straightens halfway
    assert 4.0 < tilt_deg(peg.world.orientation_anchor()) < 6.0
    more = tool_rotation_from_rpy((0.0, 0.0, 0.0))
    peg.world.set_orientation_anchor(more)  # the hand upright, the tool too: nothing to yield
    yield_to_upright(peg, 0.05)
    np.testing.assert_allclose(peg.world.orientation_anchor(), more, atol=1e-12)
    peg.state.force_contact = False  # in free air the tool follows the hand
    peg.world.set_orientation_anchor(tilted)
    yield_to_upright(peg, 0.05)
    np.testing.assert_allclose(peg.world.orientation_anchor(), tilted, atol=1e-12)


def test_rerun_anchor_path_plays_the_recorded_orientation_back(peg):
    from app.studio.intents import DemoRef, Tilt
    from scenes.frames import quat_wxyz_to_mat
    peg.submit(Intent(Kind.RECORD))
    run_for(peg, 0.1)
    peg.submit(Intent(Kind.TILT, Tilt(9.0, 0.0)))
    run_for(peg, 0.5)
    peg.submit(Intent(Kind.TILT, Tilt(0.0, -6.0)))
    run_for(peg, 0.5)
    peg.submit(Intent(Kind.STOP))
    run_for(peg, 0.05)
    demo = peg.state.store.demos[-1]
    assert demo.meta["hold"] == "loose"
    peg.submit(Intent(Kind.TILT, Tilt(0.0, 0.0)))  # the hand elsewhere before the re-run
    run_for(peg, 0.05)
    peg.submit(Intent(Kind.RERUN, DemoRef(demo.name)))
    drive(peg, lambda: peg.state.rerun is not None)  # the arm reset to the recording's start
    run_for(peg, 0.45)  # within the first tilt's stretch of the recording
    assert abs(rpy_deg_from_gizmo(gizmo_wxyz_from_tool(peg.world.orientation_anchor()))[0]
               - 9.0) < 0.1
    run_for(peg, 0.5)  # the second's
    r, p, _ = rpy_deg_from_gizmo(gizmo_wxyz_from_tool(peg.world.orientation_anchor()))
    assert abs(r) < 0.1 and abs(p + 6.0) < 0.1
    i = int(np.searchsorted(demo.t - demo.t[0], 0.95))
    np.testing.assert_allclose(peg.world.orientation_anchor(),
                               quat_wxyz_to_mat(demo.channels["anchor_quat"][i]), atol=0.02)
