"""What the studio's loop does with each intent, and the per-step teaching/replay bookkeeping.

Every function here runs in the loop thread (the only owner of the world and the studio state);
``handle`` dispatches an :class:`app.studio.Intent` to ``do_<kind>``. A user's mistake raises
:class:`learner.errors.ComplyError`; ``handle`` turns it into one notification and changes nothing.
"""

from __future__ import annotations

import time

import numpy as np

from learner.errors import ComplyError

from . import learning, replaying, sessions_io
from .gui_teach import NO_DEMO, demo_table, plot_data
from .simlink import scene_defaults
from .teaching import DemoStore, Recorder, demo_velocity


def new_store(studio) -> DemoStore:
    """A fresh working session ``sessions/studio-YYYYmmdd-HHMMSS`` (created on the first demo)."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    folder = studio.sessions_dir / f"studio-{stamp}"
    return DemoStore(folder, studio.world.scene_dict())


def handle(studio, intent) -> None:
    name = f"do_{intent.kind}"
    fn = globals().get(name) or getattr(learning, name, None) or getattr(replaying, name, None)
    if fn is None:
        return
    try:
        fn(studio, intent)
    except ComplyError as exc:
        studio.notify("Not done", str(exc), client=intent.client, error=True)


# ---- per step -------------------------------------------------------------------------------
def before_step(studio) -> None:
    """Re-run of a recorded anchor path: set the anchor for the current time."""
    if studio.rerun_path is not None:
        t, anchor, _ = studio.rerun_path
        tau = studio.world.time - studio.rerun_t0
        if tau > t[-1]:
            studio.rerun_path = None
            finish_recording(studio, None)
            return
        a = np.array([np.interp(tau, t, anchor[:, k]) for k in range(3)])
        studio.world.set_anchor(a)


def after_step(studio) -> None:
    w = studio.world
    if studio.recorder is not None and studio.recorder.due(w.time):
        studio.recorder.sample(w.time, w.tool_position(), w.wrist_force(),
                               w.anchor() if w.anchor() is not None else w.tool_position(),
                               w.hand_force(), w.q())
    if studio.replay_running:
        replaying.after_step(studio)


# ---- world ------------------------------------------------------------------------------------
def do_scene(studio, intent) -> None:
    """A new fixture: its default tilt goes into the slider (which then asks for ``params``)."""
    name = intent.payload["name"]
    defaults = scene_defaults(name)
    g = studio.gui.world
    if "tilt_deg" in defaults:
        g.tilt.value = defaults["tilt_deg"]
    studio.rebuild_world(name, **world_params(studio, name))
    studio.store.scene = studio.world.scene_dict()
    learning.draw_spec(studio)


def world_params(studio, name: str) -> dict:
    g = studio.gui.world
    params = {"friction": float(g.friction.value)}
    if "tilt_deg" in scene_defaults(name):
        params["tilt_deg"] = float(g.tilt.value)
    return params


def do_params(studio, intent) -> None:
    name = studio.gui.world.scene.value
    params = world_params(studio, name)
    if name == studio.world.name and params == studio.world.params:
        return  # nothing changed (e.g. the slider was set from Python)
    studio.rebuild_world(name, **params)
    studio.store.scene = studio.world.scene_dict()


def do_pause(studio, intent) -> None:
    studio.paused = bool(intent.payload["paused"])


def do_step(studio, intent) -> None:
    studio.step_once += 1


def do_reset(studio, intent) -> None:
    studio.world.reset()
    studio.replay_running = False
    studio.hand.move_to(studio.world.tool_position())


def do_anchor(studio, intent) -> None:
    if studio.replay_running or studio.rerun_path is not None:
        return
    studio.world.set_anchor(intent.payload["position"])
    if "phase" not in intent.payload:  # a scripted hand: the gizmo follows it
        studio.hand.move_to(intent.payload["position"])


def do_tool_drag(studio, intent) -> None:
    """The tool dragged directly: the anchor is the pointer plus the grab's offset."""
    if studio.replay_running or studio.rerun_path is not None:
        return
    p = intent.payload
    if p["phase"] == "start":
        studio.tool_grab_offset = studio.world.tool_position() - p["grab"]
    offset = getattr(studio, "tool_grab_offset", np.zeros(3))
    anchor = p["pointer"] + offset
    studio.world.set_anchor(anchor)
    studio.hand.move_to(anchor)


def do_hand_refused(studio, intent) -> None:
    a = studio.world.anchor()
    studio.hand.move_to(a if a is not None else studio.world.tool_position())
    studio.notify("Hand busy", "Another tab is driving the spring; wait until it lets go.",
                  client=intent.client)


def do_disconnect(studio, intent) -> None:
    studio.hand.release(intent.client.client_id)


# ---- teach ------------------------------------------------------------------------------------
def do_record(studio, intent) -> None:
    if studio.recorder is not None or studio.replay_running:
        return
    start_recording(studio, studio.store.next_name(), {})


