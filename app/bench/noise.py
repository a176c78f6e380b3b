"""Teacher noise: how the direction error and the axis count degrade with the teacher's aim.

``noise_deg`` is, for the human-like teacher (the bench's default, :mod:`scenes.human_teacher`),
the RMS of its per-demonstration aim error (a 2-D normal tilt of the fixture's axis, plus its slow
wander); for the scripted teacher (:mod:`scenes.teacher`), its force-direction noise (a tilt of
|N(0, noise_deg)| wandering by ±noise_deg/3). Everything else about the teacher stays as it is
(hesitation, rest, tremor, failures), and every batch is learned as in Table I.

A person's aim is not known in degrees, so this sweep is how the simulated figures can be read
against the paper's human demonstrations: the level at which our error matches Table I's is the
simulated teacher's "human-equivalent" aim error.
"""

from __future__ import annotations

from learner.combine import ESTIMATORS
from learner.errors import LearningError

from .config import PAPER, SETUP_BY_NAME
from .demos import generate, mean_std
from .stats import wilson_ci
from .table1 import direction_errors, expected
from .theta import calibration, theta_result

SECTION = 5  # seed component of this section


def noise_sweep(levels, setups, n_demos: int, batch_size: int, theta_threshold: float,
                seed: int, workers: int, teacher: str = "human") -> dict:
    """``{"setups": {setup: {level: {estimator: {mean, std, axes_correct}}}}, "theta": {level:
    {min_direct, max_indirect, threshold, separable}}}``."""
    requests = [(SETUP_BY_NAME[s], n_demos, float(lv), (seed, SECTION, k, j))
                for k, s in enumerate(setups) for j, lv in enumerate(levels)]
    sets = generate(requests, workers, "teacher noise", teacher=teacher)
    out: dict = {}
    for (setup, _n, level, set_seed), ds in zip(requests, sets):
        _ref, n_expected = expected(setup)
        row: dict = {"demos": len(ds.demos), "failed": len(ds.failed),
                     "reached_goal": ds.reached_goal,
                     "flagged_failed": sum(ds.flagged_failed)}
        for j, est in enumerate(ESTIMATORS):
            errs, axes = direction_errors(ds, batch_size, est, theta_threshold)
            right = sum(a == n_expected for a in axes)
            row[est] = {**mean_std(errs, (*set_seed, 99, j)),
                        "axes_correct": right / len(axes) if axes else None,
                        "axes_correct_ci95": wilson_ci(right, len(axes))}
        out.setdefault(setup.name, {})[f"{level:g}"] = row
    # θ of direct against indirect at each level (Fig. 5's separation), when both were run
    by = {(setup.name, level): ds for (setup, _n, level, _s), ds in zip(requests, sets)}
    theta_by_level = {}
    for level in levels:
        d, i = by.get(("valley-direct", float(level))), by.get(("valley-indirect", float(level)))
        if d is None or i is None:
            continue
        try:
            t = theta_result(calibration(d, i, batch_size))
        except LearningError:
            continue
        theta_by_level[f"{level:g}"] = {k: t[k] for k in ("min_direct", "max_indirect",
                                                           "threshold", "separable")}
    return {"setups": out, "theta": theta_by_level,
            "equivalent_noise_deg": {name: equivalent_noise(name, rows)
                                     for name, rows in out.items()}}


def equivalent_noise(setup: str, rows: dict, estimator: str = "robust") -> float | None:
    """The noise [deg] at which our mean error first reaches the paper's Table I mean for
    ``setup`` (linear between the swept levels); None when the paper has no value for it or the
    sweep never reaches it."""
    target = PAPER["direction_error"].get(setup, {}).get("mean")
    levels = sorted((float(k), v[estimator]["mean"]) for k, v in rows.items()
                    if v[estimator]["mean"] is not None)
    if target is None or not levels:
        return None
    if levels[0][1] >= target:
        return levels[0][0]
    for (l0, e0), (l1, e1) in zip(levels, levels[1:]):
        if e0 < target <= e1:
            return float(l0 + (target - e0) / (e1 - e0) * (l1 - l0))
    return None
