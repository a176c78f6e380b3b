"""The scripted teacher: moves the spring anchor as an operator's hand would.

A demonstration, every 10 ms (100 Hz):

1. **start** from a point of the scene's start region (``side`` +1/-1 picks a side of a valley or a
   half of a funnel's opening), the arm at rest there;
2. **approach and push**: the hand pushes along ``u``, the expected direction tilted by a random
   angle (``noise_deg``, the teacher's error in force direction, mean of |tilt| ≈ noise_deg) that
   also wanders slowly (a random walk of ±noise_deg/3). The hand advances along ``u`` at a speed
   ``v`` (0.025-0.05 m/s, ±20 % jitter) but never leads the tip by more than ``F_push / k`` along
   ``u`` (F_push 8-14 N): an operator pushes with a force, not into the table. Across ``u`` the
   hand follows the tool (time constant 30 ms), as a hand holding a sliding tool does;
   Once the tool touches (|f| > 1 N) the hand keeps at least F_push/2 of pressure;
3. ``style="indirect"`` adds a drift across the fixture (along the valley, around a funnel) of
   0.6-0.9 × the push speed from the touch until the tip is at the goal, toward and past the
   middle of the fixture, as in the paper's indirect valley trajectories;
4. **stop** once the tip has been within the goal tolerance and still for 0.15 s (or at 8 s).
   This teacher reads the registry's goal to stop; the human-like teacher
   (:mod:`scenes.human_teacher`, ``teacher="human"`` in :func:`scripted_batch` and
   :func:`teach_session`) does not.

The hand feels the touch from the tared sensor once physics has run (:func:`felt_force`).

**Tilted starts** (``tilt_start_deg`` = MAX > 0, ``comply teach --tilt-start-deg MAX``): the tool
starts tilted by an angle drawn uniformly in [MAX/3, MAX] about a horizontal axis of random
azimuth (in a batch, the axes a quarter turn apart from one demonstration to the next),
and the hand holds it loosely in rotation (:data:`scenes.teaching.SOFT_HOLD`, 2 N·m/rad): before
the touch its grip keeps the start's orientation, from the touch on the grip follows the tool's
orientation (50 ms), so the fixture's chamfer can turn the tool, as a person lets a peg settle
in a hole. The scene's rotational tasks (``peg-in-hole``) are always held loosely; the pen is
held upright at 40 N·m/rad unless tilted. Without a tilt nothing is drawn: demonstrations are the
same as before.

The recording (100 Hz) holds t, x, f (tared sensor, world), contact flags and the channels
``spring_force``, ``anchor``, ``q``, ``quat_tool``, ``torque``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from learner.demonstration import Demonstration

from .frames import R_TOOL_DOWN, mat_to_quat_wxyz, quat_wxyz_to_mat
from .human_teacher import human_demonstration
from .phase_teacher import TaskPlan
from .replay import place_at_start
from .sim import Simulator
from .teacher_hand import (FOLLOW_TAU, TOUCH_FORCE, TeacherError, _tilt,  # noqa: F401
                           check_tilt, felt_force, follow_orientation, followed,
                           sample_start, tilted_start_rotation)
from .teaching import SOFT_HOLD, SpringController, SpringParams
from .world import World

MAX_DEMO_TIME = 8.0  # [s]
#: The scripted teacher stops once the tip has been within the goal's tolerance and slower than
#: HOLD_SPEED [m/s] for HOLD_TIME [s]: a script that knows the goal, not the replay's settling
#: rule (:data:`scenes.replay.STILL_SPEED`) nor what the human-like teacher's hand feels
#: (:data:`scenes.human_teacher.HAND_STILL_SPEED`).
HOLD_SPEED = 0.005
HOLD_TIME = 0.15
RAMP_SPEED = 0.2  # [m/s] how fast the hand builds up pressure after the touch
#: The teachers ``scripted_batch``/``teach_session`` (``teacher=``) and ``comply teach
#: --teacher`` know: this module's scripted one and :mod:`scenes.human_teacher`'s.
TEACHERS = ("scripted", "human")


def scripted_demonstration(world: World, rng: np.random.Generator, noise_deg: float = 6.0,
                           side: int | None = None, style: str = "direct", start=None,
                           name: str = "", spring: SpringParams = SpringParams(),
                           azimuth: float | None = None, aim: str = "direction",
                           tilt_start_deg: float = 0.0,
                           tilt_axis_azimuth: float | None = None,
                           grip: SpringParams = SOFT_HOLD) -> Demonstration:
    """One demonstration of ``world``'s scene by the scripted teacher (module docstring).

    ``side`` (+1/-1) picks the side of the start region (valleys, grooves); ``azimuth`` [rad]
    places the start over one part of a round opening; ``start`` (3,) [m] overrides both.
    ``aim="direction"`` pushes along the scene's insertion direction (an operator who knows
    the task), ``aim="goal"`` straight at the goal from wherever the tip is.
    ``tilt_start_deg`` [deg]: start tilted by up to this, held loosely (module docstring), about
    a horizontal axis of random azimuth or of ``tilt_axis_azimuth`` [rad]; ``grip``: the
    loose hand's rotational stiffness and damping (``k_rot``, ``c_rot``, ``k_twist``,
    ``c_twist`` of it replace ``spring``'s)."""
    if aim not in ("direction", "goal"):
        raise TeacherError(f"aim: expected 'direction' or 'goal', got {aim!r}")
    if style not in ("direct", "indirect"):
        raise TeacherError(f"style: expected 'direct' or 'indirect', got {style!r}")
    check_tilt(tilt_start_deg)
    info = world.scene
    region = info.start_region
    if start is None:
        start = sample_start(info, rng, side=side, azimuth=azimuth)
    if side is None:
        side = 1 if (np.asarray(start) - region.center) @ region.u_dir >= 0 else -1
    R_start, tilt_deg, tilt_axis = None, 0.0, None
    if tilt_start_deg > 0:
        R_start, tilt_deg, tilt_axis = tilted_start_rotation(rng, tilt_start_deg,
                                                             tilt_axis_azimuth)
    loose = tilt_start_deg > 0 or info.rotational
    if loose:
        spring = replace(spring, k_rot=grip.k_rot, c_rot=grip.c_rot, k_twist=grip.k_twist,
                         c_twist=grip.c_twist)
    sim = Simulator(world)
    place_at_start(sim, start, R_start)
    R0 = sim.tip_rotation()
    ctrl = SpringController(spring, R_hold=R0 if loose else R_TOOL_DOWN)
    sim.set_controller(ctrl)
    push = _draw_push(rng, region, start, noise_deg, style)
    plan = TaskPlan(info, HOLD_SPEED, HOLD_TIME)  # a multi-phase task's phases (issue 21)
    held = _push_until_held(sim, ctrl, push, rng, noise_deg, aim, spring.k, loose, plan)
    meta = {"scene": info.name, "params": info.params, "side": int(side), "style": style,
            "noise_deg": float(noise_deg), "speed": float(push.speed),
            "push_force": float(push.f_push),
            "start": np.asarray(start, dtype=float).tolist(), "teacher": "scripted", "aim": aim,
            "reached_goal": held, **plan.meta()}
    if loose:
        meta.update(hold="loose", start_tilt_deg=tilt_deg,
                    start_tilt_axis=None if tilt_axis is None else tilt_axis.tolist(),
                    start_quat_tool=mat_to_quat_wxyz(R0).tolist(),
                    spring_k_rot=spring.k_rot, spring_c_rot=spring.c_rot,
                    spring_k_twist=spring.k_twist, spring_c_twist=spring.c_twist)
    return sim.stop_recording(name=name, meta=meta)


