"""A new user's journey, end to end, as a person would: real Chromium, Playwright's real mouse.

One test (issue 9, extended for issue 25). On the funnel it teaches four demonstrations by
dragging the hand gizmo's arrows with ``page.mouse`` (aimed with :func:`tools.browser.project`
and the tab's own camera): over the opening off its middle, down into the funnel until the tip
slides to the bottom, a rest in contact there, Stop, lift, over the next quarter of the opening
with the on-screen Nudge buttons (the step typed in: 20 mm). It learns, downloads the spec (JSON),
every controller target and the session zip, and opens and checks each file (the spec read back,
each controller's files read back as the controller reads them, one replayed with ``comply
replay``, the session's scene and demonstrations). It moves the replay start with the start
gizmo and replays. Then it changes the scene to the valley: the page asks first (the funnel's
demonstrations are not saved under a name), a click starts the new session, and nothing of the
funnel's stays (demonstrations, θ, the spec's arrows, the outcomes, the export line). It teaches
three demonstrations on the valley, learns and replays. Every click is a real mouse click
(``force``: no wait for a software-rendered page to stand still); no intent is submitted from
Python, the studio's state is only read (to wait on the physics and to check the figures).

Along the way it measures what a person feels: drag-to-motion latency (a drag's first mouse
step to the server's anchor moving, and to the tool moving 1 mm) and click-to-change latency
(a real click on X-ray fixture, a nudge, Record, Stop, to the change on the server; X-ray also to
the page's checkbox), checks that no click is lost (quick clicks on X-ray and a quick double
nudge all count), that Reset arm and Move the start do not move while the readouts and the
replay's progress change, and that the readouts box stays where it is and in view. It prints
the latencies and how long it took.

Set ``COMPLY_TEACH_SHOTS=DIR`` to keep a screenshot of every step (the ones in docs/studio.md).

Run: ``python3 -m pytest -m browser -s tests/test_studio_teach_browser.py`` (CI=true: never
skipped).
"""

from __future__ import annotations

import os
import statistics
import threading
import time
import zipfile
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
OFFSET_M = 0.02  # each funnel start: this far off the opening's middle along x and y
STEP_MM = 20  # the nudge step typed into the Teach tab
PUSH_BELOW_GOAL_M = 0.06  # the hand goes this far below the goal: ~18 N of spring at the bottom
REST_S = 2.0  # [s] of simulated rest in contact before Stop
SHOTS = os.environ.get("COMPLY_TEACH_SHOTS")
CLICK = dict(timeout=TIMEOUT_MS, no_wait_after=True, force=True)  # a real click, no waiting
T0 = [time.monotonic()]  # when the test began (for the log)
LATENCY: dict[str, list[float]] = {}  # what -> [s], printed at the end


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
        context = browser.new_context(viewport={"width": WIDTH, "height": HEIGHT},
                                      accept_downloads=True)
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


def log(what: str) -> None:
    print(f"  {time.monotonic() - T0[0]:6.1f} s  {what}", flush=True)


class Steps:
    """A log line and (with COMPLY_TEACH_SHOTS) a screenshot per step."""

    def __init__(self, page):
        self.page, self.t0, self.n = page, time.monotonic(), 0

    def __call__(self, what: str, show: str | None = None) -> None:
        """Log ``what``; with COMPLY_TEACH_SHOTS, shoot the page with the panel scrolled to the
        text ``show`` and the notifications closed."""
        self.n += 1
        log(what)
        if not SHOTS:
            return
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


class When:
    """The first moment (``time.perf_counter``) ``predicate()`` holds, polled every 5 ms in a
    thread from now on (light enough for a loaded machine)."""

    def __init__(self, predicate, timeout_s: float = 300.0):
        self.t: float | None = None
        self._done = threading.Event()

        def poll() -> None:
            deadline = time.perf_counter() + timeout_s
            while time.perf_counter() < deadline and not self._done.is_set():
                if predicate():
                    self.t = time.perf_counter()
                    return
                time.sleep(0.005)
        self._thread = threading.Thread(target=poll, daemon=True)
        self._thread.start()

    def since(self, t0: float, what: str, timeout_s: float = 300.0) -> float:
        """Wait for it; record and return the latency from ``t0`` under ``what``."""
        self._thread.join(timeout_s)
        self._done.set()
        if self.t is None:
            raise TimeoutError(f"timed out waiting for {what}")
        LATENCY.setdefault(what, []).append(self.t - t0)
        return self.t - t0


