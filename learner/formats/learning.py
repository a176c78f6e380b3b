"""``learner.learn``: the method (:mod:`learner.spec`) on demonstrations checked for unit
mistakes (:mod:`learner.formats.plausibility`), giving a :class:`LearnedSpec` that writes and
reads its JSON (:mod:`learner.formats.spec_json`)."""

from __future__ import annotations

from typing import Sequence

from ..combine import DEFAULT_ESTIMATOR, DEFAULT_MIN_COMPLIANCE_RATIO
from ..demonstration import Demonstration
from ..geometric import DEFAULT_TOLERANCE_DEG as GEOMETRIC_TOLERANCE_DEG
from ..motion import MotionConfig
from ..segmentation import SegmentationConfig
from ..spec import (DEFAULT_DOF, DEFAULT_THETA_THRESHOLD, LearnSettings, learned_motion,
                    usable_batch)
from ..perpendicular import DEFAULT_AXIS_THRESHOLD
from ..spec6 import DEFAULT_K_ROT, DEFAULT_ROTATIONAL_THETA_THRESHOLD, DEFAULT_TORQUE_THRESHOLD
from ..stiffness import DEFAULT_K, DEFAULT_STIFFNESS_RULE
from .plausibility import check_batch
from .spec_json import LearnedSpec


def learn(demos: Sequence[Demonstration], estimator: str = DEFAULT_ESTIMATOR,
          theta_threshold: float = DEFAULT_THETA_THRESHOLD, k: float = DEFAULT_K,
          v_des: float | None = None, force_threshold: float | None = None,
          segmentation: SegmentationConfig | None = None,
          min_compliance_ratio: float = DEFAULT_MIN_COMPLIANCE_RATIO,
          allow_implausible: bool = False, motion: MotionConfig | None = None,
          skip_unusable: bool = False, dof: int = DEFAULT_DOF, k_rot: float = DEFAULT_K_ROT,
          rotational_theta_threshold: float = DEFAULT_ROTATIONAL_THETA_THRESHOLD,
          torque_threshold: float = DEFAULT_TORQUE_THRESHOLD,
          geometric_tolerance_deg: float = GEOMETRIC_TOLERANCE_DEG,
          stiffness: str = DEFAULT_STIFFNESS_RULE, axis_count: str | None = None,
          axis_threshold: float = DEFAULT_AXIS_THRESHOLD) -> LearnedSpec:
    """Learn a :class:`LearnedSpec` from demonstrations (Eq. 1-7, 9-12).

    ``stiffness`` (:data:`learner.stiffness.STIFFNESS_RULES`): ``perpendicular`` (the default: d
    stiff, the compliant axes perpendicular to it) or ``paper`` (Eq. 9-11 as printed).
    ``axis_count`` (:data:`learner.perpendicular.AXIS_COUNTS`): ``perpendicular`` (θ⊥ against
    ``axis_threshold``, the default of the 2016 estimators) or ``theta`` (Eq. 7's θ against
    ``theta_threshold``; the geometric estimator's own θ, its only rule); θ is computed and
    reported either way.

    ``dof=6`` learns the rotational half too (:mod:`learner.spec6`: ``k_rot`` [N·m/rad],
    ``rotational_theta_threshold``, ``torque_threshold`` [N·m]); every demonstration then needs
    the channels ``quat_tool`` and ``torque_tip`` (else a :class:`LearningError` naming it).
    ``estimator="geometric"`` is the 2017 family (:mod:`learner.geometric`, δ =
    ``geometric_tolerance_deg``); its spec carries the intersection's figures in ``geometric``.

    ``force_threshold`` [N] is a shortcut for ``SegmentationConfig(on_threshold_n=...)``;
    ``motion`` chooses the moving samples (:mod:`learner.motion`; the default rule unless given).
    Each demonstration is judged (:func:`learner.motion.judge`). With ``skip_unusable``
    one judged "no contact" or "no sliding" (or whose mean force is zero) is left out and named in
    ``warnings``; without it (the default) one with no contact raises :class:`LearningError`, as
    before, and one with too little motion is learned from with a warning. Nothing usable left
    raises :class:`LearningError` either way. Demonstrations implausible for a hand-guided motion
    (positions in mm, time in ms: :mod:`learner.formats.plausibility`) raise
    :class:`~learner.errors.ImplausibleError` unless ``allow_implausible``.
    """
    settings = LearnSettings.checked(
        force_threshold=force_threshold, segmentation=segmentation, motion=motion,
        estimator=estimator, theta_threshold=theta_threshold, k=k, v_des=v_des,
        min_compliance_ratio=min_compliance_ratio, skip_unusable=skip_unusable, dof=dof,
        k_rot=k_rot, rotational_theta_threshold=rotational_theta_threshold,
        torque_threshold=torque_threshold, geometric_tolerance_deg=geometric_tolerance_deg,
        stiffness=stiffness, axis_count=axis_count, axis_threshold=axis_threshold)
    batch = usable_batch(demos, settings)  # Eq. 1-3 per demonstration
    if not allow_implausible:
        check_batch(batch)  # mm for m, ms for s
    return LearnedSpec.of(learned_motion(batch, settings))  # Eq. 4-12
