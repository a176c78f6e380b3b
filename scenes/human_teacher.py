"""A human-like teacher: moves the spring anchor as a person's hand does, imperfectly.

The scripted teacher (:mod:`scenes.teacher`) is a steady best case. This one draws, per
demonstration and from its own seeded generator, what differs from person to person and from try
to try (:class:`HumanParams` holds the distributions, :class:`HumanPlan` one draw, recorded in the
demonstration's meta), and runs through the phases a person goes through, every 10 ms (100 Hz):

1. **approach** from the start at rest: the hand speeds up over ``accel_s`` and moves along its
   aim ``u``: the fixture's axis (``SceneInfo.expected_direction``, which a person sees) tilted by
   an **aim error** drawn per demonstration from a 2-D normal distribution (RMS ``noise_deg``),
   which also **wanders** slowly within the demonstration (an Ornstein-Uhlenbeck process,
   ``wander_deg``, 0.5 s). The hand's **speed varies**: a mean drawn per demonstration, modulated
   by a slow sine (``speed_swing``, period 0.8-1.6 s) and noise, between 0.3 and 1.8 × the mean;
2. **touch and ramp-up**: once the hand feels the tool touch (|f| > 1 N), its push builds up to
   ``push`` over ``ramp_s`` (smoothly). The push is the spring's stretch along ``u``: the hand
   advances at its speed but never stretches the spring beyond push / k nor lets it go below a
   third of the ramped push; across ``u`` it follows the tool (30 ms), as a hand holding a
   sliding pen does. ``style="indirect"`` adds a drift along the fixture (0.6-0.9 × the speed)
   for ``drift_s`` after the touch, toward and past the middle, and on until the tool's path
   since the touch has drifted at least ``min_drift_deg`` (20°) from straight across the valley:
   a person who means an indirect path makes it visibly diagonal (with the drift for ``drift_s``
   only, 18 % of the indirect demonstrations' in-contact paths drifted less than 15°, and 27 %
   of what the learner sees of them, no more than a direct slide's aim error gives;
   ``min_drift_deg=0`` is that teacher: docs/method.md);
3. **hesitation**: once, mid-slide (when the tool has covered a drawn share of its sideways
   distance to the opening's axis, or a drawn time after the touch, whichever comes first), the
   hand holds still for ``hesitation_s``; the tool slows down to a stop, then the slide resumes;
4. **arrival** as a hand feels it: the tool has not moved (< 3 mm/s) for 0.3 s while the hand
   pushes with at least half its push, outside the hesitation. The teacher knows roughly where
   the opening is (its centre, to a few mm) but not where the goal is: it never reads it;
5. **rest** at the bottom, still pushing, for ``rest_s`` (1-4 s: people hold before they press
   Stop), then **release** (the push ramps down over 0.3 s) and **lift-off** (the hand lifts the
   tool 20-40 mm along the axis); the recording ends 0.3 s later. A person also gives up (release
   and lift, no rest) when the tool slides on 0.1 m past the touch or nothing stops it within
   6 s (off a table's edge, say). Meta ``ended``: ``rested``, ``gave_up`` or ``timeout`` (16 s).

All along, a physiological **tremor** moves the hand: a sine of 8-12 Hz whose frequency drifts,
``tremor_mm`` in amplitude along a drawn direction (0.1-0.4 mm: 0.03-0.1 N through the spring).

A small share (``failure_rate``) of the demonstrations **fail**, in one of three ways drawn evenly:
``stuck_on_wall`` (from the touch on, the hand presses the pen into the wall it felt: along the
felt force, leaned 10-20° further from the opening's axis, so nearer the wall's normal, and
friction holds the tool there), ``beside_opening`` (the start is beyond the rim, as a person who
came down beside the opening) and ``gave_up`` (release and lift 0.2-0.5 s after the touch, or
sooner, after 15-40 % of the way to the axis). An
ordinary attempt can fail too (a large aim error on a sticky wall). Meta ``failure`` names the
mode, ``failed`` is true for a failure mode or when the tool ended away from the goal; the latter
(``reached_goal``) is judged after the recording from the registry, as the operator would see it,
and the teacher never uses it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from learner.demonstration import Demonstration

from .phase_teacher import TaskPlan
from .replay import place_at_start
from .sim import Simulator
from .teacher_hand import (FOLLOW_TAU, TOUCH_FORCE, TeacherError, _tilt, felt_force, followed,
                           sample_start)
from .teaching import SpringController, SpringParams
from .world import World

FAILURE_MODES = ("stuck_on_wall", "beside_opening", "gave_up")
#: A hand feels the tool has stopped when it has moved slower than this [m/s] for this long [s]
#: (the arrival of phase 4). What a person feels, not the replay's settling rule
#: (:data:`scenes.replay.STILL_SPEED`, :data:`scenes.replay.STILL_TIME`), which a robot
#: controller applies to its own motion.
HAND_STILL_SPEED = 0.003
HAND_STILL_TIME = 0.3
RELEASE_S = 0.3  # [s] push ramped down before the lift
AFTER_LIFT_S = 0.3  # [s] recorded after the lift, before Stop
MAX_DEMO_TIME = 16.0  # [s]
#: A person gives up when the tool slides on this far from where it touched [m], or nothing
#: stops it this long after the touch [s] (a tool sliding away on the table, off a tilted rim).
GIVE_UP_SLIDE = 0.1
GIVE_UP_PRESS_S = 6.0
PUSH_FLOOR = 0.3  # the hand keeps at least this share of its (ramped) push on a sliding tool


@dataclass(frozen=True)
class HumanParams:
    """The distributions a :class:`HumanPlan` is drawn from (ranges are uniform, [low, high])."""

    wander_deg: float = 1.5  # [deg] std of the aim's slow wander within a demonstration
    speed_mps: tuple[float, float] = (0.02, 0.06)  # [m/s] mean hand speed
    speed_swing: tuple[float, float] = (0.2, 0.4)  # relative amplitude of the slow variation
    accel_s: tuple[float, float] = (0.3, 0.6)  # [s] to reach speed from rest
    push_n: tuple[float, float] = (6.0, 14.0)  # [N]
    ramp_s: tuple[float, float] = (0.2, 0.5)  # [s] push ramp-up after the touch
    tremor_hz: tuple[float, float] = (8.0, 12.0)  # [Hz] physiological tremor
    tremor_mm: tuple[float, float] = (0.1, 0.4)  # [mm] its amplitude at the hand
    hesitation_s: tuple[float, float] = (0.3, 0.8)  # [s]
    hesitation_share: tuple[float, float] = (0.3, 0.6)  # of the sideways distance at the touch
    hesitation_after_s: tuple[float, float] = (0.15, 0.4)  # [s] after the touch, at the latest
    rest_s: tuple[float, float] = (1.0, 4.0)  # [s]
    lift_mm: tuple[float, float] = (20.0, 40.0)  # [mm]
    lift_speed_mps: tuple[float, float] = (0.04, 0.08)  # [m/s]
    drift: tuple[float, float] = (0.6, 0.9)  # indirect: drift speed / hand speed
    drift_s: tuple[float, float] = (0.6, 1.2)  # [s] indirect: how long the drift lasts...
    min_drift_deg: float = 20.0  # [deg] ...at least, and until the path has drifted this far
    opening_error_mm: float = 3.0  # [mm] std of where the teacher believes the opening is
    failure_rate: float = 0.1
    stuck_lean_deg: tuple[float, float] = (10.0, 20.0)  # stuck_on_wall: beyond the felt force
    give_up_s: tuple[float, float] = (0.2, 0.5)  # gave_up: contact time before the lift, or
    give_up_share: tuple[float, float] = (0.15, 0.4)  # ...this share of the way, if sooner


@dataclass(frozen=True)
class HumanPlan:
    """One demonstration's draw from :class:`HumanParams` (recorded in meta ``human``)."""

    aim_error_deg: float  # angle of the aim from the fixture's axis
    aim_azimuth_deg: float  # direction of that tilt about the axis
    speed_mps: float
    speed_swing: float
    speed_period_s: float
    accel_s: float
    push_n: float
    ramp_s: float
    tremor_hz: float
    tremor_mm: float
    hesitation_s: float
    hesitation_share: float
    hesitation_after_s: float
    rest_s: float
    lift_mm: float
    lift_speed_mps: float
    drift: float
    drift_s: float
    failure: str | None  # a FAILURE_MODES entry, or None for an ordinary attempt
    stuck_lean_deg: float
    give_up_s: float
    give_up_share: float


