"""Teaching by hand, end to end, as a person would: real Chromium, Playwright's real mouse.

One test teaches four demonstrations on the funnel by dragging the hand gizmo's arrows with
``page.mouse`` (aimed with :func:`tools.browser.project` and the tab's own camera): over the
opening off its middle, down into the funnel until the tip slides to the bottom, a rest in contact
there, Stop, lift, move over the next quarter of the opening with the on-screen nudge buttons
(a drag costs a loaded machine's software WebGL a minute; a click does not). Then it presses Learn and Replay in
the page, moves the replay start off the middle of the opening with the start gizmo, and waits
for the page to report SUCCESS. No Python intent is submitted; the studio's state is only read
(to wait on the physics and to check the figures afterwards).

It prints how long it took. Set ``COMPLY_TEACH_SHOTS=DIR`` to keep a screenshot of every step.

Run: ``python3 -m pytest -m browser -s tests/test_studio_teach_browser.py`` (CI=true: never
skipped).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest

from tools.browser import (CHROMIUM, CHROMIUM_FLAGS, canvas_is_drawn, chromium_available,
                           project, wait_for)

pytestmark = pytest.mark.browser

if not chromium_available() and not os.environ.get("CI"):
    pytest.skip(f"{CHROMIUM} is missing (apt-get install -y chromium); CI never skips",
                allow_module_level=True)

TIMEOUT_MS = 300_000  # [ms] generous: software WebGL on a loaded 2-core machine draws <1 frame/s
WIDTH, HEIGHT = 960, 600
PANEL_PX = 420  # the control panel covers the page's right edge: aim left of it
OFFSET_M = 0.02  # each start: this far off the opening's middle along x and y
PUSH_BELOW_GOAL_M = 0.06  # the hand goes this far below the goal: ~18 N of spring at the bottom
REST_S = 2.0  # [s] of simulated rest in contact before Stop
SHOTS = os.environ.get("COMPLY_TEACH_SHOTS")
T0 = [time.monotonic()]  # when the test began (for the drags' log)


def open_studio(tmp_path_factory, scene: str | None = None):
    """A studio on a free port (on ``scene``, default the funnel), stopped afterwards."""
    from app.studio import Studio

    kw = {} if scene is None else {"scene": scene}
    s = Studio(port=0, sessions_dir=tmp_path_factory.mktemp("sessions"), examples_dir=None,
               **kw)
    yield s
    s.stop()


def open_page(studio):
    """Headless Chromium on ``studio``'s page, its Teach text shown and the tab connected."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True,
                                     args=list(CHROMIUM_FLAGS))
        context = browser.new_context(viewport={"width": WIDTH, "height": HEIGHT})
        pg = context.new_page()
        pg.goto(studio.url)
        pg.get_by_text("How to teach").first.wait_for(timeout=TIMEOUT_MS)
        wait_for(lambda: len(studio.server.get_clients()) >= 1, 60, what="the tab to connect")
        yield pg
        browser.close()


@pytest.fixture(scope="module")
def studio(tmp_path_factory):
    yield from open_studio(tmp_path_factory)


@pytest.fixture(scope="module")
def page(studio):
    yield from open_page(studio)


class Steps:
    """Timestamps and (with COMPLY_TEACH_SHOTS) a screenshot per step."""

    def __init__(self, page):
        self.page, self.t0, self.n = page, time.monotonic(), 0

    def __call__(self, what: str, show: str | None = None) -> None:
        """Log ``what``; with COMPLY_TEACH_SHOTS, shoot the page with the panel scrolled to the
        text ``show`` and the notifications closed."""
        self.n += 1
        print(f"  {time.monotonic() - self.t0:6.1f} s  {what}", flush=True)
        if SHOTS:
            if show is not None:  # best effort: a panel redrawn meanwhile detaches the element
                try:
                    self.page.get_by_text(show).first.scroll_into_view_if_needed(timeout=30_000)
                except Exception as exc:  # noqa: BLE001 (a screenshot is not the test)
                    print(f"    (not scrolled to {show!r}: {type(exc).__name__})", flush=True)
            close = self.page.locator("button.mantine-Notification-closeButton")
            for k in range(close.count()):
                close.nth(k).dispatch_event("click")
            Path(SHOTS).mkdir(parents=True, exist_ok=True)
            self.page.screenshot(path=f"{SHOTS}/{self.n:02d}-{what.replace(' ', '-')}.png",
                                 timeout=TIMEOUT_MS)


def press(page, role: str, name: str, exact: bool = False) -> None:
    """A GUI element by role and name: a DOM click for buttons (on a software renderer a full
    mouse click waits seconds for the page to settle), a real pointer click for tabs (Mantine's
    tabs switch on one)."""
    loc = page.get_by_role(role, name=name, exact=exact)
    if role == "tab":
        loc.click()
    else:
        loc.dispatch_event("click")


