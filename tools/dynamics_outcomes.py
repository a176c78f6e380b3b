"""Do replays end the same with the controller's J and f_dyn from MuJoCo as from pinocchio?

``python tools/dynamics_outcomes.py [--starts 10] [--seed 0]``: every scene, ``starts`` seeded
starts inside its start region, each replayed twice (``dynamics="pinocchio"``, the default, and
``dynamics="mujoco"``, :mod:`scenes.impedance`) with a spec of two compliant axes across the
scene's direction (``K = 500 N/m d dᵀ``, v_des 30 mm/s) and with the stiff baseline; on
``peg-in-hole`` also from tilted starts (roll and pitch uniform within ±10°) with a 6-D spec
(compliant about the horizontal axes, 60 N·m/rad about the peg's axis), the soft-wrist baseline
and the 3-D spec. Prints, per set, the successes of each, how many verdicts (success, settled)
changed, how many replays ended in the same state to 1e-9 (joint positions and velocities, final
tip, largest contact force, duration), and the largest differences of the final tip [m], the
largest contact force [N] and the duration [s].

``--against mujoco-compiled``: the MuJoCo path with its control periods in C
(:mod:`scenes.compiled_control`) instead. ``--against nudged`` compares the pinocchio path with itself, its torques multiplied by
``1 + 1e-13`` at every control step (a rounding-sized change, like the two dynamics' difference):
how far contact alone carries such a difference. ``--only WORD``: the sets whose name holds it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np

if __package__ in (None, ""):  # run as ``python tools/NAME.py``: import from this checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from scenes.registry import SCENES  # noqa: E402
from scenes.replay import ReplayRun  # noqa: E402
from scenes.world import build_world  # noqa: E402

TOLERANCE = 1e-9
NUDGE = 1e-13
_Z = np.array([0.0, 0.0, 1.0])


def _specs(direction):
    d = np.asarray(direction, dtype=float)
    three = SimpleNamespace(stiffness=500.0 * np.outer(d, d), direction=d, speed=0.03,
                            rotational=None)
    rot = SimpleNamespace(k=60.0, stiffness=60.0 * np.outer(_Z, _Z), speed=0.0, direction=None)
    six = SimpleNamespace(stiffness=three.stiffness, direction=d, speed=0.03, rotational=rot)
    return three, six


class _Nudged:
    """``inner``, its torques multiplied by ``1 + NUDGE``."""

    def __init__(self, inner):
        self.inner = inner

    def reset(self, sim) -> None:
        self.inner.reset(sim)

    def compute(self, sim) -> None:
        self.inner.compute(sim)
        sim.data.ctrl[:] *= 1.0 + NUDGE


def _run(world, spec, start, baseline, rpy, dynamics) -> dict:
    run = ReplayRun(world, spec, start, baseline, start_rpy_deg=rpy,
                    dynamics="pinocchio" if dynamics == "nudged" else dynamics)
    if dynamics == "nudged":
        run.sim.set_controller(_Nudged(run.controller))
    while not run.done:
        run.tick()
    r, d = run.result(), run.sim.data
    return {"success": r.success, "settled": r.settled, "tip": r.final_position,
            "state": np.r_[d.qpos, d.qvel], "force": r.max_contact_force, "time": r.duration}


def _sets(n_starts: int, seed: int):
    """(set name, scene, spec, baseline, [(start, rpy)])."""
    out = []
    for name, info in SCENES.items():
        rng = np.random.default_rng([seed, len(out)])
        starts = [(p, None) for p in info.sample_starts(rng, n_starts, valid=True)]
        three, six = _specs(info.expected_direction)
        out += [(f"{name} 3-D", name, three, None, starts),
                (f"{name} stiff", name, three, "stiff", starts)]
        if info.rotational:
            tilted = [(p, (*rng.uniform(-10.0, 10.0, 2), 0.0))
                      for p in info.sample_starts(rng, n_starts, valid=True)]
            out += [(f"{name} 6-D tilted", name, six, None, tilted),
                    (f"{name} soft-wrist tilted", name, three, "soft-wrist", tilted),
                    (f"{name} 3-D tilted", name, three, None, tilted)]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--against", choices=("mujoco", "mujoco-compiled", "nudged"), default="mujoco")
    ap.add_argument("--only", default="")
    a = ap.parse_args()
    print(f"pinocchio against {a.against}")
    print("set                        | n  | success pin/other | verdicts changed | same to 1e-9 "
          "| max Δ tip [m] | max Δ force [N] | max Δ duration [s]")
    for label, scene, spec, baseline, starts in _sets(a.starts, a.seed):
        if a.only not in label:
            continue
        world = build_world(scene)
        pairs = [(_run(world, spec, p, baseline, rpy, "pinocchio"),
                  _run(world, spec, p, baseline, rpy, a.against)) for p, rpy in starts]
        changed = sum((x["success"], x["settled"]) != (y["success"], y["settled"])
                      for x, y in pairs)
        d_tip = [float(np.abs(x["tip"] - y["tip"]).max()) for x, y in pairs]
        d_force = [abs(x["force"] - y["force"]) for x, y in pairs]
        d_time = [abs(x["time"] - y["time"]) for x, y in pairs]
        same = sum(max(float(np.abs(x["state"] - y["state"]).max()), t, f, dt) <= TOLERANCE
                   for (x, y), t, f, dt in zip(pairs, d_tip, d_force, d_time))
        wins = (sum(x["success"] for x, _ in pairs), sum(y["success"] for _, y in pairs))
        print(f"{label:26s} | {len(pairs):2d} | {wins[0]:8d} / {wins[1]:<6d} | {changed:16d} | "
              f"{same:12d} | {max(d_tip):13.1e} | {max(d_force):15.1e} | {max(d_time):.3f}",
              flush=True)


if __name__ == "__main__":
    main()
