"""Table I: the error of the learned direction d (Eq. 6), batches of 4, for both estimators.

The error is the angle between d and the scene's expected direction (straight down for the valley
and the upward funnel, the funnel's axis for the tilted one), over every full batch of the set;
the table gives its mean and sample standard deviation. Both estimators learn from the very same
batches: ``paper`` (Eq. 6 as printed, the top eigenvector of the centred Σ_f) and ``robust`` (the
mean direction of the v_f; see docs/method.md). The number of compliant axes found (Eq. 7, with
the threshold chosen in the Fig. 5 section) is reported beside it.
"""

from __future__ import annotations

from learner.combine import ESTIMATORS
from learner.evaluation import axis_error_deg, direction_error_deg, plane_error_deg
from scenes.registry import scene_info

from .demos import DemoSet, learn_batches, mean_std


def expected(setup) -> tuple:
    info = scene_info(setup.scene)
    n_axes = 2 if setup.style == "indirect" else info.expected_compliant_axes
    return info.expected_direction, n_axes


def direction_errors(demo_set: DemoSet, batch_size: int, estimator: str,
                     theta_threshold: float) -> tuple[list[float], list[int]]:
    """Per batch: direction error [deg] and the number of compliant axes found."""
    ref, _n = expected(demo_set.setup)
    errs, axes = [], []
    for spec in learn_batches(demo_set, batch_size, estimator, theta_threshold):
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


def table1(sets: dict[str, DemoSet], batch_size: int, theta_threshold: float) -> dict:
    """``{setup: {estimator: {mean, std, n, errors, axes, axes_correct}, "compliance": {mean,
    std}}}``."""
    out = {}
    for name, s in sets.items():
        _ref, n_expected = expected(s.setup)
        row = {}
        for est in ESTIMATORS:
            errs, axes = direction_errors(s, batch_size, est, theta_threshold)
            row[est] = {**mean_std(errs), "errors": errs, "axes": axes,
                        "expected_axes": n_expected,
                        "axes_correct": (sum(a == n_expected for a in axes) / len(axes)
                                         if axes else None)}
        row["compliance"] = mean_std(compliance_errors(s, batch_size, theta_threshold))
        out[name] = row
    return out
