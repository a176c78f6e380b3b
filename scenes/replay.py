"""Run a learned spec (or the stiff baseline) from a start to completion and judge it.

A start is the tool tip's position in the world frame [m] and, optionally, the tool's orientation
there (``start_rpy_deg``: roll, pitch, yaw [deg] about the world axes from pointing straight down,
:func:`scenes.frames.tool_rotation_from_rpy`); the arm is put there by IK (the tool pointing down
without it). A start the arm cannot reach raises :class:`UnreachableStart`; a start where the tool
would be inside a fixture raises :class:`StartInsideFixture` (both exit 2 on the CLI).

The controller holds the start's orientation: stiffly (k_rot = 60 N·m/rad, the 3-D spec's hold,
unchanged for starts pointing down), or with the rotational stiffness of a 6-D spec
(:mod:`scenes.impedance`), so a 3-D and a 6-D spec from the same tilted start compare directly.
Baselines: ``stiff`` (position control, K = 3000 N/m I, the stiff hold) and ``soft-wrist`` (the
spec's translational K with a uniformly soft wrist, ``K_rot = K_ROT_SOFT I``).

The run ends when the tip has been still (< 2 mm/s) for 0.5 s with the stopping rule engaged
(:mod:`scenes.impedance`), or at ``max_duration``. Success: the final tip within the scene's
tolerance (6 mm) of the goal (point, or the bottom line of a groove).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from learner.controller import STILL_SPEED, STILL_TIME
from learner.errors import ComplyError

from .frames import R_TOOL_DOWN, tool_rotation_from_rpy
from .impedance import ImpedanceController, ImpedanceParams, rotational_damping_for
from .kinematics import UnreachableStart
from .sim import Simulator
from .world import World

BASELINES = ("stiff", "soft-wrist")
#: Where a replay's controller takes J and f_dyn from unless told (:data:`scenes.impedance.DYNAMICS`:
#: "pinocchio", the controller's own model; "mujoco-compiled", MuJoCo's, its control periods in C:
#: docs/scenes.md, Speed). ``app.bench.speed`` measures the replays' controller.
REPLAY_DYNAMICS = "pinocchio"
MAX_DURATION_S = 30.0  # [s] the longest a replay runs unless its caller says otherwise
K_ROT_SOFT = 2.0  # [N·m/rad] the soft-wrist baseline, about every axis (docs/six_d.md)


def _norm(v: np.ndarray) -> float:
    """|v| of a vector: ``np.linalg.norm``'s own sqrt(v · v), without its checks."""
    return math.sqrt(v.dot(v))


class StartInsideFixture(ComplyError):
    """The requested start puts the tool inside a fixture or the table."""


@dataclass(frozen=True)
class ReplayResult:
    success: bool
    final_position: np.ndarray  # (3,) [m] tool tip at the end, world
    goal_distance: float  # [m]
    max_contact_force: float  # [N] largest total contact force on the tool (100 Hz samples)
    duration: float  # [s] simulated
    settled: bool  # ended by the stillness rule (else by max_duration)
    controller: str  # "impedance" | "stiff" | "soft-wrist"
    trajectory: np.ndarray  # (N, 3) [m] tip at 100 Hz
    #: [N·m] largest |torque| the tool exerted about its tip (tared wrist sensor, 100 Hz)
    max_tip_torque: float = 0.0
    #: the tool's tilt from pointing down at the end [deg] (None unless the start gave one)
    final_tilt_deg: float | None = None
    start_rpy_deg: tuple[float, float, float] | None = None
    #: a chain's replay (:mod:`scenes.chain_replay`): the 1-based phase it ended in, how many
    #: it has, and each switch (time [s], the phase left, the rule that fired); else None
    phase: int | None = None
    n_phases: int | None = None
    switches: tuple[dict, ...] = ()

    def to_dict(self) -> dict:
        d = {"success": self.success, "final_position": self.final_position.tolist(),
             "goal_distance": self.goal_distance, "max_contact_force": self.max_contact_force,
             "duration": self.duration, "settled": self.settled,
             "controller": self.controller}
        if self.start_rpy_deg is not None:
            d["start_rpy_deg"] = list(self.start_rpy_deg)
            d["max_tip_torque"] = self.max_tip_torque
            d["final_tilt_deg"] = self.final_tilt_deg
        if self.phase is not None:
            d.update(phase=self.phase, n_phases=self.n_phases,
                     switches=[dict(s) for s in self.switches])
        return d


