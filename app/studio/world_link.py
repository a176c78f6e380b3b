"""The studio's handle on the simulated world (:mod:`scenes`): teach, record, replay.

:class:`WorldLink` wraps one :class:`scenes.sim.Simulator` (which owns the ``MjData``) and its
teaching :class:`scenes.teaching.SpringController`, whose anchor is the operator's hand. A
demonstration is recorded by the simulator's own recorder (100 Hz, the same channels as
``comply teach``). The hand holds the tool's orientation too, toward an orientation anchor
(:meth:`WorldLink.set_orientation_anchor`), firmly (the pen's 40 N·m/rad) or loosely
(:data:`scenes.teaching.SOFT_HOLD`, :meth:`WorldLink.set_grip`). A replay is a
:class:`scenes.replay.ReplayRun` on this simulator: the same
placement, controller (Eq. 8, 12), stopping rule, time limit and success test as
``comply replay``; the studio's loop ticks it and draws it.
"""

from __future__ import annotations

import mujoco
import numpy as np

from learner import Demonstration
from learner.errors import ComplyError
from learner.segmentation import SegmentationConfig
from scenes.kinematics import UnreachableStart
from scenes.registry import SCENES, scene_info
from scenes.replay import ReplayRun
from scenes.robot import HOME_Q
from scenes.sim import Simulator
from scenes.teaching import SOFT_HOLD, SpringController, SpringParams
from scenes.world import build_world

DEFAULT_SCENE = "funnel"
START_HEIGHT_M = 0.03  # default start: this far above the centre of the scene's start region
HAND_START_HEIGHT_M = 0.07  # the arm starts (and resets) with the tip this far over the opening
CAMERA_MIN_SIZE_M = 0.03  # the default view frames at least this much fixture [m]
MIN_DEMO_SAMPLES = 10  # a shorter recording (0.1 s at 100 Hz) is not kept
#: Geom groups a drop line from the tip can land on: the fixtures, the table and the floor
#: (group 0); the arm and the tool (group 1) are not in the way.
SURFACE_GROUPS = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)
CONTACT_ON_N = SegmentationConfig().on_threshold_n  # [N] the learner's contact threshold
CONTACT_OFF_N = SegmentationConfig().off  # [N] and where its contact ends


def scene_names() -> tuple[str, ...]:
    """Registered scenes, the default first."""
    names = sorted(SCENES)
    return tuple([DEFAULT_SCENE] + [n for n in names if n != DEFAULT_SCENE])


