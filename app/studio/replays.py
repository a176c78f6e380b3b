"""The replays' life on the loop thread: one on the live world judged when its
:class:`scenes.replay.ReplayRun` is done (:func:`finish`) or ended without an outcome
(:func:`stop`), a batch from random starts collected as its replays finish (:func:`poll_batch`),
the outcomes forgotten with their world or session (:func:`clear`), the start gizmo put back
for a new world (:func:`reset_start`).

The Replay tab's handlers start replays; the studio's loop ticks the live one and calls these.
Every outcome is labelled from the settings of the click that started it.
"""

from __future__ import annotations

import numpy as np

from scenes.frames import tool_rotation_from_rpy

from . import hand_moves
from .orientation import GIZMO_WXYZ, tilt_deg
from .port import StudioPort
from .state import Panel, ReplayOutcome


def finish(studio: StudioPort) -> None:
    """The running replay has settled or timed out: judge it (:meth:`scenes.replay.ReplayRun.
    result`), record its outcome with the settings that started it, give the arm back to the
    spring where it stands."""
    s, w = studio.state, studio.world
    active, s.replay, s.replay_note = s.replay, None, None
    r = active.run.result()
    w.end_replay()
    why = "settled" if r.settled else f"time limit {active.run.max_duration:.0f} s"
    tilted = ("" if r.start_rpy_deg is None else
              f"; tilt {tilt_deg(tool_rotation_from_rpy(r.start_rpy_deg)):.1f}° at the start, "
              f"{r.final_tilt_deg:.1f}° at the end, peak torque {r.max_tip_torque:.2f} N·m"
              + (", 6-D spec" if getattr(studio.state.spec, "dof", 3) == 6 else
                 ", 3-D spec: the orientation held stiffly"))
    phase = "" if r.phase is None else f", ended in phase {r.phase} of {r.n_phases}"
    s.outcomes.append(ReplayOutcome(
        r.success, active.settings.stiff,
        f"{r.goal_distance * 1000:.1f} mm from the goal after {r.duration:.1f} s ({why}"
        f"{phase})" + tilted,
        np.array(active.settings.start_m), r.trajectory))
    hand_moves.follow_tool(studio)
    s.dirty.add(Panel.REPLAY)


def reset_start(studio: StudioPort) -> None:
    """A new world: the start gizmo at its default start, pointing down, with its rings only on
    a rotational scene."""
    g, s = studio.start_gizmo, studio.state
    g.position = studio.world.default_start()
    g.wxyz = GIZMO_WXYZ
    g.disable_rotations = not studio.world.info.rotational
    s.start_rpy_deg = (0.0, 0.0, 0.0) if studio.world.info.rotational else None
    s.dirty.add(Panel.REPLAY)


def stop(studio: StudioPort, why: str | None = None) -> None:
    """End the replay under way without an outcome (the arm was reset, the world rebuilt, the
    physics blew up); ``why`` is shown in the tab."""
    s = studio.state
    if s.replay is None:
        return
    s.replay = None
    s.replay_note = None if why is None else f"Replay stopped: {why}"
    if studio.world.replaying:
        studio.world.end_replay()
    hand_moves.follow_tool(studio)
    s.dirty.add(Panel.REPLAY)


def clear(studio: StudioPort) -> None:
    """Forget the outcomes and the note (they belong to a world or a session that is gone)."""
    s = studio.state
    s.outcomes.clear()
    s.replay_note = None
    s.dirty.add(Panel.REPLAY)


def poll_batch(studio: StudioPort) -> None:
    """Collect the finished replays of a batch (they run on their own simulators)."""
    s = studio.state
    batch = s.batch
    if batch is None:
        return
    try:
        finished = batch.collect()
    except BaseException:  # a bug in a replay: the batch is over; the loop reports it
        s.batch = None
        raise
    for start, ok, x, msg in finished:
        s.outcomes.append(ReplayOutcome(ok, batch.baseline == "stiff", msg, start, x))
        s.replay_note = None
        s.dirty.add(Panel.REPLAY)
    if batch.done():
        s.batch = None