@dataclass(frozen=True)
class _Push:
    """The scripted hand's draws for one demonstration: its push tilted by ``tilt`` [rad] toward
    ``azimuth`` [rad] from the expected direction (or the goal), its speed [m/s] and push [N],
    and the indirect style's drift (3,) along the fixture (zero for the direct style)."""

    tilt: float
    azimuth: float
    speed: float
    f_push: float
    drift: np.ndarray


def _draw_push(rng: np.random.Generator, region, start, noise_deg: float, style: str) -> _Push:
    tilt = np.deg2rad(abs(rng.normal(0.0, noise_deg)))
    azimuth = rng.uniform(0, 2 * np.pi)
    speed = rng.uniform(0.025, 0.05)  # [m/s]
    f_push = rng.uniform(8.0, 14.0)  # [N]
    drift = np.zeros(3)
    if style == "indirect":  # drift along the fixture, toward and past its middle
        v0 = (np.asarray(start) - region.center) @ region.v_dir
        sign = -np.sign(v0) if abs(v0) > 1e-3 else rng.choice((-1.0, 1.0))
        drift = sign * rng.uniform(0.6, 0.9) * region.v_dir
    return _Push(tilt, azimuth, speed, f_push, drift)


def _push_until_held(sim: Simulator, ctrl: SpringController, push: _Push,
                     rng: np.random.Generator, noise_deg: float, aim: str, k: float,
                     loose: bool, plan: TaskPlan) -> bool:
    """Record the hand's push every 10 ms (module docstring, 2-4; ``k`` [N/m] the spring's)
    until the tip has been within the goal's tolerance and slower than :data:`HOLD_SPEED` for
    :data:`HOLD_TIME` (True), or :data:`MAX_DEMO_TIME` has passed (False). A multi-phase task
    pushes along ``plan``'s phase, turning to the next once the tool has stopped under it."""
    info = sim.world.scene
    dt = sim.control_period
    n_tick = int(round(dt / sim.dt))
    wander = np.zeros(2)
    anchor = sim.tip_position()
    ctrl.set_anchor(anchor)
    held = 0.0
    touched = arrived = False
    sim.start_recording()
    while sim.t < MAX_DEMO_TIME * len(plan.phases):
        x = sim.tip_position()
        wander = np.clip(wander + rng.normal(0, np.deg2rad(noise_deg) / 10, 2),
                         -np.deg2rad(noise_deg) / 3, np.deg2rad(noise_deg) / 3)
        base = plan.direction
        if aim == "goal":
            to_goal = info.goal - x
            if np.linalg.norm(to_goal) > info.tolerance:
                base = to_goal / np.linalg.norm(to_goal)
        u = _tilt(base, push.tilt, push.azimuth) if aim == "goal" else \
            plan.aimed(push.tilt, push.azimuth)
        u = _tilt(u, np.linalg.norm(wander), np.arctan2(wander[1], wander[0]))
        arrived = arrived or info.goal_distance(x) < info.tolerance  # latched: drift stops
        push_dir = u + (1.0 if touched and not arrived else 0.0) * push.drift
        push_dir /= np.linalg.norm(push_dir)
        v = push.speed * (1.0 + rng.uniform(-0.2, 0.2))
        touched = touched or felt_force(sim) > TOUCH_FORCE
        # along push_dir: advance at v; once touched keep at least F_push/2 of pressure (ramped
        # up at RAMP_SPEED); never lead the tip by more than F_push / k
        lead = (anchor - x) @ push_dir
        step = v * dt
        if touched:
            step = max(step, min(RAMP_SPEED * dt, 0.5 * push.f_push / k - lead))
        step = min(step, max(0.0, push.f_push / k - lead))
        across = (anchor - x) - lead * push_dir
        across = followed(info.teacher_holds, across)  # the hand may hold its place
        anchor = anchor + step * push_dir - (dt / FOLLOW_TAU) * plan.follow(across, anchor)
        ctrl.set_anchor(anchor)
        if loose and touched:  # the loose grip lets the fixture turn the tool
            ctrl.set_orientation_anchor(follow_orientation(ctrl.orientation_anchor,
                                                           sim.tip_rotation(), dt))
        sim.step(n_tick)
        near = info.goal_distance(sim.tip_position()) < info.tolerance
        speed = float(np.linalg.norm(sim.tip_velocity()))
        if plan.feel(touched, speed, dt):
            plan.advance(sim.n_recorded, sim.tip_position())
        still = speed < HOLD_SPEED
        held = held + dt if (near and still and plan.last) else 0.0
        if held >= HOLD_TIME:
            break
    return bool(held >= HOLD_TIME)


