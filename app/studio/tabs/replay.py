"""The Replay tab: replay the learned motion from the start gizmo on the live world, replay from N
random starts on their own simulators, and the map of outcomes (a green or red marker at each
start).

A replay on the live world is a :class:`scenes.replay.ReplayRun` on the studio's simulator,
ticked by the loop at 100 Hz in real time: the stopping rule, the time limit and the success
test are those of ``comply replay``; while it runs the tab shows its elapsed time and the tip's
distance to the goal. Every outcome is labelled from the settings of the click that started it
(a "Stiff baseline" toggled meanwhile changes the next replay, not this one).

The start gizmo is the Replay tab's: viser 1.1 does not tell the server which tab a page shows
(the tab group keeps its selection in the browser), so the tab's **Move the start** checkbox
shows it, and the hand's gizmo hides meanwhile; moving the hand, Record or Replay put it away.

On a rotational scene (``rotational: true``, e.g. ``peg-in-hole``) the start gizmo shows its
rotation rings: they tilt the start, read at the click as roll, pitch, yaw [deg] about the world
x, y, z from pointing straight down (:func:`app.studio.orientation.rpy_deg_from_gizmo`) and
passed in the REPLAY intent to :class:`scenes.replay.ReplayRun` as ``start_rpy_deg``, which is
what ``comply replay --start-rpy`` does. A 6-D spec holds the start's orientation with its K_rot;
a 3-D spec keeps the stiff orientation hold, as on the command line. The tab shows the start's
tilt (the gizmo reports each move: START_POSE).

A multi-phase spec (issue 21) replays as its chain (:class:`scenes.chain_replay.ChainReplayRun`):
the progress line says which phase it is in, live, and the outcome the phase it ended in.

A replay's end (judged, or stopped without an outcome), the batch's outcomes as they come and the
start gizmo put back for a new world are :mod:`app.studio.replays`.

Intents: REPLAY, REPLAY_MANY, CLEAR_MAP, PLACE_START, START_POSE.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser

from app.palette import GREEN, RED
from learner.errors import ComplyError
from scenes.frames import tool_rotation_from_rpy

from .. import phase_marks
from ..intents import (Intent, Kind, ReplayManySettings, ReplaySettings, StartPose, Toggle,
                       vec3)
from ..orientation import rpy_deg_from_gizmo, tilt_deg
from ..port import StudioPort, Wiring
from ..replay_batch import ReplayBatch, random_starts
from ..replays import clear
from ..state import ActiveReplay, Panel, ReplayOutcome, StudioState
from ..widgets import assign

NAME, TITLE, ICON, PANEL = "replay", "Replay", viser.Icon.PLAYER_PLAY, Panel.REPLAY
NO_REPLAY_TEXT = "No replay yet."


@dataclass
class ReplayPanel:
    place: viser.GuiCheckboxHandle
    replay: viser.GuiButtonHandle
    n_starts: viser.GuiSliderHandle
    spread_m: viser.GuiSliderHandle
    replay_many: viser.GuiButtonHandle
    baseline: viser.GuiCheckboxHandle
    outcome: viser.GuiMarkdownHandle
    clear: viser.GuiButtonHandle
    start_pose: viser.GuiMarkdownHandle


def build(gui: viser.GuiApi, state: StudioState) -> ReplayPanel:
    gui.add_markdown("**Replay** runs the learned impedance motion from the start (over the "
                     "middle of the opening unless moved). Tick **Move the start** to show its "
                     "gizmo (a cyan ball, arrows in the world's colours) and drag it elsewhere; "
                     "the learned spec's arrows step aside meanwhile.")
    place = gui.add_checkbox("Move the start", initial_value=False,
                             hint="Shows the cyan start gizmo (the hand's gizmo hides meanwhile); "
                                  "on a rotational scene its rings tilt the start.")
    replay = gui.add_button("Replay", color="blue", icon=viser.Icon.PLAYER_PLAY)
    baseline = gui.add_checkbox("Stiff baseline", initial_value=False,
                                hint="Replay with full stiffness on every axis, for comparison.")
    n_starts = gui.add_slider("Random starts", min=2, max=30, step=1, initial_value=8)
    spread_m = gui.add_slider("Start spread [m]", min=0.005, max=0.1, step=0.005,
                              initial_value=0.04)
    replay_many = gui.add_button("Replay from N random starts", icon=viser.Icon.GRID_DOTS)
    clear = gui.add_button("Clear outcome map", color="gray", icon=viser.Icon.ERASER)
    # the texts that change (the start as it is dragged, a replay's progress) after every
    # control, so that none of them moves under the pointer (issue 25)
    start_pose = gui.add_markdown("")
    outcome = gui.add_markdown(NO_REPLAY_TEXT)
    return ReplayPanel(place, replay, n_starts, spread_m, replay_many, baseline, outcome, clear,
                       start_pose)


def start_rpy(start_gizmo) -> tuple[float, float, float] | None:
    """The start's tilt the gizmo shows now (roll, pitch, yaw [deg]); None when it has no rings
    (not a rotational scene: the start points down, as on the command line without
    ``--start-rpy``)."""
    if start_gizmo.disable_rotations:
        return None
    return vec3(rpy_deg_from_gizmo(start_gizmo.wxyz))


def wire(panel: ReplayPanel, wiring: Wiring) -> None:
    """The callbacks read the start gizmo and the settings at the click."""
    submit, start_gizmo = wiring.submit, wiring.start_gizmo
    panel.replay.on_click(lambda e: submit(Intent(Kind.REPLAY, ReplaySettings(
        vec3(start_gizmo.position), bool(panel.baseline.value), start_rpy(start_gizmo)),
        e.client)))
    panel.replay_many.on_click(lambda e: submit(Intent(Kind.REPLAY_MANY, ReplayManySettings(
        vec3(start_gizmo.position), int(panel.n_starts.value), float(panel.spread_m.value),
        bool(panel.baseline.value), start_rpy(start_gizmo)), e.client)))
    start_gizmo.on_update(lambda e: submit(Intent(Kind.START_POSE, StartPose(
        vec3(start_gizmo.position), start_rpy(start_gizmo)))))
    panel.clear.on_click(lambda e: submit(Intent(Kind.CLEAR_MAP)))
    panel.place.on_update(lambda e: submit(Intent(Kind.PLACE_START, Toggle(
        bool(panel.place.value)), e.client)))


# ---- what the tab shows ---------------------------------------------------------------------
def start_markdown(start_m, rpy_deg) -> str:
    """Where the start is, and its tilt on a rotational scene."""
    x, y, z = (1e3 * float(v) + 0.0 for v in np.round(start_m, 4))
    head = f"start ({x:.0f}, {y:.0f}, {z:.0f}) mm"
    if rpy_deg is None:
        return head + ", tool pointing down"
    tilt = tilt_deg(tool_rotation_from_rpy(rpy_deg))
    r, p, yaw = (round(float(a), 1) + 0.0 for a in rpy_deg)  # no "-0.0"
    return (f"{head}, tilted **{tilt:.1f}°** from down (roll {r:+.1f}°, pitch {p:+.1f}°, yaw "
            f"{yaw:+.1f}°, as `comply replay --start-rpy {r:.1f} {p:.1f} {yaw:.1f}`): turn the "
            "start gizmo's rings to tilt it")


def outcome_markdown(outcomes: list[ReplayOutcome]) -> str:
    """The latest outcome first, then how many on the map succeeded."""
    if not outcomes:
        return NO_REPLAY_TEXT
    last = outcomes[-1]
    head = (("**SUCCESS** ✓" if last.success else "**FAILURE** ✗")
            + (" (stiff baseline)" if last.stiff else ""))
    n_ok = sum(1 for o in outcomes if o.success)
    return f"{head} — {last.message}  \n{n_ok}/{len(outcomes)} replays succeeded on the map."


def show(panel: ReplayPanel, studio: StudioPort) -> None:
    """The outcome text, the map of outcomes, and the latest outcome's trail."""
    s, overlays = studio.state, studio.overlays
    assign(panel.place, "value", s.placing_start)
    assign(panel.start_pose, "content", start_markdown(studio.start_gizmo.position,
                                                       s.start_rpy_deg))
    assign(panel.outcome, "content", s.replay_note or outcome_markdown(s.outcomes))
    if s.outcomes:
        overlays.outcomes.set(np.array([o.start_m for o in s.outcomes]),
                              np.array([GREEN if o.success else RED for o in s.outcomes]))
    else:
        overlays.outcomes.hide()
    if s.replay is None:  # (while one runs, draw draws its trail)
        if s.outcomes and len(s.outcomes[-1].trajectory_m) > 1:
            overlays.replay_trail.set(s.outcomes[-1].trajectory_m)
        else:
            overlays.replay_trail.hide()


