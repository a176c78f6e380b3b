"""``comply learn PATH...``: learn a compliant motion spec from recorded demonstrations."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from app.files.inputs import load_demonstrations
from learner import learn, learn_phases
from learner.combine import DEFAULT_ESTIMATOR, ESTIMATORS
from learner.evaluation import direction_error_deg
from learner.geometric import DEFAULT_TOLERANCE_DEG as GEOMETRIC_TOLERANCE_DEG
from learner.errors import ComplyError
from learner.formats.plausibility import (MAX_DEMO_SPEED_M_S, MAX_POSITION_M,
                                          MAX_SAMPLE_INTERVAL_S, MIN_DEMO_SPEED_M_S)
from learner.formats.chain_json import LearnedChain, save_chain
from learner.formats.spec_json import LearnedSpec, save_spec
from learner.perpendicular import AXIS_COUNTS, DEFAULT_AXIS_THRESHOLD
from learner.spec import DEFAULT_THETA_THRESHOLD
from learner.spec6 import DEFAULT_K_ROT, DEFAULT_ROTATIONAL_THETA_THRESHOLD
from learner.stiffness import DEFAULT_K, DEFAULT_STIFFNESS_RULE, STIFFNESS_RULES

DOWN = np.array([0.0, 0.0, -1.0])


#: ``comply learn --help``, for a terminal.
DESCRIPTION = """\
Learn a compliant motion from demonstrations, as Suomalainen & Kyrki (IROS 2016) do: the
direction to push along, the desired speed, and a stiffness that is soft along the compliant
axes the demonstrations slid along and stiff across them.

Each PATH is a demonstration (.csv or .npz), a session folder (its kept demonstrations), a
folder of demonstration files, or a studio export .zip. Files are in seconds, metres and newtons,
in the world frame (docs/formats.md). Prints a readable summary, or the spec as JSON with --json;
--out writes the spec file that comply replay and comply export read. Warnings about doubtful
data are printed on stderr.

--phases auto (or N) learns a task made of several compliant motions in sequence (slide down,
then along, then in): the demonstrations are cut into phases from their force and motion, each
phase is learned as above and ends by a learned rule the replay follows (docs/method.md,
"Multi-phase tasks"; needs hmmlearn: pip install -e '.[phases]'). A task of one phase gives the
same spec as without --phases.
"""
EPILOG = """\
examples:
  comply learn demo1.csv demo2.csv demo3.csv demo4.csv
  comply learn my-funnel --json --out funnel.json
  comply learn peg --dof 6 --out peg6.json
  comply learn my-trough --phases auto --json --out chain.json

