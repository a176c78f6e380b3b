"""6-D compliant motions on ``peg-in-hole``, measured headless in one run (docs/six_d.md).

``python -m app.bench.six_d [--n 16] [--starts 24] [--seed 14] [--workers 2] [--only PART ...]``
teaches the peg-in-hole with the scripted teacher from starts tilted up to 15° (held loosely in
rotation, ``comply teach --tilt-start-deg 15``), learns 3-D and 6-D specs, and prints:

- ``learn``: the direction and axis errors of both parts against the scene's truth (d = -z,
  compliant translation and rotation both in the horizontal plane, no rotational direction),
  over batches of 4 and for the whole set; learned as a robot would (:func:`learn_robot`: t, x,
  f, orientation and wrist torque, force segmentation, no contact flag);
- ``replay``: from ``--starts`` starts over the hole tilted 5-15° about random horizontal axes,
  the same starts for every controller: the learned 6-D spec, the 3-D spec (its stiff
  orientation hold, 60 N·m/rad, at the start's tilt) and a uniformly soft wrist (the 3-D spec's
  translation, 2 N·m/rad about every axis): how many went in, the peak contact force and the peak
  torque about the tip (tared wrist sensor), and the tilt left at the end;
- ``soft``: the uniformly soft wrist at several stiffnesses, on the replay part's starts;
- ``theta``: θ_r of batches of 4 from two sets, starts tilted about one fixed horizontal axis
  (one rotational compliant axis) and about random ones (two); the threshold halfway between,
  as the paper's Fig. 5 chose θ;
- ``torque``: per demonstration the mean torque about the tip |τ̄|, the angle between τ̄ and
  ω̄ (the work the wrist does on the turn) and the turn; the same for upright starts;
- ``grip``: the teacher's loose grip (soft pivot, firm twist) against one loose about every
  axis: the turn about the vertical in the learned ω_c, the twist left at the end, the
  rotational plane's error;
- ``weighted``: the rotational and translational compliant planes learned as two 3-D problems
  (Comply) and as one weighted 6-D problem (:mod:`learner.twist6`) for several lengths ℓ:
  principal angles between the learned 4-D compliant subspace and the true one;
- ``damping``: the 6-D spec's replays with the rotational damping c_rot of the 3-D hold (3.0)
  and lower, on the replay part's starts;
- ``cost``: µs per physics step of the peg in the hole against the ball tip in the chamfered
  hole (both in contact, pushing; raw ``mj_step``, interleaved) and the wall time of a 6-D
  replay against its simulated time.

``learn`` and ``replay`` are also the bench's 6-D section (:func:`measure`, ``results.json``
``six_d``): their functions return data, and the script and ``comply bench`` draw the same rows
(:func:`app.bench.tables.six_d_learn_rows`, :func:`~app.bench.tables.six_d_replay_rows`). The
other parts print their own tables; ``theta``, ``torque``, ``grip`` and ``weighted`` learn with
the recorded contact flag, as measured for docs/six_d.md.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import numpy as np

PARTS = ("learn", "replay", "soft", "theta", "torque", "grip", "weighted", "damping", "cost")
SCENE = "peg-in-hole"
TILT_MAX_DEG = 15.0  # [deg] the teacher's starts
REPLAY_TILT_DEG = (5.0, 15.0)  # [deg] the replays' starts
LENGTHS_M = (0.005, 0.02, 0.135, 0.5)  # [m] ℓ of the weighted 6-D reading
C_ROTS = (3.0, 2.0, 1.5, 1.0, 0.5)  # [N·m·s/rad] the damping part
K_SOFTS = (0.5, 2.0, 6.0)  # [N·m/rad] the soft part
DOWN = np.array([0.0, 0.0, -1.0])
TEACH_SEED = 14  # the script's and the bench's seed of this part
#: Who teaches (docs/bench.md): the human-like teacher of the paper's scenes cannot start tilted.
TEACHER = ("scripted teacher (tilted starts, a loose grip: scenes.teaching.SOFT_HOLD, soft "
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


def run_task(task: ReplayTask6) -> dict:
    """Run one :class:`ReplayTask6` (module-level, for worker processes)."""
    from scenes.impedance import ImpedanceController, ImpedanceParams
    from scenes.replay import ReplayRun
    from scenes.world import build_world

    world = build_world(SCENE)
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
    from scenes.teacher import scripted_batch
    from scenes.teaching import SOFT_HOLD
    from scenes.world import build_world
    return scripted_batch(build_world(SCENE), n, seed=seed, tilt_start_deg=tilt_deg,
                          tilt_axis_azimuth=axis_azimuth, grip=SOFT_HOLD if grip is None
                          else grip)


def tilted_starts(n: int, seed: int) -> list[tuple[tuple, tuple]]:
    """``n`` (start, rpy) pairs over the hole: the scene's start region, a tilt drawn in
    :data:`REPLAY_TILT_DEG` about a horizontal axis of uniform azimuth."""
    from scenes.world import build_world
    info = build_world(SCENE).scene
    rng = np.random.default_rng(seed)
    out = []
    for p in info.sample_starts(rng, n):
        tilt = rng.uniform(*REPLAY_TILT_DEG)
        phi = rng.uniform(0, 2 * np.pi)
        out.append((tuple(float(a) for a in p),
                    (float(tilt * np.cos(phi)), float(tilt * np.sin(phi)), 0.0)))
    return out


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

    from .demos import FORCE_SEGMENTATION, robot_view_6d
    return learn([robot_view_6d(d) for d in demos], dof=dof, segmentation=FORCE_SEGMENTATION)


def _learn_row(batch) -> dict:
    """One set's 6-D spec scored against the truth (errors [deg], axis counts, θ_r)."""
    from learner.evaluation import direction_error_deg, plane_error_deg

    s = learn_robot(batch, 6)
    r = s.rotational
    return {"d": direction_error_deg(s.direction, DOWN), "n": s.n_compliant_axes,
            "plane": plane_error_deg(s.compliant_axes, -DOWN) if s.n_compliant_axes == 2
            else None, "n_rot": r.n_compliant_axes,
            "plane_rot": plane_error_deg(r.compliant_axes, -DOWN)
            if r.n_compliant_axes == 2 else None,
            "theta_rot": float(r.theta), "d_rot": r.direction is None,
            "applied": int(sum(r.torque_applied))}


