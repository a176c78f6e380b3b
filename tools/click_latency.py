"""Where a click's time goes in headless Chromium: ``python tools/click_latency.py``.

For the Teach tab's **+x** nudge (a button) and **X-ray fixture** (a checkbox) it prints, per
click, how long the click call took and when the studio's state changed, both from the call's
start: once with Playwright's locator click (found, scrolled into view and hit-tested in the
page, as the journey test clicks) and once with a bare ``page.mouse.click`` at the element's
box, read beforehand. The difference between the call's end and the change is the studio's own
share (the message over the websocket, the loop's tick); the rest is the browser's and
Playwright's. Issue 25 item 7; the figures are in docs/studio.md.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

if __package__ in (None, ""):  # run as ``python tools/NAME.py``: import from this checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tools.browser import browser_page, chromium_available, wait_for  # noqa: E402

CLICK = dict(timeout=300_000, no_wait_after=True, force=True)  # as the journey test clicks


def timed_click(page, locator, how: str, changed) -> tuple[float, float]:
    """[s] the click call's duration and the time to ``changed()``, from the call's start."""
    box = locator.bounding_box() if how == "mouse" else None
    t0 = time.perf_counter()
    if box is None:
        locator.click(**CLICK)
    else:
        page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    t1 = time.perf_counter()
    wait_for(changed, 60, interval_s=0.005, what="the studio's state to change")
    return t1 - t0, time.perf_counter() - t0


def main(clicks: int = 4) -> int:
    from app.studio import Studio

    if not chromium_available():
        print("click_latency: /usr/bin/chromium is missing", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        studio = Studio(port=0, sessions_dir=Path(tmp), examples_dir=None)
        try:
            with browser_page(studio.url, 960, 600) as page:
                page.get_by_text("How to teach").first.wait_for(timeout=300_000)
                time.sleep(5.0)  # the scene fades in
                plus_x = page.get_by_role("button", name="+x", exact=True).first
                xray = page.get_by_role("checkbox", name="X-ray fixture").first
                for how in ("locator", "mouse"):
                    for _ in range(clicks):
                        a0 = studio.world.anchor()[0]
                        call, change = timed_click(page, plus_x, how,
                                                   lambda: studio.world.anchor()[0] > a0 + 1e-4)
                        print(f"+x     {how:7s}: click call {1e3 * call:6.0f} ms, "
                              f"state changed at {1e3 * change:6.0f} ms", flush=True)
                        time.sleep(1.0)
                    for _ in range(clicks):
                        want = not studio.state.xray
                        call, change = timed_click(page, xray, how,
                                                   lambda: studio.state.xray == want)
                        print(f"X-ray  {how:7s}: click call {1e3 * call:6.0f} ms, "
                              f"state changed at {1e3 * change:6.0f} ms", flush=True)
                        time.sleep(1.0)
        finally:
            studio.stop()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
