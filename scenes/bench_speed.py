"""Speed benchmark: simulator + controller steps per second against raw ``mj_step``.

Both run on the same compiled model from the same state (the funnel scene, the arm over the
opening, descending into it under the Eq. 8 controller), in one process, one after the other; the
raw run replays the torques the controller computed, so both see the same motion and contacts.
The goal is a ratio (raw / full) within 2, so that a 5 s replay (5000 steps at 1 kHz) takes well
under a second. Run ``python -m scenes.bench_speed``.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from .impedance import ImpedanceController
from .replay import place_at_start
from .sim import CONTROL_EVERY, Simulator
from .world import build_world


def bench_speed(scene: str = "funnel", steps: int = 3000, repeats: int = 3,
                control_every: int = CONTROL_EVERY) -> dict[str, float]:
    """``{sim_steps_per_s, raw_mj_step_per_s, ratio, replay_5s_seconds, control_hz}`` (best of
    ``repeats``); the controller is the Eq. 8 impedance controller with two compliant axes,
    run every ``control_every`` physics steps (default 2: 500 Hz)."""
    world = build_world(scene)
    info = world.scene
    start = info.start_region.center + 0.03 * info.start_region.axis + [0.02, 0.0, 0.0]
    d = info.expected_direction
    K = 500.0 * np.outer(d, d)

    sim = Simulator(world, control_every=control_every)
    q0 = place_at_start(sim, start)
    raw = mujoco.MjData(world.model)
    best_raw = best_sim = np.inf
    sim.set_controller(ImpedanceController(K, d, 0.04))
    sim.step(200)  # warm up (first calls into pinocchio and numpy)
    for _ in range(repeats):
        sim.reset(q0)
        sim.set_controller(ImpedanceController(K, d, 0.04))
        t0 = time.perf_counter()
        sim.step(steps)
        best_sim = min(best_sim, time.perf_counter() - t0)

        # raw stepping replays the torques the controller produced (recorded on a second,
        # identical run), so that both runs see the same motion and the same contacts
        sim.reset(q0)
        sim.set_controller(ImpedanceController(K, d, 0.04))
        ctrl = np.empty((steps, world.model.nu))
        for i in range(steps):
            sim.step(1)
            ctrl[i] = sim.data.ctrl
        mujoco.mj_resetData(world.model, raw)
        raw.qpos[:7] = q0
        mujoco.mj_forward(world.model, raw)
        t0 = time.perf_counter()
        for i in range(steps):
            raw.ctrl[:] = ctrl[i]
            mujoco.mj_step(world.model, raw)
        best_raw = min(best_raw, time.perf_counter() - t0)
    sim_rate, raw_rate = steps / best_sim, steps / best_raw
    return {"sim_steps_per_s": sim_rate, "raw_mj_step_per_s": raw_rate,
            "ratio": raw_rate / sim_rate, "replay_5s_seconds": 5000.0 / sim_rate,
            "control_hz": 1.0 / (control_every * world.model.opt.timestep)}


def main() -> None:
    print("physics 1 kHz; controller rate | raw mj_step/s | sim+controller/s | ratio | 5 s replay")
    for every in (CONTROL_EVERY, 1, 5):
        r = bench_speed(control_every=every)
        tag = " (default)" if every == CONTROL_EVERY else ""
        print(f"{r['control_hz']:6.0f} Hz{tag:10s} | {r['raw_mj_step_per_s']:13.0f} | "
              f"{r['sim_steps_per_s']:16.0f} | {r['ratio']:5.2f} | {r['replay_5s_seconds']:.3f} s")


if __name__ == "__main__":
    main()