def learn_part(demos, seed: int = TEACH_SEED) -> dict:
    """Errors of both parts against the truth, over batches of 4 (means with bootstrap 95 %
    intervals, axis counts with Wilson intervals) and for all demonstrations together."""
    from learner.evaluation import make_batches

    from .stats import rate, summary

    rows = [_learn_row(b) for b in make_batches(demos, 4)]
    n = len(rows)
    batches = {
        "n": n,
        "direction_error_deg": summary([r["d"] for r in rows], (seed, 61)),
        "translational_two_axes": rate(sum(r["n"] == 2 for r in rows), n),
        "plane_error_deg": summary([r["plane"] for r in rows], (seed, 62)),
        "rotational_two_axes": rate(sum(r["n_rot"] == 2 for r in rows), n),
        "rotational_plane_error_deg": summary([r["plane_rot"] for r in rows], (seed, 63)),
        "theta_r": sorted(r["theta_rot"] for r in rows),
        "no_rotational_direction": sum(r["d_rot"] for r in rows),
        "rows": rows}
    return {"batch_size": 4, "batches": batches, "all": dict(_learn_row(demos), n_demos=len(demos))}


#: The replay part's controllers: key in results.json, label, which spec, baseline.
CONTROLLERS = (("learned_6d", "learned 6-D spec", "6d", None),
               ("3d_stiff_wrist", "3-D spec, stiff wrist (60 N·m/rad)", "3d", None),
               ("soft_wrist", "3-D spec, uniformly soft wrist (2 N·m/rad)", "3d", "soft-wrist"))


