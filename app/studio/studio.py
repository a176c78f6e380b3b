"""The studio: one viser server, one loop that owns the simulated world and the studio's state,
GUI callbacks that only submit intents.

Threads: viser runs callbacks in its thread pool; each reads the widgets it needs, builds an
:class:`app.studio.intents.Intent` and :meth:`Studio.submit`\\ s it. The loop thread
(:meth:`Studio.run`, or :meth:`Studio.tick` from a test) drains the queue through one handler
table (:func:`handler_table`: a kind without a handler raises), steps the physics in real time
(as many steps of ``world.timestep`` as wall time has passed, at most :data:`MAX_CATCH_UP_S` per
tick; a replay in whole 100 Hz ticks of :class:`scenes.replay.ReplayRun`) at 200 Hz, redraws the
panels the handlers marked, and draws a frame every :data:`FRAME_S` (40 frames/s) inside
``server.atomic()``. Only the loop touches the world's ``MjData`` and :class:`StudioState`.

Several tabs may be open; the hand gizmo is shared and the first tab that grabs it drives the
spring until it lets go or disconnects (:class:`app.studio.hand.Hand`). One gizmo shows at a time:
the hand's, or the replay start's while the Replay tab's "Move the start" is ticked.

The server answers only its own page (:mod:`app.studio.guard`: the WebSocket's Origin, and a
per-run secret in the URL beyond loopback) and caps uploads before viser buffers them
(:mod:`app.studio.upload_cap`).
"""

from __future__ import annotations

import queue
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import viser

from app.palette import CYAN, GOAL
from learner.errors import ComplyError
from learner.limits import DEFAULT_LIMITS, Limits

from . import guard, hand
from .demo_store import working_store
from .draw.mujoco_geoms import MjDrawing
from .draw.overlays import build_overlays
from .intents import Intent, Kind, UnknownIntent, UploadRefused
from .orientation import tilt_deg
from .state import Panel, StudioState
from .tabs import learn, learn_export, replay, sessions, teach, world
from .upload_cap import cap_uploads
from .world_link import DEFAULT_SCENE, WorldLink, make_world, scene_names

TICK_S = 1.0 / 200.0  # loop period [s]: intents are handled and physics stepped at 200 Hz
FRAME_S = 1.0 / 40.0  # drawn frame period [s]: 40 frames/s (smooth, light on a software renderer)
MAX_CATCH_UP_S = 0.1  # most simulated time per tick [s]; a slower machine runs below real time
FORCE_M_PER_N = 0.006  # arrow display scale [m per N]
VEL_M_PER_M_PER_S = 2.0  # arrow display scale [m per m/s]
#: torque arrow display scale [m per N·m]: the loose grip's 0.35 N·m at a 10° lag is 35 mm, a
#: peg's 1 N·m against the hole's edge 10 cm
TORQUE_M_PER_NM = 0.1
TOOL_BODIES = ("tool", "ft_sensor", "link7")  # dragging any of these pulls the spring
FIXTURE_BODIES = ("fixture",)  # what X-ray fixture draws see-through
EXAMPLES_DIR = Path(__file__).resolve().parents[2] / "sessions"

Handler = Callable[["Studio", Intent], None]
#: Where each tab's panel is redrawn from the state, in the order they are redrawn.
SHOW: dict[Panel, Callable[["Studio"], None]] = {
    Panel.WORLD: world.show, Panel.TEACH: teach.show, Panel.LEARN: learn.show,
    Panel.EXPORT: learn_export.show, Panel.REPLAY: replay.show, Panel.SESSIONS: sessions.show}


def handler_table() -> dict[Kind, Handler]:
    """Every intent kind's handler, gathered from the modules that own them (one each)."""
    table: dict[Kind, Handler] = {}
    for part in (hand, world, teach, learn, learn_export, replay, sessions):
        for kind, fn in part.HANDLERS.items():
            if kind in table:
                raise RuntimeError(f"two handlers for {kind}: {table[kind]} and {fn}")
            table[kind] = fn
    return table


@dataclass
class StudioGui:
    """The control panel's handles, one dataclass per tab (built by the tab's module)."""

    world: world.WorldPanel
    teach: teach.TeachPanel
    learn: learn.LearnPanel
    replay: replay.ReplayPanel
    sessions: sessions.SessionsPanel
    export: learn_export.ExportPanel  # the Learn tab's export block


