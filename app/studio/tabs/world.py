"""The always-visible part of the page: the readouts box over the scene's bottom-left corner
(the status line, live readouts of the forces, the speed, the tip's position and distance to the
goal, and contact), and on top of the control panel the view (X-ray fixture, Frame fixture), Reset
arm and the world's settings (the scene picker, friction and tilt, funnels only; pause/step).

The readouts box (:mod:`app.studio.hud`) has a fixed place and a fixed height, its lines never
wrap, and it is not part of the panel's layout: the live values change 2.7 times a second, and
when they sat above the buttons their changing line count moved Reset arm (and the rest of the
panel) under the pointer, the panel's scroll took them out of view, and tooltips covered them
(issue 25). The tip's position names its axes in the colours of the gizmo's arrows (x red, y
green, z blue).

Contact is shown as the learner reads it, from the force (|f| above 2 N, below 1 N it ends: the
hysteresis of :class:`learner.segmentation.SegmentationConfig`), and, labelled apart, as the
simulator knows it (a touching geom), which a real robot would not have.

Intents: SCENE (a new fixture, with its default tilt, and a new session: a session belongs to one
scene, :mod:`app.studio.session_start`; asked first in a dialog when the current session has
demonstrations not saved under a name), WORLD_PARAMS (friction or tilt: the world is rebuilt, the
session and its demonstrations kept, so one can be re-run in the changed world; the replay
outcomes of the old world are cleared), PAUSE, STEP, RESET, XRAY, FRAME.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import viser

from learner.errors import ComplyError

from .. import hand_moves, hud, session_start
from ..camera import aim_camera
from ..intents import Intent, Kind, Pause, SceneChoice, Toggle, WorldParams
from ..orientation import tilt_deg
from ..port import StudioPort, Wiring
from ..state import Panel, StudioState
from ..widgets import assign
from ..world_link import CONTACT_ON_N, scene_defaults, scene_names

NAME, TITLE, ICON, PANEL = "world", None, None, Panel.WORLD  # the top, above the tabs


@dataclass
class WorldPanel:
    """Handles of the world panel (:func:`build` creates them; :func:`show` writes them)."""

    readouts: viser.GuiHtmlHandle  # the readouts box: the status line and the live values
    scene: viser.GuiDropdownHandle
    friction: viser.GuiSliderHandle
    tilt: viser.GuiSliderHandle
    paused: viser.GuiCheckboxHandle
    step: viser.GuiButtonHandle
    reset: viser.GuiButtonHandle
    xray: viser.GuiCheckboxHandle
    frame: viser.GuiButtonHandle


@dataclass(frozen=True)
class Readouts:
    hand_N: np.ndarray  # (3,) the hand's force on the arm
    wrist_N: np.ndarray  # (3,) the wrist sensor's force
    velocity_m_per_s: np.ndarray  # (3,) the tool's velocity
    tip_m: np.ndarray | None = None  # (3,) the tool tip
    goal_distance_m: float | None = None  # the tip from the (simulated) goal
    contact_by_force: bool = False  # as the learner reads it
    contact_simulator: bool = False  # the simulator's flag
    hand_torque_Nm: np.ndarray = field(default_factory=lambda: np.zeros(3))  # (3,) about the tip
    tilt_deg: float | None = None  # the tool from straight down (rotational scenes)


def build(gui: viser.GuiApi, state: StudioState) -> WorldPanel:
    """The readouts box (over the scene, out of the panel's flow), the view and Reset arm on
    top; the world's settings in a folder (closed at first, so that the Teach tab's buttons are
    in view)."""
    readouts = gui.add_html(hud.box(["<b>Comply</b> · starting…"] + format_readouts(None)))
    xray = gui.add_checkbox("X-ray fixture", initial_value=False,
                            hint="Draw the fixture see-through, to watch the tip inside it.")
    frame = gui.add_button("Frame fixture", icon=viser.Icon.FOCUS_CENTERED, color="gray",
                           hint="Back to the default view: the fixture and the tool.")
    reset = gui.add_button("Reset arm", icon=viser.Icon.REFRESH, color="gray",
                           hint="The arm at rest with the tip over the middle of the opening.")
    with gui.add_folder("World: scene, friction, pause", expand_by_default=False):
        scene_dd = gui.add_dropdown("Scene", options=scene_names(), initial_value=state.world.name,
                                    hint="The fixture to teach on; changing it resets the arm.")
        friction = gui.add_slider("Friction μ", min=0.0, max=1.0, step=0.05, initial_value=0.25,
                                  hint="Tool-fixture friction (Eq. 13: slides while tan α > μ).")
        tilt = gui.add_slider("Funnel tilt [°]", min=-30.0, max=30.0, step=1.0,
                              initial_value=0.0, hint="Funnels only: tilt sideways about x.")
        paused = gui.add_checkbox("Pause physics", initial_value=False)
        step = gui.add_button("Step", hint="Advance the paused physics by one step.",
                              icon=viser.Icon.PLAYER_TRACK_NEXT)
    return WorldPanel(readouts, scene_dd, friction, tilt, paused, step, reset, xray, frame)


def wire(panel: WorldPanel, wiring: Wiring) -> None:
    """Every callback reads its widgets now and submits an intent."""
    submit = wiring.submit

    def params(e) -> None:
        submit(Intent(Kind.WORLD_PARAMS, WorldParams(panel.scene.value,
                                                     float(panel.friction.value),
                                                     float(panel.tilt.value))))

    panel.scene.on_update(lambda e: submit(Intent(   # the tab that asks answers the dialog
        Kind.SCENE, SceneChoice(panel.scene.value, float(panel.friction.value)), e.client)))
    panel.friction.on_update(params)
    panel.tilt.on_update(params)
    panel.paused.on_update(lambda e: submit(Intent(Kind.PAUSE, Pause(bool(panel.paused.value)))))
    panel.step.on_click(lambda e: submit(Intent(Kind.STEP)))
    panel.reset.on_click(lambda e: submit(Intent(Kind.RESET, client=e.client)))
    panel.xray.on_update(lambda e: submit(Intent(Kind.XRAY, Toggle(bool(panel.xray.value)))))
    panel.frame.on_click(lambda e: submit(Intent(Kind.FRAME, client=e.client)))


def show(panel: WorldPanel, studio: StudioPort) -> None:
    """The scene picker, the tilt slider (shown for funnels only) and X-ray as the world is."""
    world = studio.world
    assign(panel.scene, "value", world.name)
    funnel = "tilt_deg" in world.params
    if funnel:
        assign(panel.tilt, "value", float(world.params["tilt_deg"]))
    assign(panel.tilt, "visible", funnel)
    assign(panel.xray, "value", studio.state.xray)


def format_readouts(r: Readouts | None) -> list[str]:
    """The live values as the readouts box's five lines (HTML, never more nor fewer: the box
    keeps its height): forces and speed, the hand's torque (and the tool's tilt on a rotational
    scene), the tip and its distance to the goal, contact as the learner reads it, and the
    simulator's own flag."""
    if r is None:
        return ["hand — N · wrist — N · speed — mm/s", "hand torque |τ| — N·m",
                "tip — mm", "contact —", "simulator: —"]
    hn = float(np.linalg.norm(r.hand_N))
    wn = float(np.linalg.norm(r.wrist_N))
    sp = float(np.linalg.norm(r.velocity_m_per_s))
    tn = float(np.linalg.norm(r.hand_torque_Nm))
    tilt = "" if r.tilt_deg is None else f" · tool tilted <b>{r.tilt_deg:.1f}°</b> from down"
    lines = [f"hand (red) <b>{hn:.1f} N</b> · wrist (blue) <b>{wn:.1f} N</b> · "
             f"speed (green) <b>{1e3 * sp:.0f} mm/s</b>",
             f"hand torque (gold) |τ| <b>{tn:.2f} N·m</b>{tilt}"]
    if r.tip_m is None:
        return lines + ["tip — mm", "contact —", "simulator: —"]
    x, y, z = (1e3 * float(v) + 0.0 for v in np.round(r.tip_m, 3))
    to_goal = ("" if r.goal_distance_m is None else
               f" · <b>{1e3 * r.goal_distance_m:.1f} mm</b> from the goal")
    touch = "<b>in contact</b>" if r.contact_by_force else "no contact"
    sim = "touching" if r.contact_simulator else "not touching"
    return lines + [f"tip {hud.axis(0)} {x:.0f} · {hud.axis(1)} {y:.0f} · {hud.axis(2)} {z:.0f} "
                    f"mm{to_goal}",
                    f"{touch} (force {wn:.1f} N, learner's threshold {CONTACT_ON_N:g} N)",
                    f"simulator: {sim} (a real robot has no such flag)"]