def rerun_anchor_path(world: World, demo: Demonstration, name: str = "",
                      spring: SpringParams = SpringParams()) -> Demonstration:
    """Re-run ``demo``'s recorded hand (its ``anchor`` channel, 100 Hz) from its first joint
    angles (``q`` channel) in ``world``, which may differ (other friction, other tilt). In the
    same world with the same spring it reproduces the recording exactly (MuJoCo is
    deterministic). A demonstration held loosely in rotation (:func:`recorded_grip`: meta
    ``hold`` ``"loose"``, a tilted start or a studio recording with rotation) re-runs its grip
    too (its ``anchor_quat`` channel, with its spring's recorded rotational stiffness,
    :data:`~scenes.teaching.SOFT_HOLD`'s when not recorded). Returns the new recording."""
    anchor = np.asarray(demo.channels["anchor"], dtype=float)
    q0 = np.asarray(demo.channels["q"][0], dtype=float)
    grip = recorded_grip(demo)
    if grip is not None:
        m = demo.meta
        spring = replace(spring, k_rot=float(m.get("spring_k_rot", SOFT_HOLD.k_rot)),
                         c_rot=float(m.get("spring_c_rot", SOFT_HOLD.c_rot)),
                         k_twist=m.get("spring_k_twist", SOFT_HOLD.k_twist),
                         c_twist=m.get("spring_c_twist", SOFT_HOLD.c_twist))
    ctrl = SpringController(spring, R_hold=R_TOOL_DOWN if grip is None
                            else quat_wxyz_to_mat(grip[0]))
    sim = Simulator(world, q=q0)
    sim.set_controller(ctrl)
    n_tick = int(round(sim.control_period / sim.dt))
    sim.start_recording()
    for i, a in enumerate(anchor):
        ctrl.set_anchor(a)
        if grip is not None:
            ctrl.set_orientation_anchor(quat_wxyz_to_mat(grip[i]))
        sim.step(n_tick)
    meta = dict(demo.meta, rerun_of=demo.name, scene=world.scene.name, params=world.scene.params)
    return sim.stop_recording(name=name or f"{demo.name}-rerun", meta=meta)