def click(page, role: str, name: str, exact: bool = False) -> None:
    """A real mouse click on a GUI element (moved to it, pressed, released)."""
    page.get_by_role(role, name=name, exact=exact).first.click(**CLICK)


def readouts_at(page) -> dict:
    """Where the readouts box is, read in the page at once (its HTML is rewritten 2.7 times a
    second, faster than a round trip to a loaded browser, so a handle to it goes stale)."""
    b = page.evaluate("""() => { const e = document.getElementById('comply-readouts');
        if (e === null) return null; const r = e.getBoundingClientRect();
        return {x: r.x, y: r.y, width: r.width, height: r.height}; }""")
    assert b is not None, "the readouts box is not on the page"
    return b


def layout_y(page, role: str, name: str) -> float:
    """Where an element sits in the control panel's layout [px]: its top from the top of the
    panel's scrolled content (so scrolling does not count, a text above it that grows does)."""
    return page.get_by_role(role, name=name, exact=True).first.evaluate("""e => {
        let p = e.parentElement;
        while (p && !(p.scrollHeight > p.clientHeight
                      && /(auto|scroll)/.test(getComputedStyle(p).overflowY))) p = p.parentElement;
        const top = e.getBoundingClientRect().top;
        return p ? top - p.getBoundingClientRect().top + p.scrollTop : top; }""")


def drag(page, studio, camera, grip_m, to_m, moves: int = 3, hand: bool = True) -> None:
    """Bring the mouse onto the world point ``grip_m``, press, move it in steps to where
    ``to_m`` projects, release: a person's drag. A drag of the ``hand`` records its
    drag-to-motion latency. (Chromium handles one input event per frame it draws: on a loaded
    machine every step can take seconds.)"""
    u0, v0 = project(camera, grip_m)
    u1, v1 = project(camera, to_m)
    for u, v in ((u0, v0), (u1, v1)):
        assert 0 < u < WIDTH - PANEL_PX and 0 < v < HEIGHT, f"({u:.0f}, {v:.0f}) is off the scene"
    page.mouse.move(u0, v0)  # onto the handle: the gizmo lights it
    page.mouse.down()
    if hand:
        a0, x0 = studio.world.anchor().copy(), studio.world.tool_position()
        anchor = When(lambda: np.linalg.norm(studio.world.anchor() - a0) > 1e-4, 60)
        tool = When(lambda: np.linalg.norm(studio.world.tool_position() - x0) > 1e-3, 60)
    t0 = time.perf_counter()
    for k in range(1, moves + 1):
        s = k / moves
        page.mouse.move(u0 + s * (u1 - u0), v0 + s * (v1 - v0))
    page.mouse.up()
    if hand:
        try:
            anchor.since(t0, "drag: first mouse step -> anchor moved", 60)
            tool.since(t0, "drag: first mouse step -> tool moved 1 mm", 60)
        except TimeoutError:
            pass  # a grab that took nothing: the caller tries again


def drag_hand(page, studio, camera, axis: int, distance_m: float, tries: int = 3,
              along: float = 0.6) -> None:
    """Drag the hand gizmo's arrow ``axis`` (0 x red, 1 y green, 2 z blue; in the world's axes)
    by ``distance_m`` along that world axis. Waits until the anchor has got there; a grab that
    took nothing (the hand did not move at all) is tried again, as a person would."""
    from app.studio.hand import HAND_GIZMO_SCALE

    hand = np.array(studio.hand.gizmo.position, dtype=float)
    arrow = np.eye(3)[axis]  # each arrow points along + its world axis
    grip = hand + along * HAND_GIZMO_SCALE * arrow  # ``along`` the arrow's length from the hand
    want = hand[axis] + distance_m
    for attempt in range(tries):
        drag(page, studio, camera, grip, grip + distance_m * arrow)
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
    log(f"  drag {'xyz'[axis]} {1e3 * distance_m:+.0f} mm done")
    off = np.delete(studio.world.anchor() - hand, axis)
    assert np.all(np.abs(off) < 1e-6), f"a drag along {'xyz'[axis]} moved the hand by {off}"


