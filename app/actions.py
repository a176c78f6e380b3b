"""What the studio's loop does with each intent, and the per-step teaching/replay bookkeeping.

Every function here runs in the loop thread (the only owner of the world and the studio state);
``handle`` dispatches an :class:`app.studio.Intent` to ``do_<kind>``. A user's mistake raises
:class:`learner.errors.ComplyError`; ``handle`` turns it into one notification and changes nothing.
"""

from __future__ import annotations

import time
import numpy as np

from learner.errors import ComplyError

from . import sessions_io
from .gui_learn import theta_histogram_png, theta_markdown
from .gui_replay import outcome_markdown
from .gui_teach import NO_DEMO, demo_table, plot_data
from .simlink import scene_defaults
from .teaching import DemoStore, Recorder, demo_velocity

OK_COLOR = np.array([60, 170, 60], np.uint8)
FAIL_COLOR = np.array([220, 50, 47], np.uint8)


def new_store(studio) -> DemoStore:
    """A fresh working session ``sessions/studio-YYYYmmdd-HHMMSS`` (created on the first demo)."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    folder = studio.sessions_dir / f"studio-{stamp}"
    return DemoStore(folder, studio.world.scene_dict())


def handle(studio, intent) -> None:
    fn = globals().get(f"do_{intent.kind}")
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
        studio.replay_x.append(w.tool_position())
        done, ok, msg = w.replay_state()
        if done:
            studio.replay_running = False
            stiff = studio.gui.replay.baseline.value
            studio.replay_results.append((bool(ok), stiff, msg))
            studio.replay_trails.append((np.array(studio.replay_x), bool(ok)))
            studio.replay_map.append((studio.replay_x[0], bool(ok)))
            studio.gui.replay.outcome.content = outcome_markdown(studio.replay_results)
            draw_map(studio)
            studio.replay_trail.set(np.array(studio.replay_x))
            studio.hand.move_to(w.tool_position())
            w.set_anchor(w.tool_position())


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


# ---- learn ------------------------------------------------------------------------------------
def do_learn(studio, intent) -> None:
    learn_now(studio, intent.client, announce=True)


def do_relearn(studio, intent) -> None:
    if studio.spec is not None:
        learn_now(studio, intent.client, announce=False)


def learn_now(studio, client, announce: bool) -> None:
    from learner import learn
    from learner.calibration import thetas

    s = studio.store
    kept = [d for d, k, m in zip(s.demos, s.kept, s.masks) if k and m.any()]
    skipped = [d.name for d, k, m in zip(s.demos, s.kept, s.masks) if k and not m.any()]
    if not kept:
        raise ComplyError("no kept demonstration with an in-contact phase: record one that "
                          "pushes into the fixture (or load a session)" if skipped else
                          "no kept demonstrations: record (or load) some first")
    g = studio.gui.learn
    threshold = float(g.threshold.value)
    spec = learn(kept, estimator=g.estimator.value, theta_threshold=threshold)
    studio.spec = spec
    batch = []
    if len(kept) >= 4:
        try:
            batch = thetas(kept, 4)
        except ComplyError:
            batch = []
    g.theta.content = theta_markdown(spec, threshold)
    g.histogram.image = theta_histogram_png(batch, threshold, spec.theta)
    draw_spec(studio)
    if announce:
        extra = f" (skipped, no contact: {', '.join(skipped)})" if skipped else ""
        studio.notify("Learned", f"θ = {spec.theta:.2f} → {spec.n_compliant_axes} compliant "
                      f"axes from {len(kept)} demonstrations{extra}", client=client)


def draw_spec(studio) -> None:
    spec = studio.spec
    if spec is None:
        studio.learn_view.hide()
        studio.demo_trails.hide()
        return
    kept = [(d, m) for d, m, k in zip(studio.store.demos, studio.store.masks, studio.store.kept)
            if k and m.any()]
    starts = np.array([d.x[np.argmax(m)] if m.any() else d.x[0] for d, m in kept])
    g = studio.gui.learn
    studio.learn_view.show(spec, studio.world.goal(), starts, g.show_demo_arrows.value,
                           g.show_ellipsoids.value)
    studio.demo_trails.set_many([d.x for d, _ in kept], [m for _, m in kept])


# ---- replay -----------------------------------------------------------------------------------
def do_replay(studio, intent) -> None:
    if studio.spec is None:
        raise ComplyError("nothing to replay: Learn first")
    if studio.recorder is not None:
        raise ComplyError("stop recording first")
    start = np.array(studio.start_gizmo.position, dtype=float)
    studio.world.start_replay(studio.spec, start, stiff=bool(studio.gui.replay.baseline.value))
    studio.replay_running = True
    studio.replay_x = [studio.world.tool_position()]
    studio.gui.replay.outcome.content = "Replaying…"


def do_replay_many(studio, intent) -> None:
    if studio.spec is None:
        raise ComplyError("nothing to replay: Learn first")
    if studio.batch is not None:
        raise ComplyError("a batch of replays is already running")
    g = studio.gui.replay
    studio.batch = studio.world.start_batch(studio.spec, int(g.n_starts.value),
                                            float(g.spread_m.value),
                                            np.array(studio.start_gizmo.position, dtype=float),
                                            stiff=bool(g.baseline.value))
    g.outcome.content = f"Replaying from {int(g.n_starts.value)} random starts…"


def poll_batch(studio) -> None:
    """Collect finished replays of a running batch (they run on their own MjData)."""
    if studio.batch is None:
        return
    for start, ok, x, msg in studio.batch.collect():
        studio.replay_map.append((start, ok))
        studio.replay_trails.append((x, ok))
        studio.replay_results.append((ok, bool(studio.gui.replay.baseline.value), msg))
        draw_map(studio)
        studio.gui.replay.outcome.content = outcome_markdown(studio.replay_results)
    if studio.batch.done():
        studio.batch = None


def draw_map(studio) -> None:
    if not studio.replay_map:
        studio.markers.hide()
        return
    pts = np.array([p for p, _ in studio.replay_map])
    cols = np.array([OK_COLOR if ok else FAIL_COLOR for _, ok in studio.replay_map])
    studio.markers.set(pts, cols)


def do_clear_map(studio, intent) -> None:
    studio.replay_map.clear()
    studio.replay_results.clear()
    studio.replay_trails.clear()
    studio.markers.hide()
    studio.replay_trail.hide()
    studio.gui.replay.outcome.content = outcome_markdown([])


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


def replace_demos(studio, demos, kept, spec=None) -> None:
    """Swap in a loaded session's demonstrations (after it was read completely)."""
    studio.store = new_store(studio)
    studio.store.replace_all(demos, kept)  # and copied into the new working folder
    studio.spec = None
    draw_spec(studio)
    refresh_demo_list(studio)
    if spec is not None or studio.store.kept_demos():
        try:
            learn_now(studio, None, announce=False)
        except ComplyError:
            studio.spec = None

