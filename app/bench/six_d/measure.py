"""The 6-D measurement (docs/six_d.md): the human-like teacher shows ``blade-in-slot`` from tilted
starts, the specs are learned as a robot would, and the learned wrist replays beside uniform ones
from the same tilted starts.

- :func:`teach_human`: the human-like teacher holding the tool loosely
  (:mod:`scenes.human_peg_teacher`, ``comply teach --teacher human --tilt-start-deg 15``): tilted
  across the slot, some demonstrations stuck or given up, as a person's;
- :func:`discard_short`: what an operator does with the learner's ``ends`` warning (demonstrations
  that ended short of another along d): leave those out and learn again. The learner's own
  check, never the simulator's truth;
- :func:`learn_part`: the direction and axis errors of both parts against the scene's truth
  (d = -z, two translational compliant axes in the horizontal plane; the rotational compliant
  axis or plane of ``SceneInfo.rotational_axis``; no rotational direction), over batches of 4
  and for the whole set; learned as a robot would (:func:`learn_robot`: t, x, f, orientation and
  wrist torque, force segmentation, no contact flag);
- :func:`replay_part`: from tilted starts (5-15° about the scene's tilt axis, or about random
  horizontal axes), the same starts for every controller of :data:`CONTROLLERS`: the learned
  6-D spec, the 3-D spec's stiff orientation hold (60 N·m/rad) and uniformly soft wrists (the
  translation with 2, 0.5 or 0.1 N·m/rad about every axis): how many went in (Wilson 95 %), the
  peak contact force and torque about the tip, the tilt left.

:func:`measure` is the bench's 6-D section (``results.json`` ``six_d``,
:mod:`app.bench.six_d.section`); ``python -m app.bench.six_d`` prints the same tables and the
studies of :mod:`app.bench.six_d.studies` (on ``peg-in-hole``, the scripted teacher).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from app.fanout import Engine

SCENE = "blade-in-slot"  # the measurement's scene: the rotational axes matter there
PEG = "peg-in-hole"  # the studies' scene (the learner's design decisions, scripted teacher)
TILT_MAX_DEG = 15.0  # [deg] the teacher's starts
REPLAY_TILT_DEG = (5.0, 15.0)  # [deg] the replays' starts
LENGTHS_M = (0.005, 0.02, 0.135, 0.5)  # [m] ℓ of the weighted 6-D reading
C_ROTS = (3.0, 2.0, 1.5, 1.0, 0.5)  # [N·m·s/rad] the damping part
K_SOFTS = (0.5, 2.0, 6.0)  # [N·m/rad] the soft part
DOWN = np.array([0.0, 0.0, -1.0])
TEACH_SEED = 14  # the script's and the bench's seed of this part
#: Who teaches the measurement (``results.json`` ``six_d.teacher``) and how (``teacher_detail``).
TEACHER = "human"
TEACHER_DETAIL = ("human-like teacher (scenes.human_peg_teacher: tilted starts, a grip soft "
                  "across the tool and firm in twist, yielding toward upright, turning back a "
                  "tip-over; aim error, hesitation, rest, some failures)")
#: The studies' teacher (python -m app.bench.six_d, on peg-in-hole).
STUDY_TEACHER = ("scripted teacher (tilted starts, a loose grip: scenes.teaching.SOFT_HOLD, soft "
                 "pivot 2 N·m/rad, firm twist 40 N·m/rad)")


@dataclass(frozen=True)
class ReplayTask6:
    """One replay: ``spec`` from ``start`` (3,) [m] tilted by ``rpy`` (3,) [deg]."""

    spec: object
    start: tuple[float, float, float]
    rpy: tuple[float, float, float]
    baseline: str | None = None
    c_rot: float | None = None  # override the 6-D spec's rotational damping
    k_soft: float | None = None  # a uniformly soft wrist of this stiffness [N·m/rad]
    scene: str = PEG


def run_task(task: ReplayTask6) -> dict:
    """Run one :class:`ReplayTask6` (module-level, for worker processes)."""
    from scenes.impedance import ImpedanceController, ImpedanceParams
    from scenes.replay import ReplayRun
    from scenes.world import build_world

    world = build_world(task.scene)
    run = ReplayRun(world, task.spec, np.array(task.start), task.baseline,
                    start_rpy_deg=task.rpy)
    ctrl = None
    if task.c_rot is not None:
        ctrl = ImpedanceController.from_spec(task.spec, ImpedanceParams(c_rot=task.c_rot),
                                             R_hold=run.controller.R_hold)
    if task.k_soft is not None:
        from scenes.impedance import rotational_damping_for
        ctrl = ImpedanceController(task.spec.stiffness, task.spec.direction, task.spec.speed,
                                   ImpedanceParams(c_rot=rotational_damping_for(task.k_soft)),
                                   run.controller.R_hold,
                                   rotational_stiffness=task.k_soft * np.eye(3))
    if ctrl is not None:
        run.controller = ctrl
        run.sim.set_controller(ctrl)
    t0 = time.perf_counter()
    while not run.done:
        run.tick()
    r = run.result()
    return {"success": r.success, "force": r.max_contact_force, "torque": r.max_tip_torque,
            "tilt": r.final_tilt_deg, "distance_mm": 1000 * r.goal_distance,
            "duration": r.duration, "wall": time.perf_counter() - t0}


def teach(n: int, seed: int, tilt_deg: float = TILT_MAX_DEG, axis_azimuth=None, grip=None):
    """The studies' demonstrations: the scripted teacher on ``peg-in-hole``, tilted."""
    from scenes.teacher import scripted_batch
    from scenes.teaching import SOFT_HOLD
    from scenes.world import build_world
    return scripted_batch(build_world(PEG), n, seed=seed, tilt_start_deg=tilt_deg,
                          tilt_axis_azimuth=axis_azimuth, grip=SOFT_HOLD if grip is None
                          else grip)


