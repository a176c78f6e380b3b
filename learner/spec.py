"""The learned motion (:class:`LearnedMotion`) and the steps of the method that make it.

Learning runs the whole method in three steps: :class:`LearnSettings` (what was asked for, in
range), :func:`usable_batch` (Eq. 1-3 per demonstration, :mod:`learner.single`: the
demonstrations to learn from) and :func:`learned_motion` (Eq. 4-7 over the batch,
:mod:`learner.combine`; Eq. 9-11 for the stiffness, :mod:`learner.stiffness`; the desired speed
of Eq. 12, v_des = 1/N Σ |v̄_i| unless given). ``estimator="geometric"`` (the 2017 family,
:mod:`learner.geometric`) takes G1-G8 in place of Eq. 4-11, on the same Eq. 1-3 means.

**Comply's defaults deviate from Eq. 7 and 9-11 as printed** (issue 19, docs/method.md): K has
d stiff and the compliant axes perpendicular to d (``stiffness="perpendicular"``;
``"paper"`` keeps Eq. 9-11), and θ⊥, the compliant motion's uncentred moments perpendicular to
d (:mod:`learner.perpendicular`), decides the axis count (``axis_count="perpendicular"``;
``"theta"`` keeps Eq. 7). θ is computed and reported either way, and the spec records which
rules made it (``stiffness_rule``, ``axis_count``; a file without them reads as ``paper`` and
``theta``, what made it). The geometric estimator has its own rules (G7-G8: K stiff along d,
its θ against ``theta_threshold``) and records them so.

The velocities come from the part of each in-contact phase where the tool moves
(:mod:`learner.motion`), and :mod:`learner.checks` adds a plain sentence to ``warnings`` for
everything in the data that makes the spec doubtful (empty when nothing is wrong).

**6-D** (``dof=6``, beyond the paper): the motion also carries a rotational half
(:class:`learner.spec6.RotationalSpec`, the same reasoning applied to the tool's rotation and the
torque about its tip) in ``rotational``.

This module knows no file. ``learner.learn`` (:mod:`learner.formats.learning`) runs these steps
with the demonstrations checked for unit mistakes in between, and returns a
:class:`learner.LearnedSpec` (:mod:`learner.formats.spec_json`): this motion with its JSON.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from . import __version__
from .checks import batch_checks
from .combine import (DEFAULT_ESTIMATOR, DEFAULT_MIN_COMPLIANCE_RATIO, ESTIMATORS, GEOMETRIC,
                      Combined, direction, has_compliant_motion, pca, theta)
from .demonstration import Demonstration
from .errors import ComplyError, LearningError
from .geometric import DEFAULT_TOLERANCE_DEG as GEOMETRIC_TOLERANCE_DEG
from .geometric import combine as combine_geometric
from .motion import GOOD, DemoReport, MotionConfig, judge_motion
from .segmentation import SegmentationConfig
from .single import DemoFeatures, demo_features
from .perpendicular import (DEFAULT_AXIS_COUNT, DEFAULT_AXIS_THRESHOLD, LEGACY_AXIS_COUNT,
                            Perpendicular, check_axis_count, count_axes, perpendicular)
from .spec6 import (DEFAULT_K_ROT, DEFAULT_ROTATIONAL_THETA_THRESHOLD, DEFAULT_TORQUE_THRESHOLD,
                    MAX_K_ROT_N_M_PER_RAD, RotationalSpec, check_rotation_channels,
                    learn_rotational)
from .stiffness import (DEFAULT_K, DEFAULT_STIFFNESS_RULE, LEGACY_STIFFNESS_RULE, check_rule,
                        right_handed, stiffness_matrix)

DEFAULT_THETA_THRESHOLD = 8.4  # the paper's Fig. 5
#: ``learn(dof=...)``: 3, the paper's translation (the default), or 6, with rotation.
DOFS = (3, 6)
DEFAULT_DOF = 3
#: [m/s] the largest v_des a spec may command (``learn(v_des=...)``, ``comply learn --v-des``,
#: a spec file): faster than any compliant motion a person could teach. Not the bound on a
#: demonstration's own speed, which catches unit mistakes
#: (:data:`learner.formats.plausibility.MAX_DEMO_SPEED_M_S`, 1 m/s).
MAX_SPEED_M_S = 2.0
MAX_K_N_PER_M = 1.0e4  # [N/m] twice the stiffest translational impedance of the LWR4+ (5000)


@dataclass(frozen=True)
class LearnedMotion:
    """A learned compliant motion, everything in the world frame.

    direction (3,) unit d (Eq. 6); speed v_des [m/s] (Eq. 12); compliant_axes (n, 3) unit rows;
    rotation R (3, 3) right-handed, the frame K was built in: [c1, c2, d] for the
    ``perpendicular`` stiffness rule, the eigenvectors of Σ_c for ``paper`` (Eq. 9); stiffness K
    (3, 3) [N/m] (Eq. 9-11, :mod:`learner.stiffness`); eigenvalues_* (3,) largest first
    [(m/s)²]; v_f, v_c (N, 3) [m/s] per demonstration (Eq. 2-3); theta: Eq. 7's θ, always
    reported; axis_ratio: θ⊥ of :mod:`learner.perpendicular` (eigenvalues_perpendicular its
    μ1, μ2), against axis_threshold; axis_count: which of the two decided n_compliant_axes;
    warnings: plain sentences, empty when nothing is doubtful, and notes: sentences true of the
    data that do not make the spec doubtful (:mod:`learner.checks`). A file without
    ``stiffness_rule`` / ``axis_count`` reads as ``paper`` / ``theta``, what made it.
    """

    direction: np.ndarray
    speed: float
    n_compliant_axes: int
    compliant_axes: np.ndarray
    theta: float
    theta_threshold: float
    eigenvalues_compliant: np.ndarray
    eigenvalues_direction: np.ndarray
    eigenvectors_compliant: np.ndarray
    eigenvectors_direction: np.ndarray
    rotation: np.ndarray
    stiffness: np.ndarray
    k: float
    estimator: str
    mean_vf: np.ndarray
    mean_vc: np.ndarray
    v_f: np.ndarray
    v_c: np.ndarray
    demonstrations: tuple[str, ...]
    covariance_centred: bool = True
    speed_source: str = "demonstrations"
    segmentation: dict = field(default_factory=dict)
    comply_version: str = __version__
    warnings: tuple[str, ...] = ()
    rotational: RotationalSpec | None = None  # the rotational half of a 6-D spec
    #: the geometric estimator's intersection (:meth:`learner.geometric.GeometricResult.to_dict`);
    #: None for the 2016 family, whose JSON then has no ``geometric`` key
    geometric: dict | None = None
    stiffness_rule: str = LEGACY_STIFFNESS_RULE  # learner.stiffness.STIFFNESS_RULES
    axis_count: str = LEGACY_AXIS_COUNT  # learner.perpendicular.AXIS_COUNTS
    axis_ratio: float = float("nan")  # θ⊥ (inf: μ2 = 0; nan: not computed, an old file)
    axis_threshold: float = DEFAULT_AXIS_THRESHOLD
    eigenvalues_perpendicular: np.ndarray = field(default_factory=lambda: np.zeros(2))
    notes: tuple[str, ...] = ()  # true of the data, not doubts about the spec (learner.checks)

    @property
    def n_demonstrations(self) -> int:
        return len(self.demonstrations)

    @property
    def dof(self) -> int:
        """6 when the spec has a rotational half, else 3."""
        return 3 if self.rotational is None else 6

    @property
    def rotational_stiffness(self) -> np.ndarray | None:
        """(3, 3) [N·m/rad] K_rot of a 6-D spec (Eq. 11 for rotation), None for a 3-D spec."""
        return None if self.rotational is None else self.rotational.stiffness.copy()


@dataclass(frozen=True)
class LearnSettings:
    """What a learn was asked for, each value in the range a spec may hold (:meth:`checked`).

    ``segmentation`` finds the in-contact phase, ``motion`` its moving samples
    (:mod:`learner.motion`); ``skip_unusable`` leaves out a demonstration judged "no contact" or
    "no sliding" instead of failing on it; ``dof`` 3 or 6 (6: also the rotational half,
    :mod:`learner.spec6`: ``k_rot`` [N·m/rad], ``rotational_theta_threshold``,
    ``torque_threshold`` [N·m]); ``geometric_tolerance_deg``: δ of the geometric estimator
    (:mod:`learner.geometric`, G3). ``stiffness`` (:data:`learner.stiffness.STIFFNESS_RULES`)
    builds K; ``axis_count`` (:data:`learner.perpendicular.AXIS_COUNTS`; None: ``perpendicular``,
    θ⊥ against ``axis_threshold``, for the 2016 estimators, the geometric estimator's own θ
    otherwise) decides the number of compliant axes (module docstring).
    """

    estimator: str = DEFAULT_ESTIMATOR
    theta_threshold: float = DEFAULT_THETA_THRESHOLD
    k: float = DEFAULT_K  # [N/m]
    v_des: float | None = None  # [m/s] None: the demonstrations' mean speed (Eq. 12)
    segmentation: SegmentationConfig = field(default_factory=SegmentationConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)
    min_compliance_ratio: float = DEFAULT_MIN_COMPLIANCE_RATIO
    skip_unusable: bool = False
    dof: int = DEFAULT_DOF
    k_rot: float = DEFAULT_K_ROT  # [N·m/rad]
    rotational_theta_threshold: float = DEFAULT_ROTATIONAL_THETA_THRESHOLD
    torque_threshold: float = DEFAULT_TORQUE_THRESHOLD  # [N·m]
    geometric_tolerance_deg: float = GEOMETRIC_TOLERANCE_DEG  # [deg]
    stiffness: str = DEFAULT_STIFFNESS_RULE
    axis_count: str | None = None
    axis_threshold: float = DEFAULT_AXIS_THRESHOLD

    @property
    def axis_rule(self) -> str:
        """What decides the axis count: ``axis_count``, else the estimator family's default."""
        if self.axis_count is not None:
            return self.axis_count
        return LEGACY_AXIS_COUNT if self.estimator == GEOMETRIC else DEFAULT_AXIS_COUNT

    @classmethod
    def checked(cls, force_threshold: float | None = None,
                segmentation: SegmentationConfig | None = None,
                motion: MotionConfig | None = None, **values) -> "LearnSettings":
        """The settings, each value checked first (:class:`ComplyError`, one line naming it);
        ``force_threshold`` [N] is a shortcut for ``SegmentationConfig(on_threshold_n=...)``."""
        settings = cls(**values)
        settings._check_ranges()
        if segmentation is None and force_threshold is not None:
            segmentation = SegmentationConfig(on_threshold_n=float(force_threshold))
        changes = {"segmentation": segmentation, "motion": motion}
        return replace(settings, **{k: v for k, v in changes.items() if v is not None})

    def _check_rules(self) -> None:
        check_rule(self.stiffness)
        if self.axis_count is not None:
            check_axis_count(self.axis_count)
        if not (math.isfinite(self.axis_threshold) and self.axis_threshold >= 1):
            raise ComplyError(f"axis threshold: expected a number >= 1, got "
                              f"{self.axis_threshold}")
        if self.estimator == GEOMETRIC and (self.stiffness != "perpendicular"
                                            or self.axis_rule != LEGACY_AXIS_COUNT):
            raise ComplyError("the geometric estimator builds K stiff along d and counts the "
                              "axes by its own θ (G7-G8): stiffness 'paper' and axis count "
                              "'perpendicular' are for the 2016 estimators")

    def _check_ranges(self) -> None:
        if self.estimator not in ESTIMATORS:
            raise ComplyError(f"estimator: expected one of {', '.join(ESTIMATORS)}, got "
                              f"{self.estimator!r}")
        if not (math.isfinite(self.theta_threshold) and self.theta_threshold >= 1):
            raise ComplyError(f"theta threshold: expected a number >= 1, got "
                              f"{self.theta_threshold}")
        self._check_rules()
        if not (math.isfinite(self.k) and 0 < self.k <= MAX_K_N_PER_M):
            raise ComplyError(f"k: expected a stiffness in (0, {MAX_K_N_PER_M:g}] N/m, got "
                              f"{self.k}")
        v_des = self.v_des
        if v_des is not None and not (math.isfinite(v_des) and 0 < v_des <= MAX_SPEED_M_S):
            raise ComplyError(f"v_des: expected a speed in (0, {MAX_SPEED_M_S:g}] m/s, got {v_des}")
        tol = self.geometric_tolerance_deg
        if not (math.isfinite(tol) and 0 < tol <= 45):
            raise ComplyError(f"geometric tolerance: expected an angle in (0, 45] degrees, got "
                              f"{tol}")
        if isinstance(self.dof, bool) or self.dof not in DOFS:
            raise ComplyError(f"dof: expected 3 or 6, got {self.dof!r}")
        if self.dof == 6:
            if not (math.isfinite(self.k_rot) and 0 < self.k_rot <= MAX_K_ROT_N_M_PER_RAD):
                raise ComplyError(f"k_rot: expected a stiffness in (0, "
                                  f"{MAX_K_ROT_N_M_PER_RAD:g}] N·m/rad, got {self.k_rot}")
            if not (math.isfinite(self.rotational_theta_threshold)
                    and self.rotational_theta_threshold >= 1):
                raise ComplyError(f"rotational theta threshold: expected a number >= 1, got "
                                  f"{self.rotational_theta_threshold}")
            if not (math.isfinite(self.torque_threshold) and self.torque_threshold >= 0):
                raise ComplyError(f"torque threshold: expected a torque >= 0 N·m, got "
                                  f"{self.torque_threshold}")


