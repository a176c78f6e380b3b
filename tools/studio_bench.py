"""Speed of the studio while serving: ``python tools/studio_bench.py [--seconds 10]``.

Prints figures (it is a benchmark, not a timed test):

- **drag-to-motion latency** on loopback: a real mouse drag on the hand gizmo in headless
  Chromium; for each small mouse step, the time from the step's input event until (a) the server
  has the new anchor, (b) the simulated tool has moved 1 mm, (c) the tab has received the next
  scene update after that (what the user sees, minus the page's own draw time). Also the same
  chain without a browser (intent -> anchor -> tool moved), the studio's own share.
- **scene update rate with two tabs open**: websocket messages per second each tab receives
  (viser sends one message per update window, so this is the scene's frame rate as delivered).
- **real-time factor** of the physics while serving both tabs: simulated seconds per wall second.

Everything runs on this machine: the studio's loop, viser, and Chromium's software renderer share
the same cores, as they would on a laptop.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as ``python tools/NAME.py``: import from this checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tools.browser import (CHROMIUM, CHROMIUM_FLAGS, chromium_available, project,  # noqa: E402
                           wait_for)
from app.studio.intents import HandMove, Intent, Kind, vec3  # noqa: E402


def _percentiles(xs) -> str:
    if not xs:
        return "n/a"
    xs = sorted(xs)
    p = lambda q: xs[min(len(xs) - 1, int(q * len(xs)))]  # noqa: E731
    return (f"median {statistics.median(xs) * 1e3:6.1f} ms · p90 {p(0.9) * 1e3:6.1f} ms · "
            f"max {xs[-1] * 1e3:6.1f} ms  (n={len(xs)})")


def python_latency(studio, n: int = 20) -> tuple[list[float], list[float]]:
    """Intent -> anchor applied, intent -> tool moved 1 mm, with the studio's loop running."""
    t_anchor, t_move = [], []
    for k in range(n):
        x0 = studio.world.tool_position()
        target = x0 + np.array([0.0, 0.0, -0.01 if k % 2 == 0 else 0.01])
        t0 = time.perf_counter()
        studio.submit(Intent(Kind.ANCHOR, HandMove(vec3(target))))
        wait_for(lambda: np.allclose(studio.world.spring.anchor, target), 5, 0.0005)
        t_anchor.append(time.perf_counter() - t0)
        wait_for(lambda: np.linalg.norm(studio.world.tool_position() - x0) > 1e-3, 5, 0.0005)
        t_move.append(time.perf_counter() - t0)
        time.sleep(0.5)  # from rest: the next step starts with the arm still
    return t_anchor, t_move


class Watcher:
    """Polls the studio at ~2 kHz in a thread: when did the anchor / the tool last change?"""

    def __init__(self, studio):
        self.studio = studio
        self.events: list[tuple[str, float]] = []
        self.track: list[tuple[float, np.ndarray]] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        s = self.studio
        g_last = np.array(s.hand.gizmo.position, dtype=float)
        while not self._stop.is_set():
            g = np.array(s.hand.gizmo.position, dtype=float)
            if np.linalg.norm(g - g_last) > 1e-5:
                self.events.append(("anchor", time.perf_counter()))
                g_last = g
            self.track.append((time.perf_counter(), s.world.tool_position()))
            time.sleep(0.0005)

    def moved(self, t0: float, distance_m: float = 1e-3) -> float | None:
        """First time after ``t0`` that the tool is ``distance_m`` from where it was at ``t0``."""
        track = list(self.track)
        ref = next((x for t, x in track if t >= t0), None)
        if ref is None:
            return None
        return next((t for t, x in track if t > t0 and np.linalg.norm(x - ref) > distance_m),
                    None)

    def first(self, kind: str, after: float) -> float | None:
        return next((t for k, t in list(self.events) if k == kind and t > after), None)

    def stop(self) -> None:
        self._stop.set()


def browser_latency(page, studio, frames: list[float], n_steps: int = 10):
    """Real mouse steps on the gizmo's z arrow; latencies [s] from each step's input event to
    the server's anchor, to the tool moving 1 mm, to the tab's next scene update after that."""
    client = max(studio.server.get_clients().values(), key=lambda c: c.client_id)
    from app.studio.hand import HAND_GIZMO_SCALE

    hand = np.array(studio.hand.gizmo.position, dtype=float)
    grip = hand + np.array([0.0, 0.0, 0.6 * HAND_GIZMO_SCALE])  # the z arrow, up along the pen
    u0, v0 = project(client.camera, grip)
    u1, v1 = project(client.camera, grip + np.array([0.0, 0.0, -0.10]))
    watcher = Watcher(studio)
    page.mouse.move(u0, v0)
    page.mouse.down()
    a_lat, m_lat, f_lat = [], [], []
    for k in range(1, n_steps + 1):
        s = k / n_steps
        t0 = time.perf_counter()
        page.mouse.move(u0 + s * (u1 - u0), v0 + s * (v1 - v0))
        deadline = time.perf_counter() + 5.0
        while time.perf_counter() < deadline:
            page.wait_for_timeout(5)  # pumps the page's websocket events into ``frames``
            ta, tm = watcher.first("anchor", t0), watcher.moved(t0)
            tf = next((t for t in frames if tm is not None and t > tm), None)
            if ta is not None and tm is not None and tf is not None:
                a_lat.append(ta - t0)
                m_lat.append(tm - t0)
                f_lat.append(tf - t0)
                break
        page.wait_for_timeout(800)  # let the tool settle: the next step starts from rest
    page.mouse.up()
    watcher.stop()
    return a_lat, m_lat, f_lat