def _replay_summary(rs: list[dict]) -> dict:
    from .stats import rate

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


def replay_part(spec3, spec6, starts, workers: int) -> dict:
    """Every controller of :data:`CONTROLLERS` from the same tilted ``starts``: went-in count
    (Wilson 95 %), tip to goal, peak contact force and torque about the tip, tilt left."""
    from . import parallel
    specs = {"3d": spec3, "6d": spec6}
    tasks = [ReplayTask6(specs[which], p, rpy, base) for _, _, which, base in CONTROLLERS
             for p, rpy in starts]
    results = parallel.run_all(run_task, tasks, workers, "6-D replays", quiet=True)
    out = {}
    for i, (key, label, _, _) in enumerate(CONTROLLERS):
        out[key] = dict(_replay_summary(results[i * len(starts):(i + 1) * len(starts)]),
                        label=label)
    return out


def measure(n: int, n_starts: int, seed: int, workers: int) -> dict:
    """The bench's 6-D section (``results.json`` ``six_d``): teach ``n`` tilted demonstrations,
    learn the 3-D and 6-D specs from all of them, score the learn part, replay every controller
    from ``n_starts`` tilted starts."""
    demos = teach(n, seed)
    spec3, spec6 = learn_robot(demos, 3), learn_robot(demos, 6)
    starts = tilted_starts(n_starts, seed + 1)
    return dict(header(demos, seed, len(starts)), learn=learn_part(demos, seed),
                controllers=replay_part(spec3, spec6, starts, workers))


def header(demos, seed: int, n_starts: int) -> dict:
    """What the section's tables say about its setup (``results.json`` ``six_d``)."""
    return {"scene": SCENE, "seed": seed, "n_demos": len(demos), "teacher": TEACHER,
            "teacher_tilt_max_deg": TILT_MAX_DEG,
            "reached_bottom": sum(bool(d.meta["reached_goal"]) for d in demos),
            "n_starts": n_starts, "replay_tilt_deg": list(REPLAY_TILT_DEG)}


def _print_table(table) -> None:
    from .report import md_table
    print(md_table(table))


def theta_part(n: int, seed: int) -> dict:
    from learner import learn
    from learner.calibration import calibrate_threshold
    from learner.evaluation import make_batches

    one = teach(n, seed + 100, axis_azimuth=0.0)  # tilted about ±x only
    two = teach(n, seed + 200)
    th_one = [learn(b, dof=6).rotational.theta for b in make_batches(one, 4)]
    th_two = [learn(b, dof=6).rotational.theta for b in make_batches(two, 4)]
    cal = calibrate_threshold(th_one, th_two)
    print(f"- tilted about one axis (x): θ_r = {_thetas(th_one)}")
    print(f"- tilted about random horizontal axes: θ_r = {_thetas(th_two)}")
    print(f"- smallest one-axis θ_r {cal.min_one_axis:.2f}, largest two-axes θ_r "
          f"{cal.max_two_axes:.2f}: {'separable' if cal.separable else 'NOT separable'}, "
          f"threshold halfway {cal.threshold:.2f}")
    return {"one_axis": th_one, "two_axes": th_two, "calibration": cal.to_dict()}