@dataclass(frozen=True)
class Batch:
    """The demonstrations a motion is learned from, each with its Eq. 1-3 features and its
    report (:func:`learner.motion.judge_motion`), and a sentence for each one left out."""

    demos: list[Demonstration]
    features: list[DemoFeatures]
    reports: list[DemoReport]
    skipped: list[str]

    @property
    def v_mean(self) -> np.ndarray:
        """(N, 3) [m/s] v̄ of each demonstration (Eq. 1)."""
        return np.array([ft.v_mean for ft in self.features])


def usable_batch(demos: Sequence[Demonstration], settings: LearnSettings) -> Batch:
    """Eq. 1-3 for each demonstration, judged; with ``settings.skip_unusable`` one judged "no
    contact" or "no sliding" (or whose mean force is zero) is left out and named in
    ``skipped``, without it one with no contact raises :class:`LearningError`. Nothing usable
    left raises :class:`LearningError` either way; so does a 6-D learn on a recording without
    the rotation's channels (named before anything else is computed)."""
    demos = list(demos)
    if not demos:
        raise LearningError("no demonstrations to learn from")
    if settings.dof == 6:
        for demo in demos:  # before anything else: a 3-D recording is named at once
            check_rotation_channels(demo)
    used, features, reports, skipped = [], [], [], []
    for demo in demos:
        try:
            ft = demo_features(demo, settings.segmentation, settings.motion)  # may raise
        except LearningError as exc:
            if not settings.skip_unusable:
                raise
            skipped.append(f"skipped {exc}")
            continue
        report = judge_motion(demo, ft.phase, ft.motion, settings.motion)
        if report.verdict != GOOD and settings.skip_unusable:
            skipped.append(f"skipped {report.reason}")
            continue
        used.append(demo)
        features.append(ft)
        reports.append(report)
    if not used:
        raise LearningError("no usable demonstration: " + "; ".join(skipped))
    return Batch(used, features, reports, skipped)


