"""``comply calibrate``: choose the axis-count thresholds from a one-axis set and a two-axes set
(Fig. 5): θ⊥'s (the default count, ``comply learn --axis-threshold``) and θ's (Eq. 7,
``--theta-threshold``)."""

from __future__ import annotations

import argparse
import json

import numpy as np

from app.files.inputs import load_demonstrations
from learner.calibration import calibrate
from learner.segmentation import SegmentationConfig


#: ``comply calibrate --help``, for a terminal.
DESCRIPTION = """\
Choose the axis-count thresholds the way the paper does (Sec. IV-C, Fig. 5), on every batch of
a set of demonstrations that need one compliant axis (for example the valley, slid straight
down) and of a set that needs two (the valley, drifting along it): for θ⊥ (the default count:
the ratio of the compliant motion's moments perpendicular to the learned d; comply learn
--axis-threshold) and for Eq. 7's θ = λc,1 / λc,2 (--theta-threshold). Each threshold is the
midpoint between the smallest one-axis and the largest two-axes value; when the sets overlap no
threshold separates them, the output says so, and θ⊥'s is the midpoint of the widest of the gaps
that count the most batches right.

Each PATH is read as comply learn reads it. Prints θ⊥ and θ per batch and the thresholds (--json:
as JSON, θ⊥ under axis_ratio); --plot writes a histogram like Fig. 5 (θ).
"""
EPILOG = """\
example:
  comply calibrate --one-axis direct/ --two-axes indirect/ --plot fig5.png
"""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("calibrate", help="choose the θ⊥ and θ thresholds from two labelled sets",
                       description=DESCRIPTION, epilog=EPILOG)
    p.add_argument("--one-axis", nargs="+", required=True, metavar="PATH",
                   help="demonstrations that need one compliant axis (e.g. valley, direct)")
    p.add_argument("--two-axes", nargs="+", required=True, metavar="PATH",
                   help="demonstrations that need two compliant axes (e.g. valley, indirect)")
    p.add_argument("--batch-size", type=int, default=4, help="demonstrations per batch (default 4)")
    p.add_argument("--force-threshold", type=float, default=None, metavar="F",
                   help="contact starts above F newtons (default 2)")
    p.add_argument("--plot", metavar="FILE", help="write a histogram of θ like Fig. 5 (PNG)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def _fmt(v: float) -> str:
    return "inf" if np.isinf(v) else f"{v:.2f}"


def run(args: argparse.Namespace) -> int:
    seg = (SegmentationConfig() if args.force_threshold is None
           else SegmentationConfig(on_threshold_n=args.force_threshold))
    result = calibrate(load_demonstrations(args.one_axis), load_demonstrations(args.two_axes),
                       batch_size=args.batch_size, segmentation=seg)
    if args.plot:
        from app.files.theta_histogram import theta_histogram
        theta_histogram(result, args.plot)
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    r = result.axis_ratio
    print(f"theta_perp per batch of {result.batch_size} (the default axis count)")
    print("  one axis : " + " ".join(_fmt(v) for v in r.theta_one_axis))
    print("  two axes : " + " ".join(_fmt(v) for v in r.theta_two_axes))
    print(f"smallest one-axis theta_perp  {_fmt(r.min_one_axis)}")
    print(f"largest two-axes theta_perp   {_fmt(r.max_two_axes)}")
    how = ("the midpoint" if r.separable else
           "the sets OVERLAP: the middle of the widest gap that counts the most batches right")
    print(f"threshold (--axis-threshold)  {_fmt(r.threshold)}  ({how})")
    print(f"theta (Eq. 7) per batch of {result.batch_size}")
    print("  one axis : " + " ".join(_fmt(v) for v in result.theta_one_axis))
    print("  two axes : " + " ".join(_fmt(v) for v in result.theta_two_axes))
    print(f"smallest one-axis theta  {_fmt(result.min_one_axis)}")
    print(f"largest two-axes theta   {_fmt(result.max_two_axes)}")
    if result.separable:
        print(f"threshold (--theta-threshold) {_fmt(result.threshold)}  (the midpoint; paper: 8.4)")
    else:
        print(f"threshold (--theta-threshold) {_fmt(result.threshold)}  (the sets OVERLAP: no "
              "threshold separates them)")
    if args.plot:
        print(f"histogram written to {args.plot}")
    return 0
