"""Speed: simulation + controller steps per second against raw ``mj_step``, replays per second on
every worker, and the learner's time per 1,000 demonstrations.

- **steps/s** (:func:`bench_speed`, also ``python -m app.bench.speed``): the simulator with the
  Eq. 8 controller against raw ``mj_step`` on the same compiled model from the same state (the
  funnel scene, the arm over the opening, descending into it), in one process, alternately (raw
  first on even repeats, the simulator first on odd ones), after a warm-up of both. The raw run
  replays the torques the controller computed, written when they change (every
  ``control_every`` steps, as the controller holds them), one ``mj_step`` per physics step from
  Python; it ends in the very same state as the controlled run (checked), so both see the same
  motion and contacts. The simulator is stepped as :class:`scenes.replay.ReplayRun` steps it:
  one 100 Hz period (10 physics steps, then the stability check) per call. The figure is the
  median over repeats of the per-repeat ratio (simulator time / raw time): each ratio compares
  two runs made moments apart, which matters on a shared machine. The goal is a ratio within 2,
  so that a 5 s replay (5000 steps at 1 kHz) takes well under a second.
- **replays/s**: wall-clock of ``n_replays`` full reproductions spread over the engine's workers
  (the pool already started), with the simulated time per wall second.
- **learning**: :func:`learner.learn` on batches of 4 until ``n_demos`` demonstrations were
  learned, scaled to 1,000.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from typing import TypedDict

import mujoco
import numpy as np
import pinocchio as pin

from app.fanout import Engine, ReplayTask, run_replay_task
from app.fanout.replay import world
from learner.spec import DEFAULT_THETA_THRESHOLD
from scenes.impedance import ImpedanceController
from scenes.replay import REPLAY_DYNAMICS, place_at_start
from scenes.sim import CONTROL_EVERY, Simulator
from scenes.world import build_world

from . import cells
from .context import Context
from .section import Row, Section, Table


_LWA = pin.LOCAL_WORLD_ALIGNED


def _setup(scene: str, control_every: int, dynamics: str = REPLAY_DYNAMICS):
    world = build_world(scene)
    info = world.scene
    start = info.start_region.center + 0.03 * info.start_region.axis + [0.02, 0.0, 0.0]
    d = info.expected_direction
    K = 500.0 * np.outer(d, d)
    sim = Simulator(world, control_every=control_every)
    q0 = place_at_start(sim, start)
    return world, sim, q0, (lambda: ImpedanceController(K, d, 0.04, dynamics=dynamics))


def bench_speed(scene: str = "funnel", steps: int = 3000, repeats: int = 5,
                control_every: int = CONTROL_EVERY,
                dynamics: str = REPLAY_DYNAMICS) -> dict[str, float]:
    """``{sim_steps_per_s, raw_mj_step_per_s, ratio, ratio_min, ratio_max, replay_5s_seconds,
    control_hz, repeats}``; rates and ratio are medians over ``repeats`` (``ratio`` is the
    median of the per-repeat ratios, so it is not exactly raw/sim of the median rates). The
    controller is the Eq. 8 impedance controller with two compliant axes, run every
    ``control_every`` physics steps (default 2: 500 Hz), its J and f_dyn from ``dynamics``
    (:data:`scenes.impedance.DYNAMICS`; default: the replays' own, ``REPLAY_DYNAMICS``)."""
    world, sim, q0, make = _setup(scene, control_every, dynamics)
    m = world.model
    tick = sim.steps_per_tick
    steps = max(tick, steps - steps % tick)
    every = control_every

    # the controller's torques, one row per control period (held over `every` physics steps)
    sim.reset(q0)
    sim.set_controller(make())
    torques = []
    for _ in range(steps // every):
        sim.step(every)
        torques.append(sim.data.ctrl.copy())
    q_end = sim.data.qpos.copy()

    raw = mujoco.MjData(m)
    raw_ctrl, inner = raw.ctrl, range(every)

    def run_raw() -> float:
        mujoco.mj_resetData(m, raw)
        raw.qpos[:7] = q0
        mujoco.mj_forward(m, raw)
        t0 = time.perf_counter()
        for u in torques:
            raw_ctrl[:] = u
            for _ in inner:
                mujoco.mj_step(m, raw)
        return time.perf_counter() - t0

    def run_sim() -> float:
        sim.reset(q0)
        sim.set_controller(make())
        t0 = time.perf_counter()
        for _ in range(steps // tick):
            sim.step(tick)
        return time.perf_counter() - t0

    run_raw(), run_sim()  # warm up (first calls into MuJoCo, pinocchio and numpy)
    if not np.array_equal(raw.qpos, q_end) or not np.array_equal(sim.data.qpos, q_end):
        raise AssertionError("bench_speed: the raw and the controlled runs did not end in the "
                             "same state")
    t_raw, t_sim = [], []
    for r in range(repeats):
        if r % 2 == 0:
            t_raw.append(run_raw())
            t_sim.append(run_sim())
        else:
            t_sim.append(run_sim())
            t_raw.append(run_raw())
    ratios = [s / r for s, r in zip(t_sim, t_raw)]
    sim_rate = steps / statistics.median(t_sim)
    raw_rate = steps / statistics.median(t_raw)
    return {"sim_steps_per_s": sim_rate, "raw_mj_step_per_s": raw_rate,
            "ratio": statistics.median(ratios), "ratio_min": min(ratios),
            "ratio_max": max(ratios), "replay_5s_seconds": 5000.0 / sim_rate,
            "control_hz": 1.0 / (control_every * m.opt.timestep), "repeats": repeats}


def breakdown(scene: str = "funnel", steps: int = 3000, repeats: int = 5) -> dict[str, float]:
    """Microseconds per piece at the default rate (medians over ``repeats``): ``mj_step`` and
    the full simulator step per physics step; what the controller really costs per call,
    interleaved with physics (sim - raw of paired runs, per controller call: it includes the
    simulator's loop, the 100 Hz posture refresh and stability check); the controller alone at
    one state (warm caches, a step off the 100 Hz tick); its pinocchio calls alone; and the
    100 Hz pieces alone."""
    world, sim, q0, make = _setup(scene, CONTROL_EVERY)
    r = [bench_speed(scene, steps, 1) for _ in range(repeats)]
    per_step = [(1e6 / x["sim_steps_per_s"], 1e6 / x["raw_mj_step_per_s"]) for x in r]
    per_step_sim = statistics.median(s for s, _ in per_step)
    per_step_raw = statistics.median(w for _, w in per_step)
    overhead = statistics.median(s - w for s, w in per_step)  # paired: runs moments apart
    sim.reset(q0)
    ctrl = make()
    sim.set_controller(ctrl)
    sim.step(CONTROL_EVERY * 7 + 1)  # off a 100 Hz tick
    kin, q, qd = sim.kin, sim.data.qpos[:7], sim.data.qvel[:7]

    def alone(fn, n=5000):
        best = np.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            best = min(best, time.perf_counter() - t0)
        return best / n * 1e6

    assert not sim.control_tick  # the controller alone is timed off the 100 Hz tick
    out = {
        "raw_mj_step": per_step_raw,
        "sim_step": per_step_sim,
        "controller_interleaved_per_call": overhead * CONTROL_EVERY,
        "controller_alone": alone(lambda: ctrl.compute(sim)),
        "pin_computeFrameJacobian": alone(lambda: pin.computeFrameJacobian(
            kin.model, kin.data, q, kin.tip_frame, _LWA)),
        "pin_nonLinearEffects": alone(lambda: pin.nonLinearEffects(kin.model, kin.data, q, qd)),
        "posture_refresh_100Hz": alone(lambda: ctrl.task.refresh_posture(
            q, qd, ctrl.q_posture, 5.0, 1.0)),
        "check_stable_100Hz": alone(sim.check_stable),
    }
    return out


def main() -> None:
    """``python -m app.bench.speed``: the ratio at three controller rates and the breakdown."""
    print("physics 1 kHz; medians of 7 alternating repeats of 3000 steps")
    print("controller rate | raw mj_step/s | sim+controller/s | ratio (min-max) | 5 s replay")
    for every in (CONTROL_EVERY, 1, 5):
        r = bench_speed(control_every=every, repeats=7)
        tag = " (default)" if every == CONTROL_EVERY else ""
        print(f"{r['control_hz']:6.0f} Hz{tag:10s} | {r['raw_mj_step_per_s']:13.0f} | "
              f"{r['sim_steps_per_s']:16.0f} | {r['ratio']:4.2f} ({r['ratio_min']:.2f}-"
              f"{r['ratio_max']:.2f}) | {r['replay_5s_seconds']:.3f} s")
    print("breakdown at the default rate [us]:")
    for key, value in breakdown().items():
        print(f"  {key:34s} {value:6.2f}")


def step_rates(spec, scene: str, n_steps: int) -> dict:
    """:func:`bench_speed` for the report, with ``slowdown`` = raw / (simulation + controller)
    (the median of the per-repeat ratios) and the simulator's real-time factor. ``spec`` is
    not used: the benchmark's controller is fixed (two compliant axes along the funnel's
    axis), so that its figure compares across runs and commits."""
    r = dict(bench_speed(scene, steps=n_steps))
    r["slowdown"] = float(r["ratio"])
    r["realtime_factor"] = r["sim_steps_per_s"] * float(world(scene).model.opt.timestep)
    r.update(n_steps=n_steps, scene=scene,
             source=f"app.bench.speed.bench_speed (Eq. 8 impedance controller, controller at "
                    f"{r['control_hz']:g} Hz, median of {r['repeats']} repeats)")
    compiled = compiled_rates(scene, n_steps)
    if compiled is not None:
        r["compiled"] = compiled
    return r


def compiled_rates(scene: str, n_steps: int) -> dict | None:
    """:func:`bench_speed` on the compiled control periods (``dynamics="mujoco-compiled"``, an
    opt-in: the replays' default stays :data:`~scenes.replay.REPLAY_DYNAMICS`), in the same run
    as the default's figure; None when the library is not built (``setup.py``)."""
    from scenes.compiled_control import CompiledControlMissing
    try:
        c = dict(bench_speed(scene, steps=n_steps, dynamics="mujoco-compiled"))
    except CompiledControlMissing:
        return None
    c["slowdown"] = float(c["ratio"])
    return c


def replay_rate(spec, scene: str, n_replays: int, engine: Engine, seed: int) -> dict:
    from scenes.registry import scene_info
    rng = np.random.default_rng([seed, 7])
    starts = scene_info(scene).sample_starts(rng, n_replays, valid=True)
    tasks = [ReplayTask(scene, spec, tuple(p), None) for p in starts]
    engine.map(run_replay_task, tasks[:engine.cpus], "speed warm-up", quiet=True)
    t0 = time.perf_counter()
    rs = engine.map(run_replay_task, tasks, "speed: replays")
    wall = time.perf_counter() - t0
    sim_t = sum(r.get("duration") or 0.0 for r in rs)
    return {"replays_per_s": n_replays / wall, "workers": engine.cpus, "n_replays": n_replays,
            "wall_s": wall, "simulated_s_per_wall_s": sim_t / wall, "scene": scene}


def learning_time(demos, n_demos: int, batch_size: int = 4, estimator: str = "robust") -> dict:
    """Seconds per 1,000 demonstrations of :func:`app.bench.demos.learn_batch` (force
    segmentation, unusable ones left out: the bench's own learning) on batches of 4, with
    ``estimator``."""
    from .demos import learn_batch
    demos = list(demos)
    if len(demos) < batch_size:
        return {"s_per_1000_demos": None, "n_demos": 0}
    done, t0, k = 0, time.perf_counter(), 0
    while done < n_demos:
        batch = [demos[(k + j) % len(demos)] for j in range(batch_size)]
        learn_batch(batch, estimator, DEFAULT_THETA_THRESHOLD)
        done += batch_size
        k += batch_size
    wall = time.perf_counter() - t0
    return {"s_per_1000_demos": wall * 1000.0 / done, "n_demos": done, "batch_size": batch_size,
            "ms_per_batch": 1e3 * wall * batch_size / done, "estimator": estimator}


# ---- the section ---------------------------------------------------------------------------
class SpeedPart(TypedDict):
    #: step_rates' keys, "replays": replay_rate, "replays_per_s", "learning": learning_time,
    #: "learn_s_per_1000_demos" (each part only when it could be measured)
    speed: dict


def run(ctx: Context) -> SpeedPart | None:
    """The speed figures, on the funnel spec of the reproduction (any scene's without one)."""
    cfg, specs = ctx.cfg, ctx.specs
    if not specs:
        return None
    spec = specs.get("funnel") or next(iter(specs.values()))
    speed: dict = {}
    st = ctx.step("speed_steps", lambda: step_rates(spec, "funnel", cfg.speed_steps))
    if st:
        speed.update(st)
    rr = ctx.step("speed_replays", lambda: replay_rate(spec, "funnel", cfg.speed_replays,
                                                       ctx.engine, cfg.seed))
    if rr:
        speed["replays"] = rr
        speed["replays_per_s"] = rr["replays_per_s"]
    all_demos = [d for s in ctx.sets.values() for d in s.demos]
    lt = ctx.step("speed_learning", lambda: learning_time(all_demos, cfg.learn_demos))
    if lt:
        speed["learning"] = lt
        speed["learn_s_per_1000_demos"] = lt["s_per_1000_demos"]
    lg = ctx.step("speed_learning_geometric", lambda: learning_time(
        all_demos, cfg.learn_demos, estimator="geometric"))
    if lg:  # the 2017 estimator on the same batches, right after (issue 20: < 50 ms a batch)
        speed["learning_geometric"] = lg
        if lt:
            speed["learning_geometric_ratio"] = lg["s_per_1000_demos"] / lt["s_per_1000_demos"]
    return {"speed": speed}


def rows(res) -> Table:
    sp = res["speed"]
    out = [["simulation + controller", cells.num(sp.get("sim_steps_per_s"), ",.0f"), "steps/s"],
           ["raw mj_step (same model, same run)", cells.num(sp.get("raw_mj_step_per_s"), ",.0f"),
            "steps/s"],
           ["slowdown: raw / (simulation + controller)", cells.num(sp.get("slowdown"), ".2f")
            + (f" ({sp['ratio_min']:.2f}..{sp['ratio_max']:.2f})" if "ratio_min" in sp else ""),
            "×"],
           ["real-time factor (1 kHz physics)", cells.num(sp.get("realtime_factor"), ".1f"), "×"]]
    if "compiled" in sp:  # the opt-in control periods in C, measured right after
        c = sp["compiled"]
        out.append(["slowdown, control periods in C (dynamics='mujoco-compiled', opt-in)",
                    cells.num(c.get("slowdown"), ".2f")
                    + f" ({c['ratio_min']:.2f}..{c['ratio_max']:.2f})", "×"])
    if "replays" in sp:
        r = sp["replays"]
        out.append([f"replays on {r['workers']} workers", cells.num(r["replays_per_s"], ".2f"),
                    "replays/s"])
        out.append(["simulated time per wall second",
                    cells.num(r["simulated_s_per_wall_s"], ".1f"), "s/s"])
    if "learning" in sp:
        out.append(["learning (batches of 4)", cells.num(sp["learn_s_per_1000_demos"], ".3f"),
                    "s per 1,000 demonstrations"])
    if "learning_geometric" in sp:
        g = sp["learning_geometric"]
        out.append(["learning, geometric estimator (the same batches)",
                    cells.num(g["s_per_1000_demos"], ".3f") + f" ({g['ms_per_batch']:.1f} ms a "
                    f"batch of 4, × {cells.num(sp.get('learning_geometric_ratio'), '.2f')} the "
                    "robust one)", "s per 1,000 demonstrations"])
    load = res.get("meta", {}).get("load_average")
    note = (f"Measured by {sp.get('source', '?')}; machine: "
            f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"
            + (f", load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} at the end"
               if load else "") + " (shared with other work while measured).")
    return Table("Speed", ["", "value", "unit"], out, note)


def headline(res) -> list[Row]:
    sp = res.get("speed", {})
    if not sp:
        return []
    return [["simulation + controller / raw mj_step [steps/s]",
             f"{cells.num(sp.get('sim_steps_per_s'), ',.0f')} / "
             f"{cells.num(sp.get('raw_mj_step_per_s'), ',.0f')}", ""],
            ["replays per second on all workers / learning per 1,000 demos",
             f"{cells.num(sp.get('replays_per_s'), '.1f')} / "
             f"{cells.num(sp.get('learn_s_per_1000_demos'), '.3f')} s", ""]]


SECTION = Section("speed", run, (rows,), headline)


if __name__ == "__main__":
    main()
