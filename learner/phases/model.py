"""The phases of a task as a hidden Markov model, and the forward algorithm that follows them.

**States.** Each phase j (0-based) has two hidden states, *moving* (2j) and *still* (2j + 1):
the teacher slides the tool along the phase's surface, and it comes to rest under the push, at
the phase's end (where the next surface blocks it) or during a hesitation. Each state emits the
observation of :mod:`learner.phases.features` (the force's direction and the scaled velocity,
6 numbers) from a Gaussian with a full covariance.

**Transitions** are block left-to-right: within a phase, moving and still may follow each other
(a hesitation and the slide resumed); from either state of phase j to the moving state of phase
j + 1 (or its still state: a phase whose motion the teacher cut short); never back to an earlier
phase. The model starts in phase 0 (either state). The transition matrix's zeros stay zero
through EM (Baum-Welch keeps them), so the order is the model's, not a learned accident.

**The forward algorithm** gives, at each sample, the probability of each state given the
observations so far (:meth:`PhaseModel.forward`): what a robot can know online, and what the
learned transition rule of a replay reads (:mod:`learner.phases.transition`). A sample without
an observation (no contact) leaves the probabilities as they are but for one step of the
transition matrix.

The model is plain numbers (no hmmlearn object: :mod:`learner.phases.fit` makes it), so a spec
file holds it and a replay runs it without hmmlearn.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .features import N_FEATURES, FeatureConfig

STATES_PER_PHASE = 2  # moving, still
MOVING, STILL = 0, 1


def allowed_transitions(n_phases: int) -> np.ndarray:
    """(S, S) bool: the block left-to-right structure (module docstring)."""
    s = STATES_PER_PHASE * n_phases
    allowed = np.zeros((s, s), dtype=bool)
    for j in range(n_phases):
        a = STATES_PER_PHASE * j
        allowed[a:a + 2, a:a + 2] = True
        if j + 1 < n_phases:
            allowed[a:a + 2, a + 2:a + 4] = True
    return allowed


def state_phase(n_phases: int) -> np.ndarray:
    """(S,) int: the phase of every state."""
    return np.repeat(np.arange(n_phases), STATES_PER_PHASE)


@dataclass(frozen=True, eq=False)
class PhaseModel:
    """A fitted model (module docstring). ``means`` (S, 6), ``covars`` (S, 6, 6), ``transmat``
    (S, S) rows summing to 1, ``startprob`` (S,); ``v_scale`` [m/s] and ``features`` make the
    observations; ``log_likelihood`` of the batch it was fitted on."""

    n_phases: int
    means: np.ndarray
    covars: np.ndarray
    transmat: np.ndarray
    startprob: np.ndarray
    v_scale: float
    features: FeatureConfig = FeatureConfig()
    log_likelihood: float = float("nan")

    @property
    def n_states(self) -> int:
        return STATES_PER_PHASE * self.n_phases

    @property
    def phase_of_state(self) -> np.ndarray:
        return state_phase(self.n_phases)

    @cached_property
    def _whitening(self) -> tuple[np.ndarray, np.ndarray]:
        """(S, 6, 6) L_s⁻¹ of each covariance's Cholesky factor and (S,) the constant of each
        log density, computed once (a replay evaluates the densities every 10 ms)."""
        L = np.linalg.cholesky(self.covars)
        inv = np.linalg.inv(L)
        log_det = 2.0 * np.log(np.diagonal(L, axis1=1, axis2=2)).sum(axis=1)
        return inv, -0.5 * (log_det + N_FEATURES * np.log(2 * np.pi))

    def log_emission(self, obs: np.ndarray) -> np.ndarray:
        """(T, S): log N(o_t; μ_s, Σ_s) for observations (T, 6)."""
        obs = np.asarray(obs, dtype=float).reshape(-1, N_FEATURES)
        inv, const = self._whitening
        z = np.einsum("sij,tsj->tsi", inv, obs[:, None, :] - self.means[None])  # (T, S, 6)
        return const[None] - 0.5 * (z * z).sum(axis=2)

    def forward(self, obs: np.ndarray) -> np.ndarray:
        """(T, S): the filtered probabilities p(state_t | o_1..o_t) (module docstring)."""
        log_b = self.log_emission(obs)
        alpha = np.empty_like(log_b)
        p = self.startprob.copy()
        for t in range(log_b.shape[0]):
            p = self.step(p if t == 0 else p @ self.transmat, log_b[t])
            alpha[t] = p
        return alpha

    @staticmethod
    def step(prior: np.ndarray, log_b: np.ndarray) -> np.ndarray:
        """One filtering update: ``prior`` (S,) times the emission likelihoods, normalised
        (with log-space scaling, so a very unlikely observation cannot underflow to zero)."""
        w = np.log(np.maximum(prior, 1e-300)) + log_b
        w = np.exp(w - w.max())
        return w / w.sum()

    def phase_probabilities(self, state_probs: np.ndarray) -> np.ndarray:
        """(..., n_phases): the state probabilities summed per phase."""
        state_probs = np.asarray(state_probs, dtype=float)
        out = np.zeros(state_probs.shape[:-1] + (self.n_phases,))
        for s, j in enumerate(self.phase_of_state):
            out[..., j] += state_probs[..., s]
        return out


__all__ = ["PhaseModel", "STATES_PER_PHASE", "MOVING", "STILL", "allowed_transitions",
           "state_phase"]