def teach_human(n: int, seed: int, scene: str = SCENE, tilt_deg: float = TILT_MAX_DEG):
    """The measurement's demonstrations: the human-like teacher holding the tool loosely."""
    from scenes.teacher import scripted_batch
    from scenes.world import build_world
    return scripted_batch(build_world(scene), n, seed=seed, teacher="human",
                          tilt_start_deg=tilt_deg)


def tilted_starts(n: int, seed: int, scene: str = PEG) -> list[tuple[tuple, tuple]]:
    """``n`` (start, rpy) pairs over the opening: the scene's start region, a tilt drawn in
    :data:`REPLAY_TILT_DEG` about the scene's ``start_tilt_axis`` (either way), or about a
    horizontal axis of uniform azimuth."""
    from scenes.world import build_world
    info = build_world(scene).scene
    rng = np.random.default_rng(seed)
    out = []
    for p in info.sample_starts(rng, n):
        tilt = rng.uniform(*REPLAY_TILT_DEG)
        phi = rng.uniform(0, 2 * np.pi)
        axis = np.array([np.cos(phi), np.sin(phi), 0.0])
        if info.start_tilt_axis is not None:
            axis = np.asarray(info.start_tilt_axis, dtype=float) * (1 if phi < np.pi else -1)
        out.append((tuple(float(a) for a in p), tuple(float(a) for a in tilt * axis)))
    return out


def discard_short(demos) -> tuple[list, list[str]]:
    """The demonstrations an operator keeps after the learner's ``ends`` check (those that
    ended short of another along d: :func:`learner.checks.ends_apart`, read from the 3-D spec's
    notes, where issue 19 moved it from its warnings, which it names), and the names left out."""
    spec = learn_robot(demos, 3)
    warning = [w for w in (*spec.warnings, *spec.notes) if w.startswith("ends: ")]
    if not warning:
        return list(demos), []
    names = warning[0][len("ends: "):].split(" ended ")[0].split(", ")
    return [d for d in demos if d.name not in names], names


def _stats(values) -> str:
    v = np.asarray([x for x in values if x is not None], dtype=float)
    if v.size == 0:
        return "-"
    return f"{v.mean():.1f} ± {v.std():.1f}"


def _thetas(values) -> str:
    return ", ".join("inf" if not np.isfinite(x) else f"{x:.1f}" for x in sorted(values))


def learn_robot(demos, dof: int):
    """Learn as a robot's recordings would be learned: t, x, f, the tool's orientation and the
    wrist's torque, no contact flag, no meta (force segmentation, as the rest of the bench)."""
    from learner import learn

    from ..demos import FORCE_SEGMENTATION, robot_view_6d
    return learn([robot_view_6d(d) for d in demos], dof=dof, segmentation=FORCE_SEGMENTATION)


