"""The 6-D studies behind docs/six_d.md, beyond the bench's section (``python -m app.bench.six_d
--only PART``): each prints its own table.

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

All of them on ``peg-in-hole``, taught by the scripted teacher (the learner's design decisions,
made on a kind teacher), and learned as a robot would (:func:`~app.bench.six_d.measure.
learn_robot`: force segmentation, no contact flag).
"""

from __future__ import annotations

import time

import numpy as np

from app.fanout import Engine

from .measure import (C_ROTS, DOWN, K_SOFTS, LENGTHS_M, PEG, ReplayTask6, _stats, _thetas,
                      learn_robot, run_task, teach)


def theta_part(n: int, seed: int) -> dict:
    from learner.calibration import calibrate_threshold
    from learner.evaluation import make_batches

    one = teach(n, seed + 100, axis_azimuth=0.0)  # tilted about ±x only
    two = teach(n, seed + 200)
    th_one = [learn_robot(b, 6).rotational.theta for b in make_batches(one, 4)]
    th_two = [learn_robot(b, 6).rotational.theta for b in make_batches(two, 4)]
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

    from ..demos import FORCE_SEGMENTATION, robot_view_6d

    print("| starts | mean |τ̄| about the tip [N·m] | angle(ω̄, τ̄) [deg] | turned [deg] |")
    print("|---|---|---|---|")
    for name, demos in (("tilted up to 15°", tilted), ("upright", upright)):
        sizes, angles, turns = [], [], []
        for d in map(robot_view_6d, demos):
            ft = demo_features(d, FORCE_SEGMENTATION)
            w, t, moving = rotational_means(d, ft)
            sizes.append(np.linalg.norm(t))
            turns.append(np.degrees(np.linalg.norm(w) * moving))
            if np.linalg.norm(w) > 1e-9 and np.linalg.norm(t) > 1e-12:
                angles.append(np.degrees(np.arccos(np.clip(w @ t / np.linalg.norm(w)
                                                           / np.linalg.norm(t), -1, 1))))
        print(f"| {name} ({len(demos)}) | {np.mean(sizes):.3f} ({np.min(sizes):.3f}-"
              f"{np.max(sizes):.3f}) | {_stats(angles)} | {_stats(turns)} |")


def grip_part(demos, n: int, seed: int) -> None:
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
        w_c = learn_robot(ds, 6).rotational.omega_c
        share = np.sqrt(np.mean(w_c[:, 2] ** 2 / np.maximum(np.sum(w_c ** 2, axis=1), 1e-12)))
        twist = [abs(np.degrees(rotation_vector(quat_to_matrix(d.channels["quat_tool"][-1])
                                                @ R_TOOL_DOWN.T)[2])) for d in ds]
        planes = []
        for b in make_batches(ds, 4):
            r = learn_robot(b, 6).rotational
            if r.n_compliant_axes == 2:
                planes.append(plane_error_deg(r.compliant_axes, -DOWN))
        print(f"| {name} | {share:.2f} | {_stats(twist)} | {_stats(planes)} "
              f"({len(planes)} batches with 2 axes) | "
              f"{sum(bool(d.meta['reached_goal']) for d in ds)}/{len(ds)} |")


def weighted_part(demos) -> None:
    from learner.evaluation import make_batches
    from learner.single import demo_features

    from ..demos import FORCE_SEGMENTATION, robot_view_6d
    from learner.twist6 import compliant_subspace, rotation_share, subspace_angles_deg

    truth = np.zeros((6, 4))
    truth[0, 0] = truth[1, 1] = truth[3, 2] = truth[4, 3] = 1.0  # v_x, v_y, ω_x, ω_y
    batches = make_batches(demos, 4)
    sep = []
    for b in batches:
        s = learn_robot(b, 6)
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
            views = [robot_view_6d(d) for d in b]
            S = compliant_subspace(views, ell, features=[demo_features(v, FORCE_SEGMENTATION)
                                                         for v in views])
            ang.append(subspace_angles_deg(S, truth).max())
            shares.append(np.sort(rotation_share(S)))
        share = np.mean(shares, axis=0)
        print(f"| one 6-D problem, ℓ = {1000 * ell:g} mm | {_stats(ang)} | "
              f"{', '.join(f'{x:.2f}' for x in share)} |")


def damping_part(spec6, starts, engine: Engine) -> None:
    tasks = [ReplayTask6(spec6, p, rpy, None, c) for c in C_ROTS for p, rpy in starts]
    results = engine.map(run_task, tasks, "6-D damping", quiet=True)
    print("| c_rot [N·m·s/rad] | went in | peak contact force [N] | duration [s] |")
    print("|---|---|---|---|")
    for i, c in enumerate(C_ROTS):
        rs = results[i * len(starts):(i + 1) * len(starts)]
        print(f"| {c:g} | {sum(r['success'] for r in rs)}/{len(rs)} | "
              f"{np.mean([r['force'] for r in rs]):.1f} (max "
              f"{np.max([r['force'] for r in rs]):.1f}) | "
              f"{np.mean([r['duration'] for r in rs]):.2f} |")


def soft_part(spec3, starts, engine: Engine) -> None:
    tasks = [ReplayTask6(spec3, p, rpy, None, None, k) for k in K_SOFTS for p, rpy in starts]
    results = engine.map(run_task, tasks, "soft wrists", quiet=True)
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

    sims = {"peg in the hole (peg-in-hole)": pushing(PEG),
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
    world = build_world(PEG)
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