def recorded_grip(demo: Demonstration) -> np.ndarray | None:
    """The recorded orientation anchor (N, 4) w, x, y, z when ``demo`` was held loosely (meta
    ``hold``, or, in a studio recording from before the studio wrote it, an anchor turned from
    pointing down by more than half a degree), else None (held pointing down)."""
    quat = demo.channels.get("anchor_quat")
    if quat is None:
        return None
    quat = np.asarray(quat, dtype=float)
    if demo.meta.get("hold") == "loose":
        return quat
    if demo.meta.get("hold") == "firm":
        return None
    down = mat_to_quat_wxyz(R_TOOL_DOWN)
    turned = 2 * np.degrees(np.arccos(np.clip(np.abs(quat @ down), 0.0, 1.0)))
    return quat if turned.max() > 0.5 else None


def demonstration_function(teacher: str = "scripted"):
    """The function that makes one demonstration for ``teacher`` (:data:`TEACHERS`), called as
    ``fn(world, rng, noise_deg, side=..., style=..., azimuth=..., name=...)``."""
    if teacher == "scripted":
        return scripted_demonstration
    if teacher == "human":
        return human_demonstration
    raise TeacherError(f"teacher: expected one of {', '.join(TEACHERS)}, got {teacher!r}")


def scripted_batch(world: World, n: int, seed: int = 0, style: str = "direct",
                   noise_deg: float = 6.0, teacher: str = "scripted",
                   tilt_start_deg: float = 0.0, tilt_axis_azimuth: float | None = None,
                   grip: SpringParams = SOFT_HOLD) -> list[Demonstration]:
    """``n`` demonstrations with sides alternating +1, -1, ... (a batch of 4 holds 2 of each),
    by the scripted teacher or, ``teacher="human"``, the human-like one
    (:mod:`scenes.human_teacher`; ``noise_deg`` is then the RMS of its aim error; on a
    rotational scene or from tilted starts it holds the tool loosely,
    :mod:`scenes.human_peg_teacher`, and draws its own tilts).
    ``tilt_start_deg`` > 0: tilted starts. The scripted teacher's are about horizontal axes a
    quarter turn apart from one demonstration to the next (+ jitter; a batch of 4 tilts every
    way, as the paper's batches hold both sides of the valley), or, with ``tilt_axis_azimuth``
    [rad] or on a scene with a ``start_tilt_axis``, about that one axis, its sign alternating
    (one rotational compliant axis); ``grip`` is its loose hand."""
    make = demonstration_function(teacher)
    check_tilt(tilt_start_deg)
    info = world.scene
    extra = {}
    if teacher == "human" and (tilt_start_deg > 0 or info.rotational):
        from .human_peg_teacher import human_peg_demonstration
        make, extra = human_peg_demonstration, {"tilt_start_deg": float(tilt_start_deg)}
    elif tilt_start_deg > 0:
        extra = {"tilt_start_deg": float(tilt_start_deg), "grip": grip}
        if tilt_axis_azimuth is None and info.start_tilt_axis is not None:
            tilt_axis_azimuth = float(np.arctan2(info.start_tilt_axis[1],
                                                 info.start_tilt_axis[0]))
    rng = np.random.default_rng(seed)
    round_opening = info.start_region.shape == "disk"
    demos = []
    for i in range(n):
        side = 1 if i % 2 == 0 else -1
        # round openings: starts spread around the rim, a quarter turn apart (+ jitter)
        azimuth = (i * np.pi / 2 + rng.uniform(-0.4, 0.4)) if round_opening else None
        if "grip" in extra:
            extra["tilt_axis_azimuth"] = (
                i * np.pi / 2 + np.pi / 4 + rng.uniform(-0.4, 0.4) if tilt_axis_azimuth is None
                else tilt_axis_azimuth + (np.pi if i % 2 else 0.0))
        demos.append(make(
            world, rng, noise_deg, side=None if round_opening else side, style=style,
            azimuth=azimuth, name=f"{info.name}-{style}-{i:02d}", **extra))
    return demos