def progress_markdown(run, goal_distance_m: float, stiff: bool) -> str:
    """A replay under way: elapsed time of its limit, the tip's distance to the goal."""
    what = "stiff baseline" if stiff else "learned motion"
    return (f"**Replaying** the {what}… {run.sim.t:.1f} s of at most {run.max_duration:.0f} s · "
            f"tip **{1e3 * goal_distance_m:.1f} mm** from the goal"
            + phase_marks.replay_phase_text(run))


def draw(panel: ReplayPanel, studio: StudioPort, frame: int) -> None:
    """While a replay runs: its trail so far (10 Hz) and its progress (4 Hz)."""
    replay = studio.state.replay
    if replay is None:
        return
    if frame % 4 == 0 and len(replay.run.trajectory) > 1:
        studio.overlays.replay_trail.set(np.array(replay.run.trajectory))
    if frame % 10 == 0:
        d = studio.world.goal_distance(studio.world.tool_position())
        assign(panel.outcome, "content",
               progress_markdown(replay.run, d, replay.settings.stiff))


# ---- handlers (run in the loop thread) ------------------------------------------------------
def on_replay(studio: StudioPort, intent: Intent) -> None:
    p: ReplaySettings = intent.payload
    s = studio.state
    if s.spec is None:
        raise ComplyError("nothing to replay: Learn first")
    if s.recording is not None:
        raise ComplyError("stop recording first")
    run = studio.world.start_replay(s.spec, np.array(p.start_m), "stiff" if p.stiff else None,
                                    p.start_rpy_deg)
    s.replay = ActiveReplay(run, p)
    s.replay_note = "Replaying…"
    s.place_start(False)
    s.dirty.add(Panel.REPLAY)