def torque_part(tilted, upright) -> None:
    from learner.single import demo_features
    from learner.spec6 import rotational_means

    print("| starts | mean |τ̄| about the tip [N·m] | angle(ω̄, τ̄) [deg] | turned [deg] |")
    print("|---|---|---|---|")
    for name, demos in (("tilted up to 15°", tilted), ("upright", upright)):
        sizes, angles, turns = [], [], []
        for d in demos:
            ft = demo_features(d)
            w, t, moving = rotational_means(d, ft)
            sizes.append(np.linalg.norm(t))
            turns.append(np.degrees(np.linalg.norm(w) * moving))
            if np.linalg.norm(w) > 1e-9 and np.linalg.norm(t) > 1e-12:
                angles.append(np.degrees(np.arccos(np.clip(w @ t / np.linalg.norm(w)
                                                           / np.linalg.norm(t), -1, 1))))
        print(f"| {name} ({len(demos)}) | {np.mean(sizes):.3f} ({np.min(sizes):.3f}-"
              f"{np.max(sizes):.3f}) | {_stats(angles)} | {_stats(turns)} |")


def grip_part(demos, n: int, seed: int) -> None:
    from learner import learn
    from learner.evaluation import make_batches, plane_error_deg
    from learner.rotation import quat_to_matrix, rotation_vector
    from scenes.frames import R_TOOL_DOWN
    from scenes.teaching import SOFT_HOLD, SpringParams

    loose = SpringParams(k_rot=SOFT_HOLD.k_rot, c_rot=SOFT_HOLD.c_rot)
    print("| grip | vertical share of |ω_c| (rms) | twist left at the end [deg] | "
          "rotational plane error, batches of 4 [deg] | reached the bottom |")
    print("|---|---|---|---|---|")
    for name, ds in (("soft pivot, firm twist (SOFT_HOLD)", demos),
                     ("soft about every axis", teach(n, seed, grip=loose))):
        w_c = learn(ds, dof=6).rotational.omega_c
        share = np.sqrt(np.mean(w_c[:, 2] ** 2 / np.maximum(np.sum(w_c ** 2, axis=1), 1e-12)))
        twist = [abs(np.degrees(rotation_vector(quat_to_matrix(d.channels["quat_tool"][-1])
                                                @ R_TOOL_DOWN.T)[2])) for d in ds]
        planes = []
        for b in make_batches(ds, 4):
            r = learn(b, dof=6).rotational
            if r.n_compliant_axes == 2:
                planes.append(plane_error_deg(r.compliant_axes, -DOWN))
        print(f"| {name} | {share:.2f} | {_stats(twist)} | {_stats(planes)} "
              f"({len(planes)} batches with 2 axes) | "
              f"{sum(bool(d.meta['reached_goal']) for d in ds)}/{len(ds)} |")


def weighted_part(demos) -> None:
    from learner import learn
    from learner.evaluation import make_batches
    from learner.twist6 import compliant_subspace, rotation_share, subspace_angles_deg

    truth = np.zeros((6, 4))
    truth[0, 0] = truth[1, 1] = truth[3, 2] = truth[4, 3] = 1.0  # v_x, v_y, ω_x, ω_y
    batches = make_batches(demos, 4)
    sep = []
    for b in batches:
        s = learn(b, dof=6)
        S = np.zeros((6, 4))
        S[:3, :2] = s.rotation[:, :2]
        S[3:, 2:] = s.rotational.rotation[:, :2]
        sep.append(subspace_angles_deg(S, truth).max())
    print("| reading | largest principal angle to the true compliant subspace [deg] | "
          "rotation share of the 4 compliant eigenvectors |")
    print("|---|---|---|")
    print(f"| two 3-D problems (Comply) | {_stats(sep)} | 0, 0, 1, 1 by construction |")
    for ell in LENGTHS_M:
        ang, shares = [], []
        for b in batches:
            S = compliant_subspace(b, ell)
            ang.append(subspace_angles_deg(S, truth).max())
            shares.append(np.sort(rotation_share(S)))
        share = np.mean(shares, axis=0)
        print(f"| one 6-D problem, ℓ = {1000 * ell:g} mm | {_stats(ang)} | "
              f"{', '.join(f'{x:.2f}' for x in share)} |")