def learned_motion(batch: Batch, settings: LearnSettings) -> LearnedMotion:
    """Eq. 4-7 over the batch, Eq. 9-12, the warnings of :mod:`learner.checks`, and for a 6-D
    learn the rotational half (:func:`learner.spec6.learn_rotational`)."""
    demos, features, s = batch.demos, batch.features, settings
    v_mean = batch.v_mean  # (N, 3)
    v_f = np.array([ft.v_f for ft in features])  # (N, 3)
    v_c = np.array([ft.v_c for ft in features])  # (N, 3)
    n = len(demos)
    if np.linalg.norm(v_f.mean(axis=0)) < 1e-12:
        raise LearningError("the demonstrations do not move along their force: no direction")
    labels = [dm.name or f"demo{i}" for i, dm in enumerate(demos)]

    compliant = has_compliant_motion(v_mean, v_c, s.min_compliance_ratio)  # Eq. 3's v_c
    if s.estimator == GEOMETRIC:  # G1-G8 of learner.geometric
        fam, geo = combine_geometric(v_mean, np.array([ft.f_mean for ft in features]), compliant,
                                     s.theta_threshold, s.k, s.geometric_tolerance_deg)
        perp = perpendicular(fam.v_c, fam.direction)  # θ⊥ reported beside the G7 θ
    else:  # Eq. 4-11
        (fam, perp), geo = _combine_2016(v_f, v_c, s, compliant), None
    d = fam.direction
    speed = float(np.mean(np.linalg.norm(v_mean, axis=1))) if s.v_des is None else float(s.v_des)
    if not speed > 0:
        raise LearningError("the demonstrations do not move in contact: speed is zero")
    source = "demonstrations" if s.v_des is None else "given"
    starts = np.array([dm.x[ft.phase.start] for dm, ft in zip(demos, features)])  # (N, 3)
    ends = np.array([dm.x[ft.phase.stop - 1] for dm, ft in zip(demos, features)])  # (N, 3)
    checks = batch_checks(
        d, speed, source, v_mean, np.array([ft.f_hat for ft in features]), fam.v_f, fam.v_c,
        starts, ends, batch.reports, [dm.label for dm in demos], fam.n_axes,
        perp.rotation[:, 1], s.min_compliance_ratio, geometric=geo, v_c_force=v_c)
    warnings = batch.skipped + checks.warnings
    rotational = None
    if s.dof == 6:
        rotational, rotation_warnings = learn_rotational(
            demos, features, s.k_rot, s.rotational_theta_threshold, s.torque_threshold)
        warnings += rotation_warnings
    return LearnedMotion(
        direction=d, speed=speed, n_compliant_axes=fam.n_axes,
        compliant_axes=fam.rotation[:, :fam.n_axes].T.copy(),
        theta=fam.theta if n > 1 else float("inf"), theta_threshold=float(s.theta_threshold),
        eigenvalues_compliant=fam.eigenvalues_compliant,
        eigenvalues_direction=fam.eigenvalues_direction,
        eigenvectors_compliant=fam.eigenvectors_compliant,
        eigenvectors_direction=fam.eigenvectors_direction,
        rotation=fam.rotation, stiffness=fam.stiffness, k=float(s.k), estimator=s.estimator,
        mean_vf=fam.mean_vf, mean_vc=fam.mean_vc, v_f=fam.v_f, v_c=fam.v_c,
        demonstrations=tuple(labels), covariance_centred=fam.centred, speed_source=source,
        segmentation=_segmentation_record(s.segmentation, s.motion),
        warnings=tuple(warnings), notes=tuple(checks.notes), rotational=rotational,
        geometric=fam.geometric,
        stiffness_rule=s.stiffness, axis_count=s.axis_rule,
        axis_ratio=perp.ratio if n > 1 else float("inf"),
        axis_threshold=float(s.axis_threshold), eigenvalues_perpendicular=perp.eigenvalues,
    )


