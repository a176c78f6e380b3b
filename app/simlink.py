"""The studio's handle on the simulated world (:mod:`scenes`): teach with the spring, replay a spec.

:class:`WorldLink` wraps one :class:`scenes.sim.Simulator` (which owns the ``MjData``) and its two
controllers: the teaching :class:`scenes.teaching.SpringController` whose anchor is the operator's
hand, and the :class:`scenes.impedance.ImpedanceController` of a replay (Eq. 8, 12), stepped one
physics step at a time by the studio's loop. Replay success is judged as :func:`scenes.replay.
run_replay` does (still for 0.5 s with the stopping rule engaged, or the time limit; success
within the scene's tolerance of the goal). Batches of replays from random starts run with
``run_replay`` on their own simulators in a worker thread (:class:`ReplayBatch`), never on the
studio's ``MjData``.
"""

from __future__ import annotations

import queue
import threading

import numpy as np

from learner.errors import ComplyError
from scenes.registry import SCENES, scene_info
from scenes.replay import STILL_SPEED, STILL_TIME, make_controller, place_at_start, run_replay
from scenes.sim import Simulator
from scenes.teaching import SpringController
from scenes.world import build_world

DEFAULT_SCENE = "funnel"
START_HEIGHT_M = 0.03  # default start: this far above the centre of the scene's start region


def scene_names() -> tuple[str, ...]:
    """Registered scenes, the default first."""
    names = sorted(SCENES)
    return tuple([DEFAULT_SCENE] + [n for n in names if n != DEFAULT_SCENE])


def scene_defaults(name: str) -> dict:
    """The scene's default parameters (``friction``, and ``tilt_deg`` for funnels)."""
    return dict(SCENES[name].params) if name in SCENES else {}