def damping_part(spec6, starts, workers: int) -> None:
    from . import parallel
    tasks = [ReplayTask6(spec6, p, rpy, None, c) for c in C_ROTS for p, rpy in starts]
    results = parallel.run_all(run_task, tasks, workers, "6-D damping", quiet=True)
    print("| c_rot [N·m·s/rad] | went in | peak contact force [N] | duration [s] |")
    print("|---|---|---|---|")
    for i, c in enumerate(C_ROTS):
        rs = results[i * len(starts):(i + 1) * len(starts)]
        print(f"| {c:g} | {sum(r['success'] for r in rs)}/{len(rs)} | "
              f"{np.mean([r['force'] for r in rs]):.1f} (max "
              f"{np.max([r['force'] for r in rs]):.1f}) | "
              f"{np.mean([r['duration'] for r in rs]):.2f} |")


def soft_part(spec3, starts, workers: int) -> None:
    from . import parallel
    tasks = [ReplayTask6(spec3, p, rpy, None, None, k) for k in K_SOFTS for p, rpy in starts]
    results = parallel.run_all(run_task, tasks, workers, "soft wrists", quiet=True)
    print("| uniformly soft wrist [N·m/rad] | went in | peak contact force [N] | tilt left [deg] |")
    print("|---|---|---|---|")
    for i, k in enumerate(K_SOFTS):
        rs = results[i * len(starts):(i + 1) * len(starts)]
        print(f"| {k:g} | {sum(r['success'] for r in rs)}/{len(rs)} | "
              f"{np.mean([r['force'] for r in rs]):.1f} (max "
              f"{np.max([r['force'] for r in rs]):.1f}) | {_stats(r['tilt'] for r in rs)} |")