def _combine_2016(v_f: np.ndarray, v_c: np.ndarray, s: LearnSettings,
                  compliant: bool) -> tuple[Combined, Perpendicular]:
    """Eq. 4-11 on the Eq. 2-3 vectors (N, 3) [m/s]: the 2016 family, K and the axis count by
    the rules ``s`` names (module docstring), with θ⊥ (:mod:`learner.perpendicular`)."""
    pca_f, pca_c = pca(v_f), pca(v_c)  # Eq. 4-5
    d = direction(v_f, s.estimator, pca_f)  # Eq. 6
    th = theta(pca_c.eigenvalues)  # Eq. 7
    perp = perpendicular(v_c, d)  # θ⊥ and R = [c1, c2, d]
    n = len(v_f)
    n_axes = count_axes(s.axis_rule, th if n > 1 else float("inf"), s.theta_threshold,
                        perp.ratio, s.axis_threshold, n, compliant)
    R = perp.rotation if s.stiffness == "perpendicular" else right_handed(pca_c.eigenvectors)
    K = stiffness_matrix(R, n_axes, s.k)  # Eq. 9-11 (learner.stiffness: the rule's R)
    return Combined(d, n_axes, R, K, th, pca_c.eigenvalues, pca_c.eigenvectors,
                    pca_f.eigenvalues, pca_f.eigenvectors, pca_f.mean, pca_c.mean, v_f, v_c,
                    pca_c.centred), perp


def _segmentation_record(segmentation: SegmentationConfig, motion: MotionConfig) -> dict:
    """The settings a spec records under ``segmentation``: contact detection and the motion
    rule (docs/formats.md)."""
    return {"on_threshold_n": segmentation.on_threshold_n,
            "off_threshold_n": segmentation.off,
            "min_samples": segmentation.min_samples,
            "max_gap_s": segmentation.max_gap_s,
            "use_file_mask": segmentation.use_file_mask, **motion.to_dict()}
