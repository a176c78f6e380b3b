"""Choosing the axis-count thresholds from two labelled sets, by the paper's rule (Sec. IV-C).

θ (Eq. 7) is computed on every batch of a set of demonstrations known to need one compliant axis
(the valley, direct trajectories) and of a set known to need two (the valley, indirect). The
threshold is the midpoint between the smallest one-axis θ and the largest two-axes θ, which
maximises the distance to both sets: the paper's 11.4 and 5.4 give 8.4. When the sets overlap
there is no threshold that separates them; the midpoint is still reported with
``separable = False``.

The default axis count is θ⊥ (:mod:`learner.perpendicular`), which needs each batch's d: so
:func:`calibrate` learns every batch (the default learner,
:func:`learner.spec.learned_motion`) and chooses
θ⊥'s threshold by :func:`choose_threshold`, the paper's midpoint when the sets separate and the
midpoint of the widest of the best gaps when they overlap; this is the rule that chose
:data:`learner.perpendicular.DEFAULT_AXIS_THRESHOLD` on held-out measurement batches
(``python -m app.bench.axis_count``), and ``comply calibrate`` prints both (``axis_ratio`` in
its JSON).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from .combine import pca, theta
from .demonstration import Demonstration
from .errors import LearningError
from .evaluation import make_batches
from .segmentation import SegmentationConfig
from .single import demo_features
from .spec import LearnSettings, learned_motion, usable_batch


@dataclass(frozen=True)
class Calibration:
    """θ per batch of each set, each set's extreme, and the chosen threshold."""

    theta_one_axis: tuple[float, ...]
    theta_two_axes: tuple[float, ...]
    min_one_axis: float
    max_two_axes: float
    threshold: float
    separable: bool
    batch_size: int
    #: θ⊥ per batch and its threshold by :func:`choose_threshold` (its ``theta_*`` fields hold
    #: θ⊥), when computed (:func:`calibrate`); None from :func:`calibrate_threshold`.
    axis_ratio: "Calibration | None" = None

    def to_dict(self) -> dict:
        def num(v: float):
            return v if np.isfinite(v) else None
        out = {"theta_one_axis": [num(v) for v in self.theta_one_axis],
               "theta_two_axes": [num(v) for v in self.theta_two_axes],
               "min_one_axis": num(self.min_one_axis), "max_two_axes": num(self.max_two_axes),
               "threshold": num(self.threshold), "separable": self.separable,
               "batch_size": self.batch_size}
        if self.axis_ratio is not None:
            r = self.axis_ratio
            out["axis_ratio"] = {"one_axis": [num(v) for v in r.theta_one_axis],
                                 "two_axes": [num(v) for v in r.theta_two_axes],
                                 "min_one_axis": num(r.min_one_axis),
                                 "max_two_axes": num(r.max_two_axes),
                                 "threshold": num(r.threshold), "separable": r.separable}
        return out


def batch_theta(v_c: np.ndarray) -> float:
    """Eq. 4-5, 7 on one batch's compliant motions v_c (n, 3): θ = λ_c,1 / λ_c,2."""
    return theta(pca(v_c).eigenvalues)


def thetas(demos: Sequence[Demonstration], batch_size: int = 4,
           segmentation: SegmentationConfig = SegmentationConfig(),
           groups: Sequence | None = None) -> list[float]:
    """θ of every batch of ``batch_size`` demonstrations (balanced over ``groups`` if given)."""
    v_c = [demo_features(d, segmentation).v_c for d in demos]
    return [batch_theta(np.array(b)) for b in make_batches(v_c, batch_size, groups)]


