"""Teaching the peg tilted by hand, end to end, as a person would: real Chromium, Playwright's real
mouse (issues 24 and 25 item 6).

One test on ``peg-in-hole``: it turns the hand's red ring with ``page.mouse`` (aimed with
:func:`tools.browser.project` at the middle of the arc, :data:`app.studio.hand.RINGS_SCALE`), and
teaches three tilted insertions: tilted (the first by the ring, the next two typed in the Teach
tab's Tilt fields), a nudge off the middle of the opening, Record, the blue arrow dragged down
until the peg is at the bottom, a rest there, Stop, Reset arm. Then Learn with 6 degrees of
freedom, and in the Replay tab the start gizmo's red ring turned by the mouse to tilt the start,
Replay, and SUCCESS in the page. No Python intent is submitted; the studio's state is only read.

It prints how long each step took (``COMPLY_TEACH_SHOTS=DIR`` keeps a screenshot of each).
Run: ``python3 -m pytest -m browser -s tests/test_studio_six_d_browser.py``.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from test_studio_teach_browser import (HEIGHT, PANEL_PX, TIMEOUT_MS, WIDTH, Steps, drag,
                                       drag_hand, nudge, open_page, open_studio, sim_wait)
from test_studio_teach_browser import click as press

from tools.browser import canvas_is_drawn, chromium_available, wait_for

pytestmark = pytest.mark.browser

if not chromium_available():
    import os
    if not os.environ.get("CI"):
        pytest.skip("chromium is missing; CI never skips", allow_module_level=True)

TILT_DEG = 10.0  # each demonstration's tilt from down
REST_S = 1.5  # [s] of simulated rest at the bottom before Stop
PUSH_BELOW_GOAL_M = 0.05  # the hand goes this far below the goal: ~15 N at the bottom


@pytest.fixture(scope="module")
def studio(tmp_path_factory):
    yield from open_studio(tmp_path_factory, "peg-in-hole")


@pytest.fixture(scope="module")
def page(studio):
    yield from open_page(studio)


def ring_middle(center, wxyz, radius_m: float):
    """The middle of a gizmo's red ring (about its local x, the quarter arc from its local y to
    its local z) and the tangent there that turns it positively about x (3,), world frame."""
    from scenes.frames import quat_wxyz_to_mat

    R = quat_wxyz_to_mat(wxyz)
    y, z = R[:, 1], R[:, 2]
    return (np.asarray(center, dtype=float) + radius_m * (y + z) / np.sqrt(2.0),
            (z - y) / np.sqrt(2.0))


def turn_red_ring(page, studio, camera, gizmo, radius_m: float, degrees: float, turned,
                  what: str, tries: int = 3) -> None:
    """Grab ``gizmo``'s red ring at its middle and drag along it by ``degrees``; wait until
    ``turned()`` says the turn arrived (a grab before the page drew the gizmo takes nothing:
    again, as a person would)."""
    grip, tangent = ring_middle(gizmo.position, gizmo.wxyz, radius_m)
    arc = radius_m * np.radians(degrees)
    for attempt in range(tries):
        drag(page, studio, camera, grip, grip + arc * tangent, moves=4, hand=False)
        try:
            wait_for(turned, 120, what=what)
            return
        except TimeoutError:
            if attempt == tries - 1:
                raise
            print(f"  (the grab on the ring took nothing: again) [{what}]", flush=True)


def type_tilt(page, roll: float, pitch: float) -> None:
    """The Teach tab's Tilt fields, typed (keyboard: a person sets an exact tilt)."""
    label = page.get_by_text("Tilt roll, pitch [deg]").first
    for k, value in enumerate((roll, pitch)):
        box = label.locator(f"xpath=following::input[{k + 1}]")
        box.fill(f"{value:g}")
        box.press("Enter")