def start_recording(studio, name: str, meta: dict) -> None:
    w = studio.world
    studio.recorder = Recorder(name, dict(w.scene_dict(), **meta, source="studio"))
    g = studio.gui.teach
    g.record.disabled = True
    g.stop.disabled = False
    g.state.content = f"**● Recording {name}…**"
    studio.trail.set(np.zeros((0, 3)))


def do_stop(studio, intent) -> None:
    if studio.recorder is None:
        return
    studio.rerun_path = None
    finish_recording(studio, intent.client)


def finish_recording(studio, client) -> None:
    rec, studio.recorder = studio.recorder, None
    g = studio.gui.teach
    g.record.disabled = False
    g.stop.disabled = True
    demo = rec.finish()
    if demo is None:
        g.state.content = "Too short: nothing recorded."
        return
    i = studio.store.add(demo)  # saved to disk now
    g.state.content = (f"Saved **{demo.name}** ({demo.duration:.1f} s, "
                       f"{int(studio.store.masks[i].sum())} samples in contact).")
    refresh_demo_list(studio, select=demo.name)
    sessions_io.refresh_list(studio, select=studio.gui.sessions.saved.value)


def refresh_demo_list(studio, select: str | None = None) -> None:
    g = studio.gui.teach
    s = studio.store
    g.demos.content = demo_table(s.rows())
    names = tuple(d.name for d in s.demos) or (NO_DEMO,)
    g.selected.options = names
    g.selected.value = select if select in names else names[-1]
    show_selected(studio)


def selected_index(studio) -> int | None:
    name = studio.gui.teach.selected.value
    for i, d in enumerate(studio.store.demos):
        if d.name == name:
            return i
    return None


def show_selected(studio) -> None:
    i = selected_index(studio)
    g = studio.gui.teach
    if i is None:
        studio.trail.hide()
        return
    demo, mask = studio.store.demos[i], studio.store.masks[i]
    studio.trail.set(demo.x, mask)
    fdata, vdata = plot_data(demo.t, demo.f, demo_velocity(demo), mask)
    g.force_plot.data = fdata
    g.speed_plot.data = vdata
    if g.keep.value != studio.store.kept[i]:
        g.keep.value = studio.store.kept[i]  # its intent finds nothing to change


def do_select(studio, intent) -> None:
    show_selected(studio)


def do_keep(studio, intent) -> None:
    i = selected_index(studio)
    if i is None or studio.store.kept[i] == bool(intent.payload["kept"]):
        return
    studio.store.set_kept(i, bool(intent.payload["kept"]))
    studio.gui.teach.demos.content = demo_table(studio.store.rows())


def do_discard(studio, intent) -> None:
    i = selected_index(studio)
    if i is None:
        return
    studio.store.set_kept(i, False)
    studio.gui.teach.keep.value = False
    studio.gui.teach.demos.content = demo_table(studio.store.rows())


def do_rerun(studio, intent) -> None:
    """Re-run the selected demonstration's anchor path from its start in the current world."""
    i = selected_index(studio)
    if i is None or studio.recorder is not None:
        return
    demo = studio.store.demos[i]
    if "anchor" not in demo.channels:
        raise ComplyError(f"{demo.name}: has no recorded anchor path to re-run")
    q0 = demo.channels["q"][0] if "q" in demo.channels else None
    studio.world.reset(q=q0)
    anchor = np.asarray(demo.channels["anchor"], dtype=float)
    studio.world.set_anchor(anchor[0])
    studio.rerun_path = (demo.t - demo.t[0], anchor, demo.name)
    studio.rerun_t0 = studio.world.time
    start_recording(studio, f"{studio.store.next_name()}-rerun-{demo.name}",
                    {"rerun_of": demo.name})


# ---- sessions ---------------------------------------------------------------------------------
def refresh_session_list(studio) -> None:
    sessions_io.refresh_list(studio)


def do_save(studio, intent) -> None:
    sessions_io.save(studio, intent.client)


def do_load(studio, intent) -> None:
    sessions_io.load(studio, intent.client)


def do_export(studio, intent) -> None:
    sessions_io.export(studio, intent.client)


def do_import(studio, intent) -> None:
    sessions_io.import_upload(studio, intent.payload["name"], intent.payload["data"],
                              intent.client)


def replace_demos(studio, demos, kept, spec=None, scene: dict | None = None) -> None:
    """Swap in a loaded session's demonstrations (after it was read completely)."""
    studio.store = new_store(studio)
    if scene:
        studio.store.scene = dict(scene)
    studio.store.replace_all(demos, kept)  # and copied into the new working folder
    studio.spec = None
    learning.draw_spec(studio)
    refresh_demo_list(studio)
    if spec is not None or studio.store.kept_demos():
        try:
            learning.learn_now(studio, None, announce=False)
        except ComplyError:
            studio.spec = None

