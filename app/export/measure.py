"""The measurements quoted in docs/export.md: ``python -m app.export.measure``.

For each shipped session (learned with the defaults) and one start inside its opening, every
target is exported to a temporary folder, read back from its own files and replayed, beside the
spec's own replay: outcome, distance to the goal and how far apart the final tips are. Then the
spec's replay with the simulator's damping against the damping the unit-mass targets write
(2√k on every axis), which the read-back does not simulate. About a minute on a quiet machine.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from app.export import TARGETS, target
from app.export.folder import export_files, write_folder
from app.export.plan import DEFAULT_ROTATIONAL_STIFFNESS, build_plan
from app.export.readback import load_export, replay_params
from learner import learn
from learner.session import load_session
from scenes.impedance import ImpedanceParams
from scenes.replay import run_replay
from scenes.world import build_world

ROOT = Path(__file__).resolve().parents[2]
#: session -> (scene, a start inside its opening [m])
CASES = {"funnel": ("funnel", (0.58, 0.02, 0.20)),
         "valley-direct": ("valley", (0.58, 0.03, 0.20)),
         "funnel-tilted": ("funnel-tilted", (0.57, -0.03, 0.20)),
         "valley-indirect": ("valley", (0.53, -0.02, 0.20))}


def _mm(x: float) -> str:
    return f"{1000 * x:.2f}"


def main() -> int:
    print("| session | target | spec's replay [mm to goal] | target's files [mm to goal] | "
          "final tips apart [mm] |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, (scene, start) in CASES.items():
            spec = learn(load_session(ROOT / "sessions" / name).kept_demonstrations)
            world = build_world(scene)
            ref = run_replay(world, spec, start)
            for t in TARGETS:
                plan = build_plan(spec, target(t), name)
                exported = load_export(write_folder(export_files(plan), Path(tmp) / f"{name}-{t}"))
                res = run_replay(world, exported.motion(), start,
                                 params=replay_params(exported.rotational_stiffness))
                gap = float(np.linalg.norm(res.final_position - ref.final_position))
                ok = {True: "success", False: "FAILED"}
                print(f"| {name} | {t} | {ok[ref.success]} {_mm(ref.goal_distance)} | "
                      f"{ok[res.success]} {_mm(res.goal_distance)} | {_mm(gap)} |")
    print()
    sim = ImpedanceParams()
    print(f"| session | simulator's damping {sim.damping:.1f} N·s/m [mm to goal, s] | "
          "2√k on every axis [mm to goal, s] | final tips apart [mm] |")
    print("|---|---|---|---|")
    for name, (scene, start) in CASES.items():
        spec = learn(load_session(ROOT / "sessions" / name).kept_demonstrations)
        world = build_world(scene)
        a = run_replay(world, spec, start)
        unit = ImpedanceParams(damping=2 * np.sqrt(spec.k),
                               c_rot=2 * np.sqrt(DEFAULT_ROTATIONAL_STIFFNESS))
        b = run_replay(world, spec, start, params=unit)
        gap = float(np.linalg.norm(a.final_position - b.final_position))
        print(f"| {name} | {_mm(a.goal_distance)}, {a.duration:.2f} | {_mm(b.goal_distance)}, "
              f"{b.duration:.2f} | {_mm(gap)} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