class Studio:
    """The server, the loop and the state. ``start_loop=False`` lets a test drive :meth:`tick`."""

    def __init__(self, scene: str = DEFAULT_SCENE, host: str = "127.0.0.1", port: int = 8080,
                 sessions_dir: str | Path = "sessions", examples_dir: Path | None = EXAMPLES_DIR,
                 start_loop: bool = True, world_factory: Callable[..., WorldLink] = make_world,
                 verbose: bool = False, limits: Limits = DEFAULT_LIMITS):
        self.world_factory = world_factory
        self.limits = limits  # what an upload may be (max_upload_bytes) and hold
        self.sessions_dir = Path(sessions_dir)
        self.examples_dir = examples_dir
        self.intents: queue.Queue[Intent] = queue.Queue()
        self.handlers = handler_table()
        self.access = guard.Access.for_host(host)
        self.refusals = guard.RefusalLog()
        self.server = guard.guarded_server(
            self.access, lambda: viser.ViserServer(host=host, port=port, verbose=verbose),
            self.refusals)
        self.upload_cap = cap_uploads(self.server, limits.max_upload_bytes,
                                      self._upload_refused)
        self.server.gui.configure_theme(show_share_button=False, control_width="large",
                                        dark_mode=False, show_logo=False)
        self.server.scene.set_up_direction("+z")
        first_world = world_factory(scene)
        self.gui = self._build_gui(scene)
        self.drawing = MjDrawing(self.server.scene, first_world.model)
        self.drawing.update(first_world.data, static_too=True)
        self.overlays = build_overlays(self.server.scene)
        self.overlays.goal.set(first_world.goal()[None], np.array([GOAL]))
        self.hand = hand.Hand(self.server, first_world.tool_position(), self.submit)
        self.hand.attach_tool(self.drawing.nodes_of(TOOL_BODIES))
        # turned like the hand's (its z arrow down, clear of the pen above the opening); its
        # rotation rings (a rotational scene) tilt the start
        self.start_gizmo = self.server.scene.add_transform_controls(
            "/start_gizmo", scale=0.1, disable_rotations=not first_world.info.rotational,
            opacity=0.8, depth_test=False, position=first_world.default_start(),
            wxyz=hand.GIZMO_WXYZ, visible=False)
        self.server.scene.add_icosphere("/start_gizmo/marker", radius=0.006, color=CYAN)
        self.server.scene.add_label("/start_gizmo/label", "replay start",
                                    position=hand.LABEL_LOCAL_M)
        self.state = StudioState(world=first_world,
                                 store=working_store(self.sessions_dir, first_world.scene_dict()),
                                 learn_settings=learn.read_settings(self.gui.learn))
        world.scene_defaults_to_state(self)  # the hand's rotation and the learn's dof
        replay.reset_start(self)  # the start gizmo's rings on a rotational scene
        self._wire()
        teach.add_nudge_keys(self.server.gui, self.gui.teach, self.submit)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.server.on_client_connect(self._on_connect)
        self.server.on_client_disconnect(lambda c: self.submit(Intent(Kind.DISCONNECT, client=c)))
        sessions.refresh_session_list(self)
        self.refresh_panels()
        if start_loop:
            self._thread = threading.Thread(target=self.run, name="comply-studio", daemon=True)
            self._thread.start()

    # ---- construction ---------------------------------------------------------------------
    def _build_gui(self, scene: str) -> StudioGui:
        gui = self.server.gui
        world_panel = world.build(gui, scene_names(), scene)
        tabs = gui.add_tab_group()
        with tabs.add_tab("Teach", viser.Icon.HAND_FINGER):
            teach_panel = teach.build(gui)
        with tabs.add_tab("Learn", viser.Icon.BRAIN):
            learn_panel = learn.build(gui)
            export_panel = learn_export.build(gui)
        with tabs.add_tab("Replay", viser.Icon.PLAYER_PLAY):
            replay_panel = replay.build(gui)
        with tabs.add_tab("Sessions", viser.Icon.FOLDER):
            sessions_panel = sessions.build(gui)
        return StudioGui(world_panel, teach_panel, learn_panel, replay_panel, sessions_panel,
                         export=export_panel)

    def _wire(self) -> None:
        """Every callback only reads its widgets and submits an intent (each tab's ``wire``)."""
        world.wire(self.gui.world, self.submit)
        teach.wire(self.gui.teach, self.submit)
        learn.wire(self.gui.learn, self.submit)
        learn_export.wire(self.gui.export, self.submit)
        replay.wire(self.gui.replay, self.submit, self.start_gizmo)
        sessions.wire(self.gui.sessions, self.submit)

    def _upload_refused(self, client_id: int, filename: str, size: int, reason: str) -> None:
        """viser's event loop: an upload was refused before it was buffered (upload_cap)."""
        self.submit(Intent(Kind.UPLOAD_REFUSED, UploadRefused(filename, size, reason),
                           self.server.get_clients().get(client_id)))

    def _on_connect(self, client: viser.ClientHandle) -> None:
        world.aim_camera(client, self)

    @property
    def world(self) -> WorldLink:
        """The scene and its simulator (``state.world``; replaced when the world is rebuilt)."""
        return self.state.world

    def rebuild_world(self, scene: str, **params) -> None:
        """A new world (scene or its parameters changed); a recording under way is saved first,
        a replay under way ends. Called from the loop only."""
        new = self.world_factory(scene, **params)  # SceneError: nothing changes
        self.end_activity()
        self.state.world = new
        self.state.store.scene = new.scene_dict()
        self.drawing.remove()
        self.drawing = MjDrawing(self.server.scene, new.model)
        self.drawing.update(new.data, static_too=True)
        self.hand.attach_tool(self.drawing.nodes_of(TOOL_BODIES))
        hand.follow_tool(self)
        replay.reset_start(self)
        self.overlays.goal.set(new.goal()[None], np.array([GOAL]))
        replay.clear(self)  # the outcomes were of the old world

    def end_activity(self) -> None:
        """Before the arm is reset or the world replaced: save a recording under way (an anchor
        path re-run included) and end a replay under way."""
        if self.state.recording is not None:
            teach.finish_recording(self)
        replay.stop(self)

    # ---- intents ----------------------------------------------------------------------------
    def submit(self, intent: Intent) -> None:
        """Queue ``intent`` for the loop (any thread; what every GUI callback does)."""
        if not isinstance(intent, Intent):
            raise TypeError(f"submit: expected an Intent, got {intent!r}")
        self.intents.put(intent)

    def handle(self, intent: Intent) -> None:
        """Run ``intent``'s handler (the loop thread). A user's mistake (ComplyError) becomes
        one notification; an intent without a handler raises :class:`UnknownIntent`."""
        fn = self.handlers.get(intent.kind)
        if fn is None:
            raise UnknownIntent(f"no handler for intent {intent.kind!r}")
        try:
            fn(self, intent)
        except ComplyError as exc:
            self.notify("Not done", str(exc), client=intent.client, error=True)

    def drain(self) -> None:
        while True:
            try:
                intent = self.intents.get_nowait()
            except queue.Empty:
                return
            self.handle(intent)

    def refresh_panels(self) -> None:
        """Redraw the panels the handlers marked, from the state."""
        dirty = self.state.dirty
        for panel, show in SHOW.items():
            if panel in dirty:
                dirty.discard(panel)
                show(self)

    def notify(self, title: str, body: str, client=None, error: bool = False) -> None:
        """One notification to ``client`` (or to every tab when None)."""
        self.state.notifications.append((title, body))
        targets = [client] if client is not None else list(self.server.get_clients().values())
        for c in targets:
            try:
                c.add_notification(title, body, color="red" if error else "blue",
                                   auto_close_seconds=8.0 if error else 4.0)
            except Exception:  # a tab that closed meanwhile: the others still get it
                pass

    # ---- the loop -------------------------------------------------------------------------
    def _quanta_due(self, wall_dt: float, quantum_s: float) -> int:
        """Whole quanta of physics to run now; the remainder carries to the next tick."""
        s = self.state
        if not s.paused:
            s.sim_debt_s = min(s.sim_debt_s + wall_dt, MAX_CATCH_UP_S)
            n = int(s.sim_debt_s / quantum_s + 1e-9)
            s.sim_debt_s -= n * quantum_s
            return n
        n, s.steps_requested = s.steps_requested, 0
        return n

    def tick(self, wall_dt: float | None = None, draw: bool = True) -> None:
        """Drain intents, advance physics by ``wall_dt`` (default: wall time since last tick),
        redraw the marked panels, draw one frame (when ``draw``)."""
        s = self.state
        now = time.perf_counter()
        if wall_dt is None:
            wall_dt = now - s.last_tick_s
        s.last_tick_s = now
        self.drain()
        try:
            if s.replay is not None:  # whole 100 Hz ticks of the replay, judged by ReplayRun
                n_steps = s.replay.run.steps_per_tick
                for _ in range(self._quanta_due(wall_dt, n_steps * self.world.timestep)):
                    try:
                        self.world.tick_replay()
                    except ComplyError as exc:  # the physics blew up: the world was reset
                        replay.stop(self, str(exc))
                        raise
                    s.sim_time_total_s += n_steps * self.world.timestep
                    if s.replay.run.done:
                        replay.finish(self)
                        break
            else:
                n = self._quanta_due(wall_dt, self.world.timestep)
                for _ in range(n):
                    teach.before_physics_step(self)
                    try:
                        self.world.step()
                    except ComplyError:  # the physics blew up and the world was reset:
                        if s.recording is not None:  # keep what was recorded before it
                            teach.finish_recording(self)
                        raise
                s.sim_time_total_s += n * self.world.timestep
            replay.poll_batch(self)
            s.force_contact = world.contact_by_force(s.force_contact, self.world.wrist_force())
        finally:
            self.refresh_panels()
        if draw:
            self.draw()

    def run(self) -> None:
        last_draw = 0.0
        while not self._stop.is_set():
            t0 = time.perf_counter()
            draw = t0 - last_draw >= FRAME_S - 0.001
            if draw:
                last_draw = t0
            try:
                self.tick(draw=draw)
            except ComplyError as exc:  # e.g. the physics blew up: the world was reset
                self.notify("Simulation", str(exc), error=True)
            except Exception as exc:  # a bug: keep serving, show it, print the traceback
                import traceback

                traceback.print_exc()
                self.notify("Studio error", f"{type(exc).__name__}: {exc}", error=True)
            rest = TICK_S - (time.perf_counter() - t0)
            if rest > 0:
                self._stop.wait(rest)

    def draw(self) -> None:
        """One frame: the arm, the spring and the arrows, the live trails and plots, and (4 Hz)
        the readouts and the status line."""
        s, w, o = self.state, self.world, self.overlays
        x = w.tool_position()
        r = world.Readouts(w.hand_force(), w.wrist_force(), w.tool_velocity(), x,
                           w.goal_distance(x), s.force_contact, w.in_contact(),
                           w.hand_torque(), tilt_deg(w.tool_rotation()) if w.info.rotational
                           else None)
        frame = s.frames_drawn
        with self.server.atomic():
            self.drawing.update(w.data)
            self.drawing.see_through(FIXTURE_BODIES, s.xray)
            self.hand.show(not s.placing_start and s.replay is None)
            if self.start_gizmo.visible != s.placing_start:
                self.start_gizmo.visible = s.placing_start
            anchor = w.anchor()
            if anchor is not None:
                o.spring.set(anchor, x, float(np.linalg.norm(r.hand_N)))
                o.hand_arrow.set(x[None], FORCE_M_PER_N * r.hand_N[None])
                o.torque_arrow.set(x[None], TORQUE_M_PER_NM * r.hand_torque_Nm[None])
            else:
                o.spring.hide()
                o.hand_arrow.hide()
                o.torque_arrow.hide()
            o.wrist_arrow.set(x[None], FORCE_M_PER_N * r.wrist_N[None])
            o.velocity_arrow.set(x[None], VEL_M_PER_M_PER_S * r.velocity_m_per_s[None])
            o.drop_line.set(x, w.surface_below(x))
            teach.draw_live(self, frame)
            replay.draw_live(self, frame)
            if frame % 15 == 0:
                self.gui.world.readouts.content = world.format_readouts(r)
                self.gui.world.status.content = world.status_line(self)
        s.frames_drawn += 1
        s.rates.update(s.frames_drawn, s.sim_time_total_s)

    @property
    def real_time_factor(self) -> float:
        return float(self.state.rates.real_time_factor)

    @property
    def frame_rate(self) -> float:
        return float(self.state.rates.fps)

    @property
    def url(self) -> str:
        """The page's URL on this machine (with the secret beyond loopback)."""
        host = self.server.get_host()
        host = "127.0.0.1" if host.strip("[]") in guard.WILDCARD_HOSTS else host
        return self.access.page_url(host, self.server.get_port())

    @property
    def share_url(self) -> str | None:
        """The URL another machine opens (None on loopback): the host named with ``--host``,
        or for a wildcard this machine's name."""
        if self.access.secret is None:
            return None
        host = self.server.get_host()
        if host.strip("[]") in guard.WILDCARD_HOSTS:
            import socket
            host = socket.gethostname()
        return self.access.page_url(host, self.server.get_port())

    def stop(self) -> None:
        self._stop.set()
        if self.state.batch is not None:
            self.state.batch.cancel()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        self.server.stop()
