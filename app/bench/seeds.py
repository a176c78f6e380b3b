"""Repeatability: Table I and Fig. 5 again with other seeds (fresh demonstrations, same counts).

The paper's statistics are over 7 batches of 4; how much they move between two sets of 30
demonstrations says how far apart ours and the paper's must be before the difference means
anything. Each extra seed re-runs the four Table I setups with the same protocol (teacher,
batches in the order taught, force segmentation), ``n_demos`` demonstrations per setup.
"""

from __future__ import annotations

from learner.combine import ESTIMATORS
from learner.errors import LearningError

from .config import SETUPS
from .demos import generate
from .table1 import table1
from .theta import calibration, theta_result

SECTION = 8


def seed_sweep(seeds, n_demos: int, noise_deg: float, batch_size: int, theta_threshold: float,
               workers: int, teacher: str = "human") -> dict:
    """``{seed: {"direction_error": {setup: {estimator: {mean, std, ci95, axes_correct}}},
    "theta": {...}}}``."""
    requests = [(s, n_demos, noise_deg, (seed, SECTION, k)) for seed in seeds
                for k, s in enumerate(SETUPS)]
    sets = generate(requests, workers, "other seeds", teacher=teacher)
    out = {}
    for j, seed in enumerate(seeds):
        mine = {ds.setup.name: ds for ds in sets[j * len(SETUPS):(j + 1) * len(SETUPS)]}
        t1 = table1(mine, batch_size, theta_threshold, seed)
        row = {"direction_error": {s: {e: {k: v[e][k] for k in ("mean", "std", "ci95",
                                                                 "axes_correct")}
                                       for e in ESTIMATORS} for s, v in t1.items()}}
        try:
            t = theta_result(calibration(mine["valley-direct"], mine["valley-indirect"],
                                         batch_size))
            row["theta"] = {k: t[k] for k in ("min_direct", "max_indirect", "threshold",
                                              "separable")}
        except (LearningError, KeyError):
            row["theta"] = None
        out[str(seed)] = row
    return out
