"""End to end in real headless Chromium (Debian's, through Playwright's ``executable_path``).

One studio (its own loop running, port 0) and one browser serve the whole module; the tests run in
order: the page draws, a real mouse drag moves the arm and records a demonstration, Learn shows θ,
Replay shows an outcome, the exported zip is accepted by ``comply learn``, a bad upload is one
notification. Waits are for page text or studio state, never fixed sleeps.

Run: ``python3 -m pytest -m browser tests/test_studio_browser.py`` (CI=true: never skipped).
"""

from __future__ import annotations

import os
import time
import zipfile
from urllib.parse import urlparse

import numpy as np
import pytest

from tools.browser import CHROMIUM_FLAGS, CHROMIUM, canvas_is_drawn, chromium_available, project
from tools.browser import wait_for

pytestmark = pytest.mark.browser

if not chromium_available() and not os.environ.get("CI"):
    pytest.skip(f"{CHROMIUM} is missing (apt-get install -y chromium); CI never skips",
                allow_module_level=True)

TIMEOUT_MS = 60_000


@pytest.fixture(scope="module")
def studio(tmp_path_factory):
    from app.studio import Studio

    s = Studio(port=0, sessions_dir=tmp_path_factory.mktemp("sessions"), examples_dir=None)
    yield s
    s.stop()


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=list(CHROMIUM_FLAGS))
        yield b
        b.close()


@pytest.fixture(scope="module")
def page(browser, studio):
    context = browser.new_context(viewport={"width": 820, "height": 560}, accept_downloads=True)
    pg = context.new_page()
    pg.set_default_timeout(TIMEOUT_MS)  # every wait and click: a loaded machine is slow
    pg.requests = []  # every URL the page asks for
    pg.on("request", lambda r: pg.requests.append(r.url))
    pg.goto(studio.url)
    pg.get_by_text("Comply").first.wait_for(timeout=TIMEOUT_MS)
    wait_for(lambda: len(studio.server.get_clients()) >= 1, 30, what="the tab to connect")
    yield pg
    context.close()


def press(page, role: str, name: str, exact: bool = False) -> None:
    """Click a GUI element by its role and name. A DOM click (no mouse travel): on a software
    renderer a full mouse click waits seconds for the page to settle; the drag test below uses the
    real mouse."""
    loc = page.get_by_role(role, name=name, exact=exact)
    if role == "tab":  # Mantine's tabs switch on a real pointer click
        loc.click()
    else:
        loc.dispatch_event("click")


def the_client(studio):
    return list(studio.server.get_clients().values())[0]


def test_the_page_draws_and_calls_nothing_outside(page, studio):
    wait_for(lambda: studio.state.frames_drawn > 30, 30, what="frames")
    client = the_client(studio)
    wait_for(lambda: client.camera.image_height > 0, 30, what="the camera to report")
    deadline = time.monotonic() + 30
    shot = page.screenshot()
    while not canvas_is_drawn(shot) and time.monotonic() < deadline:
        shot = page.screenshot()
    assert canvas_is_drawn(shot), "the screenshot is blank"
    hosts = {urlparse(u).hostname for u in page.requests if urlparse(u).scheme in ("http", "https",
                                                                                   "ws", "wss")}
    assert hosts <= {"127.0.0.1", "localhost"}, hosts
    assert page.get_by_role("button", name="Share").count() == 0


