"""A screenshot of the studio in headless Chromium: ``python tools/screenshot.py static/studio.png``.

By default the studio is shown after a learn: it loads the shipped example session of the funnel
(or, when none is shipped, teaches a few demonstrations with the scripted hand), learns, ticks
X-ray fixture (the learned arrows meet inside the funnel), and shoots the page with θ, the
warnings and the learned arrows on screen. ``--plain`` shoots the studio as it opens (``--scene NAME`` on that scene, e.g. ``peg-in-hole``
with the hand's rotation rings). Runs the
studio on a free loopback port and stops it afterwards.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

if __package__ in (None, ""):  # run as ``python tools/NAME.py``: import from this checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tools.browser import browser_page, chromium_available, wait_for  # noqa: E402


def scripted_demos(studio, n: int = 4) -> None:
    """Teach ``n`` demonstrations by moving the hand along a scripted path (through the loop)."""
    from tools.autoteach import teach_demo

    for i in range(n):
        teach_demo(studio, i, n)


def prepare_learned(studio) -> None:
    """Load the funnel example (or teach a few demonstrations), then press Learn."""
    labels = studio.state.session_labels
    example = next((lab for lab in labels if "funnel" in lab and "tilt" not in lab), None)
    if example is not None:
        studio.gui.sessions.saved.value = example
        studio.gui.sessions.load.value = True  # a click
        wait_for(lambda: len(studio.state.store) > 0, 60.0, what="the session to load")
    else:
        scripted_demos(studio)
    studio.gui.learn.learn.value = True  # a click
    wait_for(lambda: studio.state.spec is not None, 60.0, what="the studio to learn")


def main(argv: list[str] | None = None) -> int:
    from app.studio import Studio

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out", nargs="?", default="static/studio.png")
    p.add_argument("--plain", action="store_true", help="the studio as it opens, before a learn")
    p.add_argument("--scene", default=None, help="with --plain: open on this scene")
    p.add_argument("--tab", default="Learn", help="control-panel tab to show (default Learn)")
    p.add_argument("--width", type=int, default=1400)
    p.add_argument("--height", type=int, default=900)
    args = p.parse_args(argv)
    if args.scene is not None and not args.plain:
        p.error("--scene: only with --plain (the learned picture loads the funnel's example)")
    if not chromium_available():
        print("screenshot: /usr/bin/chromium is missing (apt-get install -y chromium)",
              file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        scene = {} if args.scene is None else {"scene": args.scene}
        studio = Studio(port=0, sessions_dir=Path(tmp), **scene)
        try:
            with browser_page(studio.url, args.width, args.height) as page:
                page.set_default_timeout(300_000)  # a loaded machine draws <1 frame/s
                page.get_by_text("Comply").first.wait_for(timeout=300_000)
                if not args.plain:
                    prepare_learned(studio)
                    studio.gui.world.xray.value = True  # a click: see the arrows inside
                    page.get_by_role("tab", name=args.tab).click()
                    page.get_by_text("θ =").first.wait_for(timeout=300_000)
                close = page.locator("button.mantine-Notification-closeButton")
                for i in range(close.count()):  # the "software WebGL" notice
                    close.nth(i).dispatch_event("click")
                time.sleep(4.0)  # the scene fades in; let SwiftShader draw the final state
                Path(args.out).parent.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=args.out)
        finally:
            studio.stop()
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
