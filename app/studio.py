"""The studio: one viser server, one loop that owns the simulated world, GUI callbacks that only
record intent.

Threads: viser runs callbacks in its thread pool; each one puts an :class:`Intent` on a queue and
returns. The loop thread (:meth:`Studio.run`, or :meth:`Studio.tick` from a test) drains the queue,
steps the physics in real time (as many steps of ``world.timestep`` as wall time has passed, at
most :data:`MAX_CATCH_UP_S` per tick) at 200 Hz, and draws a frame every :data:`FRAME_S` (40 frames/s) inside ``server.atomic()``. Only the loop
touches the world's ``MjData``, the demonstration list and the learned spec.

Several tabs may be open; the hand gizmo is shared and the first tab that grabs it drives the
spring until it lets go or disconnects (:class:`app.hand.Hand`).
"""

from __future__ import annotations

import queue
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
import viser

from learner.errors import ComplyError

from . import actions, replaying
from .gui_learn import LearnGui, build_learn_gui
from .gui_replay import ReplayGui, build_replay_gui
from .gui_sessions import SessionsGui, build_sessions_gui
from .gui_teach import TeachGui, build_teach_gui, plot_data
from .gui_world import WorldGui, build_world_gui, format_readouts
from .hand import Hand
from .learn_view import LearnView
from .mjdraw import MjDrawing
from .overlays import BLUE, CYAN, GREEN, RED, ArrowSet, Markers, Spring, Trail
from .simlink import DEFAULT_SCENE, WorldLink, make_world, scene_names

TICK_S = 1.0 / 200.0  # loop period [s]: intents are handled and physics stepped at 200 Hz
FRAME_S = 1.0 / 40.0  # drawn frame period [s]: 40 frames/s (smooth, light on a software renderer)
MAX_CATCH_UP_S = 0.1  # most simulated time per tick [s]; a slower machine runs below real time
FORCE_M_PER_N = 0.006  # arrow display scale [m per N]
VEL_M_PER_M_PER_S = 2.0  # arrow display scale [m per m/s]
TOOL_BODIES = ("tool", "ft_sensor", "link7")  # dragging any of these pulls the spring
EXAMPLES_DIR = Path(__file__).resolve().parents[1] / "sessions"


@dataclass(frozen=True)
class Intent:
    """What a callback asks the loop to do: ``kind`` names a handler in :mod:`app.actions`."""

    kind: str
    payload: dict = field(default_factory=dict)
    client: Any = None  # the viser ClientHandle that asked, or None (Python / tests)


@dataclass
class StudioGui:
    world: WorldGui
    teach: TeachGui
    learn: LearnGui
    replay: ReplayGui
    sessions: SessionsGui


@dataclass
class Readouts:
    hand_N: np.ndarray
    wrist_N: np.ndarray
    velocity_m_per_s: np.ndarray


