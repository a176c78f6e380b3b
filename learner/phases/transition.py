"""How a replay knows one phase has ended: the learned transition rule, and the forward
algorithm run online on what the robot measures.

**The rule** (:class:`Transition`) of phase j (but the last): the robot moves on to phase j + 1
when the forward probability (:meth:`learner.phases.model.PhaseModel.forward`, from the force and
the motion measured so far) that it is at the phase's end, in phase j's *still* state or in any
state of a later phase, has stayed at or above ``probability`` for ``dwell_s``, **or** when the
phase's own motion has settled (the replay's stopping rule: the tool slower than 2 mm/s for 0.5 s
with the push at its limit, which ends a single-phase replay). What it learns from the
demonstrations is the model: what the end of each phase looks like to the wrist (in the trough,
the push straight down onto the floor, the tool at rest: on the wall the same push reads tilted by
the wall's reaction) and how likely each phase is to follow. The last phase's rule is
``"settled"``: the chain ends as a single-phase replay does.

Why both: the forward probability moves on as soon as the wrench says the phase is over (in the
trough 0.6-0.7 s sooner than the settle rule: the median switch at 2.59 against 3.21 s with the
scripted teacher's chain, 3.76 against 4.43 s with the human-like one's, ``tools/phase_study.py``)
and also when the environment, not the controller, carries the tool into the next phase; the
settle rule is the fallback for an end the model has not seen. docs/method.md measures each
alone (on this task each suffices: 24 of 24 starts).

**Measured on the demonstrations** (:func:`learned_transitions`): the rule is run on every
demonstration it was learned from, and ``agreement`` records in how many it fired and its lag
behind the decoded boundary (median, seconds): a rule that fires on none of the demonstrations
would not fire on the robot either.

:class:`PhaseTracker` runs the model's forward algorithm on a replay's samples (the tared force and
the tool tip's position at 100 Hz, :class:`learner.phases.features.FeatureStream`): a sample
out of contact leaves the probabilities as they were (the time spent in free space moves the
robot through no phase).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .features import FeatureStream
from .model import STATES_PER_PHASE, STILL, PhaseModel

FORWARD, SETTLED = "forward-or-settled", "settled"
RULES = (FORWARD, SETTLED)
DEFAULT_PROBABILITY = 0.9
DEFAULT_DWELL_S = 0.05  # [s] 5 samples at 100 Hz


@dataclass(frozen=True)
class Transition:
    """How a phase ends in a replay (module docstring): ``rule`` (:data:`RULES`), the forward
    probability's threshold and dwell [s], the states that count as the phase's end, and the
    rule's ``agreement`` with the demonstrations it was learned from."""

    rule: str
    probability: float = DEFAULT_PROBABILITY
    dwell_s: float = DEFAULT_DWELL_S
    end_states: tuple[int, ...] = ()
    agreement: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        if self.rule == SETTLED:
            return {"rule": SETTLED}
        return {"rule": self.rule, "probability": self.probability, "dwell_s": self.dwell_s,
                "end_states": list(self.end_states), "agreement": dict(self.agreement)}


def end_states(model: PhaseModel, phase: int) -> tuple[int, ...]:
    """Phase ``phase``'s end: its still state and every state of a later phase."""
    first_later = STATES_PER_PHASE * (phase + 1)
    return (STATES_PER_PHASE * phase + STILL,) + tuple(range(first_later, model.n_states))


def first_firing(end_mass: np.ndarray, t: np.ndarray, probability: float, dwell_s: float
                 ) -> int | None:
    """The first sample at which ``end_mass`` (T,) has been >= ``probability`` for ``dwell_s``
    [s] of the time stamps ``t`` (T,), or None."""
    start = None
    for i, m in enumerate(end_mass):
        if m >= probability:
            start = i if start is None else start
            if t[i] - t[start] >= dwell_s - 1e-9:
                return i
        else:
            start = None
    return None


def learned_transitions(model: PhaseModel, decoded: Sequence[tuple[np.ndarray, np.ndarray,
                                                                   np.ndarray]],
                        probability: float = DEFAULT_PROBABILITY,
                        dwell_s: float = DEFAULT_DWELL_S) -> list[Transition]:
    """The rule of every phase, each measured on ``decoded``: per demonstration its time stamps
    at the in-contact samples (n,), observations (n, 6) and decoded phases (n,)."""
    out = []
    for j in range(model.n_phases - 1):
        ends = list(end_states(model, j))
        lags, fired = [], 0
        for t, obs, phases in decoded:
            mass = model.forward(obs)[:, ends].sum(axis=1)
            i = first_firing(mass, t, probability, dwell_s)
            later = np.flatnonzero(phases > j)
            if i is None or later.size == 0:
                continue
            fired += 1
            lags.append(float(t[i] - t[later[0]]))
        agreement = {"fired": fired, "n": len(decoded),
                     "median_lag_s": float(np.median(lags)) if lags else None}
        out.append(Transition(FORWARD, probability, dwell_s, tuple(ends), agreement))
    out.append(Transition(SETTLED))
    return out


class PhaseTracker:
    """The forward algorithm of ``model`` on a replay's samples, one at a time (module
    docstring): :meth:`update` returns the state probabilities (None before the first contact)."""

    def __init__(self, model: PhaseModel):
        self.model = model
        self.stream = FeatureStream(model.v_scale, model.features)
        self.probabilities: np.ndarray | None = None
        self._held: dict[int, float] = {}  # phase -> since when its end has been likely [s]

    def update(self, t: float, x, f) -> np.ndarray | None:
        obs = self.stream.push(t, x, f)
        if obs is not None:
            prior = self.model.startprob if self.probabilities is None \
                else self.probabilities @ self.model.transmat
            self.probabilities = self.model.step(prior, self.model.log_emission(obs)[0])
        return self.probabilities

    def phase_probabilities(self) -> np.ndarray | None:
        """(n_phases,) the current probability of each phase (None before the first contact)."""
        p = self.probabilities
        return None if p is None else self.model.phase_probabilities(p)

    def ended(self, phase: int, transition: Transition, t: float) -> bool:
        """Whether ``transition`` (phase ``phase``'s rule) fires at time ``t`` [s] on the
        probabilities so far: the end's mass at or above its threshold for its dwell."""
        if transition.rule != FORWARD or self.probabilities is None:
            return False
        mass = float(self.probabilities[list(transition.end_states)].sum())
        if mass < transition.probability:
            self._held.pop(phase, None)
            return False
        since = self._held.setdefault(phase, t)
        return t - since >= transition.dwell_s - 1e-9


__all__ = ["Transition", "PhaseTracker", "learned_transitions", "end_states", "first_firing",
           "FORWARD", "SETTLED", "RULES", "DEFAULT_PROBABILITY", "DEFAULT_DWELL_S"]
