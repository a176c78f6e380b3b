"""``comply teach --scene NAME --scripted N --out DIR [--seed S] [--teacher human]``: simulated
demonstrations.

The scripted teacher (:mod:`scenes.teacher`, the default) or the human-like one
(:mod:`scenes.human_teacher`: aim error, tremor, hesitation, rest, lift-off, some failures) moves
the spring anchor as an operator's hand would and records at 100 Hz; the demonstrations are
written as a session folder.
"""

from __future__ import annotations

import argparse

from learner.errors import ComplyError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("teach", help="record demonstrations in a simulated scene",
                       description=__doc__)
    p.add_argument("--scene", required=True, help="scene name (see `comply scenes`)")
    p.add_argument("--scripted", type=int, required=True, metavar="N",
                   help="make N demonstrations with the scripted teacher")
    p.add_argument("--out", required=True, metavar="DIR", help="session folder to write")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--teacher", choices=("scripted", "human"), default="scripted",
                   help="scripted (default) or human (scenes/human_teacher.py)")
    p.add_argument("--style", choices=("direct", "indirect"), default="direct",
                   help="direct, or indirect (drifting along the fixture)")
    p.add_argument("--noise-deg", type=float, default=6.0, metavar="DEG",
                   help="teacher's error in force direction [deg] (default 6)")
    p.add_argument("--friction", type=float, default=None, help="friction coefficient μ")
    p.add_argument("--tilt-deg", type=float, default=None, help="funnel tilt [deg]")
    p.add_argument("--tilt-start-deg", type=float, default=0.0, metavar="MAX",
                   help="start the tool tilted by up to MAX degrees about a random horizontal "
                        "axis, held loosely so the fixture can turn it (scripted teacher)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from scenes.teacher import teach_session

    if args.scripted < 1:
        raise ComplyError(f"--scripted: expected at least 1 demonstration, got {args.scripted}")
    if not 0 <= args.noise_deg <= 45:
        raise ComplyError(f"--noise-deg: expected 0..45 degrees, got {args.noise_deg}")
    folder = teach_session(args.scene, args.scripted, args.out, seed=args.seed, style=args.style,
                           noise_deg=args.noise_deg, friction=args.friction,
                           tilt_deg=args.tilt_deg, teacher=args.teacher,
                           tilt_start_deg=args.tilt_start_deg)
    by = "" if args.teacher == "scripted" else f" ({args.teacher} teacher)"
    if args.tilt_start_deg > 0:
        by += f", starts tilted up to {args.tilt_start_deg:g}°"
    print(f"{args.scripted} demonstrations of {args.scene}{by} written to {folder}")
    return 0
