"""The studio: one viser server, one loop that owns the simulated world and the studio's state,
GUI callbacks that only submit intents, and the parts of the control panel in one list,
:data:`TABS` (each a :class:`app.studio.port.Tab`): the studio builds, wires, redraws and draws
them in that order and gathers their handlers, and they get the studio back only as a
:class:`app.studio.port.StudioPort` (or, in their callbacks, a :class:`~app.studio.port.Wiring`).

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
per-run secret in the URL beyond loopback), caps uploads before viser buffers them
(:mod:`app.studio.upload_cap`) and checks every widget value a tab sends against the widget
before viser keeps it (:mod:`app.studio.value_check`).
"""

from __future__ import annotations

import itertools
import queue
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace
from typing import Callable

import numpy as np
import viser

from app.files.session_folder import clean_sessions_folder
from app.palette import CYAN, GOAL
from learner.errors import ComplyError
from learner.formats.limits import DEFAULT_LIMITS, Limits

from . import (guard, hand, hand_moves, phase_marks, recording, recovery, replays, session_start,
               value_check)
from .camera import aim_camera
from .demo_store import working_store
from .draw.mujoco_geoms import MjDrawing
from .draw.overlays import build_overlays
from .intents import Intent, Kind, UnknownIntent, UploadRefused, ValueRefused
from .learning import default_dof, default_phases
from .orientation import GIZMO_WXYZ
from .port import Handler, Tab
from .session_list import refresh_session_list
from .state import Panel, StudioState
from .tabs import learn, learn_export, replay, sessions, teach, world
from .upload_cap import cap_uploads
from .world_link import DEFAULT_SCENE, WorldLink, contact_by_force, make_world, scene_defaults

TICK_S = 1.0 / 200.0  # loop period [s]: intents are handled and physics stepped at 200 Hz
FRAME_S = 1.0 / 40.0  # drawn frame period [s]: 40 frames/s (smooth, light on a software renderer)
MAX_CATCH_UP_S = 0.1  # most simulated time per tick [s]; a slower machine runs below real time
FORCE_M_PER_N = 0.006  # arrow display scale [m per N]
VEL_M_PER_M_PER_S = 2.0  # arrow display scale [m per m/s]
#: torque arrow display scale [m per N·m]: the loose grip's 0.35 N·m at a 10° lag is 35 mm, a
#: peg's 1 N·m against the hole's edge 10 cm
TORQUE_M_PER_NM = 0.1
#: dragging any of these pulls the spring; not the pen ("tool"), along which the gizmo's blue
#: arrow runs (a handle in front of the arrow would take its grabs: app/studio/hand.py)
TOOL_BODIES = ("ft_sensor", "link7")
#: [px] the start gizmo's arrows and rings, easier to grab than viser's 2.5; it has no plane
#: squares, which lay where its rings' middles are (drei's arcs: 0.65 × its 0.1 m scale)
START_LINE_WIDTH = 5.0
START_AXIS_M = 0.12  # [m] the start's tool axis drawn this long (the peg's length)
FIXTURE_BODIES = ("fixture",)  # what X-ray fixture draws see-through
EXAMPLES_DIR = Path(__file__).resolve().parents[2] / "sessions"

#: The parts of the control panel, in the order they are built (on the page, top to bottom, tab
#: by tab), redrawn and drawn: the always-visible top, then the four tabs (the export block in the
#: Learn tab, under the learn's own widgets).
TABS: tuple[Tab, ...] = (world, teach, learn, learn_export, replay, sessions)


def handler_table() -> dict[Kind, Handler]:
    """Every intent kind's handler, gathered from the parts that own them (one each): the hand's
    moves, the value check, the recovery of a cut-off recording and the tabs."""
    table: dict[Kind, Handler] = {}
    for part in (hand_moves, value_check, recovery, *TABS):
        for kind, fn in part.HANDLERS.items():
            if kind in table:
                raise RuntimeError(f"two handlers for {kind}: {table[kind]} and {fn}")
            table[kind] = fn
    return table


