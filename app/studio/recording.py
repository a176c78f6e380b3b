"""Recording a demonstration on the live world (loop thread): Record starts the simulator's
recorder, Stop saves the demonstration into the working session the moment it ends and says what
it was (good, no contact, no sliding, did not reach the goal) and what to do next, and a Re-run
anchor path plays a recorded hand path back through the spring, one step at a time.

The Teach tab's handlers start and stop it; the studio's loop calls :func:`before_physics_step`
before every physics step and :func:`finish_recording` when the world is reset or replaced (a
recording under way is saved first, never lost). While it records, the samples are also written
as they come into a journal (:mod:`app.studio.journal`; the loop calls :func:`flush_journal`
every tick, which writes every :data:`~app.studio.journal.FLUSH_EVERY_S`), removed once Stop has
saved the demonstration: a studio killed mid-recording leaves it, and the next one offers it
back (:mod:`app.studio.recovery`).
"""

from __future__ import annotations

import time

import numpy as np

from learner.errors import WriteError
from scenes.frames import quat_wxyz_to_mat
from scenes.sim import RECORDED

from . import hand_moves, phase_marks
from .journal import FLUSH_EVERY_S, Journal
from .port import StudioPort
from .session_list import refresh_session_list
from .state import Panel, Recording
from .verdict import NO_CONTACT, NO_SLIDING, NOT_REACHED, DemoVerdict

GOOD_ENOUGH = 4  # good kept demonstrations before the hint says: Learn


def stop_hint(name: str, v: DemoVerdict, n_good: int) -> str:
    """What the Teach tab says after Stop: the verdict of ``name`` and what to do next."""
    r = v.report
    if v.verdict == NO_CONTACT:
        return (f"**{name}: no contact**, it never pushed into the fixture (not kept). Record "
                "again and drag the hand down until the readout says **in contact**.")
    if v.verdict == NO_SLIDING:
        return (f"**{name}: no sliding**, the tool moved {1e3 * r.path_length_m:.0f} mm in "
                "contact (not kept). Start over the opening but off its middle and push down, so "
                "that the tip slides along a wall to the bottom.")
    rest = (f" The {r.rest_end_s:.1f} s of rest before Stop are left out." if
            r.rest_end_s >= 0.5 else "")
    if v.verdict == NOT_REACHED:
        return (f"**{name}: did not reach the goal**: it ended {1e3 * v.goal_distance_m:.0f} mm "
                "from it, stuck on the way (kept). Pull the hand further down (a stronger push), "
                "or tick **X-ray fixture** to see the tip; discard it if it stays stuck." + rest)
    head = f"**{name} is good**: slid at {1e3 * r.sliding_speed_m_per_s:.0f} mm/s.{rest} "
    if n_good >= GOOD_ENOUGH:
        return head + (f"{n_good} good ones kept: open the **Learn** tab and press **Learn** "
                       "(or teach more).")
    return head + (f"{n_good} of {GOOD_ENOUGH} good ones: lift the hand (drag the blue arrow "
                   "up), move it over another part of the opening, **Record** again.")


def start_recording(studio: StudioPort, name: str, meta: dict) -> None:
    w, s = studio.world, studio.state
    # ``scene``: the scene it is recorded on, which a session load checks (one scene a session)
    s.recording = Recording(name, dict(w.scene_dict(), scene=w.name, **w.grip_meta(), **meta,
                                       source="studio"))
    w.start_recording()
    s.teach_message = f"**● Recording {name}…**"
    studio.overlays.trail.hide()
    s.dirty.add(Panel.TEACH)
    columns = [(k, int(np.prod(w.recorded(k).shape[1:], dtype=int))) for k in RECORDED]
    session = s.store.folder.name if s.store.folder is not None else None
    try:
        s.journal = Journal.create(studio.sessions_dir, name, s.recording.meta, w.scene_dict(),
                                   session, columns)
    except WriteError as exc:
        s.journal = None
        studio.notify("Recording", f"{exc}: the recording is kept in memory only until Stop",
                      error=True)


def flush_journal(studio: StudioPort) -> None:
    """Write the samples recorded since the last write into the journal, every FLUSH_EVERY_S
    (the loop, each tick). A write that fails (a full disk) ends the journal, with one
    notification; the recording goes on in memory."""
    j = studio.state.journal
    if j is None or j.broken or time.monotonic() - j.last_flush_s < FLUSH_EVERY_S:
        return
    w = studio.world
    try:
        j.append({k: w.recorded(k, j.written) for k, _ in j.columns})
    except OSError as exc:
        j.broken = True
        studio.notify("Recording", f"{j.path}: cannot write the recording's journal "
                      f"({exc.strerror or exc}); it is kept in memory only until Stop",
                      error=True)


def finish_recording(studio: StudioPort) -> None:
    """Stop the recording under way and save it into the working session (unless too short)."""
    s = studio.state
    rec, rerun, s.recording, s.rerun = s.recording, s.rerun, None, None
    s.dirty.add(Panel.TEACH)
    if rerun is not None:  # the recorded path let go of the arm: the hand takes it again
        hand_moves.follow_tool(studio)
    if rec is None:
        return
    demo = studio.world.stop_recording(rec.name, rec.meta)
    journal, s.journal = s.journal, None
    if demo is None:
        s.teach_message = "Too short: nothing recorded."
        if journal is not None:
            journal.close(remove=True)
        return
    try:
        i = s.store.add(demo, kept=None)  # saved to disk now; unkept if no contact or sliding
    except BaseException:  # not saved (a full disk): the journal stays, offered at the next start
        if journal is not None:
            journal.close(remove=False)
        raise
    if journal is not None:  # saved: the journal goes
        journal.close(remove=True)
    v = s.store.verdicts[i]
    n_good = sum(1 for k, vd in zip(s.store.kept, s.store.verdicts) if k and vd.verdict == "good")
    s.teach_message = (f"Saved {demo.name} ({demo.duration:.1f} s, "
                       f"{int(s.store.masks[i].sum())} samples in contact).  \n"
                       + stop_hint(demo.name, v, n_good))
    s.selected_demo = demo.name
    refresh_session_list(studio)  # the working session appears there
    phase_marks.start(studio)  # a multi-phase scene: its phases, found off the loop


def before_physics_step(studio: StudioPort) -> None:
    """Re-run of a recorded anchor path: set the anchor for the current time; at its end, save."""
    rerun = studio.state.rerun
    if rerun is None:
        return
    tau = studio.world.time - rerun.t0_s
    if tau > rerun.t_s[-1]:
        finish_recording(studio)
        return
    a = np.array([np.interp(tau, rerun.t_s, rerun.anchor_m[:, k]) for k in range(3)])
    studio.world.set_anchor(a)
    if rerun.anchor_wxyz is not None:  # the sample in force at tau, as the recording held it
        i = max(int(np.searchsorted(rerun.t_s, tau, side="right")) - 1, 0)
        studio.world.set_orientation_anchor(quat_wxyz_to_mat(rerun.anchor_wxyz[i]))