def drag(page, camera, grip_m, to_m, moves: int = 5) -> None:
    """Bring the mouse onto the world point ``grip_m``, press, move it in steps to where
    ``to_m`` projects, release: a person's drag. (Chromium handles one input event per frame it
    draws, so on a loaded machine with software WebGL every step can take seconds.)"""
    u0, v0 = project(camera, grip_m)
    u1, v1 = project(camera, to_m)
    for u, v in ((u0, v0), (u1, v1)):
        assert 0 < u < WIDTH - PANEL_PX and 0 < v < HEIGHT, f"({u:.0f}, {v:.0f}) is off the scene"
    page.mouse.move(u0 - 8, v0 - 8)  # the approach: the gizmo lights the handle under it
    page.mouse.move(u0, v0)
    page.mouse.down()
    for k in range(1, moves + 1):
        s = k / moves
        page.mouse.move(u0 + s * (u1 - u0), v0 + s * (v1 - v0))
    page.mouse.up()


def drag_hand(page, studio, camera, axis: int, distance_m: float, tries: int = 3) -> None:
    """Drag the hand gizmo's arrow ``axis`` (0 x, 1 y, 2 z) by ``distance_m`` along that world
    axis; the gizmo is turned half a turn about x (app.studio.hand.GIZMO_WXYZ): its y arrow
    points along -y, its z arrow down. Waits until the anchor has got there; a grab that took
    nothing (the hand did not move at all) is tried again, as a person would."""
    from app.studio.hand import HAND_GIZMO_SCALE

    hand = np.array(studio.hand.gizmo.position, dtype=float)
    arrow = np.zeros(3)
    arrow[axis] = (1.0, -1.0, -1.0)[axis]
    grip = hand + 0.6 * HAND_GIZMO_SCALE * arrow
    step = np.zeros(3)
    step[axis] = distance_m
    want = hand[axis] + distance_m
    for attempt in range(tries):
        drag(page, camera, grip, grip + step)
        try:
            wait_for(lambda: np.linalg.norm(studio.world.anchor() - hand) > 1e-4, 120,
                     what="the grab to take the hand")
            break
        except TimeoutError:
            print(f"  (the grab on the {'xyz'[axis]} arrow took nothing: again)", flush=True)
    wait_for(lambda: abs(studio.world.anchor()[axis] - want) < 0.35 * abs(distance_m) + 0.002,
             240, what=f"the hand to move {distance_m:+.3f} m along {'xyz'[axis]}")
    # the drag's end has arrived: no late update of the gizmo (which carries all of its
    # position) can overwrite a nudge that follows
    wait_for(lambda: studio.hand.driver is None, 240, what="the drag to end")
    print(f"    drag {'xyz'[axis]} {1e3 * distance_m:+.0f} mm done at "
          f"{time.monotonic() - T0[0]:.1f} s", flush=True)
    off = np.delete(studio.world.anchor() - hand, axis)
    assert np.all(np.abs(off) < 1e-6), f"a drag along {'xyz'[axis]} moved the hand by {off}"


def nudge(page, studio, axis: int, distance_m: float) -> None:
    """Move the hand ``distance_m`` along world axis ``axis`` with the Teach tab's on-screen
    nudge buttons (5 mm a click, the default step), as a person placing it finely would."""
    label = ("+" if distance_m > 0 else "−") + "xyz"[axis]
    step = 0.005 if distance_m > 0 else -0.005
    for _ in range(int(round(abs(distance_m) / 0.005))):
        # one click, then wait to see the hand move, as a person does: viser's client coalesces
        # updates of one widget sent in the same flush, so clicks faster than the page sends
        # them would count once (measured: 4 quick clicks moved the hand 3 steps)
        want = studio.world.anchor()[axis] + step
        press(page, "button", label, exact=True)
        wait_for(lambda: abs(studio.world.anchor()[axis] - want) < 1e-4, 240,
                 what=f"the nudge {label} to arrive")
    print(f"    nudge {label} {1e3 * distance_m:+.0f} mm done at {time.monotonic() - T0[0]:.1f} s",
          flush=True)


def sim_wait(studio, seconds: float) -> None:
    t0 = studio.world.time
    wait_for(lambda: studio.world.time - t0 >= seconds, 240, what="the physics to run")


