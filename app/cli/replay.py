"""``comply replay SPEC --scene NAME --start X Y Z``: a learned spec, or an export folder's
files, replayed in simulation and judged (what it does for the user: :data:`DESCRIPTION` and
:data:`EPILOG`, its ``--help``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from learner.errors import ComplyError


#: ``comply replay --help``, for a terminal.
DESCRIPTION = """\
Run a learned spec (the JSON that comply learn --json prints or --out writes) with the Cartesian
impedance controller of Eq. 8 from a start (the tool tip, world frame, metres), or run the stiff
position-control baseline, and report whether the tool tip reached the scene's goal.

--start-rpy tilts the tool at the start (roll, pitch, yaw in degrees about the world x, y, z
axes, from pointing straight down). A 6-D spec then runs its rotational stiffness; a 3-D spec
holds the start's orientation stiffly (60 N·m/rad), as it holds a downward tool on every other
start.

SPEC may also be an export folder (comply export --out DIR): the target's own files are read
back into the simulated controller and replayed, beside the learned K of its export.json; the
output says where the two differ and what the files could not carry (docs/export.md).

A multi-phase spec (comply learn --phases) replays as a chain: each phase's impedance until its
learned transition fires on the measured force and motion (or its motion settles), then the
next one from where the tool is; the output says which phase it ended in and when it switched.
"""
EPILOG = """\
examples:
  comply replay funnel.json --scene funnel --start 0.58 0.02 0.20
  comply replay funnel.json --scene funnel --start 0.58 0.02 0.20 --baseline stiff
  comply replay peg6.json --scene peg-in-hole --start 0.551 0.001 0.155 \\
      --start-rpy 10 -4 0

exit status: 0 the replay reached the goal, 1 it did not (the result is printed all the same,
--json included), 2 bad input (a spec that does not validate, a start out of reach, an unknown
scene: one line on stderr)
"""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="reproduce a learned spec in a simulated scene",
                       description=DESCRIPTION, epilog=EPILOG)
    p.add_argument("spec", metavar="SPEC", help="spec JSON file, or an export folder")
    p.add_argument("--scene", required=True, help="scene name (comply scenes lists them)")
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


def _line(result, world, six_d: bool = False) -> str:
    verdict = "success" if result.success else "FAILED"
    p = " ".join(f"{x:+.4f}" for x in result.final_position)
    return (f"{verdict}: tip at [{p}] m, {1000 * result.goal_distance:.1f} mm from the goal "
            f"(tolerance {1000 * world.scene.tolerance:.0f} mm), max contact force "
            f"{result.max_contact_force:.1f} N, {result.duration:.2f} s ({result.controller}"
            f"{', 6-D' if six_d else ''})")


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


def chain_lines(result) -> list[str]:
    """What a chain's replay adds to its line: the phase it ended in and each switch."""
    if result.phase is None:
        return []
    lines = [f"  ended in phase {result.phase} of {result.n_phases}"]
    for sw in result.switches:
        why = "its end by the forward probability" if sw["rule"] == "forward" else "settled"
        lines.append(f"  phase {sw['from_phase']} -> {sw['from_phase'] + 1} at {sw['t']:.2f} s "
                     f"({why})")
    return lines


def run(args: argparse.Namespace) -> int:
    from app.export.readback import is_export
    from learner.formats.chain_json import load_any_spec
    from scenes.chain_replay import replay_any
    from scenes.world import build_world

    rpy = parse_rpy(args.start_rpy)
    if is_export(args.spec):
        return _run_export(args, rpy)
    spec = load_any_spec(args.spec).validate(args.spec)  # (loading validates too: the contract)
    world = build_world(args.scene, args.friction, args.tilt_deg)
    result = replay_any(world, spec, args.start, baseline=args.baseline, start_rpy_deg=rpy)
    if args.json:
        sys.stdout.write(json.dumps(result.to_dict(), indent=2) + "\n")
    else:
        print(_line(result, world, spec.dof == 6 and not args.baseline))
        for line in chain_lines(result):
            print(line)
        if rpy is not None:
            print(f"  tool tilted {result.final_tilt_deg:.1f}° from vertical at the end, max "
                  f"torque about the tip {result.max_tip_torque:.2f} N·m")
    return 0 if result.success else 1