def test_a_real_mouse_drag_moves_the_arm_and_records_a_demonstration(page, studio):
    press(page, "button", "Record")
    page.get_by_text("Recording").first.wait_for(timeout=TIMEOUT_MS)
    client = the_client(studio)
    cam = client.camera
    hand = np.array(studio.hand.gizmo.position, dtype=float)
    tool_before = studio.world.tool_position()
    from app.studio.hand import HAND_GIZMO_SCALE

    # 60% along the gizmo's z arrow, which points up along the pen (app.studio.hand)
    grip = hand + np.array([0.0, 0.0, 0.6 * HAND_GIZMO_SCALE])
    u0, v0 = project(cam, grip)
    u1, v1 = project(cam, grip + np.array([0.0, 0.0, -0.12]))
    page.mouse.move(u0, v0)
    page.mouse.down()
    for k in range(1, 11):
        s = k / 10
        page.mouse.move(u0 + s * (u1 - u0), v0 + s * (v1 - v0))
    page.mouse.up()
    wait_for(lambda: studio.hand.gizmo.position[2] < hand[2] - 0.03, 20,
             what="the gizmo to follow the mouse")
    wait_for(lambda: studio.world.tool_position()[2] < tool_before[2] - 0.02, 20,
             what="the arm to follow the spring")
    press(page, "button", "Stop")
    page.get_by_text("Saved demo01").first.wait_for(timeout=TIMEOUT_MS)
    assert len(studio.state.store) == 1
    assert (studio.state.store.folder / "session.json").exists()  # saved the moment it ended


def test_learn_shows_theta(page, studio):
    from learner.synthetic import funnel_demo

    rng = np.random.default_rng(1)
    for i in range(4):  # a few more demonstrations, as if taught in an earlier session
        studio.state.store.add(funnel_demo(rng, azimuth=np.pi * i / 2).with_name(f"syn{i}"))
    press(page, "tab", "Learn")
    press(page, "button", "Learn")
    page.get_by_text("θ =").first.wait_for(timeout=TIMEOUT_MS)
    page.get_by_text("compliant axes").first.wait_for(timeout=TIMEOUT_MS)
    assert studio.state.spec is not None


def test_replay_shows_an_outcome(page, studio):
    press(page, "tab", "Replay")
    press(page, "button", "Replay", exact=True)
    page.get_by_text("Replaying").first.wait_for(timeout=TIMEOUT_MS)
    page.get_by_text("replays succeeded").first.wait_for(timeout=120_000)
    # the outcome's own block (the readouts above also say "mm from the goal")
    text = page.get_by_text("replays succeeded").first.inner_text()
    assert "SUCCESS" in text or "FAILURE" in text, text


def test_the_exported_zip_is_accepted_by_comply_learn(page, studio, tmp_path):
    from app.cli import main

    press(page, "tab", "Sessions")
    with page.expect_download(timeout=TIMEOUT_MS) as info:
        press(page, "button", "Export zip")
    path = tmp_path / info.value.suggested_filename
    info.value.save_as(path)
    assert path.suffix == ".zip"
    folder = tmp_path / "unpacked"
    zipfile.ZipFile(path).extractall(folder)
    assert {"session.json", "spec.json", "recording.rrd"} <= set(os.listdir(folder))
    assert main(["learn", str(folder)]) == 0  # unpacked
    assert main(["learn", str(path)]) == 0  # and the zip itself


def test_a_bad_upload_is_one_clear_notification(page, studio, tmp_path):
    before = [d.name for d in studio.state.store.demos]
    bad = tmp_path / "broken.zip"
    bad.write_bytes(b"this is not a zip")
    with page.expect_file_chooser(timeout=TIMEOUT_MS) as fc:
        page.get_by_role("button", name="Import zip").click()
    fc.value.set_files(str(bad))
    page.get_by_text("not a zip file").first.wait_for(timeout=TIMEOUT_MS)
    assert [d.name for d in studio.state.store.demos] == before


def test_a_second_tab_sees_the_same_studio_and_closing_it_loses_nothing(browser, page, studio):
    n_demos = len(studio.state.store)
    context = browser.new_context(viewport={"width": 640, "height": 480})
    second = context.new_page()
    second.goto(studio.url)
    # the state is shared: the new tab's Teach panel shows the demonstration recorded above
    second.get_by_text("Saved demo01").first.wait_for(timeout=TIMEOUT_MS)
    wait_for(lambda: len(studio.server.get_clients()) == 2, 30, what="two tabs")
    context.close()
    wait_for(lambda: len(studio.server.get_clients()) == 1, 30, what="the tab to close")
    assert len(studio.state.store) == n_demos and studio.state.spec is not None
    assert studio.hand.driver is None  # nobody holds the hand
