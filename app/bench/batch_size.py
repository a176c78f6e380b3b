"""Batch size 2..5: the direction error and how often the number of compliant axes is right.

For each batch size n the same demonstrations are cut into batches of n in the order taught and
learned with every estimator, as a robot would (force segmentation). The axis count is judged
with the threshold chosen at the paper's batch size of 4 (the Fig. 5 section); θ's own
calibration at n (smallest direct, largest indirect, separable or not) is reported beside it,
since θ's scale depends on n.
"""

from __future__ import annotations

from learner.combine import ESTIMATORS
from learner.errors import LearningError

from .demos import DemoSet, mean_std
from .stats import wilson_ci
from .table1 import direction_errors, expected
from .theta import calibration, theta_result


SECTION = 13  # seed component of this section's bootstrap


def batch_size_sweep(sets: dict[str, DemoSet], sizes, theta_threshold: float,
                     seed: int = 0) -> dict:
    """``{n: {"setups": {setup: {estimator: {mean, std, n, ci95, axes_correct}}}, "theta":
    {...}}}``."""
    out = {}
    for n in sizes:
        row: dict = {"setups": {}}
        for k, (name, s) in enumerate(sets.items()):
            _ref, n_expected = expected(s.setup)
            row["setups"][name] = {}
            for j, est in enumerate(ESTIMATORS):
                errs, axes = direction_errors(s, n, est, theta_threshold)
                row["setups"][name][est] = {
                    **mean_std(errs, (seed, SECTION, n, k, j)),
                    "axes_correct": (sum(a == n_expected for a in axes) / len(axes)
                                     if axes else None),
                    "axes_correct_ci95": wilson_ci(sum(a == n_expected for a in axes),
                                                   len(axes))}
        if "valley-direct" in sets and "valley-indirect" in sets and n >= 2:
            try:
                cal = calibration(sets["valley-direct"], sets["valley-indirect"], n)
                t = theta_result(cal)
                row["theta"] = {k: t[k] for k in ("min_direct", "max_indirect", "threshold",
                                                  "separable")}
            except LearningError as exc:  # a size with no full batch in a set
                row["theta"] = {"error": str(exc)}
        out[str(n)] = row
    return out
