"""Teach a rotational scene in the running studio through the mouse's own intents, learn there,
and replay the studio's spec beside uniformly soft wrists from the bench's tilted starts (issue
24's done-when, in the studio: ``python3 tools/studio_six_d.py [--scene blade-in-slot] [--n 4]``).

Each demonstration: the hand's tilt typed (TILT, ``--tilt-deg`` about the scene's start tilt
axis, the sign alternating, or about x then y), then :func:`tools.autoteach.teach_demo` (the hand
over the opening, Record, the hand pushed past the goal, Stop). Then the Learn tab's Learn (its
defaults: 6 degrees of freedom on a rotational scene) and the 6-D spec replayed, with the 3-D spec
of the same kept demonstrations (learned as a robot would) for the uniform wrists, from
``--starts`` starts of :func:`app.bench.six_d.measure.tilted_starts` (seed 15, as the bench).
Prints the went-in count of every controller. The studio runs on a free loopback port, headless.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

if __package__ in (None, ""):  # run as ``python tools/NAME.py``: import from this checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def teach(studio, n: int, tilt_deg: float) -> None:
    """``n`` tilted demonstrations in the running studio."""
    from app.studio.intents import Intent, Kind, Tilt
    from tools.autoteach import teach_demo

    axis = studio.world.info.start_tilt_axis
    for i in range(n):
        sign = 1.0 if i % 2 == 0 else -1.0
        if axis is not None:
            roll, pitch = sign * tilt_deg * axis[0], sign * tilt_deg * axis[1]
        else:  # about x, then y, each way
            roll, pitch = (sign * tilt_deg, 0.0) if i % 4 < 2 else (0.0, sign * tilt_deg)
        studio.submit(Intent(Kind.TILT, Tilt(float(roll), float(pitch))))
        teach_demo(studio, i, n)
        d = studio.state.store.demos[-1]
        v = studio.state.store.verdicts[-1]
        print(f"  {d.name}: tilt asked {roll:+.0f}°, {pitch:+.0f}°; {v.verdict}; "
              f"reached {studio.world.goal_distance(d.x[-1]) * 1000:.1f} mm from the goal",
              flush=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python3 tools/studio_six_d.py", description=__doc__)
    p.add_argument("--scene", default="blade-in-slot")
    p.add_argument("--n", type=int, default=4, help="demonstrations")
    p.add_argument("--tilt-deg", type=float, default=10.0)
    p.add_argument("--starts", type=int, default=24)
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)

    from app.bench.six_d.measure import learn_robot, replay_part, tilted_starts
    from app.bench import cells
    from app.fanout import make_engine
    from app.studio import Studio
    from app.studio.intents import Intent, Kind
    from tools.browser import wait_for

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        studio = Studio(port=0, sessions_dir=Path(tmp), examples_dir=None, scene=args.scene)
        try:
            print(f"# {args.scene}: {args.n} demonstrations taught in the studio, tilted "
                  f"{args.tilt_deg:g}°")
            teach(studio, args.n, args.tilt_deg)
            studio.submit(Intent(Kind.LEARN, studio.state.learn_settings))
            wait_for(lambda: studio.state.spec is not None, 120, what="the studio's Learn")
            spec6 = studio.state.spec
            store = studio.state.store
            kept = [d for d, k in zip(store.demos, store.kept) if k]
        finally:
            studio.stop()
    r = spec6.rotational
    axes = [[round(float(v), 2) for v in a] for a in r.compliant_axes]
    print(f"studio's spec: dof {spec6.dof} from {spec6.n_demonstrations} kept, "
          f"{spec6.n_compliant_axes} translational and {r.n_compliant_axes} rotational compliant "
          f"axes, the rotational ones {axes}")
    starts = tilted_starts(args.starts, 15, args.scene)
    with make_engine("local", args.workers) as engine:
        out = replay_part(learn_robot(kept, 3), spec6, starts, engine, args.scene)
    for c in out.values():
        print(f"  {c['label']}: went in {cells.rate(c['went_in'])}")
    print(f"({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