def _run_export(args: argparse.Namespace, rpy) -> int:
    """An export folder: its target's files replayed, and export.json's learned K beside."""
    from app.export.readback import load_export, replay_params
    from scenes.replay import run_replay
    from scenes.world import build_world

    if args.baseline is not None:
        raise ComplyError("--baseline: not with an export folder (replay the spec for that)")
    from app.export.chain import is_chain_export
    if is_chain_export(args.spec):
        return _run_chain_export(args, rpy)
    exported = load_export(args.spec)
    world = build_world(args.scene, args.friction, args.tilt_deg)
    files = run_replay(world, exported.motion(), args.start,
                       params=replay_params(exported.rotational_stiffness), start_rpy_deg=rpy)
    learned_motion, k_rot = exported.learned()
    learned = run_replay(world, learned_motion, args.start, params=replay_params(k_rot),
                         start_rpy_deg=rpy)
    gap = float(np.linalg.norm(files.final_position - learned.final_position))
    same = files.success == learned.success
    t = exported.target
    if args.json:
        out = files.to_dict()
        out["export"] = {"target": t.name, "files_read": list(exported.readback.files),
                         "notes": list(exported.notes), "learned": learned.to_dict(),
                         "tip_difference_m": gap, "same_outcome": same,
                         "clamped": exported.manifest.get("clamped", []),
                         "cannot_express": exported.manifest.get("cannot_express", [])}
        sys.stdout.write(json.dumps(out, indent=2) + "\n")
        return 0 if files.success else 1
    print(f"{t.name}: read back {', '.join(exported.readback.files)}")
    for note in exported.notes:
        print(f"  note: {note}")
    for c in exported.manifest.get("clamped", []):
        print(f"  clamped when exported: {c.get('what')}: {c.get('asked')} -> {c.get('written')}")
    print(f"target's files: {_line(files, world)}")
    print(f"learned K:      {_line(learned, world)}")
    verdict = "same outcome" if same else "DIFFERENT OUTCOME"
    print(f"{verdict}, final tips {1000 * gap:.2f} mm apart")
    return 0 if files.success else 1


def _run_chain_export(args: argparse.Namespace, rpy) -> int:
    """A sequence's export folder: the chain of its phases' files replayed (each phase's K from
    its folder, the transitions and model from export.json), and the learned K6 chain beside."""
    from app.export.chain import load_chain_export
    from app.export.readback import replay_params
    from scenes.chain_replay import run_chain_replay
    from scenes.world import build_world

    exported = load_chain_export(args.spec)
    world = build_world(args.scene, args.friction, args.tilt_deg)
    params = replay_params(exported.phases[0].rotational_stiffness)
    files = run_chain_replay(world, exported.files_chain(), args.start, params=params,
                             start_rpy_deg=rpy)
    learned = run_chain_replay(world, exported.learned_chain(), args.start, params=params,
                               start_rpy_deg=rpy)
    gap = float(np.linalg.norm(files.final_position - learned.final_position))
    same = files.success == learned.success and files.phase == learned.phase
    t = exported.target
    if args.json:
        out = files.to_dict()
        out["export"] = {"target": t.name, "n_phases": len(exported.phases),
                         "files_read": [f"phase-{j + 1}/{f}" for j, e in
                                        enumerate(exported.phases) for f in e.readback.files],
                         "learned": learned.to_dict(), "tip_difference_m": gap,
                         "same_outcome": same}
        sys.stdout.write(json.dumps(out, indent=2) + "\n")
        return 0 if files.success else 1
    print(f"{t.name}: a sequence of {len(exported.phases)} phases, read back from "
          + ", ".join(f"phase-{j + 1}/" for j in range(len(exported.phases))))
    print(f"target's files: {_line(files, world)}")
    for line in chain_lines(files):
        print(line)
    print(f"learned K:      {_line(learned, world)}")
    for line in chain_lines(learned):
        print(line)
    verdict = "same outcome" if same else "DIFFERENT OUTCOME"
    print(f"{verdict}, final tips {1000 * gap:.2f} mm apart")
    return 0 if files.success else 1