def circle_hand(studio, stop: threading.Event, radius_m: float = 0.03, hz: float = 0.5) -> None:
    """Move the hand in a horizontal circle so that the scene changes every frame."""
    c = studio.world.tool_position() + np.array([0.0, 0.0, 0.05])
    t0 = time.perf_counter()
    while not stop.is_set():
        a = 2 * np.pi * hz * (time.perf_counter() - t0)
        studio.submit(Intent(Kind.ANCHOR, HandMove(vec3(
            c + radius_m * np.array([np.cos(a), np.sin(a), 0.0])))))
        time.sleep(0.01)


def main(argv: list[str] | None = None) -> int:
    from playwright.sync_api import sync_playwright

    from app.studio import Studio

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=10.0, help="measuring window for rates")
    args = p.parse_args(argv)
    if not chromium_available():
        print(f"studio_bench: {CHROMIUM} is missing", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        studio = Studio(port=0, sessions_dir=Path(tmp), examples_dir=None)
        try:
            print("studio: python-side drag-to-motion (intent -> anchor -> tool moved 1 mm)")
            t_a, t_m = python_latency(studio)
            print(f"  anchor applied   {_percentiles(t_a)}")
            print(f"  tool moved 1 mm  {_percentiles(t_m)}")
            with sync_playwright() as pw:
                browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True,
                                             args=list(CHROMIUM_FLAGS))
                frames: list[list[float]] = [[], []]
                pages = []
                for i in range(2):
                    page = browser.new_context(viewport={"width": 900, "height": 640}).new_page()
                    page.on("websocket", lambda ws, i=i: ws.on(
                        "framereceived", lambda _p, i=i: frames[i].append(time.perf_counter())))
                    page.goto(studio.url)
                    page.get_by_text("Comply").first.wait_for(timeout=60_000)
                    pages.append(page)
                wait_for(lambda: len(studio.server.get_clients()) >= 2, 30, what="two tabs")
                time.sleep(2.0)  # let both tabs finish loading the scene
                stop = threading.Event()
                mover = threading.Thread(target=circle_hand, args=(studio, stop), daemon=True)
                mover.start()
                time.sleep(1.0)
                sim0, w0, fr0 = (studio.state.sim_time_total_s, time.perf_counter(),
                                 studio.state.frames_drawn)
                while time.perf_counter() < w0 + args.seconds:
                    for pg in pages:  # pump both pages' events (the frame counters)
                        pg.wait_for_timeout(50)
                w1, sim1, fr1 = (time.perf_counter(), studio.state.sim_time_total_s,
                                 studio.state.frames_drawn)
                stop.set()
                mover.join()
                wall = w1 - w0
                rates = [sum(1 for t in f if w0 <= t <= w1) / wall for f in frames]
                rtf = (sim1 - sim0) / wall
                drawn = (fr1 - fr0) / wall
                print(f"two tabs open, the arm moving (hand in a circle), {wall:.1f} s window:")
                print(f"  scene frames drawn by the studio  {drawn:5.1f} /s")
                print(f"  scene updates received, tab 1     {rates[0]:5.1f} /s")
                print(f"  scene updates received, tab 2     {rates[1]:5.1f} /s")
                print(f"  physics real-time factor          {rtf:5.3f}")
                print("browser drag-to-motion (real mouse on the gizmo, tab 2; tab 1 closed):")
                pages[0].context.close()
                studio.submit(Intent(Kind.ANCHOR, HandMove(vec3(studio.world.tool_position()))))
                time.sleep(1.5)
                a_lat, m_lat, f_lat = browser_latency(pages[1], studio, frames[1])
                print(f"  mouse -> server anchor          {_percentiles(a_lat)}")
                print(f"  mouse -> tool moved 1 mm        {_percentiles(m_lat)}")
                print(f"  mouse -> tab receives update    {_percentiles(f_lat)}")
                browser.close()
        finally:
            studio.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
