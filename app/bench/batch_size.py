"""Batch size 2..5: the direction error and how often the number of compliant axes is right.

For each batch size n the same demonstrations are cut into batches of n (balanced over the
valley's sides) and learned with both estimators. The axis count is judged with the threshold
chosen at the paper's batch size of 4 (the Fig. 5 section); θ's own calibration at n (smallest
direct, largest indirect, separable or not) is reported beside it, since θ's scale depends on n.
"""

from __future__ import annotations

from learner.errors import LearningError

from .demos import DemoSet, mean_std
from .table1 import direction_errors, expected
from .theta import calibration, theta_result


def batch_size_sweep(sets: dict[str, DemoSet], sizes, theta_threshold: float) -> dict:
    """``{n: {"setups": {setup: {estimator: {mean, std, axes_correct}}}, "theta": {...}}}``."""
    out = {}
    for n in sizes:
        row: dict = {"setups": {}}
        for name, s in sets.items():
            _ref, n_expected = expected(s.setup)
            row["setups"][name] = {}
            for est in ("robust", "paper"):
                errs, axes = direction_errors(s, n, est, theta_threshold)
                row["setups"][name][est] = {
                    **mean_std(errs),
                    "axes_correct": (sum(a == n_expected for a in axes) / len(axes)
                                     if axes else None)}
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