def test_a_person_teaches_the_funnel_by_hand_and_the_replay_succeeds(page, studio):
    from learner import judge

    step = Steps(page)
    T0[0] = step.t0
    client = next(iter(studio.server.get_clients().values()))
    wait_for(lambda: client.camera.image_height == HEIGHT, 240, what="the camera to report")
    scene = {"x": 0, "y": 160, "width": WIDTH - PANEL_PX, "height": HEIGHT - 160}  # no notice
    wait_for(lambda: canvas_is_drawn(page.screenshot(clip=scene, timeout=TIMEOUT_MS)), 120,
             interval_s=1.0, what="the scene to be drawn")
    step("page open")
    cam = client.camera
    goal = studio.world.goal()
    center = studio.world.hand_start()
    np.testing.assert_allclose(studio.world.tool_position()[:2], center[:2], atol=0.002)

    corners = [(1, 1), (-1, 1), (-1, -1), (1, -1)]  # the four quarters of the opening
    drag_hand(page, studio, cam, 0, OFFSET_M)  # from the middle to the first start
    nudge(page, studio, 1, OFFSET_M)
    for i, (sx, sy) in enumerate(corners):
        n = len(studio.state.store)
        press(page, "button", "Record")
        page.get_by_text("Recording").first.wait_for(timeout=TIMEOUT_MS)
        height = studio.world.anchor()[2]
        drag_hand(page, studio, cam, 2, goal[2] - PUSH_BELOW_GOAL_M - height)  # push down
        bottom = 0.8 * studio.world.info.tolerance  # the funnel's floor is a 6 mm disc
        wait_for(lambda: studio.world.goal_distance(studio.world.tool_position()) < bottom
                 and studio.state.force_contact, 240, what="the tip at the bottom, in contact")
        page.get_by_text("in contact").first.wait_for(timeout=TIMEOUT_MS)
        sim_wait(studio, REST_S)  # resting in contact, pushing, as people do before Stop
        step(f"demo {i + 1} at the bottom")
        press(page, "button", "Stop")
        wait_for(lambda: len(studio.state.store) == n + 1, 240, what="the demonstration saved")
        page.get_by_text(f"demo{i + 1:02d} is good").first.wait_for(timeout=TIMEOUT_MS)
        page.get_by_text("left out").first.wait_for(timeout=TIMEOUT_MS)  # the rest, in the list
        step(f"demo {i + 1} stopped", show="kept and good")
        if i + 1 < len(corners):
            drag_hand(page, studio, cam, 2, height - studio.world.anchor()[2])  # lift
            nx, ny = corners[i + 1]
            if nx != sx:
                nudge(page, studio, 0, (nx - sx) * OFFSET_M)
            if ny != sy:
                nudge(page, studio, 1, (ny - sy) * OFFSET_M)
    page.get_by_text("Learn tab").first.wait_for(timeout=TIMEOUT_MS)  # the hint says what next
    step("four taught", show="kept and good")

    press(page, "tab", "Learn")
    press(page, "button", "Learn")
    page.get_by_text("θ =").first.wait_for(timeout=TIMEOUT_MS)
    spec = studio.state.spec
    assert spec is not None and spec.n_demonstrations == 4 and spec.n_compliant_axes == 2
    assert not any("speed" in w for w in spec.warnings), spec.warnings
    sliding = np.mean([judge(d).sliding_speed_m_per_s for d in studio.state.store.demos])
    rest = min(judge(d).rest_end_s for d in studio.state.store.demos)
    print(f"  learned v_des {1e3 * spec.speed:.1f} mm/s, sliding {1e3 * sliding:.1f} mm/s, "
          f"rests ≥ {rest:.1f} s left out, d {np.round(spec.direction, 3)}")
    assert rest >= 0.8 * REST_S
    assert 0.5 * sliding <= spec.speed <= 2.0 * sliding  # the rest did not slow it
    step("learned", show="θ =")

    press(page, "tab", "Replay")
    page.get_by_role("checkbox", name="Move the start").check()
    wait_for(lambda: studio.start_gizmo.visible and not studio.hand.gizmo.visible, 240,
             what="the start gizmo instead of the hand's")
    start = np.array(studio.start_gizmo.position, dtype=float)
    for attempt in range(3):  # a grab before the page has drawn the swap takes nothing: again
        drag(page, cam, start + [0.06, 0.0, 0.0], start + [0.08, 0.0, 0.0])  # its x arrow, +2 cm
        try:
            wait_for(lambda: studio.start_gizmo.position[0] > start[0] + 0.012, 120,
                     what="the start gizmo to move")
            break
        except TimeoutError:
            if attempt == 2:
                raise
            print("  (the grab on the start gizmo took nothing: again)", flush=True)
    step("start moved")
    press(page, "button", "Replay", exact=True)
    page.get_by_text("from the goal").first.wait_for(timeout=TIMEOUT_MS)  # progress while it runs
    page.get_by_text("SUCCESS").first.wait_for(timeout=TIMEOUT_MS)
    step("replayed", show="SUCCESS")
    outcome = studio.state.outcomes[-1]
    assert outcome.success and not outcome.stiff
    assert studio.world.info.start_region.contains(outcome.start_m)  # over the opening
    assert np.linalg.norm(outcome.start_m[:2] - center[:2]) > 0.012  # off its middle
    print(f"  taught, learned and replayed by hand in {time.monotonic() - step.t0:.0f} s")
