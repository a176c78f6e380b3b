"""A batch of demonstrations cut into phases, from the wrench and the motion only, and the checks
that keep a wrong batch from becoming a silent chain.

:func:`segment` observes every demonstration (:mod:`learner.phases.features`), fits the phase
model over the whole batch by EM with the given number of phases or the one BIC chooses
(:mod:`learner.phases.fit`), and decodes each demonstration (Viterbi). Every phase of a
demonstration is then the span of its samples from the first to the last it spent in that
phase (:meth:`DemoPhases.phase_slice`), which the single-phase learner takes as it takes a whole
demonstration.

**How many phases** (``phases="auto"``): the model is fitted for n = 1, 2, ... phases
(at most :data:`~learner.phases.fit.MAX_PHASES`) and each is scored by BIC
(:func:`learner.phases.fit.bic`), the smallest wins, among the counts that the batch agrees
with: a count n > 1 is a candidate only while at least :data:`CONSISTENT_SHARE` of the
demonstrations show its n phases in order (the check below) and, in the median demonstration,
the push turns at least :data:`MIN_PHASE_ANGLE_DEG` from each phase to the next (the mean
direction of the force over the phase's moving samples, :func:`turn_angles`): a phase is a
compliant motion along its own d. The first count that fails ends the search. BIC alone keeps
adding phases on a task taught from both sides of a fixture: the force and the motion of a
slide differ in sign across from one side to the other, one Gaussian per state fits that
poorly, and a model with more phases spends them on the sides, one after the other, through
which every demonstration then passes with the same push (docs/method.md has the
measurement).

**Bad input**, each a plain sentence naming the demonstration, in the segmentation's
``warnings`` (and so in the chain spec's):

- *fewer demonstrations than phases*: every phase is still learned, but from fewer
  demonstrations than there are phases; nothing then confirms that a phase seen in one
  demonstration is a phase of the task (teach more);
- *a demonstration missing a phase* and *phases in another order*: each demonstration is decoded
  a second time with a model that may visit the phases in any order (the fitted emissions, a
  transition matrix that allows every jump with probability :data:`ANY_ORDER_EPSILON`); the
  phases it visits for at least :data:`MIN_PHASE_SAMPLES` in a row must be 1, 2, ..., n, and its
  push must turn at least :data:`MIN_PHASE_ANGLE_DEG` from each to the next (a model told to
  find two phases in demonstrations of one finds them anyway, a slide and its rest: the turn
  tells). A demonstration that misses a phase or visits them in another order is **left out** of
  the chain (named, with what was found), and the model is fitted again without it. A batch
  with none left is a :class:`~learner.errors.LearningError`;
- a demonstration with no in-contact run: a ``LearningError`` naming it, or with
  ``skip_unusable`` left out and named, as the single-phase learner does.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from ..demonstration import Demonstration
from ..errors import LearningError
from .features import FeatureConfig, observations, speed_scale
from .fit import MAX_PHASES, STILL_SPEED, bic, decode, fit_model
from .model import PhaseModel

#: A phase counts as visited when a demonstration stays in it this many samples in a row
#: (0.1 s at 100 Hz: less is a landing's jolt, not a compliant motion)
MIN_PHASE_SAMPLES = 10
ANY_ORDER_EPSILON = 1e-4  # the any-order decoding's probability of each jump
#: ``"auto"``: a count of phases is a candidate only while at least this share of the batch
#: shows its phases in order (module docstring)
CONSISTENT_SHARE = 0.75
#: ``"auto"``: consecutive phases push in directions at least this far apart [deg] (a phase is
#: a compliant motion along its own d: a slide down either side of a trough is one phase)
MIN_PHASE_ANGLE_DEG = 45.0


@dataclass(frozen=True, eq=False)
class DemoPhases:
    """One demonstration decoded: its in-contact samples ``idx`` (n,) and the state and phase
    of each."""

    demo: Demonstration
    idx: np.ndarray
    states: np.ndarray
    phases: np.ndarray

    def phase_slice(self, j: int) -> slice | None:
        """The demonstration's samples from its first to its last in phase ``j`` (stop
        exclusive), or None when it has none."""
        where = self.idx[self.phases == j]
        return None if where.size == 0 else slice(int(where[0]), int(where[-1]) + 1)

    def labels(self) -> np.ndarray:
        """(N,) int: the phase of every sample, -1 where the tool was not in contact."""
        out = np.full(self.demo.n_samples, -1, dtype=int)
        out[self.idx] = self.phases
        return out


@dataclass(frozen=True, eq=False)
class Segmentation:
    """A batch cut into phases: the model, the demonstrations kept, decoded, and what was left
    out and why (``warnings``); ``bic`` per candidate count when BIC chose it (else None)."""

    model: PhaseModel
    demos: tuple[DemoPhases, ...]
    warnings: tuple[str, ...]
    bic: dict[int, float] | None

    @property
    def n_phases(self) -> int:
        return self.model.n_phases


def decode_demo(model: PhaseModel, demo: Demonstration) -> np.ndarray:
    """(N,) int: the phase of every sample of ``demo`` decoded with ``model`` (Viterbi), -1
    where the tool was not in contact; a demonstration the segmentation left out too."""
    idx, obs = observations(demo, model.v_scale, model.features)
    out = np.full(demo.n_samples, -1, dtype=int)
    if idx.size:
        out[idx] = model.phase_of_state[decode(model, obs)[0]]
    return out


def visited_phases(phases: np.ndarray, min_samples: int = MIN_PHASE_SAMPLES) -> list[int]:
    """The phases a decoded sequence visits, in order, each run of at least ``min_samples``
    (shorter runs dropped, then equal neighbours merged)."""
    edges = np.flatnonzero(np.diff(phases)) + 1
    runs = zip(np.r_[0, edges], np.r_[edges, phases.size])
    out: list[int] = []
    for a, b in runs:
        if b - a >= min_samples and (not out or out[-1] != phases[a]):
            out.append(int(phases[a]))
    return out


def any_order(model: PhaseModel) -> PhaseModel:
    """``model`` with every jump between states allowed (module docstring)."""
    T = model.transmat + ANY_ORDER_EPSILON
    start = np.full(model.n_states, 1.0)
    return replace(model, transmat=T / T.sum(axis=1, keepdims=True), startprob=start / start.sum())


def order_problem(model: PhaseModel, obs: np.ndarray) -> str | None:
    """What is wrong with one demonstration's phases, or None: a phase missing, the phases in
    another order, or a push that does not turn from one phase to the next (a phase is a new
    compliant motion: at least :data:`MIN_PHASE_ANGLE_DEG`, :func:`turn_angles`)."""
    visited = visited_phases(model.phase_of_state[decode(any_order(model), obs)[0]])
    want = list(range(model.n_phases))
    named = ", ".join(str(j + 1) for j in visited) or "none"
    missing = [j + 1 for j in want if j not in visited]
    if missing:
        return (f"no phase {', '.join(map(str, missing))} found (its wrench and motion visit "
                f"phases {named} of {model.n_phases})")
    if visited != want:
        return f"its phases come in the order {named}, not 1..{model.n_phases} as the others'"
    turns = turn_angles(model, obs)
    low = [j for j, a in enumerate(turns) if not a >= MIN_PHASE_ANGLE_DEG]
    if low:
        j = low[0]
        return (f"its push turns only {np.nan_to_num(turns[j]):.0f}° from phase {j + 1} to "
                f"{j + 2} (a new phase pushes at least {MIN_PHASE_ANGLE_DEG:g}° away): no phase "
                f"{j + 2} of its own")
    return None


def _observed(demos, features, skip_unusable):
    v_scale = speed_scale(demos, features)
    kept, warnings = [], []
    for demo in demos:
        idx, obs = observations(demo, v_scale, features)
        if idx.size == 0:
            why = f"{demo.label}: no in-contact phase (|f| never above " \
                  f"{features.segmentation.on_threshold_n:g} N for " \
                  f"{features.segmentation.min_samples} samples)"
            if not skip_unusable:
                raise LearningError(why)
            warnings.append(f"skipped {why}")
            continue
        kept.append((demo, idx, obs))
    if not kept:
        raise LearningError("no usable demonstration: " + "; ".join(warnings))
    return kept, v_scale, warnings


def turn_angles(model: PhaseModel, obs: np.ndarray) -> np.ndarray:
    """(n_phases - 1,) [deg]: how far one demonstration's push turns from each phase to the
    next: the angle between the mean force directions of its moving samples (moving: faster
    than :data:`~learner.phases.fit.STILL_SPEED` of the speed scale) in the two phases, decoded
    with ``model``; NaN where it has no moving sample in one of them."""
    phases = model.phase_of_state[decode(model, obs)[0]]
    moving = np.linalg.norm(obs[:, 3:], axis=1) >= STILL_SPEED
    sums = np.zeros((model.n_phases, 3))
    np.add.at(sums, phases[moving], obs[moving, :3])
    norm = np.linalg.norm(sums, axis=1)
    cos = np.full(model.n_phases - 1, np.nan)
    ok = (norm[1:] > 0) & (norm[:-1] > 0)
    cos[ok] = np.sum(sums[1:][ok] * sums[:-1][ok], axis=1) / (norm[1:][ok] * norm[:-1][ok])
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def _distinct(model: PhaseModel, obs: Sequence[np.ndarray]) -> bool:
    """Whether, in the median demonstration, the push turns at least
    :data:`MIN_PHASE_ANGLE_DEG` from every phase to the next."""
    angles = np.array([turn_angles(model, o) for o in obs])  # (n_demos, n - 1)
    with np.errstate(all="ignore"):
        median = np.nanmedian(angles, axis=0)
    return bool(np.all(np.nan_to_num(median, nan=0.0) >= MIN_PHASE_ANGLE_DEG))


def _fit(kept, phases, v_scale: float, features: FeatureConfig
         ) -> tuple[PhaseModel, dict[int, float] | None]:
    """The model of ``phases`` phases, or the one ``"auto"`` chooses and every candidate's BIC
    (module docstring)."""
    obs = [o for _, _, o in kept]
    if phases != "auto":
        return fit_model(obs, int(phases), v_scale, features), None
    n_obs = sum(len(o) for o in obs)
    models, scores = {}, {}
    for n in range(1, MAX_PHASES + 1):
        if n_obs < 4 * n * len(obs[0][0]):  # fewer samples than the model has numbers to fit
            break
        model = fit_model(obs, n, v_scale, features)
        if n > 1:
            agree = sum(order_problem(model, o) is None for o in obs) / len(obs)
            if agree < CONSISTENT_SHARE or not _distinct(model, obs):
                break
        models[n], scores[n] = model, bic(model, n_obs)
    best = min(scores, key=scores.get)
    return models[best], scores


def segment(demos: Sequence[Demonstration], phases: int | str = "auto",
            features: FeatureConfig = FeatureConfig(), skip_unusable: bool = False
            ) -> Segmentation:
    """Cut ``demos`` into ``phases`` phases (an integer >= 1, or ``"auto"``: BIC over 1 ..
    :data:`~learner.phases.fit.MAX_PHASES`), module docstring."""
    kept, v_scale, warnings = _observed(list(demos), features, skip_unusable)
    model, scores = _fit(kept, phases, v_scale, features)
    if model.n_phases > 1:
        problems = [(d, order_problem(model, o)) for d, _, o in kept]
        bad = {id(d) for d, why in problems if why}
        warnings += [f"{d.label}: {why}: left out of the chain" for d, why in problems if why]
        if bad:
            kept = [k for k in kept if id(k[0]) not in bad]
            if not kept:
                raise LearningError("no demonstration shows the phases in one order: "
                                    + "; ".join(w for w in warnings))
            model = fit_model([o for _, _, o in kept], model.n_phases, v_scale, features)
    if model.n_phases > len(kept):
        names = ", ".join(d.label for d, _, _ in kept)
        warnings.append(f"{model.n_phases} phases from {len(kept)} demonstration"
                        f"{'s' if len(kept) != 1 else ''} ({names}): fewer demonstrations than "
                        "phases, so nothing confirms that a phase seen in one of them is a phase "
                        f"of the task; teach at least {model.n_phases}")
    decoded = []
    for demo, idx, obs in kept:
        states = decode(model, obs)[0]
        decoded.append(DemoPhases(demo, idx, states, model.phase_of_state[states]))
    return Segmentation(model, tuple(decoded), tuple(warnings), scores)


__all__ = ["DemoPhases", "Segmentation", "segment", "decode_demo", "visited_phases",
           "order_problem", "turn_angles", "MIN_PHASE_SAMPLES", "MIN_PHASE_ANGLE_DEG"]