def contact_by_force(was: bool, wrist_N: np.ndarray) -> bool:
    """Contact as the learner reads it, from the wrist force alone, with its hysteresis
    (:class:`learner.segmentation.SegmentationConfig`): on above CONTACT_ON_N, off below
    CONTACT_OFF_N. The loop keeps it in ``state.force_contact``."""
    f = float(np.linalg.norm(wrist_N))
    return f >= CONTACT_OFF_N if was else f > CONTACT_ON_N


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
        self._replay: ReplayRun | None = None
        self.home_q = self._posture_over_opening()
        self.reset()

    def _posture_over_opening(self) -> np.ndarray:
        """Joint angles (7,) [rad] with the tool down and its tip :data:`HAND_START_HEIGHT_M`
        over the middle of the scene's opening (the arm's home posture if out of reach)."""
        try:
            return self.sim.kin.solve_ik(self.hand_start())
        except UnreachableStart:
            return HOME_Q.copy()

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
        """The controller's Cartesian force on the arm [N] (a copy): the spring while teaching,
        Eq. 8's ``K (x* - x) - D ẋ`` during a replay."""
        return self.sim.controller.cartesian_force

    def hand_torque(self) -> np.ndarray:
        """The controller's torque about the tool tip [N·m], world axes (a copy): the spring's
        rotational part while teaching, the impedance's during a replay."""
        return np.asarray(getattr(self.sim.controller, "cartesian_torque", np.zeros(3)),
                          dtype=float)

    def tool_rotation(self) -> np.ndarray:
        """R_world_tool (3, 3) of the tool now."""
        return self.sim.tip_rotation()

    def orientation_anchor(self) -> np.ndarray:
        """(3, 3) the orientation the hand's spring pulls the tool toward."""
        return self.spring.orientation_anchor

    @property
    def loose_grip(self) -> bool:
        """The hand holds the tool loosely (:data:`scenes.teaching.SOFT_HOLD`)."""
        return self.spring.params == SOFT_HOLD

    def anchor(self) -> np.ndarray | None:
        """The hand's anchor while teaching; None during a replay."""
        return None if self._replay is not None else self.spring.anchor.copy()

    def q(self) -> np.ndarray:
        return self.sim.q

    def goal(self) -> np.ndarray:
        return np.asarray(self.info.goal, dtype=float)

    def goal_distance(self, p) -> float:
        """[m] from ``p`` (3,) to the scene's goal (a point, or a groove's bottom line)."""
        return self.info.goal_distance(p)

    def default_start(self) -> np.ndarray:
        r = self.info.start_region
        return r.center + START_HEIGHT_M * r.axis

    def hand_start(self) -> np.ndarray:
        """Where the tip starts, and returns on Reset arm: over the middle of the opening [m]."""
        r = self.info.start_region
        return r.center + HAND_START_HEIGHT_M * r.axis

    def fixture_size_m(self) -> float:
        """A length [m] for what is drawn over the fixture: the opening's radius or the
        half-width of a valley or groove."""
        if self.info.opening_radius is not None:
            return float(self.info.opening_radius)
        return float(self.info.geometry.get("half_width", 0.06))

    def camera(self) -> tuple[tuple, tuple]:
        """(position, look_at) of the default view: the fixture and the tool from the front
        and a little to the side, looking down into the opening at about 40°, the arm behind
        them; aimed a little to the fixture's right, so that it shows left of the middle of the
        page, clear of the control panel on the right."""
        g = self.goal()
        # 1 for the funnel; never closer than the chamfered hole's view (the peg's 15 mm
        # opening framed the hole so tightly that the peg 7 cm over it was out of the picture)
        size = max(self.fixture_size_m(), CAMERA_MIN_SIZE_M) / 0.06
        look = g + np.array([0.0, 0.0, 0.05 * size])
        offset = size * np.array([0.34, -0.30, 0.36])
        right = np.cross(-offset, [0.0, 0.0, 1.0])
        shift = 0.07 * size * right / np.linalg.norm(right)
        return (tuple(map(float, look + offset + shift)), tuple(map(float, look + shift)))

    def in_contact(self) -> bool:
        """The simulator's own contact flag (the tool touches a fixture now)."""
        return self.sim.in_contact()

    def surface_below(self, p) -> np.ndarray | None:
        """The first point (3,) [m] of a fixture, the table or the floor straight below ``p``,
        or None (a drop line's foot)."""
        geomid = np.zeros(1, dtype=np.int32)
        dist = mujoco.mj_ray(self.model, self.data, np.asarray(p, dtype=float),
                             np.array([0.0, 0.0, -1.0]), SURFACE_GROUPS, True, -1, geomid)
        if dist < 0:
            return None
        return np.asarray(p, dtype=float) - np.array([0.0, 0.0, dist])

    def scene_dict(self) -> dict:
        return {"name": self.name, **self.params}

    def grip_meta(self) -> dict:
        """How the hand holds the tool, for a recording's meta: ``hold`` (``"loose"`` or
        ``"firm"``) and the spring's rotational gains (what
        :func:`scenes.teacher.rerun_anchor_path` and Re-run anchor path read)."""
        p = self.spring.params
        return {"hold": "loose" if self.loose_grip else "firm", "spring_k_rot": p.k_rot,
                "spring_c_rot": p.c_rot, "spring_k_twist": p.k_twist,
                "spring_c_twist": p.c_twist}

    # ---- teaching -----------------------------------------------------------------------------
    def set_anchor(self, p) -> None:
        p = np.asarray(p, dtype=float)
        if p.shape == (3,) and np.isfinite(p).all():
            self.spring.set_anchor(p)

    def set_orientation_anchor(self, R_world_tool) -> None:
        """The hand's spring pulls the tool toward ``R_world_tool`` (3, 3)."""
        self.spring.set_orientation_anchor(R_world_tool)

    def set_grip(self, loose: bool) -> None:
        """Hold the tool loosely (:data:`SOFT_HOLD`) or firmly (the pen's default). The
        spring's gains are fixed when it is made, so a change makes a new spring with the same
        anchors; the arm stays where it is (during a replay the new spring waits for its end)."""
        params = SOFT_HOLD if loose else SpringParams()
        if self.spring.params == params:
            return
        old = self.spring
        self.spring = SpringController(params, R_hold=old.orientation_anchor)
        if self._replay is None:
            self.sim.set_controller(self.spring)  # reset(): anchor at the tip, posture here
        self.spring.set_anchor(old.anchor)

    def step(self) -> None:
        """One physics step; a blow-up resets the world and raises SimulationUnstable."""
        try:
            self.sim.step()
        except ComplyError:
            self.reset()
            raise

    def reset(self, q=None) -> None:
        """Arm at rest (the tip over the opening, or ``q`` (7,) [rad]), the spring anchored at
        the tool."""
        self._replay = None
        self.sim.set_controller(self.spring)
        self.sim.reset(self.home_q if q is None else q)

    # ---- recording (the simulator's recorder) --------------------------------------------
    def start_recording(self) -> None:
        self.sim.start_recording()

    def recorded(self, key: str, start: int = 0) -> np.ndarray:
        """The samples of ``key`` recorded so far, from ``start`` on
        (:meth:`scenes.sim.Simulator.recorded`)."""
        return self.sim.recorded(key, start)

    @property
    def n_recorded(self) -> int:
        return self.sim.n_recorded

    def stop_recording(self, name: str, meta: dict) -> Demonstration | None:
        """The demonstration, or None when fewer than :data:`MIN_DEMO_SAMPLES` were recorded."""
        n = self.sim.n_recorded
        try:
            demo = self.sim.stop_recording(name, meta)
        except ComplyError:  # fewer than 2 samples
            return None
        return demo if n >= MIN_DEMO_SAMPLES and demo.n_samples >= MIN_DEMO_SAMPLES else None

    # ---- replay ----------------------------------------------------------------------------
    @property
    def replaying(self) -> bool:
        return self._replay is not None

    def start_replay(self, spec, start, baseline: str | None = None,
                     start_rpy_deg=None) -> ReplayRun:
        """Put the arm at ``start`` (3,) [m], tilted by ``start_rpy_deg`` (roll, pitch, yaw
        [deg], None: pointing down), and hand it to the replay's controller; UnreachableStart /
        StartInsideFixture / a bad tilt (ComplyError) leave the teaching spring on."""
        try:
            if getattr(spec, "phases", None) is not None:  # a multi-phase spec: its chain
                run = _chain_run(self.world, spec, start, baseline, self.sim, start_rpy_deg)
            else:
                run = ReplayRun(self.world, spec, start, baseline, sim=self.sim,
                                start_rpy_deg=start_rpy_deg)
        except ComplyError:
            self.reset()
            raise
        self._replay = run
        return run

    def tick_replay(self) -> None:
        """One 100 Hz tick of the running replay; a blow-up resets the world (and raises)."""
        try:
            self._replay.tick()
        except ComplyError:
            self.reset()
            raise

    def end_replay(self) -> None:
        """Back to teaching: the spring takes the arm where the replay left it."""
        self._replay = None
        self.sim.set_controller(self.spring)


def _chain_run(world, chain, start, baseline, sim, start_rpy_deg):
    """A chain's replay on the live simulator (:class:`scenes.chain_replay.ChainReplayRun`); a
    baseline belongs to one compliant motion."""
    from scenes.chain_replay import ChainReplayRun
    if baseline is not None:
        raise ComplyError(f"{baseline} baseline: not for a multi-phase spec (untick it)")
    return ChainReplayRun(world, chain, start, sim=sim, start_rpy_deg=start_rpy_deg)


def make_world(name: str = DEFAULT_SCENE, **params) -> WorldLink:
    return WorldLink(name, **params)