def readouts(studio: StudioPort) -> Readouts:
    """The live values now, from the world's sensors and the state's contact by force."""
    w = studio.world
    x = w.tool_position()
    return Readouts(w.hand_force(), w.wrist_force(), w.tool_velocity(), x, w.goal_distance(x),
                    studio.state.force_contact, w.in_contact(), w.hand_torque(),
                    tilt_deg(w.tool_rotation()) if w.info.rotational else None)


def status_line(studio: StudioPort) -> str:
    s = studio.state
    mode = ("replaying" if s.replay is not None else
            "recording" if s.recording is not None else
            "paused" if s.paused else "teaching")
    return (f"<b>Comply</b> · {hud.escape(studio.world.title)} · {mode} · "
            f"t = {studio.world.time:.1f} s · {s.rates.fps:.0f} fps · "
            f"real-time ×{s.rates.real_time_factor:.2f}")


def draw(panel: WorldPanel, studio: StudioPort, frame: int) -> None:
    """The readouts box, every 15th frame (2.7 times a second at 40 frames/s)."""
    if frame % 15 == 0:
        panel.readouts.content = hud.box([status_line(studio)]
                                         + format_readouts(readouts(studio)))


# ---- handlers (run in the loop thread) ------------------------------------------------------
def on_scene(studio: StudioPort, intent: Intent) -> None:
    """Another scene: a new session on it (asked first when demonstrations are unsaved)."""
    p: SceneChoice = intent.payload
    if p.name == studio.world.name:
        return
    if p.name not in scene_names():
        raise ComplyError(f"scene: expected one of {', '.join(scene_names())}, got {p.name!r}")
    session_start.ask_or_start(studio, p.name, p.friction, intent.client)


