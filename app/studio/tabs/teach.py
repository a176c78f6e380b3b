"""The Teach tab: what to do (numbered steps), Record and Stop, the guiding mode and the nudge
buttons of the hand, the list of demonstrations judged at Stop (:mod:`app.studio.verdict`) to keep
or discard, Re-run anchor path, the wrist-force and speed plots of the selected demonstration
(live while recording).

After every Stop the tab says what the demonstration was (good, no contact, no sliding, did not
reach the goal) and what to do next; one with no contact or no sliding starts unkept. On a
multi-phase scene (issue 21) the kept demonstrations are then cut into phases off the loop
(:mod:`app.studio.phase_marks`): the selected one's trail is coloured by phase and its timeline
drawn under the plots.

A demonstration is recorded by the simulator's own recorder (:meth:`scenes.sim.Simulator.
start_recording`, 100 Hz, the channels ``comply teach`` writes: ``contact``, ``spring_force``,
``anchor``, ``q``, ``quat_tool``, ``torque``) and saved into the working session the moment it
ends. Re-run anchor path plays a demonstration's recorded hand path back through the spring from
its recorded start posture, in the current world, and records the result as a new one.

The recording itself (start, save at Stop, the hint, the re-run's steps) is
:mod:`app.studio.recording`.

Intents: RECORD, STOP, SELECT, KEEP, DISCARD, RERUN, PHASES_FOUND; the guiding mode and the
nudges submit GUIDE and NUDGE, handled by :mod:`app.studio.hand_moves`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser
import viser.uplot as uplot

from app.palette import BLUE, GREEN, INK, ORANGE, RED, hex_color
from learner import Demonstration
from learner.errors import ComplyError
from learner.single import backward_velocity
from scenes.frames import R_TOOL_DOWN, quat_wxyz_to_mat
from scenes.teacher import recorded_grip

from .. import phase_marks
from ..demo_store import safe_contact_mask
from ..guiding import MODES, ROTATIONS, WITH_ROTATION
from ..hand_moves import MAX_TYPED_TILT_DEG
from ..intents import DemoRef, GuideChoice, Intent, KeepFlag, Kind, Nudge, Tilt
from ..orientation import rpy_deg_from_tool
from ..port import StudioPort, Wiring
from ..recording import finish_recording, start_recording
from ..state import AnchorPathRerun, Panel, StudioState
from ..verdict import DemoVerdict
from ..teach_steps import steps_markdown
from ..widgets import assign

NAME, TITLE, ICON, PANEL = "teach", "Teach", viser.Icon.HAND_FINGER, Panel.TEACH
NO_DEMO = "(none)"
#: The nudge buttons: (label, axis, sign); keys J/L, K/I, PageDown/PageUp do the same.
NUDGES = (("−x", 0, -1), ("+x", 0, 1), ("−y", 1, -1), ("+y", 1, 1), ("−z", 2, -1), ("+z", 2, 1))
NUDGE_KEYS = {"−x": "J", "+x": "L", "−y": "K", "+y": "I", "−z": "pagedown", "+z": "pageup"}


@dataclass
class TeachPanel:
    record: viser.GuiButtonHandle
    stop: viser.GuiButtonHandle
    state: viser.GuiMarkdownHandle
    guiding: viser.GuiDropdownHandle
    rotation: viser.GuiDropdownHandle
    nudge: viser.GuiButtonGroupHandle
    nudge_step_mm: viser.GuiNumberHandle
    tilt: viser.GuiVector2Handle
    demos: viser.GuiMarkdownHandle
    selected: viser.GuiDropdownHandle
    keep: viser.GuiCheckboxHandle
    rerun: viser.GuiButtonHandle
    delete: viser.GuiButtonHandle
    force_plot: viser.GuiUplotHandle
    speed_plot: viser.GuiUplotHandle
    phases: viser.GuiMarkdownHandle | None = None  # a multi-phase scene's phases (issue 21)
    timeline: viser.GuiImageHandle | None = None
    nudge_keys: tuple[tuple[str, viser.CommandHandle], ...] = ()  # (button label, command)
    steps: viser.GuiMarkdownHandle | None = None  # "How to teach", in the scene's words


def _no_data(n_series: int) -> tuple[np.ndarray, ...]:
    """A plot with nothing on it (no demonstration selected): flat zeros over 0-1 s."""
    return (np.array([0.0, 1.0]),) + tuple(np.zeros(2) for _ in range(n_series))


def _empty_plot(gui: viser.GuiApi, title: str, labels: tuple[str, ...], colors: tuple[str, ...],
                unit: str) -> viser.GuiUplotHandle:
    data = _no_data(len(labels))
    series = (uplot.Series(label="t [s]"),) + tuple(
        uplot.Series(label=lab, stroke=col, width=2) for lab, col in zip(labels, colors))
    return gui.add_uplot(data=data, series=series, title=title, aspect=2.0,
                         scales={"x": uplot.Scale(time=False, auto=True)},
                         axes=(uplot.Axis(label="t [s]"), uplot.Axis(label=unit)))


def build(gui: viser.GuiApi, state: StudioState) -> TeachPanel:
    """Every control above every text that changes (the message after Stop, the list), so
    that no button moves when a text grows (issue 25): the steps, the hand (guiding, rotation,
    nudges), Record and Stop, the picked demonstration's buttons, then the message, the list
    and the plots."""
    steps = gui.add_markdown(steps_markdown(state.world.info.kind))
    guiding = gui.add_dropdown("Guiding", options=MODES, initial_value=MODES[0],
                               hint="Like a robot's hand-guiding: where the hand may move. The "
                                    "gizmo shows only the handles the mode allows.")
    rotation = gui.add_dropdown("Hand rotation", options=ROTATIONS, initial_value=ROTATIONS[0],
                                hint="translation only: the tool held pointing down (the paper's "
                                     "scenes). with rotation: the gizmo's rings turn the tool, "
                                     "held loosely so the fixture can turn it too (peg-in-hole).")
    nudge = gui.add_button_group("Nudge", options=tuple(n[0] for n in NUDGES),
                                 hint="Move the hand by one step along a world axis, the way the "
                                      "gizmo's arrow of that colour points: x red, y green, z "
                                      "blue (keys J/L, K/I, PageDown/PageUp).")
    nudge_step_mm = gui.add_number("Nudge step [mm]", initial_value=5.0, min=0.5, max=50.0,
                                   step=0.5)
    tilt = gui.add_vector2("Tilt roll, pitch [deg]", initial_value=(0.0, 0.0), step=0.5,
                           min=(-MAX_TYPED_TILT_DEG, -MAX_TYPED_TILT_DEG),
                           max=(MAX_TYPED_TILT_DEG, MAX_TYPED_TILT_DEG), visible=False,
                           hint="The hand's tilt from pointing down, about the world x (roll) "
                                "and y (pitch) axes; the rings do the same by drag.")
    record = gui.add_button("Record", color="red", icon=viser.Icon.PLAYER_RECORD)
    stop = gui.add_button("Stop", icon=viser.Icon.PLAYER_STOP, disabled=True)
    selected = gui.add_dropdown("Demonstration", options=(NO_DEMO,), initial_value=NO_DEMO)
    keep = gui.add_checkbox("Keep for learning", initial_value=True)
    rerun = gui.add_button("Re-run anchor path", icon=viser.Icon.REPEAT,
                           hint="Replay this demonstration's hand path in the current scene "
                                "(e.g. after changing friction or tilt): a new demonstration.")
    delete = gui.add_button("Discard", icon=viser.Icon.TRASH, color="gray")
    message = gui.add_markdown("Not recording.")
    demos = gui.add_markdown("No demonstrations yet.")
    force_plot = _empty_plot(gui, "wrist force [N]", ("fx", "fy", "fz", "|f|"),
                             tuple(hex_color(c) for c in (RED, GREEN, BLUE, INK)), "N")
    speed_plot = _empty_plot(gui, "tool speed [m/s]", ("|v|", "contact"),
                             (hex_color(GREEN), hex_color(ORANGE)), "m/s")
    phases = gui.add_markdown("")
    timeline = gui.add_image(phase_marks.timeline_image([], []), label="phases over time",
                             format="png", visible=False)
    return TeachPanel(record, stop, message, guiding, rotation, nudge, nudge_step_mm, tilt,
                      demos, selected, keep, rerun, delete, force_plot, speed_plot, phases,
                      timeline, nudge_commands(gui), steps)


def wire(panel: TeachPanel, wiring: Wiring) -> None:
    """Every callback reads its widgets now (the demonstration picked) and submits an intent."""
    submit = wiring.submit

    def picked() -> DemoRef:
        return DemoRef(panel.selected.value)

    panel.record.on_click(lambda e: submit(Intent(Kind.RECORD, client=e.client)))
    panel.stop.on_click(lambda e: submit(Intent(Kind.STOP, client=e.client)))
    panel.selected.on_update(lambda e: submit(Intent(Kind.SELECT, picked())))
    panel.keep.on_update(lambda e: submit(Intent(
        Kind.KEEP, KeepFlag(panel.selected.value, bool(panel.keep.value)))))
    panel.rerun.on_click(lambda e: submit(Intent(Kind.RERUN, picked(), e.client)))
    panel.delete.on_click(lambda e: submit(Intent(Kind.DISCARD, picked())))
    def guide(e) -> None:
        submit(Intent(Kind.GUIDE, GuideChoice(str(panel.guiding.value),
                                              str(panel.rotation.value) == WITH_ROTATION),
                      e.client))

    def tilt(e) -> None:
        if e.client is not None:  # typed in a tab (the view's own writes are no intent)
            submit(Intent(Kind.TILT, Tilt(*map(float, panel.tilt.value)), e.client))

    panel.guiding.on_update(guide)
    panel.rotation.on_update(guide)
    panel.tilt.on_update(tilt)
    panel.nudge.on_click(lambda e: submit(nudge_intent(panel, str(panel.nudge.value), e.client)))
    for label, cmd in panel.nudge_keys:
        cmd.on_trigger(lambda e, label=label: submit(nudge_intent(panel, label, e.client)))


def nudge_intent(panel: TeachPanel, label: str, client=None) -> Intent:
    """The NUDGE of button ``label`` with the step shown now."""
    _, axis, sign = next(n for n in NUDGES if n[0] == label)
    return Intent(Kind.NUDGE, Nudge(axis, sign, float(panel.nudge_step_mm.value) / 1000.0), client)


def nudge_commands(gui: viser.GuiApi) -> tuple[tuple[str, viser.CommandHandle], ...]:
    """Keyboard nudges (:data:`NUDGE_KEYS`, none of them a camera key of viser's) in the page's
    command palette (not inside the panel: viser's commands belong to the page)."""
    return tuple((label, gui.add_command(f"Nudge the hand {label}", hotkey=key,
                                         icon=viser.Icon.ARROWS_MOVE))
                 for label, key in NUDGE_KEYS.items())


# ---- what the tab shows ---------------------------------------------------------------------
def _fmt_row(name: str, kept: bool, v: DemoVerdict) -> str:
    r = v.report
    contact = f"{r.contact_s:.1f} s" if r.n_contact_samples else "—"
    slides = f"{1e3 * r.sliding_speed_m_per_s:.0f} mm/s" if r.moving_s > 0 else "—"
    to_goal = "?" if v.goal_distance_m is None else f"{1e3 * v.goal_distance_m:.0f} mm"
    verdict = f"**{v.verdict}**" if v.verdict != "good" else "good"
    if r.n_contact_samples and r.rest_end_s >= 0.5:
        verdict += f", rest {r.rest_end_s:.1f} s left out"
    return f"| {'✓' if kept else '✗'} | {name} | {contact} | {slides} | {to_goal} | {verdict} |"


def demo_table(names, kept, verdicts: list[DemoVerdict], last: int = 6) -> str:
    """Markdown summary and the ``last`` rows: kept, name, time in contact, sliding speed,
    distance of the end from the goal, verdict (and the rest before Stop the learner leaves
    out)."""
    if not names:
        return "No demonstrations yet."
    n_kept = sum(1 for k in kept if k)
    n_good = sum(1 for k, v in zip(kept, verdicts) if k and v.verdict == "good")
    lines = [f"**{len(names)}** demonstrations, **{n_kept}** kept, **{n_good}** kept and good"
             + (f" (the last {last} below; pick any in the list)" if len(names) > last else ""),
             "", "| | demo | in contact | slides at | end to goal | verdict |",
             "|---|---|---|---|---|---|"]
    rows = list(zip(names, kept, verdicts))[-last:]
    lines += [_fmt_row(n, k, v) for n, k, v in rows]
    return "\n".join(lines)


def sample_velocity(x: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Backward-difference velocity (N, 3) [m/s] (Eq. 1's v(i)) at every sample; v(0) = v(1)."""
    v = np.zeros_like(np.asarray(x, dtype=float).reshape(-1, 3))
    if len(t) > 1:
        v[1:] = backward_velocity(x, t)
        v[0] = v[1]
    return v


def plot_data(t: np.ndarray, f: np.ndarray, v: np.ndarray, contact: np.ndarray | None,
              max_points: int = 400) -> tuple[tuple, tuple]:
    """Uplot data tuples for the force and speed plots of one demonstration."""
    idx = np.unique(np.linspace(0, len(t) - 1, min(max_points, len(t))).astype(int))
    t = np.asarray(t)[idx] - t[0]
    f = np.asarray(f)[idx]
    speed = np.linalg.norm(np.asarray(v)[idx], axis=1)
    c = np.zeros_like(t) if contact is None else np.asarray(contact, float)[idx] * speed.max()
    return ((t, f[:, 0], f[:, 1], f[:, 2], np.linalg.norm(f, axis=1)), (t, speed, c))


def live_contact_mask(studio: StudioPort) -> np.ndarray:
    """(N,) bool: the in-contact phase of the recording so far, by the very rule used once it
    is saved (:func:`app.studio.demo_store.safe_contact_mask` of the same samples)."""
    w = studio.world
    t = w.recorded("t")
    if t.shape[0] < 2:
        return np.zeros(t.shape[0], dtype=bool)
    try:
        so_far = Demonstration(t, w.recorded("x"), w.recorded("f"), w.recorded("contact"))
    except ComplyError:  # a non-finite sample of a blow-up in progress: nothing to show
        return np.zeros(t.shape[0], dtype=bool)
    return safe_contact_mask(so_far)


def show(panel: TeachPanel, studio: StudioPort) -> None:
    """The buttons, the message, the list and its selection, and (unless recording) the
    selected demonstration's trail and plots."""
    s = studio.state
    store = s.store
    recording = s.recording is not None
    assign(panel.steps, "content", steps_markdown(studio.world.info.kind))
    assign(panel.record, "disabled", recording)
    assign(panel.stop, "disabled", not recording)
    away = ("  \n*The hand's gizmo is away while the replay start is shown (Replay tab, Move the "
            "start): press Record or drag the wrist to get it back.*" if s.placing_start else "")
    assign(panel.state, "content", s.teach_message + away)
    assign(panel.demos, "content", demo_table([d.name for d in store.demos], store.kept,
                                              store.verdicts))
    assign(panel.guiding, "value", s.guiding.mode)
    assign(panel.rotation, "value", s.guiding.rotation_label)
    assign(panel.tilt, "visible", s.guiding.rotation)
    if s.guiding.rotation:  # the hand's tilt as the spring holds it now, to the field's step
        r, p, _ = rpy_deg_from_tool(studio.world.orientation_anchor())
        assign(panel.tilt, "value", (round(2 * r) / 2, round(2 * p) / 2))
    names = tuple(d.name for d in store.demos) or (NO_DEMO,)
    i = store.index_of(s.selected_demo)
    # the value first, then the options (which would reset a value they do not hold); a value
    # the state does not hold yet (the newest demonstration) comes back as a SELECT intent
    assign(panel.selected, "value", s.selected_demo if i is not None else names[-1])
    assign(panel.selected, "options", names)
    if i is not None:
        assign(panel.keep, "value", store.kept[i])  # its intent finds nothing to change
    if recording:
        return  # the trail and the plots are live (draw)
    trail = studio.overlays.trail
    if i is None:  # none yet (a new session): nothing of the last one's plots stays
        trail.hide()
        panel.force_plot.data = _no_data(len(panel.force_plot.data) - 1)
        panel.speed_plot.data = _no_data(len(panel.speed_plot.data) - 1)
        show_phases(panel, None, None, s.phase_note)
        return
    demo, mask = store.demos[i], store.masks[i]
    labels = s.phase_labels.get(demo.name)
    trail.set(demo.x, mask, phases=labels)
    fdata, vdata = plot_data(demo.t, demo.f, sample_velocity(demo.x, demo.t), mask)
    panel.force_plot.data = fdata
    panel.speed_plot.data = vdata
    show_phases(panel, demo, labels, s.phase_note)


def show_phases(panel: TeachPanel, demo, labels, note: str) -> None:
    """A multi-phase scene's phases of the selected demonstration: the timeline and its spans
    (nothing on another scene)."""
    if panel.phases is None:
        return
    if labels is None:
        assign(panel.phases, "content", f"*{note}*" if note else "")
        assign(panel.timeline, "visible", False)
        return
    assign(panel.phases, "content", f"**Phases** ({note}): "
           + phase_marks.timeline_text(demo.t, labels))
    panel.timeline.image = phase_marks.timeline_image(demo.t, labels)
    assign(panel.timeline, "visible", True)


def draw(panel: TeachPanel, studio: StudioPort, frame: int) -> None:
    """While recording: the trail (10 Hz, orange over the contact phase so far) and the plots
    (2 Hz) of the samples so far."""
    if studio.state.recording is None:
        return
    w = studio.world
    if frame % 4 == 0:
        studio.overlays.trail.set(w.recorded("x"), live_contact_mask(studio))
    if frame % 20 == 0 and w.n_recorded > 2:
        t, x = w.recorded("t"), w.recorded("x")
        fdata, vdata = plot_data(t, w.recorded("f"), sample_velocity(x, t), None)
        panel.force_plot.data = fdata
        panel.speed_plot.data = vdata


# ---- handlers (run in the loop thread) ------------------------------------------------------
def on_record(studio: StudioPort, intent: Intent) -> None:
    s = studio.state
    if s.recording is not None or s.replay is not None:
        return
    s.place_start(False)  # teaching: the hand's gizmo again
    start_recording(studio, s.store.next_name(), {})


def on_stop(studio: StudioPort, intent: Intent) -> None:
    if studio.state.recording is not None:
        finish_recording(studio)


def on_select(studio: StudioPort, intent: Intent) -> None:
    s = studio.state
    name = intent.payload.name
    chosen = name if s.store.index_of(name) is not None else None
    if chosen != s.selected_demo:
        s.selected_demo = chosen
        s.dirty.add(Panel.TEACH)


def on_keep(studio: StudioPort, intent: Intent) -> None:
    p: KeepFlag = intent.payload
    store = studio.state.store
    i = store.index_of(p.name)
    if i is None or store.kept[i] == p.kept:
        return
    store.set_kept(i, p.kept)
    studio.state.dirty.add(Panel.TEACH)


def on_discard(studio: StudioPort, intent: Intent) -> None:
    store = studio.state.store
    i = store.index_of(intent.payload.name)
    if i is None:
        return
    store.set_kept(i, False)  # the file stays, marked discarded
    studio.state.dirty.add(Panel.TEACH)


def on_rerun(studio: StudioPort, intent: Intent) -> None:
    """Re-run the picked demonstration's anchor path from its start in the current world."""
    s = studio.state
    i = s.store.index_of(intent.payload.name)
    if i is None or s.recording is not None:
        return
    if s.replay is not None:
        raise ComplyError("wait for the replay to end, then re-run")
    demo = s.store.demos[i]
    if "anchor" not in demo.channels:
        raise ComplyError(f"{demo.name}: has no recorded anchor path to re-run")
    q0 = demo.channels["q"][0] if "q" in demo.channels else None
    studio.world.reset(q=q0)
    anchor = np.asarray(demo.channels["anchor"], dtype=float)
    grip = recorded_grip(demo)  # the recorded orientation too, held as it was held
    studio.world.set_grip(loose=grip is not None)
    studio.world.set_anchor(anchor[0])
    studio.world.set_orientation_anchor(R_TOOL_DOWN if grip is None
                                        else quat_wxyz_to_mat(grip[0]))
    s.rerun = AnchorPathRerun(demo.t - demo.t[0], anchor, demo.name, studio.world.time, grip)
    start_recording(studio, f"{s.store.next_name()}-rerun-{demo.name}", {"rerun_of": demo.name})


HANDLERS = {Kind.RECORD: on_record, Kind.STOP: on_stop, Kind.SELECT: on_select,
            Kind.KEEP: on_keep, Kind.DISCARD: on_discard, Kind.RERUN: on_rerun,
            Kind.PHASES_FOUND: phase_marks.on_found}