def rotational_error_deg(axes: np.ndarray, info) -> float | None:
    """The learned rotational compliant axes (n, 3) against the scene's truth [deg]: the axis'
    error for one axis, the plane's for two (``SceneInfo.rotational_axis``: the axis, or the
    plane's normal); None when the count differs from the truth's."""
    from learner.evaluation import plane_error_deg

    truth = np.asarray(info.rotational_axis, dtype=float)
    if len(axes) != info.expected_rotational_compliant_axes:
        return None
    if len(axes) == 1:
        return float(np.degrees(np.arccos(min(1.0, abs(float(axes[0] @ truth))))))
    return float(plane_error_deg(axes, truth))


def _learn_row(batch, info) -> dict:
    """One set's 6-D spec scored against ``info``'s truth (errors [deg], axis counts, θ_r)."""
    from learner.evaluation import direction_error_deg, plane_error_deg

    s = learn_robot(batch, 6)
    r = s.rotational
    return {"d": direction_error_deg(s.direction, DOWN), "n": s.n_compliant_axes,
            "plane": plane_error_deg(s.compliant_axes, -DOWN) if s.n_compliant_axes == 2
            else None, "n_rot": r.n_compliant_axes,
            "plane_rot": plane_error_deg(r.compliant_axes, -DOWN)
            if r.n_compliant_axes == 2 else None,
            "rot_error": rotational_error_deg(r.compliant_axes, info),
            "theta_rot": float(r.theta), "d_rot": r.direction is None,
            "applied": int(sum(r.torque_applied))}


def learn_part(demos, seed: int = TEACH_SEED, scene: str = PEG) -> dict:
    """Errors of both parts against ``scene``'s truth, over batches of 4 (means with bootstrap
    95 % intervals, axis counts with Wilson intervals) and for all demonstrations together.
    ``rotational_axes_right``: batches with the scene's count of rotational compliant axes,
    ``rotational_axis_error_deg`` their error (axis or plane); ``rotational_two_axes`` and
    ``rotational_plane_error_deg`` as before (batches with two, the plane's error from the
    horizontal)."""
    from learner.evaluation import make_batches
    from scenes.registry import scene_info

    from ..stats import rate, summary

    info = scene_info(scene)
    rows = [_learn_row(b, info) for b in make_batches(demos, 4)]
    n = len(rows)
    batches = {
        "n": n,
        "direction_error_deg": summary([r["d"] for r in rows], (seed, 61)),
        "translational_two_axes": rate(sum(r["n"] == 2 for r in rows), n),
        "plane_error_deg": summary([r["plane"] for r in rows], (seed, 62)),
        "rotational_two_axes": rate(sum(r["n_rot"] == 2 for r in rows), n),
        "rotational_plane_error_deg": summary([r["plane_rot"] for r in rows], (seed, 63)),
        "rotational_axes_right": rate(sum(r["rot_error"] is not None for r in rows), n),
        "rotational_axis_error_deg": summary([r["rot_error"] for r in rows], (seed, 64)),
        "theta_r": sorted(r["theta_rot"] for r in rows),
        "no_rotational_direction": sum(r["d_rot"] for r in rows),
        "rows": rows}
    return {"batch_size": 4, "batches": batches,
            "expected_rotational_compliant_axes": info.expected_rotational_compliant_axes,
            "all": dict(_learn_row(demos, info), n_demos=len(demos))}


#: The replay part's controllers: key in results.json, label, which spec, baseline, and the
#: stiffness of a uniformly soft wrist [N·m/rad] (its translation the 3-D spec's).
CONTROLLERS = (("learned_6d", "learned 6-D spec", "6d", None, None),
               ("3d_stiff_wrist", "3-D spec, stiff wrist (60 N·m/rad)", "3d", None, None),
               ("soft_wrist", "3-D spec, uniformly soft wrist (2 N·m/rad)", "3d", "soft-wrist",
                None),
               ("soft_wrist_0_5", "3-D spec, uniformly soft wrist (0.5 N·m/rad)", "3d", None,
                0.5),
               ("soft_wrist_0_1", "3-D spec, uniformly soft wrist (0.1 N·m/rad)", "3d", None,
                0.1))