def on_params(studio: StudioPort, intent: Intent) -> None:
    p: WorldParams = intent.payload
    params = {"friction": p.friction}
    if "tilt_deg" in scene_defaults(p.scene):
        params["tilt_deg"] = p.tilt_deg
    if p.scene == studio.world.name and params == studio.world.params:
        return  # nothing changed (e.g. the slider was set from the state)
    studio.rebuild_world(p.scene, **params)  # the sliders already show it
    studio.state.dirty.add(Panel.LEARN)


def on_pause(studio: StudioPort, intent: Intent) -> None:
    studio.state.paused = intent.payload.paused


def on_step(studio: StudioPort, intent: Intent) -> None:
    studio.state.steps_requested += 1


def on_reset(studio: StudioPort, intent: Intent) -> None:
    """The arm at home; a recording under way is saved first, a replay under way ends."""
    studio.end_activity()
    studio.world.reset()
    hand_moves.follow_tool(studio)


def on_xray(studio: StudioPort, intent: Intent) -> None:
    studio.state.xray = bool(intent.payload.on)
    studio.state.dirty.add(Panel.WORLD)


def on_frame(studio: StudioPort, intent: Intent) -> None:
    """The asking tab (every tab, from Python) looks at the fixture again."""
    for client in [intent.client] if intent.client is not None else studio.clients():
        aim_camera(client, studio.world)


HANDLERS = {Kind.SCENE: on_scene, Kind.WORLD_PARAMS: on_params, Kind.PAUSE: on_pause,
            Kind.STEP: on_step, Kind.RESET: on_reset, Kind.XRAY: on_xray, Kind.FRAME: on_frame}