def start_rotation(start_rpy_deg) -> np.ndarray:
    """The tool's orientation (3, 3) at a start tilted by ``start_rpy_deg`` (None: pointing
    down); a one-line :class:`ComplyError` unless it is three finite numbers, roll and pitch
    within ±90° (beyond, the tool points up) and yaw within ±180°."""
    if start_rpy_deg is None:
        return R_TOOL_DOWN
    try:
        rpy = np.asarray(start_rpy_deg, dtype=float)
    except (TypeError, ValueError):
        rpy = np.full(1, np.nan)
    if rpy.shape != (3,) or not np.isfinite(rpy).all() or (np.abs(rpy[:2]) > 90).any() \
            or abs(rpy[2]) > 180:
        raise ComplyError(f"start-rpy: expected three finite angles R P Y in degrees (roll and "
                          f"pitch within ±90, yaw within ±180), got {list(start_rpy_deg)}")
    return tool_rotation_from_rpy(rpy)


def place_at_start(sim: Simulator, start, R_tool=None) -> np.ndarray:
    """Put the arm at rest with the tip at ``start`` (3,) [m] and the tool at ``R_tool`` (3, 3)
    (None: pointing down); returns q (7,) [rad]."""
    start = np.asarray(start, dtype=float)
    if start.shape != (3,) or not np.isfinite(start).all():
        raise ComplyError(f"start: expected three finite numbers X Y Z in metres, got {start}")
    q = sim.kin.solve_ik(start) if R_tool is None else sim.kin.solve_ik(start, R_tool)
    sim.reset(q)
    region = sim.world.scene.start_region
    suggestion = np.round(region.center + 0.03 * region.axis, 3).tolist()
    for i in range(sim.data.ncon):
        c = sim.data.contact[i]
        ids = sim.world.ids
        pair = {int(c.geom1), int(c.geom2)}
        if pair & ids.tool_geoms and pair & ids.fixture_geoms and c.dist < 0:
            name = mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_GEOM,
                                     int((pair & ids.fixture_geoms).pop())) or "fixture"
            raise StartInsideFixture(
                f"start {np.round(start, 4).tolist()} m puts the tool inside the fixture "
                f"({name}); start above the fixture, e.g. {suggestion}")
    return q


def make_controller(spec, baseline: str | None = None, R_hold=R_TOOL_DOWN,
                    params: ImpedanceParams | None = None,
                    dynamics: str = REPLAY_DYNAMICS) -> ImpedanceController:
    """The spec's impedance (6-D when the spec is; ``params``: its other gains, default
    :class:`ImpedanceParams`), or a baseline (:data:`BASELINES`), holding ``R_hold`` (3, 3);
    ``dynamics``: where its J and f_dyn come from (:data:`scenes.impedance.DYNAMICS`)."""
    if baseline is None:
        return ImpedanceController.from_spec(spec, params, R_hold=R_hold, dynamics=dynamics)
    if baseline == "stiff":
        return ImpedanceController.stiff_baseline(spec.direction, spec.speed, R_hold=R_hold,
                                                  dynamics=dynamics)
    if baseline == "soft-wrist":
        params = ImpedanceParams(c_rot=rotational_damping_for(K_ROT_SOFT))
        return ImpedanceController(spec.stiffness, spec.direction, spec.speed, params, R_hold,
                                   rotational_stiffness=K_ROT_SOFT * np.eye(3),
                                   dynamics=dynamics)
    raise ComplyError(f"baseline: expected one of {', '.join(BASELINES)}, got {baseline!r}")


