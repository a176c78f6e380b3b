"""Choosing the θ threshold of Eq. 7 from two labelled sets, by the paper's rule (Sec. IV-C).

θ is computed on every batch of a set of demonstrations known to need one compliant axis (the
valley, direct trajectories) and of a set known to need two (the valley, indirect). The threshold
is the midpoint between the smallest one-axis θ and the largest two-axes θ, which maximises the
distance to both sets: the paper's 11.4 and 5.4 give 8.4. When the sets overlap there is no
threshold that separates them; the midpoint is still reported with ``separable = False``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .combine import pca, theta
from .demonstration import Demonstration
from .errors import LearningError
from .evaluation import make_batches
from .segmentation import SegmentationConfig
from .single import demo_features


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

    def to_dict(self) -> dict:
        def num(v: float):
            return v if np.isfinite(v) else None
        return {"theta_one_axis": [num(v) for v in self.theta_one_axis],
                "theta_two_axes": [num(v) for v in self.theta_two_axes],
                "min_one_axis": num(self.min_one_axis), "max_two_axes": num(self.max_two_axes),
                "threshold": num(self.threshold), "separable": self.separable,
                "batch_size": self.batch_size}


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


def calibrate(one_axis: Sequence[Demonstration], two_axes: Sequence[Demonstration],
              batch_size: int = 4, segmentation: SegmentationConfig = SegmentationConfig()
              ) -> Calibration:
    """θ per batch of both labelled sets and the threshold between them (Sec. IV-C)."""
    if batch_size < 2:
        raise LearningError(f"batch size: expected at least 2 (θ needs a spread), got {batch_size}")
    t1 = thetas(one_axis, batch_size, segmentation)
    t2 = thetas(two_axes, batch_size, segmentation)
    return calibrate_threshold(t1, t2, batch_size)
