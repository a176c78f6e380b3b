"""The learned motion: :class:`LearnedSpec`, :func:`learn`, and its JSON file.

:func:`learn` runs the whole method: Eq. 1-3 per demonstration (:mod:`learner.single`), Eq. 4-7
over the batch (:mod:`learner.combine`), Eq. 9-11 for the stiffness (:mod:`learner.stiffness`) and
the desired speed of Eq. 12, v_des = 1/N Σ |v̄_i| unless given.

The velocities come from the part of each in-contact phase where the tool moves
(:mod:`learner.motion`), and :mod:`learner.checks` adds a plain sentence to ``warnings`` for
everything in the data that makes the spec doubtful (empty when nothing is wrong).

The JSON file (``comply learn --json``) holds every field of the dataclass; vectors are lists,
matrices lists of rows, ``theta`` is ``null`` when it is infinite (λ_c,2 = 0) or undefined.

**6-D** (``learn(..., dof=6)``, beyond the paper): the spec also carries a rotational half
(:class:`learner.spec6.RotationalSpec`, the same reasoning applied to the tool's rotation and the
torque about its tip) in ``rotational``; its JSON gains ``"dof": 6`` and the rotational keys
(``rotational_stiffness``, ``n_rotational_compliant_axes``, ...). A 3-D spec (``rotational``
None, ``dof`` 3) writes exactly the JSON it always did, with no ``dof`` key; a file without one
reads as 3-D.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from . import __version__
from .checks import batch_warnings
from .combine import (DEFAULT_ESTIMATOR, DEFAULT_MIN_COMPLIANCE_RATIO, ESTIMATORS,
                      count_compliant_axes, direction, has_compliant_motion, pca, theta)
from .demonstration import Demonstration
from .errors import ComplyError, FileFormatError, LearningError
from .files import atomic_write, read_json
from .limits import DEFAULT_LIMITS, Limits
from .plausibility import check_demonstrations
from .motion import GOOD, NO_SLIDING, DemoReport, MotionConfig, judge_motion
from .segmentation import SegmentationConfig
from .single import DemoFeatures, demo_features
from .spec6 import (DEFAULT_K_ROT, DEFAULT_ROTATIONAL_THETA_THRESHOLD, DEFAULT_TORQUE_THRESHOLD,
                    MAX_K_ROT_N_M_PER_RAD, RotationalSpec, check_rotation_channels,
                    learn_rotational)
from .stiffness import DEFAULT_K, right_handed, stiffness_matrix
from .validation import (MAX_K_N_PER_M, MAX_SPEED_M_S, dof_of, rotational_kwargs, spec_kwargs,
                         validate_rotational, validate_spec)

SPEC_FORMAT = "comply-spec"
SPEC_FORMAT_VERSION = 1
DEFAULT_THETA_THRESHOLD = 8.4  # the paper's Fig. 5
#: ``learn(dof=...)``: 3, the paper's translation (the default), or 6, with rotation.
DOFS = (3, 6)
DEFAULT_DOF = 3


@dataclass(frozen=True)
class LearnedSpec:
    """A learned compliant motion, everything in the world frame.

    direction (3,) unit d (Eq. 6); speed v_des [m/s] (Eq. 12); compliant_axes (n, 3) unit rows;
    rotation R (3, 3) columns = eigenvectors of Σ_c, right-handed (Eq. 9); stiffness K (3, 3)
    [N/m] (Eq. 9-11); eigenvalues_* (3,) largest first [(m/s)²]; v_f, v_c (N, 3) [m/s] per
    demonstration (Eq. 2-3); warnings: plain sentences, empty when nothing is doubtful
    (:mod:`learner.checks`).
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

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"format": SPEC_FORMAT, "format_version": SPEC_FORMAT_VERSION}
        if self.rotational is not None:
            out["dof"] = 6
        plain = asdict(replace(self, rotational=None))
        del plain["rotational"]
        for key, value in plain.items():
            if isinstance(value, np.ndarray):
                value = value.tolist()
            elif isinstance(value, tuple):
                value = list(value)
            out[key] = value
        if self.rotational is not None:
            out.update(self.rotational.to_dict())
        out["theta"] = self.theta if math.isfinite(self.theta) else None
        out["n_demonstrations"] = self.n_demonstrations
        out["units"] = {"speed": "m/s", "stiffness": "N/m", "k": "N/m", "v_f": "m/s",
                        "v_c": "m/s", "eigenvalues": "(m/s)^2"}
        if self.rotational is not None:
            out["units"].update({"rotational_speed": "rad/s", "rotational_stiffness": "N m/rad",
                                 "k_rot": "N m/rad", "omega_f": "rad/s", "omega_c": "rad/s",
                                 "eigenvalues_rotational": "(rad/s)^2",
                                 "torque_threshold": "N m", "turn_deg": "deg"})
            out["frame"] = "world; torques about the tool tip"
            return out
        out["frame"] = "world"
        return out

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "spec") -> "LearnedSpec":
        """A spec from its JSON object, every key's type and value checked
        (:mod:`learner.validation`); ``source`` names it in the one-line error."""
        kwargs = spec_kwargs(data, source, (f.name for f in fields(cls)))
        if data.get("format", SPEC_FORMAT) != SPEC_FORMAT:
            raise FileFormatError(f"{source}: format: expected {SPEC_FORMAT!r}")
        version = data.get("format_version", SPEC_FORMAT_VERSION)
        if isinstance(version, bool) or not isinstance(version, int) or version < 1:
            raise FileFormatError(f"{source}: format_version: expected an integer >= 1")
        if version > SPEC_FORMAT_VERSION:
            raise FileFormatError(f"{source}: format_version {version} is newer than this Comply "
                                  f"reads ({SPEC_FORMAT_VERSION}); upgrade Comply")
        norm = float(np.linalg.norm(kwargs["direction"]))
        if 0.99 < norm < 1.01 and abs(norm - 1) > 1e-12:
            kwargs["direction"] = kwargs["direction"] / norm
        eye = np.eye(3)
        kwargs.setdefault("theta_threshold", DEFAULT_THETA_THRESHOLD)
        kwargs.setdefault("estimator", DEFAULT_ESTIMATOR)
        kwargs.setdefault("comply_version", "unknown")
        for key in ("compliant_axes", "v_f", "v_c"):
            kwargs.setdefault(key, np.zeros((0, 3)))
        kwargs["warnings"] = tuple(kwargs.get("warnings", ()))
        for key in ("rotation", "eigenvectors_compliant", "eigenvectors_direction"):
            kwargs.setdefault(key, eye)
        for key in ("eigenvalues_compliant", "eigenvalues_direction", "mean_vf", "mean_vc"):
            kwargs.setdefault(key, np.zeros(3))
        kwargs.setdefault("demonstrations", ())
        if dof_of(data, source) == 6:
            kwargs["rotational"] = RotationalSpec(**rotational_kwargs(data, source))
        return cls(**kwargs).validate(source)

    def validate(self, source: str = "spec") -> "LearnedSpec":
        """Refuse out-of-range values (:func:`learner.validation.validate_spec`: speed, k, K
        symmetric PSD and not zero along d, integer axis count...; and
        :func:`~learner.validation.validate_rotational` for a 6-D spec); returns the spec."""
        validate_spec(self, source)
        if self.rotational is not None:
            validate_rotational(self.rotational, source)
        return self