def test_a_person_tilts_the_peg_teaches_it_and_replays_from_a_tilted_start(page, studio):
    from app.studio.hand import RINGS_SCALE
    from app.studio.orientation import rpy_deg_from_gizmo, tilt_deg

    step = Steps(page)
    client = next(iter(studio.server.get_clients().values()))
    wait_for(lambda: client.camera.image_height == HEIGHT, 240, what="the camera to report")
    scene = {"x": 0, "y": 160, "width": WIDTH - PANEL_PX, "height": HEIGHT - 160}
    wait_for(lambda: canvas_is_drawn(page.screenshot(clip=scene, timeout=TIMEOUT_MS)), 120,
             interval_s=1.0, what="the scene to be drawn")
    page.get_by_text("How to teach with rotation").first.wait_for(timeout=TIMEOUT_MS)
    assert studio.hand.rings.visible and studio.state.guiding.rotation
    step("page open")
    cam = client.camera
    goal = studio.world.goal()
    w = studio.world
    timings = {}

    offsets = [(0, 1), (0, -1), (1, 1)]  # a nudge off the middle: +x, -x, +y
    for i, (axis, sign) in enumerate(offsets):
        n = len(studio.state.store)
        t0 = time.monotonic()
        if i == 0:  # the ring, by the mouse
            turn_red_ring(page, studio, cam, studio.hand.rings, 0.65 * RINGS_SCALE, TILT_DEG,
                          lambda: tilt_deg(w.orientation_anchor()) > 0.6 * TILT_DEG,
                          "the hand's ring to tilt the peg")
            wait_for(lambda: studio.hand.driver is None, 240, what="the ring's drag to end")
            roll = rpy_deg_from_gizmo(studio.hand.rings.wxyz)[0]
            timings["ring drag to turn"] = time.monotonic() - t0
            print(f"    ring turned the hand to roll {roll:+.1f}° (asked {TILT_DEG:g}°)")
        else:  # typed: the other way, then about y
            roll, pitch = (-TILT_DEG, 0.0) if i == 1 else (0.0, TILT_DEG)
            type_tilt(page, roll, pitch)
            wait_for(lambda: abs(tilt_deg(w.orientation_anchor()) - TILT_DEG) < 0.5, 120,
                     what="the typed tilt")
        sim_wait(studio, 1.0)  # the peg follows the hand in the air
        assert tilt_deg(w.tool_rotation()) > 0.5 * TILT_DEG
        nudge(page, studio, axis, sign * 0.005)
        press(page, "button", "Record")
        page.get_by_text("Recording").first.wait_for(timeout=TIMEOUT_MS)
        step(f"demo {i + 1} tilted, recording")
        height = w.anchor()[2]
        # push down, the blue arrow grabbed near the hand (up along the pen it leaves the peg's
        # close view at the top)
        drag_hand(page, studio, cam, 2, goal[2] - PUSH_BELOW_GOAL_M - height, along=0.3)
        wait_for(lambda: w.goal_distance(w.tool_position()) < 0.8 * w.info.tolerance
                 and studio.state.force_contact, 240, what="the peg at the bottom, in contact")
        sim_wait(studio, REST_S)
        upright = tilt_deg(w.tool_rotation())
        step(f"demo {i + 1} at the bottom")
        press(page, "button", "Stop")
        wait_for(lambda: len(studio.state.store) == n + 1, 240, what="the demonstration saved")
        page.get_by_text(f"demo{i + 1:02d} is good").first.wait_for(timeout=TIMEOUT_MS)
        demo = studio.state.store.demos[-1]
        start_tilt = tilt_deg(_rot(demo.channels["quat_tool"][0]))
        print(f"    demo {i + 1}: started {start_tilt:.1f}° tilted, {upright:.1f}° at the "
              f"bottom, {time.monotonic() - t0:.0f} s")
        assert start_tilt > 0.5 * TILT_DEG and upright < 2.0 and demo.meta["hold"] == "loose"
        press(page, "button", "Reset arm")  # lift: the arm over the opening again
        wait_for(lambda: w.tool_position()[2] > goal[2] + 0.03, 240, what="the arm reset")
    assert [v.verdict for v in studio.state.store.verdicts] == ["good"] * 3
    step("three taught", show="kept and good")

    press(page, "tab", "Learn")
    assert studio.gui.learn.dof.value == "6"
    press(page, "button", "Learn")
    page.get_by_text("θ_r").first.wait_for(timeout=TIMEOUT_MS)
    spec = studio.state.spec
    assert spec is not None and spec.dof == 6 and spec.n_demonstrations == 3
    r = spec.rotational
    print(f"  learned: {r.n_compliant_axes} rotational compliant axes, d_r {r.direction}, "
          f"K_rot eigenvalues {np.round(np.linalg.eigvalsh(r.stiffness), 1)}")
    assert r.n_compliant_axes >= 1
    step("learned", show="θ_r")

    press(page, "tab", "Replay")
    page.get_by_role("checkbox", name="Move the start").check()
    gizmo = studio.start_gizmo
    wait_for(lambda: gizmo.visible and not studio.hand.gizmo.visible, 240,
             what="the start gizmo instead of the hand's")
    t0 = time.monotonic()
    turn_red_ring(page, studio, cam, gizmo, 0.65 * gizmo.scale, 8.0,
                  lambda: tilt_deg(_gizmo_tool(gizmo.wxyz)) > 4.0,
                  "the start gizmo's ring to tilt the start")
    timings["start ring drag to turn"] = time.monotonic() - t0
    page.get_by_text("turn the start gizmo's rings").first.wait_for(timeout=TIMEOUT_MS)
    step("start tilted", show="tilted")
    press(page, "button", "Replay", exact=True)
    page.get_by_text("SUCCESS").first.wait_for(timeout=TIMEOUT_MS)
    step("replayed", show="SUCCESS")
    outcome = studio.state.outcomes[-1]
    assert outcome.success and not outcome.stiff
    print("  " + ", ".join(f"{k} {v:.0f} s" for k, v in timings.items()))
    print(f"  tilted, taught, learned and replayed by hand in {time.monotonic() - step.t0:.0f} s")


def _rot(wxyz):
    from scenes.frames import quat_wxyz_to_mat
    return quat_wxyz_to_mat(wxyz)


def _gizmo_tool(wxyz):
    from app.studio.orientation import tool_rotation_from_gizmo
    return tool_rotation_from_gizmo(wxyz)
