"""A recording cut off by a crash, offered back: when the studio starts, every journal a killed
studio left in the sessions folder (:mod:`app.studio.journal`) is read back, and the first is
offered in a dialog shown in every tab (those open and those that open later) until one of them
answers: **Keep it** adds the demonstration to the session it was being recorded into (a new
working session when it was the session's first), judged as at Stop, and selects that session in
the Sessions tab's list (Load it to go on); **Discard it** removes the journal. Then the next one
is offered. At most :data:`app.studio.journal.FLUSH_EVERY_S` (and the tick under way) of the
recording is lost.

A journal too short to be a demonstration (what Stop calls "Too short") is removed quietly; one
that cannot be read is renamed ``.recording-XXXXXXXX.unreadable`` and left, with one line on
stderr, never offered and never deleted. While a journal is offered this studio holds its lock,
so a second studio on the same folder does not offer it too.

Intents: RECOVERY_ANSWER.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from pathlib import Path

from learner import Demonstration
from learner.errors import ComplyError

from .demo_store import claim_working_folder
from .intents import Intent, Kind, RecoveryAnswer
from .journal import left_behind, read_journal
from .port import StudioPort
from .session_list import is_session, refresh_session_list
from .state import Panel
from .verdict import judge_demo
from .world_link import MIN_DEMO_SAMPLES

TITLE = "A recording was cut off"


@dataclass
class Offer:
    """One recording cut off, offered back (holding its journal's lock in ``fd``)."""

    path: Path
    fd: int
    header: dict
    demo: Demonstration
    dialog: object = None  # the viser modal showing it, while shown


def find_offers(studio: StudioPort) -> list[Offer]:
    """Read every journal left behind (module docstring); the ones to offer, oldest first."""
    offers = []
    for path, fd in left_behind(studio.sessions_dir):
        try:
            header, demo = read_journal(path, studio.limits)
        except ComplyError as exc:  # never offered, never deleted
            path.rename(path.with_suffix(".unreadable"))
            print(f"comply studio: {path}: {exc}; left as .unreadable", file=sys.stderr)
            os.close(fd)
            continue
        if demo is None or demo.n_samples < MIN_DEMO_SAMPLES:  # Stop's "Too short"
            path.unlink(missing_ok=True)
            os.close(fd)
            continue
        offers.append(Offer(path, fd, header, demo))
    return offers


def offer_left_behind(studio: StudioPort) -> None:
    """When the studio starts: find the recordings cut off and offer the first."""
    studio.state.recovery = find_offers(studio)
    _show_first(studio)


def _show_first(studio: StudioPort) -> None:
    offers = studio.state.recovery
    if not offers:
        return
    offer, gui, submit = offers[0], studio.server_gui, studio.submit
    d, h = offer.demo, offer.header
    where = f"its session `{h['session']}`" if h.get("session") else "a new working session"

    def answer(keep: bool):
        return lambda e: submit(Intent(Kind.RECOVERY_ANSWER,
                                       RecoveryAnswer(offer.path.name, keep), e.client))
    offer.dialog = gui.add_modal(TITLE)
    with offer.dialog:
        gui.add_markdown(
            f"**{d.name}** ({d.duration:.1f} s, {d.n_samples} samples, scene "
            f"`{h['scene'].get('name', '?')}`) was being recorded when the studio stopped "
            f"(recording started {h.get('started', '?')}). Keep it (it goes into {where}, "
            "judged as at Stop), or discard it?")
        gui.add_button("Keep it", color="green").on_click(answer(True))
        gui.add_button("Discard it", color="red").on_click(answer(False))


def keep(studio: StudioPort, offer: Offer) -> Path:
    """Add the demonstration to the session it was recorded into (or a new working one)."""
    from learner.formats.session import append_demonstration

    h, d = offer.header, offer.demo
    named = h.get("session")
    folder = studio.sessions_dir / named if isinstance(named, str) and named and \
        "/" not in named and not named.startswith(".") else None
    if folder is None or not is_session(folder):
        folder = claim_working_folder(studio.sessions_dir)
    verdict = judge_demo(d, h["scene"])
    append_demonstration(folder, d, kept=verdict.keep_by_default, scene=h["scene"])
    return folder


def on_recovery_answer(studio: StudioPort, intent: Intent) -> None:
    p: RecoveryAnswer = intent.payload
    s = studio.state
    offers = s.recovery or []
    if not offers or offers[0].path.name != p.journal:  # answered already (another tab)
        return
    offer = offers[0]
    if p.keep:
        folder = keep(studio, offer)  # WriteError: offered again below
    offers.pop(0)
    try:
        offer.dialog.close()
    except Exception:  # pragma: no cover (a dialog already gone)
        pass
    offer.path.unlink(missing_ok=True)
    os.close(offer.fd)
    if p.keep:
        refresh_session_list(studio, select=folder.name)
        s.sessions_message = (f"Kept the cut-off recording {offer.demo.name} in `{folder.name}`:"
                              " Load it to go on.")
        s.dirty.add(Panel.SESSIONS)
        studio.notify("Kept", f"{offer.demo.name} ({offer.demo.duration:.1f} s) is in the "
                      f"session {folder.name}: Load it in the Sessions tab to go on",
                      client=intent.client)
    else:
        studio.notify("Discarded", f"the cut-off recording {offer.demo.name}",
                      client=intent.client)
    _show_first(studio)


HANDLERS = {Kind.RECOVERY_ANSWER: on_recovery_answer}
