"""``learner.learn_phases``: a multi-phase task learned from its demonstrations (issue 21).

The batch is cut into phases from the wrench and the motion only (:func:`learner.phases.segment.
segment`: the phase model fitted by EM, the number of phases given or chosen by BIC, bad
demonstrations left out and named); every phase is then learned by the single-phase learner,
:func:`learner.learn`, from the phase's span of every demonstration that shows it (its own d,
v_des, compliant axes, K and warnings, and every setting a single learn takes); each phase's end
is the learned transition rule (:mod:`learner.phases.transition`). A batch of one phase gives
exactly what ``learner.learn`` gives on it: today's spec.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Sequence

import numpy as np

from ..demonstration import Demonstration
from ..errors import ComplyError
from ..phases.features import FeatureConfig, observations
from ..phases.segment import DemoPhases, Segmentation, segment
from ..phases.transition import DEFAULT_DWELL_S, DEFAULT_PROBABILITY, learned_transitions
from ..segmentation import SegmentationConfig
from .chain_json import ChainPhase, LearnedChain
from .learning import learn
from .spec_json import LearnedSpec

MAX_PHASES_GIVEN = 8


def check_phases(phases) -> int | str:
    """``phases``: ``"auto"`` or an integer from 1 to :data:`MAX_PHASES_GIVEN` (``"2"`` from a
    command line too); else one line."""
    if isinstance(phases, str) and phases.strip().lower() == "auto":
        return "auto"
    try:
        n = int(str(phases).strip()) if not isinstance(phases, bool) else None
    except ValueError:
        n = None
    if n is None or str(n) != str(phases).strip() or not 1 <= n <= MAX_PHASES_GIVEN:
        raise ComplyError(f"phases: expected auto or an integer from 1 to {MAX_PHASES_GIVEN}, "
                          f"got {phases!r}")
    return n


def phase_demo(dp: DemoPhases, j: int) -> Demonstration | None:
    """Phase ``j``'s span of one demonstration as a demonstration of its own (every channel
    cut alike; no contact column: the single-phase learner finds contact from the force), or
    None when it has none."""
    sl = dp.phase_slice(j)
    if sl is None:
        return None
    d = dp.demo
    channels = {k: np.asarray(v)[sl] for k, v in d.channels.items()}
    meta = {"source": d.meta.get("source", ""), "phase": j + 1}
    return Demonstration(d.t[sl], d.x[sl], d.f[sl], None, channels, d.name, meta)


def _transitions(seg: Segmentation, probability: float, dwell_s: float):
    decoded = []
    for dp in seg.demos:
        _, obs = observations(dp.demo, seg.model.v_scale, seg.model.features)
        decoded.append((np.asarray(dp.demo.t)[dp.idx], obs, dp.phases))
    return learned_transitions(seg.model, decoded, probability, dwell_s)


def segmentation_features(learn_kwargs: dict) -> FeatureConfig:
    """The segmentation's contact rule from a learn's ``force_threshold`` or ``segmentation``
    (never a file's contact column)."""
    seg_config = learn_kwargs.get("segmentation") or SegmentationConfig()
    if learn_kwargs.get("force_threshold") is not None and learn_kwargs.get("segmentation") is None:
        seg_config = SegmentationConfig(on_threshold_n=float(learn_kwargs["force_threshold"]))
    return FeatureConfig(replace(seg_config, use_file_mask=False))


def learn_phases(demos: Sequence[Demonstration], phases: int | str = "auto",
                 probability: float = DEFAULT_PROBABILITY, dwell_s: float = DEFAULT_DWELL_S,
                 **learn_kwargs) -> LearnedSpec | LearnedChain:
    """A multi-phase spec of ``demos`` (module docstring): ``phases`` ``"auto"`` (BIC) or a
    count; ``probability`` and ``dwell_s`` [s] the transition rule's; every other keyword is
    :func:`learner.learn`'s and goes to every phase's learn (``force_threshold`` and
    ``segmentation`` also set the segmentation's contact rule). One phase: ``learn(demos)``."""
    n = check_phases(phases)
    demos = list(demos)
    if n == 1:
        return learn(demos, **learn_kwargs)
    seg = segment(demos, n, segmentation_features(learn_kwargs),
                  bool(learn_kwargs.get("skip_unusable", False)))
    return chain_of(seg, demos, n, probability, dwell_s, **learn_kwargs)


def chain_of(seg: Segmentation, demos: Sequence[Demonstration], requested: int | str,
             probability: float = DEFAULT_PROBABILITY, dwell_s: float = DEFAULT_DWELL_S,
             **learn_kwargs) -> LearnedSpec | LearnedChain:
    """The spec of a segmented batch (:func:`learn_phases` after :func:`learner.phases.segment.
    segment`): one phase, ``learn(demos)``; more, each phase learned and its transition."""
    if seg.n_phases == 1:
        return learn(list(demos), **learn_kwargs)
    specs = []
    for j in range(seg.n_phases):
        batch = [d for d in (phase_demo(dp, j) for dp in seg.demos) if d is not None]
        specs.append(learn(batch, **learn_kwargs))
    transitions = _transitions(seg, probability, dwell_s)
    selection = {"chosen_by": "bic" if requested == "auto" else "given",
                 "bic": None if seg.bic is None else {str(k): v for k, v in seg.bic.items()}}
    return LearnedChain(tuple(ChainPhase(s, t) for s, t in zip(specs, transitions)), seg.model,
                        tuple(dp.demo.name or dp.demo.label for dp in seg.demos),
                        seg.warnings, selection).validate("learned chain")


__all__ = ["learn_phases", "chain_of", "check_phases", "phase_demo", "segmentation_features",
           "MAX_PHASES_GIVEN"]