def nudge(page, studio, axis: int, distance_m: float) -> None:
    """Move the hand ``distance_m`` along world axis ``axis`` with the Teach tab's Nudge buttons
    (one click a step), waiting to see each step arrive, as a person placing it would."""
    label = ("+" if distance_m > 0 else "−") + "xyz"[axis]
    step = np.sign(distance_m) * STEP_MM / 1000.0
    for _ in range(int(round(abs(distance_m) / abs(step)))):
        want = studio.world.anchor()[axis] + step
        arrived = When(lambda: abs(studio.world.anchor()[axis] - want) < 1e-4)
        t0 = time.perf_counter()
        click(page, "button", label, exact=True)
        arrived.since(t0, "click: Nudge -> anchor moved")
    log(f"  nudge {label} {1e3 * distance_m:+.0f} mm done")


def sim_wait(studio, seconds: float) -> None:
    t0 = studio.world.time
    wait_for(lambda: studio.world.time - t0 >= seconds, 240, what="the physics to run")


def clicked_to_change(page, studio, role: str, name: str, changed, what: str) -> None:
    """A real click on ``name``; its click-to-change latency to ``changed()`` on the server."""
    done = When(changed)
    t0 = time.perf_counter()
    click(page, role, name, exact=True)
    done.since(t0, f"click: {what}")


def teach_one(page, studio, camera, step, label: str, lift: bool) -> None:
    """Record, push the hand down below the goal until the tip rests at the bottom in contact,
    Stop, and (``lift``) lift the hand back to where it started."""
    n = len(studio.state.store)
    clicked_to_change(page, studio, "button", "Record",
                      lambda: studio.state.recording is not None, "Record -> recording")
    page.get_by_text("Recording").first.wait_for(timeout=TIMEOUT_MS)
    height = studio.world.anchor()[2]
    goal = studio.world.goal()
    drag_hand(page, studio, camera, 2, goal[2] - PUSH_BELOW_GOAL_M - height)  # push down
    bottom = 0.8 * studio.world.info.tolerance
    wait_for(lambda: studio.world.goal_distance(studio.world.tool_position()) < bottom
             and studio.state.force_contact, 240, what="the tip at the bottom, in contact")
    page.get_by_text("in contact (force").first.wait_for(timeout=TIMEOUT_MS)
    sim_wait(studio, REST_S)  # resting in contact, pushing, as people do before Stop
    step(f"{label} at the bottom")
    clicked_to_change(page, studio, "button", "Stop", lambda: len(studio.state.store) == n + 1,
                      "Stop -> demonstration saved")
    name = studio.state.store.demos[-1].name
    page.get_by_text(f"{name} is good").first.wait_for(timeout=TIMEOUT_MS)
    page.get_by_text("left out").first.wait_for(timeout=TIMEOUT_MS)  # the rest, in the list
    step(f"{label} stopped", show="kept and good")
    if lift:
        drag_hand(page, studio, camera, 2, height - studio.world.anchor()[2])


def type_nudge_step(page, studio) -> None:
    """Type the nudge step into its field, as a person would (select, type, Enter)."""
    field = page.get_by_role("textbox", name="Nudge step [mm]")
    field.click(**CLICK)
    page.keyboard.press("Control+A")
    page.keyboard.type(str(STEP_MM))
    page.keyboard.press("Enter")
    wait_for(lambda: float(studio.gui.teach.nudge_step_mm.value) == STEP_MM, 120,
             what="the nudge step to reach the server")


def no_click_is_lost(page, studio) -> None:
    """Quick real clicks on X-ray fixture (no hold) each toggle it, with their latency to the
    server and to the page's checkbox; two quick nudges move two steps."""
    box_xray = page.get_by_role("checkbox", name="X-ray fixture")
    for want in (True, False, True):
        on_server = When(lambda: studio.state.xray == want)
        t0 = time.perf_counter()
        box_xray.click(**CLICK)
        on_server.since(t0, "click: X-ray -> the server's state")
        wait_for(lambda: box_xray.is_checked() == want, 120, what="the checkbox to show it")
        LATENCY.setdefault("click: X-ray -> the page's checkbox", []).append(
            time.perf_counter() - t0)
    a0 = studio.world.anchor()[0]
    plus_x = page.get_by_role("button", name="+x", exact=True)
    plus_x.click(**CLICK)
    plus_x.click(**CLICK)  # at once, a quick double press
    wait_for(lambda: studio.world.anchor()[0] > a0 + 1.5 * STEP_MM / 1000, 120,
             what="both quick nudges to arrive")
    time.sleep(1.0)
    assert studio.world.anchor()[0] == pytest.approx(a0 + 2 * STEP_MM / 1000, abs=1e-6)
    nudge(page, studio, 0, -2 * STEP_MM / 1000)  # back


