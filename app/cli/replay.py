"""``comply replay SPEC --scene NAME --start X Y Z [--json] [--baseline stiff]``.

Runs the learned spec (the JSON that ``comply learn --json`` prints or ``--out`` writes) with the
Cartesian impedance controller of Eq. 8 from a start (the tool tip, world frame, metres), or the
stiff position-control baseline, and reports whether the tool tip reached the scene's goal.

Exit status: 0 when the replay reached the goal, 1 when it did not (the result is still printed,
as JSON with ``--json``), 2 on bad input (a spec that does not validate, a start out of reach, an
unknown scene...: one line on stderr).
"""

from __future__ import annotations

import argparse
import json
import sys


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="reproduce a learned spec in a simulated scene",
                       description=__doc__.split("\n\nExit status")[0],
                       epilog="exit status: 0 the replay reached the goal, 1 it did not (the "
                              "result is printed all the same, --json included), 2 bad input "
                              "(one line on stderr)")
    p.add_argument("spec", metavar="SPEC", help="spec JSON file")
    p.add_argument("--scene", required=True, help="scene name (see `comply scenes`)")
    p.add_argument("--start", type=float, nargs=3, required=True, metavar=("X", "Y", "Z"),
                   help="tool-tip start in the world frame [m]")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--baseline", choices=("stiff",), default=None,
                   help="run the stiff position-control baseline instead")
    p.add_argument("--friction", type=float, default=None, help="friction coefficient μ")
    p.add_argument("--tilt-deg", type=float, default=None, help="funnel tilt [deg]")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from learner.spec import load_spec
    from scenes.replay import run_replay
    from scenes.world import build_world

    spec = load_spec(args.spec).validate(args.spec)  # (load_spec validates too: the contract)
    world = build_world(args.scene, args.friction, args.tilt_deg)
    result = run_replay(world, spec, args.start, baseline=args.baseline)
    if args.json:
        sys.stdout.write(json.dumps(result.to_dict(), indent=2) + "\n")
    else:
        verdict = "success" if result.success else "FAILED"
        p = " ".join(f"{x:+.4f}" for x in result.final_position)
        print(f"{verdict}: tip at [{p}] m, {1000 * result.goal_distance:.1f} mm from the goal "
              f"(tolerance {1000 * world.scene.tolerance:.0f} mm), max contact force "
              f"{result.max_contact_force:.1f} N, {result.duration:.2f} s "
              f"({result.controller})")
    return 0 if result.success else 1