exit status: 0 a spec was learned, 2 bad input or nothing to learn from (one line on stderr)
"""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("learn", help="learn a spec from demonstrations (CSV, NPZ, session, zip)",
                       description=DESCRIPTION, epilog=EPILOG)
    p.add_argument("paths", nargs="+", metavar="PATH",
                   help=".csv or .npz demonstrations, session folders, or exported .zip files")
    p.add_argument("--json", action="store_true", help="print the spec as JSON on stdout")
    p.add_argument("--out", metavar="FILE", help="write the spec JSON to FILE")
    p.add_argument("--estimator", choices=ESTIMATORS, default=DEFAULT_ESTIMATOR,
                   help=f"direction estimator (default {DEFAULT_ESTIMATOR}); 'geometric' is the "
                        "2017 family: every demonstration's arc of directions intersected "
                        "(docs/method.md)")
    p.add_argument("--geometric-tolerance", type=float, default=GEOMETRIC_TOLERANCE_DEG,
                   metavar="DEG", help="geometric estimator: how far across a demonstration's "
                   f"arc a direction may lie [deg] (default {GEOMETRIC_TOLERANCE_DEG:g})")
    p.add_argument("--stiffness", choices=STIFFNESS_RULES, default=DEFAULT_STIFFNESS_RULE,
                   help="how K is built: 'perpendicular' (d stiff, the compliant axes in the plane "
                        "perpendicular to d; the default) or 'paper' (Eq. 9-11 as printed: the "
                        "axes are Σ_c's eigenvectors; the 2016 estimators only)")
    p.add_argument("--axis-count", choices=AXIS_COUNTS, default=None,
                   help="what decides the number of compliant axes: 'perpendicular' (θ⊥, the "
                        "ratio of the compliant motion's moments perpendicular to d, above "
                        "--axis-threshold means one; the default of the 2016 estimators) or "
                        "'theta' (Eq. 7 as printed, θ above --theta-threshold means one; the "
                        "geometric estimator's own θ, its only rule); both are reported")
    p.add_argument("--axis-threshold", type=float, default=DEFAULT_AXIS_THRESHOLD, metavar="T",
                   help=f"θ⊥ above T means one compliant axis (default {DEFAULT_AXIS_THRESHOLD:g}, "
                        "chosen on held-out batches: docs/method.md)")
    p.add_argument("--theta-threshold", type=float, default=None, metavar="T",
                   help=f"θ above T means one compliant axis (default {DEFAULT_THETA_THRESHOLD}); "
                        "giving it makes θ decide the axis count unless --axis-count says "
                        "otherwise")
    p.add_argument("--k", type=float, default=DEFAULT_K, help=f"stiffness [N/m] (default {DEFAULT_K:g})")
    p.add_argument("--v-des", type=float, default=None, metavar="V",
                   help="desired speed [m/s] (default: the demonstrations' mean speed)")
    p.add_argument("--force-threshold", type=float, default=None, metavar="F",
                   help="contact starts above F newtons (default 2; ends below F/2); "
                        "used when a file has no contact column")
    p.add_argument("--allow-implausible", action="store_true",
                   help="learn even from demonstrations implausible for a hand-guided motion "
                        f"(faster than {MAX_DEMO_SPEED_M_S:g} m/s, slower than "
                        f"{MIN_DEMO_SPEED_M_S * 1000:g} mm/s, sampled slower than "
                        f"{1 / MAX_SAMPLE_INTERVAL_S:g} Hz, more than {MAX_POSITION_M:g} m from "
                        "the origin: usually positions in mm or time in ms)")
    p.add_argument("--skip-unusable", action="store_true",
                   help="leave out demonstrations with no contact or no sliding (named in the "
                        "warnings) instead of failing on them")
    p.add_argument("--dof", default="3", metavar="{3,6}",
                   help="3: translation, the paper's method (default); 6: also the rotation, "
                        "from the channels quat_tool and torque_tip (docs/six_d.md)")
    p.add_argument("--k-rot", type=float, default=DEFAULT_K_ROT, metavar="K",
                   help=f"6-D: rotational stiffness [N·m/rad] (default {DEFAULT_K_ROT:g})")
    p.add_argument("--phases", default=None, metavar="{auto,N}",
                   help="a task of several phases: auto (chosen by BIC) or N; each phase is "
                        "learned on its own (default: one compliant motion)")
    p.add_argument("--rotational-theta-threshold", type=float,
                   default=DEFAULT_ROTATIONAL_THETA_THRESHOLD, metavar="T",
                   help="6-D: θ_r above T means one rotational compliant axis (default "
                        f"{DEFAULT_ROTATIONAL_THETA_THRESHOLD:g})")
    p.set_defaults(func=run)


def parse_dof(text: str) -> int:
    """``--dof``: the integer 3 or 6, else one line (exit 2)."""
    if text.strip() not in ("3", "6"):
        raise ComplyError(f"--dof: expected 3 or 6, got {text!r}")
    return int(text)


def _vec(v: np.ndarray) -> str:
    return "[" + " ".join(f"{x:+.3f}" for x in v) + "]"


def summary(spec: LearnedSpec) -> str:
    """A readable summary of a learned spec."""
    down = direction_error_deg(spec.direction, DOWN)
    theta = "inf" if not np.isfinite(spec.theta) else f"{spec.theta:.2f}"
    ratio = "inf" if not np.isfinite(spec.axis_ratio) else f"{spec.axis_ratio:.2f}"
    decision = {0: "no compliant motion: stiff in every direction",
                1: "1 compliant axis", 2: "2 compliant axes"}[spec.n_compliant_axes]
    by_ratio = spec.axis_count == "perpendicular"
    lines = [
        f"learned from {spec.n_demonstrations} demonstration"
        f"{'s' if spec.n_demonstrations != 1 else ''} ({spec.estimator} estimator)",
        f"  direction d       {_vec(spec.direction)}  ({down:.1f} deg from straight down)",
        f"  speed v_des       {spec.speed:.4f} m/s ({spec.speed_source})",
        f"  theta_perp        {ratio}  (threshold {spec.axis_threshold:g})"
        + (f" -> {decision}" if by_ratio else "  (reported; theta decides)"),
        f"  theta (Eq. 7)     {theta}  (threshold {spec.theta_threshold:g})"
        + ("  (reported; theta_perp decides)" if by_ratio else f" -> {decision}"),
    ]
    for i, axis in enumerate(spec.compliant_axes):
        lines.append(f"  compliant axis {i + 1}  {_vec(axis)}")
    if spec.geometric is not None:
        g = spec.geometric
        lines.append(f"  arcs              feasible set {g['extent_deg']:.0f} deg long, "
                     f"agreement {g['agreement']:.2f} (<= 1: they meet within "
                     f"{g['tolerance_deg']:g} deg); the forces' tilt says mu "
                     f"{np.median(g['mu_hat']):.2f} (median; {min(g['mu_hat']):.2f}-"
                     f"{max(g['mu_hat']):.2f})")
    lines.append("  eigenvalues Sc    " + " ".join(f"{v:.3g}" for v in spec.eigenvalues_compliant)
                 + "  (m/s)^2")
    rule = {"perpendicular": "d stiff, compliant axes perpendicular to d",
            "paper": "Eq. 9-11 as printed"}[spec.stiffness_rule]
    lines.append(f"  stiffness K [N/m] (k = {spec.k:g}; {rule})")
    lines.extend("    " + " ".join(f"{v:8.1f}" for v in row) for row in spec.stiffness)
    rot = spec.rotational
    if rot is not None:
        theta_r = "inf" if not np.isfinite(rot.theta) else f"{rot.theta:.2f}"
        decision = {0: "no rotational compliance: stiff about every axis",
                    1: "1 rotational compliant axis",
                    2: "2 rotational compliant axes"}[rot.n_compliant_axes]
        applied = sum(rot.torque_applied)
        lines.append("rotation (6-D; world axes, torques about the tool tip)")
        if rot.direction is None:
            lines.append(f"  direction d_r     none (no intended torque: {applied} of "
                         f"{len(rot.torque_applied)} demonstrations drove their turn)")
        else:
            lines.append(f"  direction d_r     {_vec(rot.direction)}  at {rot.speed:.3f} rad/s")
        lines.append(f"  theta_r           {theta_r}  (threshold {rot.theta_threshold:g}) -> "
                     f"{decision}")
        for i, axis in enumerate(rot.compliant_axes):
            lines.append(f"  compliant axis {i + 1}  {_vec(axis)}")
        lines.append("  turned            " + " ".join(f"{a:.1f}" for a in rot.turn_deg)
                     + "  deg")
        lines.append(f"  stiffness K_rot [N·m/rad] (k_rot = {rot.k:g})")
        lines.extend("    " + " ".join(f"{v:8.2f}" for v in row) for row in rot.stiffness)
    return "\n".join(lines)


def chain_summary(chain: LearnedChain) -> str:
    """A readable summary of a multi-phase spec: how it was cut, then every phase's."""
    sel = chain.selection
    how = "chosen by BIC" if sel.get("chosen_by") == "bic" else "given"
    lines = [f"{chain.n_phases} phases ({how}) from {len(chain.demonstrations)} "
             f"demonstration{'s' if len(chain.demonstrations) != 1 else ''}"]
    for j, p in enumerate(chain.phases):
        t = p.transition
        end = ("ends when settled (the last phase)" if t.rule == "settled" else
               f"ends when the forward probability of its end stays above {t.probability:g} "
               f"for {t.dwell_s:g} s, or when settled")
        lines.append(f"phase {j + 1}: {end}")
        lines.extend("  " + line for line in summary(p.spec).splitlines())
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    dof = parse_dof(args.dof)
    demos = load_demonstrations(args.paths)
    axis_count = args.axis_count or ("theta" if args.theta_threshold is not None
                                     else None)  # None: the estimator's own default
    theta_threshold = (DEFAULT_THETA_THRESHOLD if args.theta_threshold is None
                       else args.theta_threshold)
    kwargs = dict(estimator=args.estimator, theta_threshold=theta_threshold, k=args.k,
                  stiffness=args.stiffness, axis_count=axis_count,
                  axis_threshold=args.axis_threshold,
                  v_des=args.v_des, force_threshold=args.force_threshold,
                  allow_implausible=args.allow_implausible, skip_unusable=args.skip_unusable,
                  dof=dof, k_rot=args.k_rot,
                  rotational_theta_threshold=args.rotational_theta_threshold,
                  geometric_tolerance_deg=args.geometric_tolerance)
    spec = learn(demos, **kwargs) if args.phases is None else \
        learn_phases(demos, args.phases, **kwargs)
    chain = isinstance(spec, LearnedChain)
    for warning in spec.all_warnings() if chain else spec.warnings:
        print(f"comply: warning: {warning}", file=sys.stderr)
    notes = ([f"phase {j + 1}: {n}" for j, p in enumerate(spec.phases) for n in p.spec.notes]
             if chain else spec.notes)
    for note in notes:
        print(f"comply: note: {note}", file=sys.stderr)
    if args.out:
        (save_chain if chain else save_spec)(spec, args.out)
    if args.json:
        sys.stdout.write(spec.to_json() + "\n")
    else:
        print(chain_summary(spec) if chain else summary(spec))
        if args.out:
            print(f"spec written to {args.out}")
    return 0