def on_replay_many(studio: StudioPort, intent: Intent) -> None:
    p: ReplayManySettings = intent.payload
    s = studio.state
    if s.spec is None:
        raise ComplyError("nothing to replay: Learn first")
    if s.batch is not None:
        raise ComplyError("a batch of replays is already running")
    starts = random_starts(studio.world.info, p.center_m, p.n_starts, p.spread_m,
                           np.random.default_rng())
    s.batch = ReplayBatch(studio.world.world, s.spec, starts, "stiff" if p.stiff else None,
                          p.start_rpy_deg)
    s.replay_note = f"Replaying from {p.n_starts} random starts…"
    s.dirty.add(Panel.REPLAY)


def on_clear_map(studio: StudioPort, intent: Intent) -> None:
    clear(studio)


def on_place_start(studio: StudioPort, intent: Intent) -> None:
    """Show the start gizmo (and hide the hand's), or put it away."""
    s = studio.state
    s.place_start(bool(intent.payload.on) and s.recording is None)
    s.dirty.add(Panel.REPLAY)


def on_start_pose(studio: StudioPort, intent: Intent) -> None:
    """The start gizmo moved or turned: the tab shows its tilt."""
    studio.state.start_rpy_deg = intent.payload.start_rpy_deg
    studio.state.dirty.add(Panel.REPLAY)


HANDLERS = {Kind.REPLAY: on_replay, Kind.REPLAY_MANY: on_replay_many,
            Kind.CLEAR_MAP: on_clear_map, Kind.PLACE_START: on_place_start,
            Kind.START_POSE: on_start_pose}
