"""``comply replay SPEC --scene NAME --start X Y Z [--start-rpy R P Y] [--json] [--baseline B]``.

Runs the learned spec (the JSON that ``comply learn --json`` prints or ``--out`` writes) with the
Cartesian impedance controller of Eq. 8 from a start (the tool tip, world frame, metres), or the
stiff position-control baseline, and reports whether the tool tip reached the scene's goal.
``--start-rpy`` tilts the tool at the start (roll, pitch, yaw in degrees about the world x, y, z
axes, from pointing straight down); a 6-D spec then runs its rotational stiffness, a 3-D spec holds
the start's orientation stiffly (60 N·m/rad), as it holds a downward tool on every other start.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from learner.errors import ComplyError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="reproduce a learned spec in a simulated scene",
                       description=__doc__)
    p.add_argument("spec", metavar="SPEC", help="spec JSON file")
    p.add_argument("--scene", required=True, help="scene name (see `comply scenes`)")
    p.add_argument("--start", type=float, nargs=3, required=True, metavar=("X", "Y", "Z"),
                   help="tool-tip start in the world frame [m]")
    p.add_argument("--start-rpy", nargs="+", default=None, metavar="DEG",
                   help="the tool's orientation at the start: R P Y [deg], roll, pitch and yaw "
                        "about the world x, y, z axes from pointing straight down")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--baseline", choices=("stiff", "soft-wrist"), default=None,
                   help="run a baseline instead: stiff (position control) or soft-wrist (the "
                        "spec's translation with a uniformly soft wrist, 2 N·m/rad)")
    p.add_argument("--friction", type=float, default=None, help="friction coefficient μ")
    p.add_argument("--tilt-deg", type=float, default=None, help="funnel tilt [deg]")
    p.set_defaults(func=run)


def parse_rpy(words: list[str] | None) -> tuple[float, float, float] | None:
    """``--start-rpy``: three finite numbers [deg], else one line (exit 2)."""
    if words is None:
        return None
    try:
        values = [float(w) for w in words]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise ComplyError(f"--start-rpy: expected three finite angles R P Y in degrees, got "
                          f"{' '.join(words)!r}")
    return values[0], values[1], values[2]


def run(args: argparse.Namespace) -> int:
    from learner.spec import load_spec
    from scenes.replay import run_replay
    from scenes.world import build_world

    rpy = parse_rpy(args.start_rpy)
    spec = load_spec(args.spec)
    world = build_world(args.scene, args.friction, args.tilt_deg)
    result = run_replay(world, spec, args.start, baseline=args.baseline, start_rpy_deg=rpy)
    if args.json:
        sys.stdout.write(json.dumps(result.to_dict(), indent=2) + "\n")
    else:
        verdict = "success" if result.success else "FAILED"
        p = " ".join(f"{x:+.4f}" for x in result.final_position)
        print(f"{verdict}: tip at [{p}] m, {1000 * result.goal_distance:.1f} mm from the goal "
              f"(tolerance {1000 * world.scene.tolerance:.0f} mm), max contact force "
              f"{result.max_contact_force:.1f} N, {result.duration:.2f} s "
              f"({result.controller}{', 6-D' if spec.dof == 6 and not args.baseline else ''})")
        if rpy is not None:
            print(f"  tool tilted {result.final_tilt_deg:.1f}° from vertical at the end, max "
                  f"torque about the tip {result.max_tip_torque:.2f} N·m")
    return 0