def save_spec(spec: LearnedSpec, path: str | Path) -> None:
    """Write ``spec`` as JSON to ``path`` (atomically: a crash leaves the old file)."""
    atomic_write(path, (spec.to_json() + "\n").encode())


def load_spec(path: str | Path, limits: Limits = DEFAULT_LIMITS,
              label: str | None = None) -> LearnedSpec:
    """Read a spec JSON file, validated; :class:`FileFormatError` naming the file (``label``,
    default the path) and the key on any problem."""
    label = str(path) if label is None else label
    data = read_json(path, "a learned spec (JSON)", label, limits)
    return LearnedSpec.from_dict(data, source=label)


def learn(demos: Sequence[Demonstration], estimator: str = DEFAULT_ESTIMATOR,
          theta_threshold: float = DEFAULT_THETA_THRESHOLD, k: float = DEFAULT_K,
          v_des: float | None = None, force_threshold: float | None = None,
          segmentation: SegmentationConfig | None = None,
          min_compliance_ratio: float = DEFAULT_MIN_COMPLIANCE_RATIO,
          allow_implausible: bool = False, motion: MotionConfig | None = None,
          skip_unusable: bool = False, dof: int = DEFAULT_DOF, k_rot: float = DEFAULT_K_ROT,
          rotational_theta_threshold: float = DEFAULT_ROTATIONAL_THETA_THRESHOLD,
          torque_threshold: float = DEFAULT_TORQUE_THRESHOLD) -> LearnedSpec:
    """Learn a :class:`LearnedSpec` from demonstrations (Eq. 1-7, 9-12).

    ``dof=6`` learns the rotational half too (:mod:`learner.spec6`: ``k_rot`` [N·m/rad],
    ``rotational_theta_threshold``, ``torque_threshold`` [N·m]); every demonstration then needs
    the channels ``quat_tool`` and ``torque_tip`` (else a :class:`LearningError` naming it).

    ``force_threshold`` [N] is a shortcut for ``SegmentationConfig(on_threshold_n=...)``;
    ``motion`` chooses the moving samples (:mod:`learner.motion`; the default rule unless given).
    Each demonstration is judged (:func:`learner.motion.judge`). With ``skip_unusable``
    one judged "no contact" or "no sliding" (or whose mean force is zero) is left out and named in
    ``warnings``; without it (the default) one with no contact raises :class:`LearningError`, as
    before, and one with too little motion is learned from with a warning. Nothing usable left
    raises :class:`LearningError` either way. Demonstrations implausible for a hand-guided motion
    (positions in mm, time in ms: :mod:`learner.plausibility`) raise
    :class:`~learner.errors.ImplausibleError` unless ``allow_implausible``.
    """
    if estimator not in ESTIMATORS:
        raise ComplyError(f"estimator: expected one of {', '.join(ESTIMATORS)}, got {estimator!r}")
    if not (math.isfinite(theta_threshold) and theta_threshold >= 1):
        raise ComplyError(f"theta threshold: expected a number >= 1, got {theta_threshold}")
    if not (math.isfinite(k) and 0 < k <= MAX_K_N_PER_M):
        raise ComplyError(f"k: expected a stiffness in (0, {MAX_K_N_PER_M:g}] N/m, got {k}")
    if v_des is not None and not (math.isfinite(v_des) and 0 < v_des <= MAX_SPEED_M_S):
        raise ComplyError(f"v_des: expected a speed in (0, {MAX_SPEED_M_S:g}] m/s, got {v_des}")
    if isinstance(dof, bool) or dof not in DOFS:
        raise ComplyError(f"dof: expected 3 or 6, got {dof!r}")
    if dof == 6:
        if not (math.isfinite(k_rot) and 0 < k_rot <= MAX_K_ROT_N_M_PER_RAD):
            raise ComplyError(f"k_rot: expected a stiffness in (0, {MAX_K_ROT_N_M_PER_RAD:g}] "
                              f"N·m/rad, got {k_rot}")
        if not (math.isfinite(rotational_theta_threshold) and rotational_theta_threshold >= 1):
            raise ComplyError(f"rotational theta threshold: expected a number >= 1, got "
                              f"{rotational_theta_threshold}")
        if not (math.isfinite(torque_threshold) and torque_threshold >= 0):
            raise ComplyError(f"torque threshold: expected a torque >= 0 N·m, got "
                              f"{torque_threshold}")
    if segmentation is None:
        segmentation = (SegmentationConfig() if force_threshold is None
                        else SegmentationConfig(on_threshold_n=float(force_threshold)))
    motion = MotionConfig() if motion is None else motion
    demos = list(demos)
    if not demos:
        raise LearningError("no demonstrations to learn from")
    if dof == 6:
        for demo in demos:  # before anything else: a 3-D recording is named at once
            check_rotation_channels(demo)
    demos, features, reports, skipped = _usable(demos, segmentation, motion, skip_unusable)
    v_mean = np.array([ft.v_mean for ft in features])  # (N, 3)
    if not allow_implausible:  # learner.plausibility: mm for m, ms for s
        # one demonstration judged "no sliding" among sliding ones is slow because the tool
        # barely moved, not because of its units: it gets the warning of learner.checks instead
        # of the speed bounds; a unit mistake makes every demonstration slow
        all_still = all(r.verdict == NO_SLIDING for r in reports)
        speeds = [None if r.verdict == NO_SLIDING and not all_still else float(np.linalg.norm(v))
                  for r, v in zip(reports, v_mean)]
        check_demonstrations(demos, speeds=speeds)
    v_f = np.array([ft.v_f for ft in features])  # (N, 3)
    v_c = np.array([ft.v_c for ft in features])  # (N, 3)
    n = len(demos)
    if np.linalg.norm(v_f.mean(axis=0)) < 1e-12:
        raise LearningError("the demonstrations do not move along their force: no direction")
    labels = [dm.name or f"demo{i}" for i, dm in enumerate(demos)]

    pca_f, pca_c = pca(v_f), pca(v_c)  # Eq. 4-5
    d = direction(v_f, estimator, pca_f)  # Eq. 6
    th = theta(pca_c.eigenvalues)  # Eq. 7
    compliant = has_compliant_motion(v_mean, v_c, min_compliance_ratio)
    n_axes = count_compliant_axes(th, theta_threshold, n, compliant)
    R = right_handed(pca_c.eigenvectors)  # Eq. 9
    K = stiffness_matrix(R, n_axes, k)  # Eq. 10-11
    speed = float(np.mean(np.linalg.norm(v_mean, axis=1))) if v_des is None else float(v_des)
    if not speed > 0:
        raise LearningError("the demonstrations do not move in contact: speed is zero")
    starts = np.array([dm.x[ft.phase.start] for dm, ft in zip(demos, features)])  # (N, 3)
    ends = np.array([dm.x[ft.phase.stop - 1] for dm, ft in zip(demos, features)])  # (N, 3)
    warnings = skipped + batch_warnings(
        d, speed, "demonstrations" if v_des is None else "given", v_mean,
        np.array([ft.f_hat for ft in features]), v_f, v_c, starts, ends, reports,
        [dm.label for dm in demos], min_compliance_ratio)
    rotational = None
    if dof == 6:
        rotational, rotation_warnings = learn_rotational(
            demos, features, k_rot, rotational_theta_threshold, torque_threshold)
        warnings += rotation_warnings
    return LearnedSpec(
        direction=d, speed=speed, n_compliant_axes=n_axes, compliant_axes=R[:, :n_axes].T.copy(),
        theta=th if n > 1 else float("inf"), theta_threshold=float(theta_threshold),
        eigenvalues_compliant=pca_c.eigenvalues, eigenvalues_direction=pca_f.eigenvalues,
        eigenvectors_compliant=pca_c.eigenvectors, eigenvectors_direction=pca_f.eigenvectors,
        rotation=R, stiffness=K, k=float(k), estimator=estimator,
        mean_vf=pca_f.mean, mean_vc=pca_c.mean, v_f=v_f, v_c=v_c,
        demonstrations=tuple(labels),
        covariance_centred=pca_c.centred,
        speed_source="demonstrations" if v_des is None else "given",
        segmentation={"on_threshold_n": segmentation.on_threshold_n,
                      "off_threshold_n": segmentation.off,
                      "min_samples": segmentation.min_samples,
                      "max_gap_s": segmentation.max_gap_s,
                      "use_file_mask": segmentation.use_file_mask, **motion.to_dict()},
        warnings=tuple(warnings), rotational=rotational,
    )


def _usable(demos: list[Demonstration], segmentation: SegmentationConfig, motion: MotionConfig,
            skip_unusable: bool) -> tuple[list[Demonstration], list[DemoFeatures],
                                          list[DemoReport], list[str]]:
    """The demonstrations to learn from, their Eq. 1-3 features and reports, and a sentence for
    each one skipped (see :func:`learn`)."""
    used, features, reports, skipped = [], [], [], []
    for demo in demos:
        try:
            ft = demo_features(demo, segmentation, motion)  # no contact, or no force: raises
        except LearningError as exc:
            if not skip_unusable:
                raise
            skipped.append(f"skipped {exc}")
            continue
        report = judge_motion(demo, ft.phase, ft.motion, motion)
        if report.verdict != GOOD and skip_unusable:
            skipped.append(f"skipped {report.reason}")
            continue
        used.append(demo)
        features.append(ft)
        reports.append(report)
    if not used:
        raise LearningError("no usable demonstration: " + "; ".join(skipped))
    return used, features, reports, skipped
