"""A download, sent to the tab that asked (every tab when asked from Python), that says what
happened: the panel's line tells the result of *this* download, and any failure is one
notification that says what to do (issue 25: a download that did nothing showed nothing, and the
previous download's line stayed on screen as if current).

The studio's three downloads go through :func:`offer`: the learned spec as JSON and as a robot
controller's zip (the Learn tab's export block), the session zip (the Sessions tab).
"""

from __future__ import annotations

import traceback
from typing import Callable

from learner.errors import ComplyError

from .port import StudioPort

#: What a download makes: (file name, its bytes, the line the panel shows once it is sent).
Made = tuple[str, bytes, str]


def send(studio: StudioPort, client, filename: str, data: bytes) -> None:
    """``data`` as the download ``filename`` to ``client`` (to every tab when None). A tab that
    closed meanwhile is skipped; when every tab asked failed: ComplyError (press again)."""
    clients = [client] if client is not None else studio.clients()
    failed = 0
    for c in clients:
        try:
            c.send_file_download(filename, data, save_immediately=True)
        except Exception:  # the tab closed meanwhile
            failed += 1
    if clients and failed == len(clients):
        raise ComplyError(f"{filename}: the tab closed before the download reached it; "
                          "press the button again")


def offer(studio: StudioPort, client, what: str, make: Callable[[], Made],
          status: Callable[[str], None]) -> bytes:
    """Make ``what`` and send it; ``status(line)`` gets the panel's line either way. A user's
    mistake (ComplyError: nothing learned yet, a missing package) goes on as that one line; any
    other failure (the disk, a bug) becomes one line too, and its traceback goes to the log."""
    try:
        filename, data, done = make()
        send(studio, client, filename, data)
    except ComplyError as exc:
        status(f"**Not downloaded**: {exc}")
        raise
    except Exception as exc:  # not the user's doing: say so, keep serving
        traceback.print_exc()
        line = (f"{what}: not downloaded ({type(exc).__name__}: {exc}); nothing was changed. "
                "Press again; if it fails again, the studio's log has the details")
        status(f"**Not downloaded**: {line}")
        raise ComplyError(line) from None
    status(done)
    return data