def teach_the_funnel(page, studio, cam, step) -> None:
    corners = [(1, 1), (-1, 1), (-1, -1), (1, -1)]  # the four quarters of the opening
    reset_at = layout_y(page, "button", "Reset arm")
    drag_hand(page, studio, cam, 0, OFFSET_M)  # from the middle to the first start
    nudge(page, studio, 1, OFFSET_M)
    for i, (sx, sy) in enumerate(corners):
        teach_one(page, studio, cam, step, f"funnel demo {i + 1}", lift=i + 1 < len(corners))
        if i == 0:  # the readouts changed (in contact, forces): the buttons did not move
            assert layout_y(page, "button", "Reset arm") == reset_at
        if i + 1 < len(corners):
            nx, ny = corners[i + 1]
            if nx != sx:
                nudge(page, studio, 0, (nx - sx) * OFFSET_M)
            if ny != sy:
                nudge(page, studio, 1, (ny - sy) * OFFSET_M)
    page.get_by_text("Learn tab").first.wait_for(timeout=TIMEOUT_MS)  # the hint says what next
    step("four taught", show="kept and good")


def learn(page, studio, n_demos: int, n_axes: int) -> None:
    from learner import judge

    click(page, "tab", "Learn")
    clicked_to_change(page, studio, "button", "Learn", lambda: studio.state.spec is not None
                      and len(studio.state.spec.demonstrations) == n_demos, "Learn -> spec")
    page.get_by_text("θ =").first.wait_for(timeout=TIMEOUT_MS)
    spec = studio.state.spec
    assert spec.n_compliant_axes == n_axes, (spec.theta, spec.warnings)
    assert not any("speed" in w for w in spec.warnings), spec.warnings
    demos = studio.state.store.demos
    sliding = np.mean([judge(d).sliding_speed_m_per_s for d in demos])
    rest = min(judge(d).rest_end_s for d in demos)
    log(f"  learned v_des {1e3 * spec.speed:.1f} mm/s, sliding {1e3 * sliding:.1f} mm/s, "
        f"rests >= {rest:.1f} s left out, d {np.round(spec.direction, 3)}, θ {spec.theta:.1f}")
    assert rest >= 0.8 * REST_S
    assert 0.5 * sliding <= spec.speed <= 2.0 * sliding  # the rest did not slow it
    page.get_by_text("Ready: the spec learned from").first.wait_for(timeout=TIMEOUT_MS)


def download(page, role: str, name: str, folder: Path) -> Path:
    """Click a download button; the file as the browser saved it."""
    with page.expect_download(timeout=TIMEOUT_MS) as info:
        click(page, role, name, exact=True)
    path = folder / info.value.suggested_filename
    info.value.save_as(path)
    return path