#: The summary keys of ``results.json`` ``six_d`` (issue 24): each the went-in rate of one
#: controller (``success_rate``, ``success``, ``n``, ``ci95`` Wilson 95 %, ``label``).
SUMMARY_KEYS = {"learned": "learned_6d", "stiff_wrist": "3d_stiff_wrist",
                "soft_wrist_2": "soft_wrist", "soft_wrist_0_5": "soft_wrist_0_5",
                "soft_wrist_0_1": "soft_wrist_0_1"}


def _replay_summary(rs: list[dict]) -> dict:
    from ..stats import rate

    force = np.array([r["force"] for r in rs])
    torque = np.array([r["torque"] for r in rs])
    dist = np.array([r["distance_mm"] for r in rs])
    tilt = np.array([r["tilt"] for r in rs if r["tilt"] is not None], dtype=float)
    return {"went_in": rate(sum(bool(r["success"]) for r in rs), len(rs)),
            "distance_mm": {"min": float(dist.min()), "max": float(dist.max())},
            "peak_force_n": {"mean": float(force.mean()), "max": float(force.max())},
            "peak_torque_nm": {"mean": float(torque.mean()), "max": float(torque.max())},
            "tilt_left_deg": ({"mean": float(tilt.mean()), "std": float(tilt.std())}
                              if tilt.size else None),
            "simulated_s": float(sum(r["duration"] for r in rs)),
            "wall_s": float(sum(r["wall"] for r in rs)), "starts": rs}


def replay_part(spec3, spec6, starts, engine: Engine, scene: str = PEG,
                controllers=CONTROLLERS) -> dict:
    """Every controller of ``controllers`` from the same tilted ``starts`` on ``scene``:
    went-in count (Wilson 95 %), tip to goal, peak contact force and torque about the tip,
    tilt left."""
    specs = {"3d": spec3, "6d": spec6}
    tasks = [ReplayTask6(specs[which], p, rpy, base, None, k, scene)
             for _, _, which, base, k in controllers for p, rpy in starts]
    results = engine.map(run_task, tasks, "6-D replays", quiet=True)
    out = {}
    for i, (key, label, *_) in enumerate(controllers):
        out[key] = dict(_replay_summary(results[i * len(starts):(i + 1) * len(starts)]),
                        label=label)
    return out


def measure(n: int, n_starts: int, seed: int, engine: Engine, scene: str = SCENE) -> dict:
    """The bench's 6-D section (``results.json`` ``six_d``): the human-like teacher shows ``n``
    tilted demonstrations of ``scene``, those the learner's ends check names are left out
    (:func:`discard_short`), the 3-D and 6-D specs are learned from the rest, the learn part
    scored, every controller replayed from ``n_starts`` tilted starts; the summary keys of
    :data:`SUMMARY_KEYS` beside the tables' ``controllers``."""
    demos = teach_human(n, seed, scene)
    kept, discarded = discard_short(demos)
    spec3, spec6 = learn_robot(kept, 3), learn_robot(kept, 6)
    starts = tilted_starts(n_starts, seed + 1, scene)
    controllers = replay_part(spec3, spec6, starts, engine, scene)
    out = dict(header(demos, seed, len(starts), scene), discarded=discarded, n_kept=len(kept),
               learn=learn_part(kept, seed, scene), controllers=controllers)
    for key, ctrl in SUMMARY_KEYS.items():
        out[key] = dict(controllers[ctrl]["went_in"], label=controllers[ctrl]["label"])
    return out


def header(demos, seed: int, n_starts: int, scene: str = SCENE,
           teacher: str = TEACHER) -> dict:
    """What the section's tables say about its setup (``results.json`` ``six_d``)."""
    return {"scene": scene, "seed": seed, "n_demos": len(demos), "teacher": teacher,
            "teacher_detail": TEACHER_DETAIL if teacher == TEACHER else STUDY_TEACHER,
            "teacher_tilt_max_deg": TILT_MAX_DEG,
            "reached_bottom": sum(bool(d.meta["reached_goal"]) for d in demos),
            "n_starts": n_starts, "replay_tilt_deg": list(REPLAY_TILT_DEG)}