class ReplayRun:
    """A replay that the caller steps: ``tick()`` advances one 100 Hz period (10 physics steps)
    and updates the stopping bookkeeping; ``done`` tells when it has settled or timed out;
    ``result()`` judges it. ``sim`` (the :class:`Simulator`) can be read between ticks.

    ``sim``: run on this simulator of ``world`` (the studio's live one, which it draws) instead
    of a new one; the arm is put at the start and the simulator's controller replaced (give it
    back its own controller afterwards). The run is the same either way.

    ``params``: the impedance's other gains (rotational stiffness...; default
    :class:`ImpedanceParams`), e.g. those an exported controller's files give. ``dynamics``:
    the controller's J and f_dyn from pinocchio (default) or MuJoCo (:mod:`scenes.impedance`)."""

    def __init__(self, world: World, spec, start, baseline: str | None = None,
                 max_duration: float | None = None, sim: Simulator | None = None,
                 start_rpy_deg=None, params: ImpedanceParams | None = None,
                 dynamics: str = REPLAY_DYNAMICS):
        if sim is not None and sim.world is not world:
            raise ComplyError("replay: the simulator given belongs to another world")
        self.world = world
        R_start = start_rotation(start_rpy_deg)
        self.start_rpy_deg = None if start_rpy_deg is None else tuple(
            float(a) for a in start_rpy_deg)
        self.sim = Simulator(world) if sim is None else sim
        self.start = np.asarray(start, dtype=float)
        place_at_start(self.sim, self.start, None if start_rpy_deg is None else R_start)
        self.controller = make_controller(spec, baseline, R_start, params, dynamics)
        self.sim.set_controller(self.controller)
        self.baseline = baseline
        if max_duration is None:
            travel = np.linalg.norm(world.scene.goal - self.start)
            max_duration = min(MAX_DURATION_S, 2.0 * travel / max(spec.speed, 1e-3) + 3.0)
        self.max_duration = float(max_duration)
        self._n_tick = int(round(self.sim.control_period / self.sim.dt))
        self._still = 0.0
        self.settled = False
        self.max_contact_force = 0.0
        self.max_tip_torque = 0.0
        self.trajectory: list[np.ndarray] = []

    @property
    def steps_per_tick(self) -> int:
        """Physics steps that one :meth:`tick` advances."""
        return self._n_tick

    @property
    def done(self) -> bool:
        return self.settled or self.sim.t >= self.max_duration

    def tick(self) -> None:
        sim = self.sim
        sim.step(self._n_tick)
        self.trajectory.append(sim.tip_position())
        self.max_contact_force = max(self.max_contact_force, _norm(sim.contact_force()))
        if self.start_rpy_deg is not None:
            self.max_tip_torque = max(self.max_tip_torque, _norm(sim.tip_torque()))
        slow = _norm(sim.tip_velocity()) < STILL_SPEED
        held = slow and self.controller.holding
        self._still = self._still + sim.control_period if held else 0.0
        self.settled = self._still >= STILL_TIME

    def result(self) -> ReplayResult:
        final = self.sim.tip_position()
        dist = self.world.scene.goal_distance(final)
        tilt = None
        if self.start_rpy_deg is not None:
            R = self.sim.tip_rotation()
            tilt = float(np.degrees(np.arccos(np.clip(-R[2, 2], -1.0, 1.0))))
        return ReplayResult(bool(dist <= self.world.scene.tolerance), final, dist,
                            self.max_contact_force, self.sim.t, self.settled,
                            "impedance" if self.baseline is None else self.baseline,
                            np.array(self.trajectory).reshape(-1, 3), self.max_tip_torque,
                            tilt, self.start_rpy_deg)


def run_replay(world: World, spec, start, baseline: str | None = None,
               max_duration: float | None = None, start_rpy_deg=None,
               params: ImpedanceParams | None = None,
               dynamics: str = REPLAY_DYNAMICS) -> ReplayResult:
    """Reproduce ``spec`` (a :class:`learner.LearnedSpec`, or anything with ``stiffness``,
    ``direction``, ``speed``; 6-D when it has a ``rotational`` part) from ``start`` (3,) [m],
    tilted by ``start_rpy_deg`` (3,) [deg] (None: pointing down), until settled or
    ``max_duration`` [s]; ``params``: the impedance's other gains (default
    :class:`ImpedanceParams`); ``dynamics``: see :class:`ReplayRun`."""
    run = ReplayRun(world, spec, start, baseline, max_duration, start_rpy_deg=start_rpy_deg,
                    params=params, dynamics=dynamics)
    while not run.done:
        run.tick()
    return run.result()


__all__ = ["ReplayResult", "ReplayRun", "run_replay", "place_at_start", "make_controller",
           "start_rotation", "StartInsideFixture", "UnreachableStart", "BASELINES",
           "K_ROT_SOFT"]