class Studio:
    """The server, the loop and the state (a :class:`app.studio.port.StudioPort` for the tabs).
    ``start_loop=False`` lets a test drive :meth:`tick`."""

    def __init__(self, scene: str = DEFAULT_SCENE, host: str = "127.0.0.1", port: int = 8080,
                 sessions_dir: str | Path = "sessions", examples_dir: Path | None = EXAMPLES_DIR,
                 start_loop: bool = True, world_factory: Callable[..., WorldLink] = make_world,
                 verbose: bool = False, limits: Limits = DEFAULT_LIMITS):
        self.world_factory = world_factory
        self.limits = limits  # what an upload may be (max_upload_bytes) and hold
        self.sessions_dir = Path(sessions_dir)
        for note in clean_sessions_folder(self.sessions_dir):  # a killed save's or load's
            print(f"comply studio: cleaned up {self.sessions_dir}/{note}", file=sys.stderr)
        self.examples_dir = examples_dir
        self.intents: queue.Queue[Intent] = queue.Queue()
        self.handlers = handler_table()
        self.access = guard.Access.for_host(host)
        self.refusals = guard.RefusalLog()
        self.server = guard.guarded_server(
            self.access, lambda: viser.ViserServer(host=host, port=port, verbose=verbose),
            self.refusals)
        self.notices = value_check.Notices()  # refusal notifications per tab, bounded
        self.upload_cap = cap_uploads(self.server, limits.max_upload_bytes,
                                      self._upload_refused)
        self.value_check = value_check.check_widget_values(self.server, self._value_refused)
        self.server_gui = self.server.gui  # what every tab shows
        self.server.gui.configure_theme(show_share_button=False, control_width="large",
                                        dark_mode=False, show_logo=False)
        self.server.scene.set_up_direction("+z")
        first_world = world_factory(scene)
        self.state = StudioState(world=first_world,
                                 store=working_store(self.sessions_dir, first_world.scene_dict()))
        self.panels = self._build_gui()
        #: each part's panel by its NAME (``studio.gui.learn.learn`` is the Learn button)
        self.gui = SimpleNamespace(**{t.NAME: self.panels[t] for t in TABS})
        self.drawing = MjDrawing(self.server.scene, first_world.model)
        self.drawing.update(first_world.data, static_too=True)
        self.overlays = build_overlays(self.server.scene)
        self.overlays.goal.set(first_world.goal()[None], np.array([GOAL]))
        self.hand = hand.Hand(self.server, first_world.tool_position(), self.submit)
        self.hand.attach_tool(self.drawing.nodes_of(TOOL_BODIES))
        # at rest like the hand's rings (half a turn about x: its rings, on a rotational scene,
        # below and beside the tip; its green arrow along -y), its rings tilt the start
        self.start_gizmo = self.server.scene.add_transform_controls(
            "/start_gizmo", scale=0.1, line_width=START_LINE_WIDTH, disable_sliders=True,
            disable_rotations=not first_world.info.rotational,
            opacity=0.8, depth_test=False, position=first_world.default_start(),
            wxyz=GIZMO_WXYZ, visible=False)
        self.server.scene.add_icosphere("/start_gizmo/marker", radius=0.006, color=CYAN)
        # the tool's axis from the start's tip up (the gizmo's z is the tool's, down): it tilts
        # with the rings, so the start's tilt shows in the scene, not only in the tab's text
        axis = np.array([[[0.0, 0.0, 0.0], [0.0, 0.0, -START_AXIS_M]]])
        self.server.scene.add_line_segments("/start_gizmo/tool_axis", points=axis, colors=CYAN,
                                            thickness=0.002)
        self.server.scene.add_label("/start_gizmo/label", "replay start",
                                    position=hand.LABEL_LOCAL_M)
        self._scene_defaults_to_state()  # the hand's rotation and the learn's dof
        replays.reset_start(self)  # the start gizmo's rings on a rotational scene
        for tab in TABS:  # every callback only reads its widgets and submits an intent
            tab.wire(self.panels[tab], self)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.server.on_client_connect(lambda c: aim_camera(c, self.world))
        self.server.on_client_disconnect(lambda c: self.submit(Intent(Kind.DISCONNECT, client=c)))
        refresh_session_list(self)
        recovery.offer_left_behind(self)  # a recording a killed studio left: keep or discard?
        self.refresh_panels()
        if start_loop:
            self._thread = threading.Thread(target=self.run, name="comply-studio", daemon=True)
            self._thread.start()

    # ---- construction ---------------------------------------------------------------------
    def _build_gui(self) -> dict[Tab, object]:
        """Each part's panel, built in :data:`TABS`' order: the parts without a title on top,
        then one page tab per title (consecutive parts with the same title share it)."""
        gui, panels, group = self.server.gui, {}, None
        for title, parts in itertools.groupby(TABS, key=lambda t: t.TITLE):
            parts = list(parts)
            if title is None:
                panels.update((t, t.build(gui, self.state)) for t in parts)
                continue
            group = group or gui.add_tab_group()
            with group.add_tab(title, parts[0].ICON):
                panels.update((t, t.build(gui, self.state)) for t in parts)
        return panels

    def _upload_refused(self, client_id: int, filename: str, size: int, reason: str) -> None:
        """viser's event loop: an upload was refused before it was buffered (upload_cap)."""
        if self.notices.allow(client_id):
            self.submit(Intent(Kind.UPLOAD_REFUSED, UploadRefused(filename, size, reason),
                               self.server.get_clients().get(client_id)))

    def _value_refused(self, client_id: int, label: str, reason: str) -> None:
        """viser's event loop: a widget value a tab sent was refused (value_check)."""
        if self.notices.allow(client_id):
            self.submit(Intent(Kind.VALUE_REFUSED, ValueRefused(label, reason),
                               self.server.get_clients().get(client_id)))

    @property
    def world(self) -> WorldLink:
        """The scene and its simulator (``state.world``; replaced when the world is rebuilt)."""
        return self.state.world

    def clients(self) -> list:
        """The tabs (viser clients) open now."""
        return list(self.server.get_clients().values())

    # ---- the world changes (loop thread) ------------------------------------------------------
    def rebuild_world(self, scene: str, new_session: bool = False, **params) -> None:
        """A new world (scene or its parameters changed); a recording under way is saved first,
        a replay under way ends; with ``new_session`` a new session begins on it (a new scene).
        Called from the loop only."""
        new = self.world_factory(scene, **params)  # SceneError: nothing changes
        self.end_activity()
        self.state.world = new
        if new_session:
            session_start.begin_session(self)
        self.state.store.scene = new.scene_dict()
        self.drawing.remove()
        self.drawing = MjDrawing(self.server.scene, new.model)
        self.drawing.update(new.data, static_too=True)
        self.hand.attach_tool(self.drawing.nodes_of(TOOL_BODIES))
        hand_moves.follow_tool(self)
        replays.reset_start(self)
        self.overlays.goal.set(new.goal()[None], np.array([GOAL]))
        replays.clear(self)  # the outcomes were of the old world

    def change_scene(self, name: str, friction: float, new_session: bool = False) -> None:
        """A new fixture with ``friction`` and the scene's default tilt (the scene picker, a
        session load); a recording under way is saved first; with ``new_session`` a new session
        begins on it (:mod:`app.studio.session_start`); every tab looks at it."""
        params = {"friction": float(friction)}
        defaults = scene_defaults(name)
        if "tilt_deg" in defaults:
            params["tilt_deg"] = float(defaults["tilt_deg"])
        self.rebuild_world(name, new_session=new_session, **params)
        self._scene_defaults_to_state()
        self.state.dirty |= {Panel.WORLD, Panel.LEARN}  # the picker, the tilt; the spec's origin
        for client in self.clients():  # a new fixture: look at it
            aim_camera(client, self.world)

    def _scene_defaults_to_state(self) -> None:
        """What a scene chooses for the operator: on a rotational one (``rotational: true``,
        e.g. ``peg-in-hole``) the hand guides with rotation and Learn learns 6-D; on the paper's
        scenes translation only and 3-D. When the studio opens and when the scene changes."""
        hand_moves.set_rotation(self, bool(self.world.info.rotational))
        s = self.state
        phase_marks.clear(self)  # another fixture: no phases of the old one's recordings
        dof, phases = default_dof(self.world.name), default_phases(self.world.name)
        if (s.learn_settings.dof, s.learn_settings.phases) != (dof, phases):
            s.learn_settings = replace(s.learn_settings, dof=dof, phases=phases)
            s.dirty.add(Panel.LEARN)

    def end_activity(self) -> None:
        """Before the arm is reset or the world replaced: save a recording under way (an anchor
        path re-run included) and end a replay under way."""
        if self.state.recording is not None:
            recording.finish_recording(self)
        replays.stop(self)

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
        for tab in TABS:
            if tab.PANEL in dirty:
                dirty.discard(tab.PANEL)
                tab.show(self.panels[tab], self)

    def notify(self, title: str, body: str, client=None, error: bool = False) -> None:
        """One notification to ``client`` (or to every tab when None)."""
        self.state.notifications.append((title, body))
        for c in [client] if client is not None else self.clients():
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
                        replays.stop(self, str(exc))
                        raise
                    s.sim_time_total_s += n_steps * self.world.timestep
                    if s.replay.run.done:
                        replays.finish(self)
                        break
            else:
                n = self._quanta_due(wall_dt, self.world.timestep)
                for _ in range(n):
                    recording.before_physics_step(self)
                    try:
                        self.world.step()
                    except ComplyError:  # the physics blew up and the world was reset:
                        if s.recording is not None:  # keep what was recorded before it
                            recording.finish_recording(self)
                        raise
                s.sim_time_total_s += n * self.world.timestep
                if n:
                    hand_moves.yield_to_upright(self, n * self.world.timestep)
            recording.flush_journal(self)  # the recording under way, written as it comes
            replays.poll_batch(self)
            s.force_contact = contact_by_force(s.force_contact, self.world.wrist_force())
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
        """One frame: the arm, the spring and the arrows, then what each part draws live (the
        trails and plots while recording or replaying, the readouts and the status line)."""
        s, w, o = self.state, self.world, self.overlays
        x = w.tool_position()
        hand_N, wrist_N = w.hand_force(), w.wrist_force()
        frame = s.frames_drawn
        with self.server.atomic():
            self.drawing.update(w.data)
            self.drawing.see_through(FIXTURE_BODIES, s.xray)
            self.hand.show(not s.placing_start and s.replay is None)
            if self.start_gizmo.visible != s.placing_start:
                self.start_gizmo.visible = s.placing_start
            anchor = w.anchor()
            if anchor is not None:
                o.spring.set(anchor, x, float(np.linalg.norm(hand_N)))
                o.hand_arrow.set(x[None], FORCE_M_PER_N * hand_N[None])
                o.torque_arrow.set(x[None], TORQUE_M_PER_NM * w.hand_torque()[None])
            else:
                o.spring.hide()
                o.hand_arrow.hide()
                o.torque_arrow.hide()
            o.wrist_arrow.set(x[None], FORCE_M_PER_N * wrist_N[None])
            o.velocity_arrow.set(x[None], VEL_M_PER_M_PER_S * w.tool_velocity()[None])
            o.drop_line.set(x, w.surface_below(x))
            for tab in TABS:
                tab.draw(self.panels[tab], self, frame)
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