def teach_session(scene: str, n: int, out, seed: int = 0, style: str = "direct",
                  noise_deg: float = 6.0, friction: float | None = None,
                  tilt_deg: float | None = None, teacher: str = "scripted",
                  tilt_start_deg: float = 0.0, mode: str = "new"):
    """Make ``n`` demonstrations of ``scene`` by ``teacher`` (:data:`TEACHERS`) and write them as
    a session folder, as a whole (:func:`learner.formats.session_write.write_session`); returns
    the folder's path. ``mode``: ``"new"`` (``out`` holds no session), ``"replace"`` (the session
    in ``out``) or ``"append"`` (to the session in ``out``, of the same scene; the new
    demonstrations are numbered on from its own). Everything that can be refused without physics
    is refused before any runs."""
    from learner.formats.session_write import check_scene, check_target, write_session

    from .world import build_world

    if n < 1:
        raise TeacherError(f"n: expected at least one demonstration, got {n}")
    if seed < 0:
        raise TeacherError(f"seed: expected an integer >= 0, got {seed}")
    demonstration_function(teacher)  # a bad name fails before any physics runs
    check_tilt(tilt_start_deg)
    index = check_target(out, mode, n)
    world = build_world(scene, friction, tilt_deg)
    info = world.scene
    scene_dict = {"name": info.name, "params": info.params}
    check_scene(out, index if mode == "append" else None, scene_dict)
    demos = scripted_batch(world, n, seed=seed, style=style, noise_deg=noise_deg,
                           teacher=teacher, tilt_start_deg=tilt_start_deg)
    if mode == "append" and index is not None:
        first = len(index["demonstrations"])
        demos = [d.with_name(f"{info.name}-{style}-{first + i:02d}") for i, d in enumerate(demos)]
    meta = {"teacher": teacher, "seed": int(seed), "style": style,
            "noise_deg": float(noise_deg), "n": int(n),
            "reached_goal": int(sum(bool(d.meta["reached_goal"]) for d in demos)),
            "ground_truth": info.to_dict()}
    if tilt_start_deg > 0:
        meta["tilt_start_deg"] = float(tilt_start_deg)
    if teacher == "human":
        meta["failed"] = int(sum(bool(d.meta["failed"]) for d in demos))
    if mode == "append" and index is not None:
        del meta["ground_truth"]  # the session's own, of the same scene
    return write_session(out, mode, scene_dict, demos, meta=meta)