def draw_plan(rng: np.random.Generator, noise_deg: float, params: HumanParams,
              failure: str | None) -> HumanPlan:
    u = lambda r: float(rng.uniform(*r))  # noqa: E731
    e = rng.normal(0.0, noise_deg / np.sqrt(2.0), 2)  # RMS |e| = noise_deg
    return HumanPlan(
        aim_error_deg=float(np.hypot(*e)),
        aim_azimuth_deg=float(np.degrees(np.arctan2(e[1], e[0]))),
        speed_mps=u(params.speed_mps), speed_swing=u(params.speed_swing),
        speed_period_s=u((0.8, 1.6)), accel_s=u(params.accel_s), push_n=u(params.push_n),
        ramp_s=u(params.ramp_s), tremor_hz=u(params.tremor_hz), tremor_mm=u(params.tremor_mm),
        hesitation_s=u(params.hesitation_s), hesitation_share=u(params.hesitation_share),
        hesitation_after_s=u(params.hesitation_after_s), rest_s=u(params.rest_s),
        lift_mm=u(params.lift_mm), lift_speed_mps=u(params.lift_speed_mps),
        drift=u(params.drift), drift_s=u(params.drift_s), failure=failure,
        stuck_lean_deg=u(params.stuck_lean_deg), give_up_s=u(params.give_up_s),
        give_up_share=u(params.give_up_share))


