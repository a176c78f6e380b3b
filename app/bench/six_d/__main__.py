"""``python -m app.bench.six_d [--n 16] [--starts 24] [--seed 14] [--workers 2] [--only PART ...]
[--seeds S ...]``: the 6-D measurement and the studies behind docs/six_d.md, headless, one run.

- ``learn``, ``replay``: the bench's 6-D section (:func:`app.bench.six_d.measure.measure`, drawn
  by :mod:`app.bench.six_d.section`): the human-like teacher on ``blade-in-slot`` from starts
  tilted up to 15° across the slot, the demonstrations its ends check names left out, the
  learned 6-D spec against the 3-D spec's stiff wrist and uniformly soft wrists (2, 0.5,
  0.1 N·m/rad) from the same tilted starts;
- ``--scene peg-in-hole``: the same measurement on the peg (where a uniformly soft wrist goes
  in as well);
- ``seeds``: the same measurement for the seeds of ``--seeds`` (the figure's spread over
  teachings);
- the studies of :mod:`app.bench.six_d.studies` on ``peg-in-hole`` with the scripted teacher
  (``soft``, ``theta``, ``torque``, ``grip``, ``weighted``, ``damping``, ``cost``), learned as a
  robot would.
"""

from __future__ import annotations

import argparse
import time

from app.fanout import make_engine

from .measure import (PEG, REPLAY_TILT_DEG, SCENE, STUDY_TEACHER, TEACH_SEED, TILT_MAX_DEG,
                      learn_robot, measure, teach, tilted_starts)
from .section import learn_rows, replay_rows, seeds_rows
from .studies import (cost_part, damping_part, grip_part, soft_part, theta_part, torque_part,
                      weighted_part)

PARTS = ("learn", "replay", "seeds", "soft", "theta", "torque", "grip", "weighted", "damping",
         "cost")
STUDIES = PARTS[3:]


def _measurement(args, engine) -> None:
    print(f"# 6-D on {args.scene}: {args.n} demonstrations by the human-like teacher tilted up "
          f"to {TILT_MAX_DEG:g}° (seed {args.seed}), {args.starts} replay starts tilted "
          f"{REPLAY_TILT_DEG[0]:g}-{REPLAY_TILT_DEG[1]:g}°")
    res = {"six_d": measure(args.n, args.starts, args.seed, engine, args.scene)}
    sd = res["six_d"]
    print(f"{sd['reached_bottom']} of {sd['n_demos']} reached the bottom; the ends check left "
          f"out {len(sd['discarded'])}: {', '.join(sd['discarded']) or 'none'}")
    if "learn" in args.only:
        print("\n== learn: errors against the scene's truth")
        print(learn_rows(res).markdown())
    if "replay" in args.only:
        print(f"\n== replay from {args.starts} tilted starts")
        print(replay_rows(res).markdown())
    if "seeds" in args.only:
        print(f"\n== seeds: the measurement for seeds {', '.join(map(str, args.seeds))}")
        runs = {s: sd if s == args.seed else measure(args.n, args.starts, s, engine, args.scene)
                for s in args.seeds}
        print(seeds_rows(runs).markdown())


def _studies(args, engine) -> None:
    demos = teach(args.n, args.seed)
    reached = sum(bool(d.meta["reached_goal"]) for d in demos)
    print(f"\n# studies on {PEG}: {args.n} demonstrations by the {STUDY_TEACHER} "
          f"(seed {args.seed}; {reached} reached the bottom)")
    spec3, spec6 = learn_robot(demos, 3), learn_robot(demos, 6)
    starts = tilted_starts(args.starts, args.seed + 1, PEG)
    parts = {
        "soft": ("a uniformly soft wrist, stiffer and softer",
                 lambda: soft_part(spec3, starts, engine)),
        "theta": (f"θ_r of batches of 4 ({args.n} demonstrations per set)",
                  lambda: theta_part(args.n, args.seed)),
        "torque": ("what the wrist reads about the tip while the peg turns",
                   lambda: torque_part(demos, teach(max(4, args.n // 2), args.seed + 300,
                                                    tilt_deg=0.0))),
        "grip": ("the teacher's loose grip", lambda: grip_part(demos, args.n, args.seed)),
        "weighted": ("two 3-D problems against one weighted 6-D problem",
                     lambda: weighted_part(demos)),
        "damping": ("the 6-D spec's rotational damping",
                    lambda: damping_part(spec6, starts, engine)),
        "cost": ("cost", lambda: cost_part(spec6, args.repeats))}
    for name in STUDIES:
        if name in args.only:
            print(f"\n== {name}: {parts[name][0]}")
            parts[name][1]()


def main(argv=None) -> None:
    p = argparse.ArgumentParser(prog="python -m app.bench.six_d",
                                description="6-D compliant motions, measured")
    p.add_argument("--n", type=int, default=16, help="demonstrations per set (multiple of 4)")
    p.add_argument("--starts", type=int, default=24, help="tilted replay starts")
    p.add_argument("--seed", type=int, default=TEACH_SEED)
    p.add_argument("--scene", choices=(SCENE, PEG), default=SCENE,
                   help="the measurement's scene (learn, replay, seeds; the studies: peg-in-hole)")
    p.add_argument("--seeds", type=int, nargs="+", default=[14, 15, 16, 17, 18],
                   help="the seeds part's seeds")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--repeats", type=int, default=7, help="timing repeats (cost)")
    p.add_argument("--only", nargs="+", choices=PARTS, default=list(PARTS))
    args = p.parse_args(argv)

    t0 = time.perf_counter()
    with make_engine("local", args.workers) as engine:
        if {"learn", "replay", "seeds"} & set(args.only):
            _measurement(args, engine)
        if set(STUDIES) & set(args.only):
            _studies(args, engine)
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
