"""``comply scenes [--json]``: the scene registry with each scene's ground truth (world frame)."""

from __future__ import annotations

import argparse
import json
import sys


#: ``comply scenes --help``, for a terminal.
DESCRIPTION = """\
List the simulated scenes with each one's ground truth in the world frame: the goal, the
direction a good spec pushes along, how many compliant axes it needs, the walls' angle and the
friction (--json: the registry as JSON). The ground truth scores a learned spec; the learner
never sees it.
"""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("scenes", help="list the simulated scenes and their ground truth",
                       description=DESCRIPTION)
    p.add_argument("--json", action="store_true", help="print the registry as JSON")
    p.set_defaults(func=run)


def _fmt(v) -> str:
    return "[" + " ".join(f"{x:+.3f}" for x in v) + "]"


def run(args: argparse.Namespace) -> int:
    from scenes.registry import SCENES

    if args.json:
        sys.stdout.write(json.dumps([s.to_dict() for s in SCENES.values()], indent=2) + "\n")
        return 0
    for s in SCENES.values():
        print(f"{s.name:15s} {s.title}")
        print(f"  goal {_fmt(s.goal)} m   direction {_fmt(s.expected_direction)}   "
              f"compliant axes {s.expected_compliant_axes}   walls {s.wall_angle_deg:g} deg   "
              f"friction {s.friction:g}")
        if s.opening_center is not None:
            print(f"  opening centre {_fmt(s.opening_center)} m   radius {s.opening_radius:.3f} m")
        if s.goal_axis is not None:
            print(f"  goal: a line along {_fmt(s.goal_axis)}, ±{s.goal_half_length:.3f} m")
        if s.runout is not None:
            print("  free along the valley, a tool runs out to "
                  + " or ".join(_fmt(p) for p in s.runout) + " m (a stop, not the goal)")
        if s.rotational:
            axis = ("about any horizontal axis" if s.start_tilt_axis is None
                    else f"about {_fmt(s.start_tilt_axis)}")
            what = "axis" if s.expected_rotational_compliant_axes == 1 else "plane's normal"
            print(f"  rotational: the tool ({s.tool}) must turn; rotational compliant axes "
                  f"{s.expected_rotational_compliant_axes} ({what} {_fmt(s.rotational_axis)}), "
                  f"starts tilted up to {s.max_start_tilt_deg:g} deg {axis}")
    return 0
