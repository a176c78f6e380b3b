"""Speed: simulation + controller steps per second against raw ``mj_step``, replays per second on
every worker, and the learner's time per 1,000 demonstrations.

- **steps/s**: one :class:`scenes.sim.Simulator` running the learned impedance controller (Eq. 8,
  pinocchio kinematics every step) for ``n_steps`` physics steps, then raw ``mujoco.mj_step`` on a
  fresh ``MjData`` of the same model from the same state, in the same process, one after the other.
  :func:`scenes.bench_speed.bench_speed` does this when it exists (it is used and named in the
  result); the fallback here measures the same thing.
- **replays/s**: wall-clock of ``n_replays`` full reproductions spread over ``workers`` processes
  (the pool already started), with the simulated time per wall second.
- **learning**: :func:`learner.learn` on batches of 4 until ``n_demos`` demonstrations were
  learned, scaled to 1,000.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from learner import learn

from . import parallel
from .backend import ReplayTask, run_replay_task, world


def step_rates(spec, scene: str, n_steps: int) -> dict:
    """Steps per second, with ``slowdown`` = raw / (simulation + controller)."""
    try:  # the scenes package's own measurement, when it has one
        from scenes.bench_speed import bench_speed
    except ImportError:
        bench_speed = None
    if bench_speed is not None:
        r = dict(bench_speed(scene, steps=n_steps))
        # scenes' "ratio" is raw / (simulation + controller), the median over its repeats
        r["slowdown"] = float(r.get("ratio", r["raw_mj_step_per_s"] / r["sim_steps_per_s"]))
        r["realtime_factor"] = r["sim_steps_per_s"] * float(world(scene).model.opt.timestep)
        hz = f", controller at {r['control_hz']:g} Hz" if "control_hz" in r else ""
        reps = f", median of {r['repeats']} repeats" if "repeats" in r else ""
        r.update(n_steps=n_steps, scene=scene,
                 source=f"scenes.bench_speed.bench_speed (Eq. 8 impedance controller{hz}{reps})")
        return r
    from scenes.impedance import ImpedanceController
    from scenes.replay import place_at_start
    from scenes.sim import Simulator
    w = world(scene)
    sim = Simulator(w)
    region = w.scene.start_region
    place_at_start(sim, region.center + np.mean(region.height) * region.axis)
    sim.set_controller(ImpedanceController.from_spec(spec))
    sim.step(100)  # warm up
    t0 = time.perf_counter()
    sim.step(n_steps)
    sim_rate = n_steps / (time.perf_counter() - t0)
    data = w.new_data()
    data.qpos[:] = sim.data.qpos
    data.qvel[:] = sim.data.qvel
    data.ctrl[:] = sim.data.ctrl
    mujoco.mj_forward(w.model, data)
    t0 = time.perf_counter()
    for _ in range(n_steps):
        mujoco.mj_step(w.model, data)
    raw_rate = n_steps / (time.perf_counter() - t0)
    return {"sim_steps_per_s": sim_rate, "raw_mj_step_per_s": raw_rate,
            "ratio": raw_rate / sim_rate, "slowdown": raw_rate / sim_rate, "n_steps": n_steps, "scene": scene,
            "timestep_s": float(w.model.opt.timestep),
            "realtime_factor": sim_rate * float(w.model.opt.timestep),
            "source": "app.bench.speed (Simulator + ImpedanceController vs mj_step)"}


def replay_rate(spec, scene: str, n_replays: int, workers: int, seed: int) -> dict:
    from scenes.registry import scene_info
    rng = np.random.default_rng([seed, 7])
    starts = scene_info(scene).sample_starts(rng, n_replays, valid=True)
    tasks = [ReplayTask(scene, spec, tuple(p), None) for p in starts]
    parallel.run_all(run_replay_task, tasks[:workers], workers, "speed warm-up", quiet=True)
    t0 = time.perf_counter()
    rs = parallel.run_all(run_replay_task, tasks, workers, "speed: replays")
    wall = time.perf_counter() - t0
    sim_t = sum(r.get("duration") or 0.0 for r in rs)
    return {"replays_per_s": n_replays / wall, "workers": workers, "n_replays": n_replays,
            "wall_s": wall, "simulated_s_per_wall_s": sim_t / wall, "scene": scene}


def learning_time(demos, n_demos: int, batch_size: int = 4) -> dict:
    demos = list(demos)
    if len(demos) < batch_size:
        return {"s_per_1000_demos": None, "n_demos": 0}
    done, t0, k = 0, time.perf_counter(), 0
    while done < n_demos:
        batch = [demos[(k + j) % len(demos)] for j in range(batch_size)]
        learn(batch)
        done += batch_size
        k += batch_size
    wall = time.perf_counter() - t0
    return {"s_per_1000_demos": wall * 1000.0 / done, "n_demos": done, "batch_size": batch_size}
