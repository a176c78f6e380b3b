"""Table I: the error of the learned direction d (Eq. 6), batches of 4, for every estimator.

The error is the angle between d and the scene's expected direction (straight down for the valley
and the upward funnel, the funnel's axis for the tilted one), over every full batch of the set;
the table gives its mean, sample standard deviation and a bootstrap 95 % interval of the mean over
the batches (:mod:`app.bench.stats`). The three estimators learn from the very same batches:
``paper`` (Eq. 6 as printed, the top eigenvector of the centred Σ_f), ``robust`` (the mean
direction of the v_f) and ``uncentred`` (the top eigenvector of the uncentred second moment; see
docs/method.md). The number of compliant axes found (Eq. 7, with the threshold chosen in the
Fig. 5 section) is reported beside it, with a Wilson interval.

Every batch is learned as a robot would learn it (:func:`app.bench.demos.learn_batch`: force
segmentation, unusable demonstrations left out by the learner); the scene's truth only scores.
A batch the learner refuses has no error (counted in ``refused``).
"""

from __future__ import annotations

from learner.combine import ESTIMATORS
from learner.evaluation import axis_error_deg, direction_error_deg, plane_error_deg
from scenes.registry import scene_info

from .demos import BATCHINGS, DemoSet, learn_batches, mean_std
from .stats import wilson_ci

SECTION = 11  # seed component of this section's bootstrap


def expected(setup) -> tuple:
    info = scene_info(setup.scene)
    n_axes = 2 if setup.style == "indirect" else info.expected_compliant_axes
    return info.expected_direction, n_axes


def direction_errors(demo_set: DemoSet, batch_size: int, estimator: str,
                     theta_threshold: float, batching: str = "taught", view: str = "force"
                     ) -> tuple[list[float], list[int]]:
    """Per batch the learner accepted: direction error [deg] and the number of compliant axes."""
    ref, _n = expected(demo_set.setup)
    errs, axes = [], []
    for spec in learn_batches(demo_set, batch_size, estimator, theta_threshold, batching, view):
        if spec is None:
            continue
        errs.append(direction_error_deg(spec.direction, ref))
        axes.append(int(spec.n_compliant_axes))
    return errs, axes


def compliance_errors(demo_set: DemoSet, batch_size: int, theta_threshold: float) -> list[float]:
    """Per batch whose axis count is right (robust estimator), how far the compliant axes are
    from the truth [deg]: one axis against the direction across the valley; two axes, the
    plane's normal against the learned d (the paper: "two compliant axes forming the plane
    perpendicular to the learned direction")."""
    info = scene_info(demo_set.setup.scene)
    _ref, n_expected = expected(demo_set.setup)
    out = []
    for spec in learn_batches(demo_set, batch_size, "robust", theta_threshold):
        if spec is None or spec.n_compliant_axes != n_expected:
            continue
        if n_expected == 1:
            out.append(axis_error_deg(spec.compliant_axes[0], info.start_region.u_dir))
        else:
            out.append(plane_error_deg(spec.compliant_axes[:2], spec.direction))
    return out


def error_row(demo_set: DemoSet, batch_size: int, estimator: str, theta_threshold: float,
              seed, batching: str = "taught", view: str = "force") -> dict:
    """``{mean, std, n, ci95, errors, axes, expected_axes, axes_correct, axes_correct_ci95,
    batches, refused}`` of one set, estimator, batching and view."""
    _ref, n_expected = expected(demo_set.setup)
    errs, axes = direction_errors(demo_set, batch_size, estimator, theta_threshold, batching,
                                  view)
    right = sum(a == n_expected for a in axes)
    n_batches = len(demo_set.batches(batch_size, batching, view))
    return {**mean_std(errs, seed), "errors": errs, "axes": axes, "expected_axes": n_expected,
            "axes_correct": right / len(axes) if axes else None,
            "axes_correct_ci95": wilson_ci(right, len(axes)),
            "batches": n_batches, "refused": n_batches - len(errs)}


def table1(sets: dict[str, DemoSet], batch_size: int, theta_threshold: float,
           seed: int = 0) -> dict:
    """``{setup: {estimator: error_row, "compliance": {mean, std, n, ci95}}}`` (taught batches)."""
    out = {}
    for k, (name, s) in enumerate(sets.items()):
        row = {est: error_row(s, batch_size, est, theta_threshold, (seed, SECTION, k, j))
               for j, est in enumerate(ESTIMATORS)}
        row["compliance"] = mean_std(compliance_errors(s, batch_size, theta_threshold),
                                     (seed, SECTION, k, 9))
        out[name] = row
    return out


def batchings(sets: dict[str, DemoSet], batch_size: int, theta_threshold: float,
              seed: int = 0) -> dict:
    """What batching does: ``{batching: {setup: {estimator: {mean, std, n, ci95, axes_correct,
    axes_correct_ci95, batches}}}}`` for the batchings of :data:`app.bench.demos.BATCHINGS`,
    over the same demonstrations."""
    out: dict = {}
    for b, batching in enumerate(BATCHINGS):
        out[batching] = {}
        for k, (name, s) in enumerate(sets.items()):
            out[batching][name] = {}
            for j, est in enumerate(ESTIMATORS):
                r = error_row(s, batch_size, est, theta_threshold, (seed, SECTION, 20 + b, k, j),
                              batching)
                out[batching][name][est] = {key: r[key] for key in (
                    "mean", "std", "n", "ci95", "axes_correct", "axes_correct_ci95",
                    "batches", "refused")}
    return out