class WorldLink:
    """One scene with its simulator; the studio's loop is the only caller."""

    def __init__(self, name: str = DEFAULT_SCENE, friction: float | None = None,
                 tilt_deg: float | None = None):
        self.name = name
        info = scene_info(name, friction, tilt_deg)  # raises SceneError (a ComplyError)
        self.params = dict(info.params)
        self.world = build_world(name, friction, tilt_deg)
        self.info = self.world.scene
        self.spring = SpringController()
        self.sim = Simulator(self.world, self.spring)
        self.model, self.data = self.sim.model, self.sim.data
        self.timestep = self.sim.dt
        self._replay = None  # (controller, max_duration, still_time)

    # ---- readings ---------------------------------------------------------------------------
    @property
    def title(self) -> str:
        return self.info.title

    @property
    def time(self) -> float:
        return self.sim.t

    def tool_position(self) -> np.ndarray:
        return self.sim.tip_position()

    def tool_velocity(self) -> np.ndarray:
        return self.sim.tip_velocity()

    def wrist_force(self) -> np.ndarray:
        """Tared force the tool exerts on the environment, world frame [N]."""
        return self.sim.sensor_wrench()[0]

    def hand_force(self) -> np.ndarray:
        """The controller's Cartesian force on the arm [N]: the spring while teaching."""
        return np.array(getattr(self.sim.controller, "cartesian_force", np.zeros(3)), float)

    def anchor(self) -> np.ndarray | None:
        """The hand's anchor while teaching; None during a replay."""
        return None if self._replay is not None else self.spring.anchor.copy()

    def q(self) -> np.ndarray:
        return self.sim.q

    def goal(self) -> np.ndarray:
        return np.asarray(self.info.goal, dtype=float)

    def default_start(self) -> np.ndarray:
        r = self.info.start_region
        return r.center + START_HEIGHT_M * r.axis

    def camera(self) -> tuple[tuple, tuple]:
        """(position, look_at) of a view on the fixture from the side, the arm to the left."""
        g = self.goal()
        return (tuple(g + np.array([0.20, -0.40, 0.22])), tuple(g + np.array([0.05, 0.0, 0.03])))

    def scene_dict(self) -> dict:
        return {"name": self.name, **self.params}

    # ---- teaching -----------------------------------------------------------------------------
    def set_anchor(self, p) -> None:
        p = np.asarray(p, dtype=float)
        if p.shape == (3,) and np.isfinite(p).all():
            self.spring.set_anchor(p)

    def step(self) -> None:
        try:
            self.sim.step()
        except ComplyError:
            self.reset()
            raise

    def reset(self, q=None) -> None:
        """Arm at rest (home, or ``q`` (7,) [rad]), the spring anchored at the tool."""
        self._replay = None
        self.sim.set_controller(self.spring)
        self.sim.reset(q)

    # ---- replay ------------------------------------------------------------------------------
    def start_replay(self, spec, start, stiff: bool = False) -> None:
        """Put the arm at ``start`` (3,) [m] and hand it to the impedance controller."""
        place_at_start(self.sim, start)  # UnreachableStart / StartInsideFixture: ComplyError
        ctrl = make_controller(spec, "stiff" if stiff else None)
        self.sim.set_controller(ctrl)
        travel = np.linalg.norm(self.goal() - np.asarray(start, dtype=float))
        self._replay = [ctrl, min(30.0, 2.0 * travel / max(spec.speed, 1e-3) + 3.0), 0.0,
                        self.sim.t]

    def replay_state(self) -> tuple[bool, bool, str]:
        """(done, success, message) of the running replay, judged like ``run_replay``."""
        if self._replay is None:
            return True, False, "no replay"
        ctrl, max_duration, still, t0 = self._replay
        speed = np.linalg.norm(self.sim.tip_velocity())
        still = still + self.timestep if (speed < STILL_SPEED and ctrl.holding) else 0.0
        self._replay[2] = still
        elapsed = self.sim.t - t0
        if still < STILL_TIME and elapsed < max_duration:
            return False, False, ""
        dist = self.info.goal_distance(self.tool_position())
        ok = dist <= self.info.tolerance
        why = "settled" if still >= STILL_TIME else f"time limit {max_duration:.0f} s"
        self._replay = None
        self.spring.reset(self.sim)
        self.sim.set_controller(self.spring)
        return True, bool(ok), f"{dist * 1000:.1f} mm from the goal after {elapsed:.1f} s ({why})"

    def start_batch(self, spec, n: int, spread_m: float, center, stiff: bool = False,
                    seed: int | None = None) -> "ReplayBatch":
        """Replays from ``n`` random starts within ±``spread_m`` of ``center`` across the
        expected direction, in a worker thread."""
        rng = np.random.default_rng(seed)
        d = np.asarray(self.info.expected_direction, dtype=float)
        u = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(d, u)
        c = np.asarray(center, dtype=float)
        starts = [c + rng.uniform(-spread_m, spread_m) * u + rng.uniform(-spread_m, spread_m) * v
                  for _ in range(n)]
        return ReplayBatch(self.world, spec, starts, "stiff" if stiff else None)


class ReplayBatch:
    """Replays from several starts in one worker thread; :meth:`collect` takes finished ones."""

    def __init__(self, world, spec, starts, baseline):
        self._out: queue.Queue = queue.Queue()
        self._left = len(starts)
        self._cancel = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(world, spec, starts, baseline),
                                        name="comply-replays", daemon=True)
        self._thread.start()

    def _run(self, world, spec, starts, baseline) -> None:
        for start in starts:
            if self._cancel.is_set():
                break
            try:
                r = run_replay(world, spec, start, baseline)
                msg = f"{r.goal_distance * 1000:.1f} mm from the goal"
                self._out.put((np.asarray(start), bool(r.success), r.trajectory, msg))
            except ComplyError as exc:
                self._out.put((np.asarray(start), False, np.zeros((0, 3)), str(exc)))
            except Exception as exc:  # keep the studio alive, report it as a failure
                self._out.put((np.asarray(start), False, np.zeros((0, 3)),
                               f"{type(exc).__name__}: {exc}"))

    def collect(self) -> list:
        out = []
        while True:
            try:
                out.append(self._out.get_nowait())
            except queue.Empty:
                break
        self._left -= len(out)
        return out

    def done(self) -> bool:
        return self._left <= 0 or (not self._thread.is_alive() and self._out.empty())

    def cancel(self) -> None:
        self._cancel.set()


def make_world(name: str = DEFAULT_SCENE, **params) -> WorldLink:
    return WorldLink(name, **params)

