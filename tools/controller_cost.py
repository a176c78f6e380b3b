"""Where a controlled simulator step's time goes: ``python tools/controller_cost.py [--repeats 15]``.

The benchmark's scene and controller (:func:`app.bench.speed.bench_speed`: the funnel, the Eq. 8
impedance controller at 500 Hz, 2000 physics steps), run as :class:`scenes.replay.ReplayRun`
steps it (10 physics steps per ``step()`` call), with parts of the controller taken away one at a
time. The physics is pinned to the torques the full controller computed (each variant computes
what it computes, then writes the recorded torques), so every variant steps through the very same
states and contacts as raw ``mj_step``, which replays the same torques (checked). Each variant is
timed between two raw runs, in CPU time of this thread (``time.thread_time``: a shared machine's
other jobs do not count, their cache traffic still does); medians over ``repeats``.

- ``loop``: the simulator's loop, its stability check and the torques written; no controller;
- ``+ pinocchio``: and the controller's two pinocchio calls (tip Jacobian, ``nonLinearEffects``);
- ``+ numpy, no posture``: the whole controller but its 100 Hz null-space posture refresh;
- ``full controller``: the whole controller (pinned);
- ``unpinned``: the controller itself driving the arm, as the benchmark runs it;
- ``mujoco: ...``: the same with ``dynamics="mujoco"`` (J from ``mj_jacSite``, f_dyn from
  ``qfrc_bias``; the control step split into ``mj_step1``, controller, ``mj_step2``):
  ``split loop`` (the split alone), ``+ mj_jacSite``, ``no posture``, ``full controller``
  (pinned), ``unpinned`` (its torques differ from pinocchio's by rounding, so it ends within
  1e-9 of the raw run's state instead of exactly on it);
- ``compiled: unpinned``: ``dynamics="mujoco-compiled"`` driving the arm, its control periods in
  C, one call per ``step()`` (:mod:`scenes.compiled_control`; it computes and writes the torques
  itself, so it cannot be pinned; like ``mujoco: unpinned`` it ends within 1e-9 of the raw run).

Prints each variant's sim/raw step rate (the benchmark's figure) and its cost beyond raw
``mj_step`` per control period (2 physics steps).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

if __package__ in (None, ""):  # run as ``python tools/NAME.py``: import from this checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from scenes.impedance import ImpedanceController  # noqa: E402
from scenes.replay import place_at_start  # noqa: E402
from scenes.sim import Simulator  # noqa: E402
from scenes.world import build_world  # noqa: E402

_LWA = pin.LOCAL_WORLD_ALIGNED
STEPS = 2000  # physics steps per run, as `comply bench --quick`


class _Pinned:
    """Runs ``inner`` (if any) on the state, then writes the recorded torques; ``split``: ask
    the simulator for ``mj_step1`` before and ``mj_step2`` after (as ``inner`` asks, if any)."""

    def __init__(self, torques, inner=None, split: bool = False):
        self.torques, self.inner = torques, inner
        self.needs_mj_step1 = split or getattr(inner, "needs_mj_step1", False)

    def reset(self, sim) -> None:
        self.i, self.ctrl = 0, sim.data.ctrl
        if self.inner is not None:
            self.inner.reset(sim)

    def compute(self, sim) -> None:
        if self.inner is not None:
            self.inner.compute(sim)
        self.ctrl[:] = self.torques[self.i]
        self.i += 1


class _PinocchioOnly:
    def reset(self, sim) -> None:
        self.kin, self.q, self.qd = sim.kin, sim.data.qpos[:7], sim.data.qvel[:7]

    def compute(self, sim) -> None:
        k = self.kin
        pin.computeFrameJacobian(k.model, k.data, self.q, k.tip_frame, _LWA)
        pin.nonLinearEffects(k.model, k.data, self.q, self.qd)


class _JacSiteOnly:
    needs_mj_step1 = True

    def reset(self, sim) -> None:
        self.args = (sim.model, sim.data, np.zeros((3, 7)), np.zeros((3, 7)),
                     sim.world.ids.tip_site)

    def compute(self, sim) -> None:
        mujoco.mj_jacSite(*self.args)


class _NoPosture(ImpedanceController):
    def reset(self, sim) -> None:
        super().reset(sim)
        self.task.refresh_posture = lambda *args: None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    repeats = ap.parse_args().repeats
    world = build_world("funnel")
    info, m = world.scene, world.model
    start = info.start_region.center + 0.03 * info.start_region.axis + [0.02, 0.0, 0.0]
    d = info.expected_direction
    K = 500.0 * np.outer(d, d)

    def make(dynamics="pinocchio"):
        return ImpedanceController(K, d, 0.04, dynamics=dynamics)

    sim = Simulator(world)
    q0 = place_at_start(sim, start)
    sim.reset(q0)
    sim.set_controller(make())
    torques = []
    for _ in range(STEPS // 2):
        sim.step(2)
        torques.append(sim.data.ctrl.copy())
    variants = {
        "loop": lambda: _Pinned(torques),
        "+ pinocchio": lambda: _Pinned(torques, _PinocchioOnly()),
        "+ numpy, no posture": lambda: _Pinned(torques, _NoPosture(K, d, 0.04)),
        "full controller": lambda: _Pinned(torques, make()),
        "unpinned": make,
        "mujoco: split loop": lambda: _Pinned(torques, split=True),
        "mujoco: + mj_jacSite": lambda: _Pinned(torques, _JacSiteOnly()),
        "mujoco: no posture": lambda: _Pinned(torques, _NoPosture(K, d, 0.04,
                                                                  dynamics="mujoco")),
        "mujoco: full": lambda: _Pinned(torques, make("mujoco")),
        "mujoco: unpinned": lambda: make("mujoco"),
        "compiled: unpinned": lambda: make("mujoco-compiled"),
    }
    raw = mujoco.MjData(m)

    def run_raw() -> float:
        mujoco.mj_resetData(m, raw)
        raw.qpos[:7] = q0
        mujoco.mj_forward(m, raw)
        t0 = time.thread_time()
        for u in torques:
            raw.ctrl[:] = u
            for _ in range(2):
                mujoco.mj_step(m, raw)
        return time.thread_time() - t0

    def run_sim(controller) -> float:
        sim.reset(q0)
        sim.set_controller(controller)
        t0 = time.thread_time()
        for _ in range(STEPS // sim.steps_per_tick):
            sim.step(sim.steps_per_tick)
        return time.thread_time() - t0

    ratio = {k: [] for k in variants}
    cost = {k: [] for k in variants}
    per_step = []
    for _ in range(repeats):
        for name, controller in variants.items():
            t1, ts, t2 = run_raw(), run_sim(controller()), run_raw()
            exact = not name.endswith(": unpinned")
            if not (np.array_equal(sim.data.qpos, raw.qpos) if exact
                    else np.allclose(sim.data.qpos, raw.qpos, rtol=0, atol=1e-9)):
                raise AssertionError(f"{name}: did not end in the raw run's state")
            t_raw = 0.5 * (t1 + t2)
            ratio[name].append(t_raw / ts)
            cost[name].append(2e6 * (ts - t_raw) / STEPS)
            per_step.append(1e6 * t_raw / STEPS)
    print(f"raw mj_step: {statistics.median(per_step):.2f} µs per physics step (CPU); medians "
          f"of {repeats} repeats of {STEPS} steps")
    print("variant                | sim/raw steps/s | beyond raw, µs per control period")
    for name in variants:
        print(f"{name:22s} | {statistics.median(ratio[name]):15.3f} | "
              f"{statistics.median(cost[name]):6.2f}")


if __name__ == "__main__":
    main()
