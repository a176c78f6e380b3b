"""``comply export SPEC --target T --out DIR``: a learned spec as a robot controller's files
(:mod:`app.export`); :data:`DESCRIPTION` and :data:`EPILOG` are its ``--help``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


#: ``comply export --help``, for a terminal.
DESCRIPTION = """\
Write a learned spec in the form a robot controller takes (YAML parameters, a URDF/xacro
snippet, a Java or C++ snippet, a service request, URScript) and DIR/export.json: the 6 × 6
stiffness and damping in the base frame, the stiffness frame, the motion, what was clamped and
what the target cannot express. Targets: crisp, franka-ros2, fzi, libfranka, sunrise, ur.

Check it before it leaves: comply replay DIR --scene NAME --start X Y Z replays the target's own
files in simulation (docs/export.md).

A multi-phase spec (comply learn --phases) exports one folder per phase (DIR/phase-1, ...) and
DIR/export.json holds the sequence: each phase's transition, the segmentation model the robot
program runs to move on, and what this target can take of a sequence; comply replay DIR replays
the chain from the files.
"""
EPILOG = """\
examples:
  comply export funnel.json --target crisp --out funnel-crisp
  comply replay funnel-crisp --scene funnel --start 0.58 0.02 0.20
"""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="write a learned spec as a robot controller's files",
                       description=DESCRIPTION, epilog=EPILOG)
    p.add_argument("spec", metavar="SPEC", help="spec JSON file (comply learn --out)")
    p.add_argument("--target", required=True, metavar="TARGET",
                   help="crisp, franka-ros2, fzi, libfranka, sunrise or ur")
    p.add_argument("--out", required=True, metavar="DIR", help="the export folder to write")
    p.add_argument("--rotational-stiffness", metavar="K", default=None,
                   help="the orientation's stiffness [N·m/rad] (default 60: what the simulated "
                        "replay holds the orientation with)")
    p.add_argument("--base-frame", default="base_link", metavar="NAME",
                   help="the robot's base frame or link (default base_link)")
    p.add_argument("--ee-frame", default="tool0", metavar="NAME",
                   help="the end-effector frame or link, at the tool tip (default tool0)")
    p.add_argument("--ee-rpy", nargs=3, default=None, metavar=("ROLL", "PITCH", "YAW"),
                   help="the end effector's orientation in the base while the motion runs, "
                        "URDF roll pitch yaw [rad] (default 0 3.14159 0: tool pointing down); "
                        "used by crisp and fzi, whose stiffness frame hangs on it")
    p.add_argument("--java-package", default="application", metavar="NAME",
                   help="the package of the Java class (sunrise; default application)")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty --out folder, replacing what a previous export "
                        "wrote there (the files its export.json lists) and nothing else")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from app.export import target
    from app.export.chain import SEQUENCE, chain_export_files
    from app.export.folder import check_out, export_files, write_folder
    from app.export.plan import build_plan, parse_ee_rpy
    from learner.formats.chain_json import LearnedChain, load_any_spec

    t = target(args.target)
    check_out(Path(args.out), args.force)  # before any work: refuse early, write nothing
    ee_rpy = None if args.ee_rpy is None else parse_ee_rpy(args.ee_rpy)
    spec = load_any_spec(args.spec)
    options = (args.rotational_stiffness, args.base_frame, args.ee_frame, ee_rpy,
               args.java_package)
    if isinstance(spec, LearnedChain):
        files, plans = chain_export_files(spec, t, str(args.spec), *options)
        out = write_folder(files, args.out, args.force)
        print(f"{t.name}: a sequence of {spec.n_phases} phases, one folder each, and "
              f"export.json to {out}")
        print(f"what {t.name} takes of a sequence: {SEQUENCE[t.name]}")
        for j, plan in enumerate(plans):
            print(f"phase {j + 1} (phase-{j + 1}/):")
            _describe(plan, json.loads(files[f"phase-{j + 1}/export.json"]), "  ")
        print(f"verify: comply replay {out} --scene NAME --start X Y Z")
        return 0
    plan = build_plan(spec, t, str(args.spec), *options)
    files = export_files(plan)
    out = write_folder(files, args.out, args.force)
    print(f"{t.name}: wrote {', '.join(sorted(f for f in files if f != 'export.json'))} and "
          f"export.json to {out}")
    _describe(plan, json.loads(files["export.json"]))
    print(f"verify: comply replay {out} --scene NAME --start X Y Z")
    return 0


def _describe(plan, manifest: dict, indent: str = "") -> None:
    """What one plan wrote: the stiffness frame and diagonal, the clamps, what it cannot say."""
    from app.export.plan import FRAME_WORDS
    t = plan.target
    R, diag = plan.frame.rotation, plan.frame.diagonal
    axes = [" ".join(f"{v:+.3f}" for v in R[:, j]) for j in range(3)]
    print(indent + "stiffness frame (base <- frame), columns x | y | z: " + " | ".join(axes))
    print(indent + "diagonal: " + ", ".join(f"{v:g}" for v in np.round(diag[:3], 3)) + " N/m; "
          + ", ".join(f"{v:g}" for v in np.round(diag[3:], 3)) + " N·m/rad"
          + (f"; the first {plan.n_compliant} compliant" if plan.n_compliant else ""))
    if t.expresses == "diagonal":
        k = plan.file_diagonal
        print(f"{indent}in the files, along {FRAME_WORDS[t.frame]}: "
              + ", ".join(f"{v:g}" for v in np.round(k[:3], 3)) + " N/m; "
              + ", ".join(f"{v:g}" for v in np.round(k[3:], 3)) + " N·m/rad")
    for c in plan.clamped:
        print(f"{indent}clamped: {c['what']}: {c['asked']:g} -> {c['written']:g} {c['unit']} "
              f"({c['source']})")
    for c in manifest["cannot_express"]:
        print(f"{indent}cannot express: {c['what']}: {c['why']}")