def calibrate_threshold(theta_one_axis: Sequence[float], theta_two_axes: Sequence[float],
                        batch_size: int = 4) -> Calibration:
    """The paper's rule on θ values already computed (nan values are ignored)."""
    one = [float(v) for v in theta_one_axis if not np.isnan(v)]
    two = [float(v) for v in theta_two_axes if not np.isnan(v)]
    if not one or not two:
        raise LearningError("calibration needs at least one full batch in each set "
                            f"(one-axis: {len(one)}, two-axes: {len(two)} batches)")
    lo, hi = min(one), max(two)
    if np.isinf(lo) and np.isinf(hi):
        threshold = float("inf")
    elif np.isinf(lo):
        threshold = 2.0 * hi  # every one-axis batch is exact: anything above hi separates
    else:
        threshold = 0.5 * (lo + hi)
    return Calibration(tuple(theta_one_axis), tuple(theta_two_axes), lo, hi, threshold,
                       bool(lo > hi), batch_size)


def _right_count(one: Sequence[float], two: Sequence[float], threshold: float) -> int:
    return sum(v > threshold for v in one) + sum(not v > threshold for v in two)


def choose_threshold(one_axis: Sequence[float], two_axes: Sequence[float],
                     batch_size: int = 4) -> Calibration:
    """The threshold rule for any statistic that is larger for one axis than for two (θ, or the
    perpendicular ratio of :mod:`learner.perpendicular`): the paper's midpoint
    (:func:`calibrate_threshold`) when the two sets separate; when they overlap, the midpoint of
    the widest of the gaps between neighbouring values that count the most batches of both sets
    right (the paper's reason for its midpoint, the largest distance to both sets, among the best
    thresholds); never below 1. ``separable`` says which. nan values are left out."""
    cal = calibrate_threshold(one_axis, two_axes, batch_size)
    if cal.separable:
        return cal
    one = [float(v) for v in one_axis if not np.isnan(v)]
    two = [float(v) for v in two_axes if not np.isnan(v)]
    values = sorted({v for v in one + two if np.isfinite(v)})
    if not values:
        return cal
    gaps = list(zip(values, values[1:])) or [(values[0], values[0])]
    scores = [_right_count(one, two, 0.5 * (a + b)) for a, b in gaps]
    a, b = max((g for g, s in zip(gaps, scores) if s == max(scores)), key=lambda g: g[1] - g[0])
    return Calibration(cal.theta_one_axis, cal.theta_two_axes, cal.min_one_axis,
                       cal.max_two_axes, max(1.0, 0.5 * (a + b)), False, batch_size)


def batch_ratios(demos: Sequence[Demonstration], batch_size: int = 4,
                 segmentation: SegmentationConfig = SegmentationConfig()
                 ) -> tuple[list[float], list[float]]:
    """(θ, θ⊥) of every batch of ``batch_size`` demonstrations in order, each batch learned by
    the default learner (:func:`learner.spec.learned_motion`, what :func:`learner.learn` runs;
    no unit check, as θ and θ⊥ are unit-free)."""
    out: tuple[list[float], list[float]] = ([], [])
    settings = LearnSettings.checked(segmentation=segmentation)
    for batch in make_batches(list(demos), batch_size):
        spec = learned_motion(usable_batch(batch, settings), settings)
        out[0].append(float(spec.theta))
        out[1].append(float(spec.axis_ratio))
    return out


def calibrate(one_axis: Sequence[Demonstration], two_axes: Sequence[Demonstration],
              batch_size: int = 4, segmentation: SegmentationConfig = SegmentationConfig()
              ) -> Calibration:
    """θ and θ⊥ per batch of both labelled sets and the thresholds between them (Sec. IV-C):
    θ's by the paper's midpoint, θ⊥'s by :func:`choose_threshold` (``axis_ratio``)."""
    if batch_size < 2:
        raise LearningError(f"batch size: expected at least 2 (θ needs a spread), got {batch_size}")
    t1, r1 = batch_ratios(one_axis, batch_size, segmentation)
    t2, r2 = batch_ratios(two_axes, batch_size, segmentation)
    cal = calibrate_threshold(t1, t2, batch_size)
    return replace(cal, axis_ratio=choose_threshold(r1, r2, batch_size))