class Studio:
    """The studio's state owner. ``start_loop=False`` lets a test drive :meth:`tick` itself."""

    def __init__(self, scene: str = DEFAULT_SCENE, host: str = "127.0.0.1", port: int = 8080,
                 sessions_dir: str | Path = "sessions", examples_dir: Path | None = EXAMPLES_DIR,
                 start_loop: bool = True, world_factory: Callable[..., WorldLink] = make_world,
                 verbose: bool = False):
        self.world_factory = world_factory
        self.sessions_dir = Path(sessions_dir)
        self.examples_dir = examples_dir
        self.intents: queue.Queue[Intent] = queue.Queue()
        self.notifications: list[tuple[str, str]] = []  # (title, body), for tests and logs
        self.server = viser.ViserServer(host=host, port=port, verbose=verbose)
        self.server.gui.configure_theme(show_share_button=False, control_width="large",
                                        dark_mode=False, show_logo=False)
        self.server.scene.set_up_direction("+z")
        self.world = world_factory(scene)
        self.gui = self._build_gui(scene)
        self._build_scene()
        self.hand = Hand(self.server, self.world.tool_position(), self._put)
        self.hand.attach_tool(self.drawing.nodes_of(TOOL_BODIES))
        self.start_gizmo = self.server.scene.add_transform_controls(
            "/start_gizmo", scale=0.12, disable_rotations=True, opacity=0.8,
            position=self.world.default_start())
        self.server.scene.add_icosphere("/start_gizmo/marker", radius=0.008, color=CYAN)
        self.server.scene.add_label("/start_gizmo/label", "replay start", position=(0, 0, 0.03))
        self.server.scene.add_label("/hand/label", "hand (drag me)", position=(0, 0, 0.05))
        # loop-owned state
        self.paused = False
        self.step_once = 0
        self.recorder = None
        self.rerun_path: tuple[np.ndarray, np.ndarray, str] | None = None
        self.spec = None
        self.replay_running = False
        self.replay_x: list[np.ndarray] = []
        self.replay_results: list[tuple[bool, bool, str]] = []
        self.replay_map: list[tuple[np.ndarray, bool]] = []
        self.replay_trails: list[tuple[np.ndarray, bool]] = []
        self.batch = None
        self.store = actions.new_store(self)
        self.frames_drawn = 0
        self.sim_time_total = 0.0
        self._rate = {"t": time.perf_counter(), "frames": 0, "sim": 0.0, "fps": 0.0, "rtf": 0.0}
        self._last_tick = time.perf_counter()
        self._sim_debt = 0.0  # wall time not yet simulated [s]
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.server.on_client_connect(self._on_connect)
        self.server.on_client_disconnect(lambda c: self._put("disconnect", client=c))
        actions.refresh_session_list(self)
        if start_loop:
            self._thread = threading.Thread(target=self.run, name="comply-studio", daemon=True)
            self._thread.start()

    # ---- construction -------------------------------------------------------------------
    def _build_gui(self, scene: str) -> StudioGui:
        gui = self.server.gui
        world = build_world_gui(gui, scene_names(), scene)
        tabs = gui.add_tab_group()
        with tabs.add_tab("Teach", viser.Icon.HAND_FINGER):
            teach = build_teach_gui(gui)
        with tabs.add_tab("Learn", viser.Icon.BRAIN):
            learn = build_learn_gui(gui)
        with tabs.add_tab("Replay", viser.Icon.PLAYER_PLAY):
            replay = build_replay_gui(gui)
        with tabs.add_tab("Sessions", viser.Icon.FOLDER):
            sessions = build_sessions_gui(gui, ())
        g = StudioGui(world, teach, learn, replay, sessions)
        self._wire(g)
        return g

    def _wire(self, g: StudioGui) -> None:
        """Every callback only records intent."""
        put = self._put
        g.world.scene.on_update(lambda e: put("scene", name=g.world.scene.value))
        g.world.paused.on_update(lambda e: put("pause", paused=g.world.paused.value))
        g.world.step.on_click(lambda e: put("step"))
        g.world.reset.on_click(lambda e: put("reset", client=e.client))
        g.world.friction.on_update(lambda e: put("params"))
        g.world.tilt.on_update(lambda e: put("params"))
        g.teach.record.on_click(lambda e: put("record", client=e.client))
        g.teach.stop.on_click(lambda e: put("stop", client=e.client))
        g.teach.selected.on_update(lambda e: put("select"))
        g.teach.keep.on_update(lambda e: put("keep", kept=g.teach.keep.value))
        g.teach.rerun.on_click(lambda e: put("rerun", client=e.client))
        g.teach.delete.on_click(lambda e: put("discard"))
        g.learn.learn.on_click(lambda e: put("learn", client=e.client))
        g.learn.threshold.on_update(lambda e: put("relearn"))
        g.learn.estimator.on_update(lambda e: put("relearn"))
        g.learn.show_demo_arrows.on_update(lambda e: put("relearn"))
        g.learn.show_ellipsoids.on_update(lambda e: put("relearn"))
        g.replay.replay.on_click(lambda e: put("replay", client=e.client))
        g.replay.replay_many.on_click(lambda e: put("replay_many", client=e.client))
        g.replay.clear.on_click(lambda e: put("clear_map"))
        g.sessions.save.on_click(lambda e: put("save", client=e.client))
        g.sessions.load.on_click(lambda e: put("load", client=e.client))
        g.sessions.export.on_click(lambda e: put("export", client=e.client))
        g.sessions.upload.on_upload(lambda e: put("import", client=e.client,
                                                  name=g.sessions.upload.value.name,
                                                  data=g.sessions.upload.value.content))

    def _build_scene(self) -> None:
        scene = self.server.scene
        self.drawing = MjDrawing(scene, self.world.model)
        self.drawing.update(self.world.data, static_too=True)
        self.spring = Spring(scene, "/teach/spring")
        self.hand_arrow = ArrowSet(scene, "/teach/hand_force", RED)
        self.wrist_arrow = ArrowSet(scene, "/teach/wrist_force", BLUE)
        self.vel_arrow = ArrowSet(scene, "/teach/velocity", GREEN)
        self.trail = Trail(scene, "/teach/trail")
        self.demo_trails = Trail(scene, "/learned/demo_trails", free_color=(190, 190, 190),
                                 contact_color=(250, 180, 90), thickness_m=0.0015)
        self.replay_trail = Trail(scene, "/replay/trail", free_color=CYAN, contact_color=CYAN)
        self.markers = Markers(scene, "/replay/outcomes")
        self.learn_view = LearnView(scene)

    def rebuild_world(self, scene: str, **params) -> None:
        """A new world (scene or its parameters changed); called from the loop only."""
        self.world = self.world_factory(scene, **params)
        self.drawing.remove()
        self.drawing = MjDrawing(self.server.scene, self.world.model)
        self.drawing.update(self.world.data, static_too=True)
        self.hand.attach_tool(self.drawing.nodes_of(TOOL_BODIES))
        self.hand.move_to(self.world.tool_position())
        self.start_gizmo.position = self.world.default_start()
        self.replay_running = False

    def _on_connect(self, client: viser.ClientHandle) -> None:
        cam = self.world.camera()
        client.camera.position = cam[0]
        client.camera.look_at = cam[1]
        client.camera.up_direction = (0.0, 0.0, 1.0)

    # ---- intents --------------------------------------------------------------------------
    def _put(self, kind: str, client=None, **payload) -> None:
        self.intents.put(Intent(kind, payload, client))

    def notify(self, title: str, body: str, client=None, error: bool = False) -> None:
        """One notification to ``client`` (or to every tab when None)."""
        self.notifications.append((title, body))
        targets = [client] if client is not None else list(self.server.get_clients().values())
        for c in targets:
            try:
                c.add_notification(title, body, color="red" if error else "blue",
                                   auto_close_seconds=8.0 if error else 4.0)
            except Exception:  # a tab that just closed
                pass

    def drain(self) -> None:
        while True:
            try:
                intent = self.intents.get_nowait()
            except queue.Empty:
                return
            actions.handle(self, intent)

    # ---- the loop -------------------------------------------------------------------------
    def tick(self, wall_dt: float | None = None, draw: bool = True) -> None:
        """Drain intents, advance physics by ``wall_dt`` (default: wall time since last tick),
        draw one frame (when ``draw``)."""
        now = time.perf_counter()
        if wall_dt is None:
            wall_dt = now - self._last_tick
        self._last_tick = now
        self.drain()
        n = 0
        if not self.paused:  # whole steps; the remainder carries to the next tick
            self._sim_debt = min(self._sim_debt + wall_dt, MAX_CATCH_UP_S)
            n = int(self._sim_debt / self.world.timestep + 1e-9)
            self._sim_debt -= n * self.world.timestep
        elif self.step_once:
            n, self.step_once = self.step_once, 0
        for _ in range(n):
            actions.before_step(self)
            try:
                self.world.step()
            except ComplyError:  # the physics blew up and the world was reset:
                if self.recorder is not None:  # keep what was recorded before it
                    actions.finish_recording(self, None)
                raise
            actions.after_step(self)
        self.sim_time_total += n * self.world.timestep
        replaying.poll_batch(self)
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
            except Exception as exc:  # never let the loop die: tell the user and go on
                import traceback

                traceback.print_exc()
                self.notify("Studio error", f"{type(exc).__name__}: {exc}", error=True)
            rest = TICK_S - (time.perf_counter() - t0)
            if rest > 0:
                self._stop.wait(rest)

    def draw(self) -> None:
        w = self.world
        x = w.tool_position()
        r = Readouts(w.hand_force(), w.wrist_force(), w.tool_velocity())
        with self.server.atomic():
            self.drawing.update(w.data)
            anchor = w.anchor()
            if anchor is not None and not self.replay_running:
                self.spring.set(anchor, x, float(np.linalg.norm(r.hand_N)))
                self.hand_arrow.set(x[None], FORCE_M_PER_N * r.hand_N[None])
            else:
                self.spring.hide()
                self.hand_arrow.hide()
            self.wrist_arrow.set(x[None], FORCE_M_PER_N * r.wrist_N[None])
            self.vel_arrow.set(x[None], VEL_M_PER_M_PER_S * r.velocity_m_per_s[None])
            if self.recorder is not None and self.frames_drawn % 4 == 0:
                self.trail.set(self.recorder.positions(), self.recorder.contact_so_far())
            if self.replay_running and self.frames_drawn % 4 == 0 and len(self.replay_x) > 1:
                self.replay_trail.set(np.array(self.replay_x))
            if self.recorder is not None and self.frames_drawn % 20 == 0 \
                    and self.recorder.n_samples > 2:  # live plots while recording (2 Hz)
                t, _, f, v = self.recorder.arrays()
                fdata, vdata = plot_data(t, f, v, None)
                self.gui.teach.force_plot.data = fdata
                self.gui.teach.speed_plot.data = vdata
            if self.frames_drawn % 15 == 0:
                self.gui.world.readouts.content = format_readouts(r)
                self.gui.world.status.content = self.status_line()
        self.frames_drawn += 1
        self._count_rates()

    def _count_rates(self) -> None:
        rt = self._rate
        now = time.perf_counter()
        if now - rt["t"] >= 1.0:
            rt["fps"] = (self.frames_drawn - rt["frames"]) / (now - rt["t"])
            rt["rtf"] = (self.sim_time_total - rt["sim"]) / (now - rt["t"])
            rt.update(t=now, frames=self.frames_drawn, sim=self.sim_time_total)

    @property
    def real_time_factor(self) -> float:
        return float(self._rate["rtf"])

    @property
    def frame_rate(self) -> float:
        return float(self._rate["fps"])

    def status_line(self) -> str:
        mode = ("replaying" if self.replay_running else
                "recording" if self.recorder is not None else
                "paused" if self.paused else "teaching")
        return (f"**Comply** · {self.world.title} · {mode} · t = {self.world.time:.1f} s · "
                f"{self.frame_rate:.0f} fps · real-time ×{self.real_time_factor:.2f}")

    @property
    def url(self) -> str:
        host = self.server.get_host()
        host = "127.0.0.1" if host in ("0.0.0.0", "") else host
        return f"http://{host}:{self.server.get_port()}"

    def stop(self) -> None:
        self._stop.set()
        if self.batch is not None:
            self.batch.cancel()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        self.server.stop()