def cost_part(spec6, repeats: int) -> None:
    import mujoco

    from scenes.impedance import ImpedanceController
    from scenes.replay import place_at_start, run_replay
    from scenes.sim import Simulator
    from scenes.world import build_world

    def pushing(name):
        world = build_world(name)
        sim = Simulator(world)
        place_at_start(sim, world.scene.opening_center + [0.0, 0.0, 0.01])
        sim.set_controller(ImpedanceController(np.diag([0.0, 0.0, 500.0]), DOWN, 0.03))
        sim.step(1500)  # settled at the bottom, pushing with ~10 N
        state = np.empty(mujoco.mj_stateSize(world.model, mujoco.mjtState.mjSTATE_PHYSICS))
        mujoco.mj_getState(world.model, sim.data, state, mujoco.mjtState.mjSTATE_PHYSICS)
        return sim, state

    sims = {"peg in the hole (peg-in-hole)": pushing(SCENE),
            "ball tip in the hole (chamfered-hole)": pushing("chamfered-hole"),
            "ball tip in the funnel (funnel)": pushing("funnel")}
    best: dict[str, list[float]] = {k: [] for k in sims}
    for _ in range(repeats):
        for name, (sim, state) in sims.items():
            m, d = sim.model, sim.data
            mujoco.mj_setState(m, d, state, mujoco.mjtState.mjSTATE_PHYSICS)
            t0 = time.perf_counter()
            for _ in range(500):
                mujoco.mj_step(m, d)
            best[name].append((time.perf_counter() - t0) / 500 * 1e6)
    peg = np.array(best["peg in the hole (peg-in-hole)"])
    for name, v in best.items():
        ratio = np.median(peg / np.array(v))  # per repeat: the two chunks ran moments apart
        print(f"- {name}: mj_step {min(v):.0f} µs fastest, {np.median(v):.0f} µs median of "
              f"{repeats} (500 steps each, {sims[name][0].data.ncon} contacts); the peg's step "
              f"costs {ratio:.2f}× this one (median of the per-repeat ratios)")
    import pinocchio as pin

    from scenes.robot import JOINT_DAMPING
    world = build_world(SCENE)
    start = world.scene.opening_center + [0.002, 0.001, 0.02]
    kin = Simulator(world).kin
    q = kin.solve_ik(start)
    pin.computeJointJacobians(world.pin_model, kin.data, q)
    pin.updateFramePlacements(world.pin_model, kin.data)
    J = pin.getFrameJacobian(world.pin_model, kin.data, kin.tip_frame, pin.LOCAL_WORLD_ALIGNED)
    Jp = np.linalg.pinv(J)
    D_tip = Jp.T @ (JOINT_DAMPING * np.eye(J.shape[1])) @ Jp  # the joints' damping at the tip
    print(f"- the arm's own joint damping ({JOINT_DAMPING:g} N·m·s/rad per joint) at the tip, "
          f"over the hole: {', '.join(f'{v:.2f}' for v in np.linalg.eigvalsh(D_tip[3:, 3:]))} "
          f"N·m·s/rad about the rotational axes (smallest: the tool's own axis)")
    t0 = time.perf_counter()
    r = run_replay(world, spec6, start, start_rpy_deg=(8.0, 4.0, 0.0))
    wall = time.perf_counter() - t0
    print(f"- a 6-D replay from a start tilted 9°: {r.duration:.2f} s simulated in {wall:.2f} s "
          f"of wall time ({r.duration / wall:.1f}× real time)")


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=16, help="demonstrations per set (multiple of 4)")
    p.add_argument("--starts", type=int, default=24, help="tilted replay starts")
    p.add_argument("--seed", type=int, default=TEACH_SEED)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--repeats", type=int, default=7, help="timing repeats (cost)")
    p.add_argument("--only", nargs="+", choices=PARTS, default=list(PARTS))
    args = p.parse_args(argv)
    from . import parallel
    from .tables import six_d_learn_rows, six_d_replay_rows

    t0 = time.perf_counter()
    demos = teach(args.n, args.seed)
    reached = sum(bool(d.meta["reached_goal"]) for d in demos)
    print(f"# 6-D on {SCENE}: {args.n} scripted demonstrations tilted up to "
          f"{TILT_MAX_DEG:g}° (seed {args.seed}; {reached} reached the bottom), "
          f"{args.starts} replay starts tilted {REPLAY_TILT_DEG[0]:g}-{REPLAY_TILT_DEG[1]:g}°")
    spec3, spec6 = learn_robot(demos, 3), learn_robot(demos, 6)
    starts = tilted_starts(args.starts, args.seed + 1)
    try:
        res = {"six_d": header(demos, args.seed, len(starts))}
        if "learn" in args.only:
            print("\n== learn: errors against the scene's truth")
            res["six_d"]["learn"] = learn_part(demos, args.seed)
            _print_table(six_d_learn_rows(res))
        if "replay" in args.only:
            print(f"\n== replay from {len(starts)} tilted starts (specs from all {args.n})")
            res["six_d"]["controllers"] = replay_part(spec3, spec6, starts, args.workers)
            _print_table(six_d_replay_rows(res))
        if "soft" in args.only:
            print("\n== soft: a uniformly soft wrist, stiffer and softer")
            soft_part(spec3, starts, args.workers)
        if "theta" in args.only:
            print(f"\n== theta: θ_r of batches of 4 ({args.n} demonstrations per set)")
            theta_part(args.n, args.seed)
        if "torque" in args.only:
            print("\n== torque: what the wrist reads about the tip while the peg turns")
            torque_part(demos, teach(max(4, args.n // 2), args.seed + 300, tilt_deg=0.0))
        if "grip" in args.only:
            print("\n== grip: the teacher's loose grip")
            grip_part(demos, args.n, args.seed)
        if "weighted" in args.only:
            print("\n== weighted: two 3-D problems against one weighted 6-D problem")
            weighted_part(demos)
        if "damping" in args.only:
            print("\n== damping: the 6-D spec's rotational damping")
            damping_part(spec6, starts, args.workers)
        if "cost" in args.only:
            print("\n== cost")
            cost_part(spec6, args.repeats)
    finally:
        parallel.shutdown()
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