def download_spec_and_controllers(page, studio, tmp: Path) -> None:
    """The spec JSON and every controller target, each file opened and checked."""
    from app.cli import main
    from app.export import TARGETS
    from app.export.readback import load_export
    from learner import load_spec

    spec = studio.state.spec
    path = download(page, "button", "Download spec (JSON)", tmp)
    assert path.name == "funnel-spec.json"
    back = load_spec(path)
    np.testing.assert_array_equal(back.stiffness, spec.stiffness)
    np.testing.assert_array_equal(back.direction, spec.direction)
    page.get_by_text("Downloaded funnel-spec.json").first.wait_for(timeout=TIMEOUT_MS)
    for name in TARGETS:
        if studio.gui.export.target.value != name:
            page.get_by_role("combobox", name="Controller").click(**CLICK)
            page.get_by_role("option", name=name, exact=True).click(**CLICK)
            wait_for(lambda: studio.gui.export.target.value == name, 120,
                     what=f"the dropdown's {name} to reach the server")
        path = download(page, "button", "Download controller zip", tmp)
        assert path.name == f"comply-{name}.zip"
        zipfile.ZipFile(path).extractall(tmp / name)
        exported = load_export(tmp / name / f"comply-{name}")  # read as the controller reads it
        assert exported.target.name == name
        np.testing.assert_allclose(np.array(exported.manifest["stiffness_6x6"])[:3, :3],
                                   spec.stiffness, atol=1e-9)
        page.get_by_text(f"Downloaded comply-{name}.zip").first.wait_for(timeout=TIMEOUT_MS)
        log(f"  {name}: {', '.join(sorted(exported.manifest['files']))} read back")
    start = [f"{v:.4f}" for v in studio.world.default_start()]
    assert main(["replay", str(tmp / "crisp" / "comply-crisp"), "--scene", "funnel",
                 "--start", *start]) == 0  # the default target's files, replayed


def download_session(page, studio, tmp: Path) -> None:
    from app.files.session_zip import import_zip

    click(page, "tab", "Sessions")
    path = download(page, "button", "Export zip", tmp)
    session, spec = import_zip(path.read_bytes(), label=path.name)
    assert session.scene["name"] == "funnel" and len(session.demonstrations) == 4
    assert {d.meta.get("scene") for d in session.demonstrations} == {"funnel"}
    np.testing.assert_array_equal(spec.direction, studio.state.spec.direction)
    log(f"  {path.name}: {len(session.demonstrations)} funnel demonstrations and the spec")


def move_the_start_and_replay(page, studio, cam, step, center) -> None:
    """Reset arm (the pen out of the start gizmo's way), Move the start, drag it 2 cm along x,
    Replay."""
    clicked_to_change(page, studio, "button", "Reset arm",  # the tip back up over the opening
                      lambda: studio.world.tool_position()[2] > center[2] - 0.005,
                      "Reset arm -> arm at rest")
    click(page, "tab", "Replay")
    place_at = layout_y(page, "checkbox", "Move the start")
    page.get_by_role("checkbox", name="Move the start").click(**CLICK)
    wait_for(lambda: studio.start_gizmo.visible and not studio.hand.gizmo.visible, 240,
             what="the start gizmo instead of the hand's")
    log("  the start gizmo shows")
    assert not studio.overlays.spec.direction._handle.visible  # the spec's arrows step aside
    start = np.array(studio.start_gizmo.position, dtype=float)
    for attempt in range(3):  # a grab before the page has drawn the swap takes nothing: again
        drag(page, studio, cam, start + [0.06, 0.0, 0.0], start + [0.08, 0.0, 0.0],  # x, +2 cm
             hand=False)
        try:
            wait_for(lambda: studio.start_gizmo.position[0] > start[0] + 0.012, 30,
                     what="the start gizmo to move")
            break
        except TimeoutError:
            if attempt == 2:
                raise
            print("  (the grab on the start gizmo took nothing: again)", flush=True)
    step("start moved")
    replay(page, studio, step, "funnel replayed")
    assert layout_y(page, "checkbox", "Move the start") == place_at  # the progress: below it
    outcome = studio.state.outcomes[-1]
    assert studio.world.info.start_region.contains(outcome.start_m)  # over the opening
    assert np.linalg.norm(outcome.start_m[:2] - center[:2]) > 0.012  # off its middle


def replay(page, studio, step, label: str) -> None:
    n = len(studio.state.outcomes)
    click(page, "button", "Replay", exact=True)
    page.get_by_text("Replaying the learned motion").first.wait_for(timeout=TIMEOUT_MS)
    wait_for(lambda: len(studio.state.outcomes) > n, 600, what="the replay to end")
    page.get_by_text("SUCCESS").first.wait_for(timeout=TIMEOUT_MS)
    outcome = studio.state.outcomes[-1]
    assert outcome.success and not outcome.stiff, outcome.message
    step(label, show="SUCCESS")