def _smoothstep(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


def _believed_opening(info, rng, params) -> np.ndarray:
    """Where the teacher thinks the middle of the opening is (3,) [m]: the rim's centre (or the
    start region's, for a valley or groove) a few mm off."""
    centre = info.opening_center if info.opening_center is not None else info.start_region.center
    return np.asarray(centre, dtype=float) + rng.normal(0.0, 1e-3 * params.opening_error_mm, 3)


def _into_wall(f_touch, sideways, lean: float) -> np.ndarray:
    """A push (3,) unit along the force felt at the touch (which points into the wall), leaned
    by ``lean`` [rad] further away from the opening's axis, i.e. nearer the wall's normal: a pen
    pressed into a wall, which friction holds."""
    f_hat = np.asarray(f_touch, dtype=float) / max(np.linalg.norm(f_touch), 1e-9)
    out = np.asarray(sideways, dtype=float) - (np.asarray(sideways) @ f_hat) * f_hat
    if np.linalg.norm(out) < 1e-9:
        return f_hat
    return np.cos(lean) * f_hat + np.sin(lean) * out / np.linalg.norm(out)


def _sideways(info, p, opening) -> np.ndarray:
    """The part (3,) of ``p - opening`` across the fixture's axis (across the valley only, for a
    bottom line)."""
    region = info.start_region
    r = np.asarray(p, dtype=float) - opening
    r = r - (r @ region.axis) * region.axis
    if region.shape == "box":
        r = (r @ region.u_dir) * region.u_dir
    return r


@dataclass(frozen=True)
class _Attempt:
    """What one demonstration is, drawn before it starts: the plan, the failure mode (or None),
    the start, the side, where the teacher believes the opening is, the fixture's axis, the
    aim, the indirect style's drift and the tremor's direction and phase of the speed swing."""

    plan: HumanPlan
    failure: str | None
    start: np.ndarray  # (3,) [m]
    side: int
    opening: np.ndarray  # (3,) [m]
    axis: np.ndarray  # (3,) unit, the fixture's axis as the teacher sees it
    aim: np.ndarray  # (3,) unit, the axis tilted by the aim error
    drift: np.ndarray  # (3,) [per unit speed] along the fixture (indirect), else zero
    w_tremor: np.ndarray  # (3,) unit
    phase_speed: float  # [rad]
    phase_tremor: float  # [rad] at the start
    #: (3,) unit: the direction along which the hand keeps its place instead of following the
    #: tool (the scene's ``teacher_holds``), or None
    holds: np.ndarray | None = None
    #: [deg] indirect: the drift goes on until the path since the touch has drifted this far
    #: from straight across (:func:`_drifted_enough`); 0: for ``drift_s`` only
    min_drift_deg: float = 0.0


@dataclass
class _Hand:
    """The hand through the phases of one demonstration (the loop's state, changed in place)."""

    hand: np.ndarray  # (3,) [m] the spring's anchor without the tremor
    aim: np.ndarray  # (3,) unit; stuck_on_wall turns it into the wall at the touch
    phase_tremor: float  # [rad]
    wander: np.ndarray = field(default_factory=lambda: np.zeros(2))  # [rad] OU state
    speed_noise: float = 0.0
    phase: str = "approach"
    t_touch: float | None = None
    t_phase: float | None = None
    x_touch: np.ndarray | None = None
    lateral_touch: float = 0.0
    hes_start: float | None = None
    hes_end: float | None = None
    hesitating: bool = False
    still: float = 0.0  # [s] the tool has been still this long, outside the hesitation
    lifted: float = 0.0  # [m]
    x_release: np.ndarray | None = None  # where the tool was when the hand let go
    ended: str = "timeout"  # why the teacher stopped: "rested", "gave_up" or this


def human_demonstration(world: World, rng: np.random.Generator, noise_deg: float = 6.0,
                        side: int | None = None, style: str = "direct", start=None,
                        name: str = "", spring: SpringParams = SpringParams(),
                        azimuth: float | None = None, params: HumanParams = HumanParams(),
                        failure: str | None = "random", grip=None) -> Demonstration:
    """One demonstration of ``world``'s scene by the human-like teacher (module docstring).

    The arguments are the scripted teacher's (:func:`scenes.teacher.scripted_demonstration`);
    ``noise_deg`` is the RMS of the per-demonstration aim error [deg]. ``failure="random"``
    fails with probability ``params.failure_rate``; None never fails; a name from
    :data:`FAILURE_MODES` forces that failure. ``grip``: how the hand holds the tool in rotation
    (:class:`scenes.human_peg_teacher.LooseGrip`: its start orientation, turned every tick, meta
    ``grip``; a tool still turning has not arrived); None: held pointing down, as a pen."""
    _check_settings(style, failure, noise_deg)
    info = world.scene
    a = _draw_attempt(info, rng, noise_deg, side, style, start, azimuth, params, failure)
    ctrl = SpringController(spring) if grip is None else SpringController(spring, grip.R_start)
    sim = Simulator(world)
    place_at_start(sim, a.start, None if grip is None else grip.R_start)
    sim.set_controller(ctrl)
    dt = sim.control_period
    n_tick = int(round(dt / sim.dt))
    h = _Hand(hand=sim.tip_position(), aim=a.aim, phase_tremor=a.phase_tremor)
    task = TaskPlan(info, HAND_STILL_SPEED, HAND_STILL_TIME)  # a multi-phase task (issue 21)
    history = []
    sim.start_recording()
    while sim.t < MAX_DEMO_TIME:
        t = sim.t
        x = sim.tip_position()
        f = felt_force(sim)
        u, v = _hand_intent(h, a, rng, t, dt, params)
        if h.phase == "approach" and f > TOUCH_FORCE:
            _touch(h, a, info, sim, t, x)
        if h.phase == "press":
            _press(h, a, info, t, x, f)
            if h.phase == "rest" and not task.last:  # arrived: on to the task's next phase
                _next_phase(h, task, rng, noise_deg, t, x, sim.n_recorded)
        if not _move_hand(h, a, t, x, u, v, dt, spring.k, task, _drifting(h, a, info, t, x)):
            break
        tremor = (1e-3 * a.plan.tremor_mm * np.sin(h.phase_tremor) * a.w_tremor)
        h.phase_tremor += 2 * np.pi * a.plan.tremor_hz * dt + rng.normal(0.0, 0.05)
        ctrl.set_anchor(h.hand + tremor)
        if grip is not None:
            grip.tick(sim, ctrl, h.phase, dt)
        sim.step(n_tick)
        speed = float(np.linalg.norm(sim.tip_velocity()))
        turning = grip is not None and grip.turning  # a tool still turning has not arrived
        h.still = (h.still + dt if (speed < HAND_STILL_SPEED and not h.hesitating
                                    and not turning) else 0.0)
        history.append(h.phase)
    # judged after the fact, where the tool was when the hand let go (the teacher never reads it)
    final = sim.tip_position() if h.x_release is None else h.x_release
    meta = {**_meta(info, a, h, style, noise_deg, final), **task.meta()}
    if grip is not None:
        meta.update(grip.meta())
    demo = sim.stop_recording(name=name, meta=meta)
    return _with_phase_times(demo, history)


def _check_settings(style: str, failure: str | None, noise_deg: float) -> None:
    if style not in ("direct", "indirect"):
        raise TeacherError(f"style: expected 'direct' or 'indirect', got {style!r}")
    if failure not in (None, "random", *FAILURE_MODES):
        raise TeacherError(f"failure: expected None, 'random' or one of "
                           f"{', '.join(FAILURE_MODES)}, got {failure!r}")
    if not (np.isfinite(noise_deg) and 0 <= noise_deg <= 45):
        raise TeacherError(f"noise_deg: expected 0..45 degrees, got {noise_deg!r}")


def _draw_attempt(info, rng: np.random.Generator, noise_deg: float, side: int | None,
                  style: str, start, azimuth: float | None, params: HumanParams,
                  failure: str | None) -> _Attempt:
    """Everything drawn before the demonstration starts, in this order from ``rng``: the failure
    mode, the plan, the start, the believed opening, the drift's sign, the tremor."""
    region = info.start_region
    if failure == "random":
        failure = (str(rng.choice(FAILURE_MODES)) if rng.uniform() < params.failure_rate
                   else None)
    plan = draw_plan(rng, noise_deg, params, failure)
    if start is None:
        if failure == "beside_opening":
            start = region.sample(rng, 1, valid=False, side=side)[0]
        else:
            start = sample_start(info, rng, side=side, azimuth=azimuth)
    start = np.asarray(start, dtype=float)
    if side is None:
        side = 1 if (start - region.center) @ region.u_dir >= 0 else -1
    opening = _believed_opening(info, rng, params)
    axis = np.asarray(info.expected_direction, dtype=float)
    aim = _tilt(axis, np.deg2rad(plan.aim_error_deg), np.deg2rad(plan.aim_azimuth_deg))
    drift = np.zeros(3)
    if style == "indirect":
        v0 = (start - region.center) @ region.v_dir
        sign = -np.sign(v0) if abs(v0) > 1e-3 else rng.choice((-1.0, 1.0))
        drift = sign * plan.drift * region.v_dir
    w_tremor = rng.normal(size=3)
    w_tremor /= np.linalg.norm(w_tremor)
    phase_speed, phase_tremor = rng.uniform(0, 2 * np.pi, 2)
    return _Attempt(plan, failure, start, side, opening, axis, aim, drift, w_tremor,
                    phase_speed, phase_tremor, info.teacher_holds,
                    params.min_drift_deg if style == "indirect" else 0.0)


def _drifted_enough(region, x, x_touch, min_drift_deg: float) -> bool:
    """True when the tool's path from ``x_touch`` to ``x`` (3,) [m] has drifted at least
    ``min_drift_deg`` from straight across the valley (``region``: the scene's start region,
    along / across >= tan of it)."""
    r = np.asarray(x, dtype=float) - np.asarray(x_touch, dtype=float)
    along, across = abs(float(r @ region.v_dir)), abs(float(r @ region.u_dir))
    return along >= np.tan(np.deg2rad(min_drift_deg)) * across


def _drifting(h: _Hand, a: _Attempt, info, t: float, x: np.ndarray) -> bool:
    """Whether the hand adds the indirect style's drift this tick: pressing, for ``drift_s``
    after the touch and on until the path has drifted ``min_drift_deg`` (module docstring)."""
    if h.phase != "press" or not a.drift.any():
        return False
    return (t - h.t_touch < a.plan.drift_s
            or not _drifted_enough(info.start_region, x, h.x_touch, a.min_drift_deg))


def _hand_intent(h: _Hand, a: _Attempt, rng: np.random.Generator, t: float, dt: float,
                 params: HumanParams) -> tuple[np.ndarray, float]:
    """This tick's push direction ``u`` (3,) and hand speed ``v`` [m/s]: the aim's slow wander
    (OU, 0.5 s) and the speed's variation (sine + OU noise, 0.3 s), both drawn every tick."""
    plan, wander = a.plan, h.wander
    wander += -dt / 0.5 * wander + np.deg2rad(params.wander_deg) * np.sqrt(2 * dt / 0.5) \
        * rng.normal(size=2)
    h.speed_noise += -dt / 0.3 * h.speed_noise + 0.15 * np.sqrt(2 * dt / 0.3) * rng.normal()
    u = _tilt(h.aim, float(np.linalg.norm(wander)), float(np.arctan2(wander[1], wander[0])))
    swing = 1.0 + plan.speed_swing * np.sin(2 * np.pi * t / plan.speed_period_s
                                            + a.phase_speed) + h.speed_noise
    v = plan.speed_mps * float(np.clip(swing, 0.3, 1.8)) * _smoothstep(t / plan.accel_s)
    return u, v


def _touch(h: _Hand, a: _Attempt, info, sim: Simulator, t: float, x: np.ndarray) -> None:
    """The hand felt the touch: it starts pressing (stuck_on_wall: into the wall it felt)."""
    h.phase, h.t_touch, h.x_touch = "press", t, x
    h.lateral_touch = float(np.linalg.norm(_sideways(info, x, a.opening)))
    if a.failure == "stuck_on_wall":  # press the pen into the wall just felt
        h.aim = _into_wall(sim.sensor_wrench()[0], _sideways(info, x, a.opening),
                           np.deg2rad(a.plan.stuck_lean_deg))
        h.wander[:] = 0.0


def _press(h: _Hand, a: _Attempt, info, t: float, x: np.ndarray, f: float) -> None:
    """While pressing: the hesitation, giving up, and the arrival a hand feels (the tool still
    while the hand pushes with at least half its push)."""
    plan = a.plan
    since = t - h.t_touch
    covered = 1.0 - (np.linalg.norm(_sideways(info, x, a.opening))
                     / max(h.lateral_touch, 1e-9))  # share of the way to the axis
    if h.hes_start is None and a.failure != "gave_up":
        if since >= plan.hesitation_after_s or covered >= plan.hesitation_share:
            h.hes_start, h.hes_end = t, t + plan.hesitation_s
    h.hesitating = h.hes_start is not None and h.hes_start <= t < h.hes_end
    if a.failure == "gave_up" and (since >= plan.give_up_s or covered >= plan.give_up_share):
        h.phase, h.t_phase, h.ended = "release", t, "gave_up"
    elif since > GIVE_UP_PRESS_S or np.linalg.norm(x - h.x_touch) > GIVE_UP_SLIDE:
        h.phase, h.t_phase, h.ended = "release", t, "gave_up"
    elif (not h.hesitating and since > plan.ramp_s and h.still >= HAND_STILL_TIME
          and f > 0.5 * plan.push_n):
        h.phase, h.t_phase, h.ended = "rest", t, "rested"


def _next_phase(h: _Hand, task: TaskPlan, rng: np.random.Generator, noise_deg: float,
                t: float, x: np.ndarray, sample: int) -> None:
    """A phase of a multi-phase task ended (the arrival a hand feels): the hand aims along the
    next phase's direction with an aim error of its own (RMS ``noise_deg``) and presses again,
    its push built up anew (:mod:`scenes.phase_teacher`)."""
    task.advance(sample, x)
    e = rng.normal(0.0, noise_deg / np.sqrt(2.0), 2)
    h.aim = task.aimed(float(np.deg2rad(np.hypot(*e))), float(np.arctan2(e[1], e[0])))
    h.phase, h.t_touch, h.x_touch, h.still, h.ended = "press", t, x, 0.0, "timeout"
    h.wander[:] = 0.0


def _move_hand(h: _Hand, a: _Attempt, t: float, x: np.ndarray, u: np.ndarray, v: float,
               dt: float, k: float, task: TaskPlan, drifting: bool) -> bool:
    """Where the anchor goes this tick, by phase (``k`` [N/m] the spring's stiffness; ``task``
    the task's phase, :meth:`scenes.phase_teacher.TaskPlan.follow`; ``drifting``: the indirect
    style's drift is on, :func:`_drifting`); False once the recording is over (the tool lifted
    off and recorded for a while)."""
    plan = a.plan
    if h.phase in ("approach", "press"):
        push = u + (a.drift if drifting else 0.0)
        push = push / np.linalg.norm(push)
        lead = (h.hand - x) @ push
        across = (h.hand - x) - lead * push
        if h.phase == "approach":
            step = v * dt
        elif h.hesitating:
            step, across = 0.0, np.zeros(3)  # the hand holds still
        else:
            f_now = plan.push_n * _smoothstep((t - h.t_touch) / plan.ramp_s)
            step = max(v * dt, min(0.2 * dt, PUSH_FLOOR * f_now / k - lead))
        step = min(step, max(0.0, plan.push_n / k - lead))
        across = followed(a.holds, across)  # the hand may hold its place
        h.hand = h.hand + step * push - (dt / FOLLOW_TAU) * task.follow(across, h.hand)
    elif h.phase == "rest":
        if t - h.t_phase >= plan.rest_s:
            h.phase, h.t_phase = "release", t
    elif h.phase == "release":  # the push ramps down toward the tool
        if h.x_release is None:
            h.x_release = x
        lead = (h.hand - x) @ u
        h.hand = h.hand - min(max(lead, 0.0), plan.push_n / k * dt / RELEASE_S) * u
        if t - h.t_phase >= RELEASE_S:
            h.phase, h.t_phase = "lift", t
    elif h.phase == "lift":
        h.hand = h.hand + plan.lift_speed_mps * dt * -a.axis
        h.lifted += plan.lift_speed_mps * dt
        if h.lifted >= 1e-3 * plan.lift_mm:
            h.phase, h.t_phase = "after", t
    elif h.phase == "after" and t - h.t_phase >= AFTER_LIFT_S:
        return False
    return True


def _meta(info, a: _Attempt, h: _Hand, style: str, noise_deg: float, final) -> dict:
    """The demonstration's meta (module docstring), ``reached_goal`` judged at ``final``."""
    plan = a.plan
    reached = info.goal_distance(final) < info.tolerance
    return {"scene": info.name, "params": info.params, "side": int(a.side), "style": style,
            "noise_deg": float(noise_deg), "speed": plan.speed_mps, "push_force": plan.push_n,
            "start": a.start.tolist(), "teacher": "human", "aim": "direction",
            "aim_error_deg": plan.aim_error_deg, "failure": a.failure,
            "failed": bool(a.failure is not None or not reached),
            "failed_why": a.failure or (None if reached else "missed"),
            "reached_goal": bool(reached), "ended": h.ended,
            "touch_time": None if h.t_touch is None else round(h.t_touch, 3),
            "hesitation": None if h.hes_start is None
            else [round(h.hes_start, 3), round(h.hes_end, 3)],
            "human": asdict(plan)}


def _with_phase_times(demo: Demonstration, history: list[str]) -> Demonstration:
    """Record when each phase began [s] (meta ``phases``), from the per-tick phase log."""
    times = {}
    for i, p in enumerate(history):
        times.setdefault(p, round(float(demo.t[min(i, demo.n_samples - 1)]), 2))
    meta = dict(demo.meta)
    meta["phases"] = times
    return Demonstration(demo.t, demo.x, demo.f, demo.contact, dict(demo.channels), demo.name,
                         meta)


__all__ = ["HumanParams", "HumanPlan", "human_demonstration", "draw_plan", "FAILURE_MODES",
           "TeacherError"]
