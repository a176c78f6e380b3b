"""Fig. 5: θ = λ_c,1 / λ_c,2 (Eq. 7) over batches of valley-direct against valley-indirect.

θ is computed on every batch (2 demonstrations from each side) of both sets; the threshold is the
paper's rule, the midpoint of the smallest direct θ and the largest indirect θ
(:func:`learner.calibration.calibrate_threshold`). When the sets overlap no threshold separates
them; the midpoint is still reported, with ``separable: false``.
"""

from __future__ import annotations

import numpy as np

from learner.calibration import Calibration, calibrate_threshold, thetas

from .demos import DemoSet


def set_thetas(demo_set: DemoSet, batch_size: int) -> list[float]:
    """θ of every batch, dealt over the set's groups like every other section."""
    return thetas(demo_set.demos, batch_size, groups=list(demo_set.groups) or None)


def calibration(direct: DemoSet, indirect: DemoSet, batch_size: int) -> Calibration:
    return calibrate_threshold(set_thetas(direct, batch_size), set_thetas(indirect, batch_size),
                               batch_size)


def _num(v: float):
    return float(v) if np.isfinite(v) else None


def theta_result(cal: Calibration) -> dict:
    """The ``theta`` entry of results.json (infinite values as null)."""
    return {"min_direct": _num(cal.min_one_axis), "max_indirect": _num(cal.max_two_axes),
            "threshold": _num(cal.threshold), "separable": cal.separable,
            "batch_size": cal.batch_size,
            "direct": [_num(v) for v in cal.theta_one_axis],
            "indirect": [_num(v) for v in cal.theta_two_axes]}


def chosen_threshold(cal: Calibration, fallback: float = 8.4) -> tuple[float, str]:
    """The threshold the rest of the bench uses: ours when it separates the sets, else the
    paper's (said so in the report)."""
    if cal.separable and np.isfinite(cal.threshold):
        return float(cal.threshold), "calibrated on this run's valley batches (Fig. 5 rule)"
    return fallback, "the paper's 8.4 (this run's θ sets overlap or are infinite)"