def change_to_the_valley(page, studio, step) -> None:
    """The scene picker, the dialog (the funnel's demonstrations are not saved under a name),
    a new session: nothing of the funnel's stays."""
    old_folder = studio.state.store.folder.name
    page.get_by_text("World: scene, friction, pause").first.click(**CLICK)  # the folder
    page.get_by_role("combobox", name="Scene").click(**CLICK)
    page.get_by_role("option", name="valley", exact=True).click(**CLICK)
    page.get_by_text("Start a new session?").first.wait_for(timeout=TIMEOUT_MS)
    assert studio.world.name == "funnel"  # nothing changed before the answer
    step("asked before the valley")
    page.get_by_role("button", name="New session on valley").click(**CLICK)
    wait_for(lambda: studio.world.name == "valley", 240, what="the valley")
    page.get_by_text("World: scene, friction, pause").first.click(**CLICK)  # closed again
    for tab, texts in (("Replay", ["No replay yet."]), ("Sessions", [old_folder]),
                       ("Learn", ["Learn from the kept demonstrations",
                                  "Learn first, then download"]),
                       ("Teach", ["No demonstrations yet."])):  # what each tab shows now
        click(page, "tab", tab)
        for text in texts:
            page.get_by_text(text).first.wait_for(timeout=TIMEOUT_MS)
    s = studio.state
    assert len(s.store) == 0 and s.spec is None and not s.outcomes
    assert not studio.overlays.spec.direction._handle.visible  # the funnel's d arrow
    assert not np.any(studio.gui.teach.force_plot.data[-1])  # nor its last wrist force
    step("a new session on the valley", show="No demonstrations yet.")


def teach_the_valley(page, studio, step) -> None:
    """Three demonstrations from either side of the groove (the plates across x), Learn, and
    Replay from the default start."""
    cam = next(iter(studio.server.get_clients().values())).camera  # aimed at the valley
    drag_hand(page, studio, cam, 0, OFFSET_M)  # over one plate
    for i, (dx, dy) in enumerate([(-2, 0), (2, 1), (0, 0)]):
        teach_one(page, studio, cam, step, f"valley demo {i + 1}", lift=i < 2)
        if i < 2:
            nudge(page, studio, 0, dx * OFFSET_M)
            if dy:
                nudge(page, studio, 1, dy * OFFSET_M)
    learn(page, studio, 3, 1)
    step("valley learned", show="θ =")
    click(page, "tab", "Replay")
    replay(page, studio, step, "valley replayed")


def test_a_new_user_teaches_downloads_changes_scene_and_teaches_again(page, studio, tmp_path):
    step = Steps(page)
    T0[0] = time.monotonic()
    client = next(iter(studio.server.get_clients().values()))
    wait_for(lambda: client.camera.image_height == HEIGHT, 240, what="the camera to report")
    scene = {"x": 0, "y": 160, "width": WIDTH - PANEL_PX, "height": HEIGHT - 160}  # no notice
    wait_for(lambda: canvas_is_drawn(page.screenshot(clip=scene, timeout=TIMEOUT_MS)), 120,
             interval_s=1.0, what="the scene to be drawn")
    at = readouts_at(page)
    panel_left = page.get_by_role("button", name="Reset arm").bounding_box()["x"]
    assert at["x"] + at["width"] < panel_left and at["y"] + at["height"] <= HEIGHT  # in view
    step("page open")
    cam = client.camera
    center = studio.world.hand_start()
    np.testing.assert_allclose(studio.world.tool_position()[:2], center[:2], atol=0.002)
    type_nudge_step(page, studio)
    no_click_is_lost(page, studio)

    teach_the_funnel(page, studio, cam, step)
    assert readouts_at(page) == at  # the panel scrolled; the readouts stayed
    learn(page, studio, 4, 2)
    step("funnel learned", show="θ =")
    download_spec_and_controllers(page, studio, tmp_path)
    step("downloaded", show="Downloaded comply-")
    download_session(page, studio, tmp_path)
    move_the_start_and_replay(page, studio, cam, step, center)

    change_to_the_valley(page, studio, step)
    teach_the_valley(page, studio, step)

    for what, xs in LATENCY.items():
        print(f"  latency {what}: median {1e3 * statistics.median(xs):.0f} ms, "
              f"max {1e3 * max(xs):.0f} ms (n={len(xs)})")
    print(f"  the journey took {time.monotonic() - T0[0]:.0f} s")
