"""Fitting the phase model (:mod:`learner.phases.model`) by EM over a batch, choosing the number
of phases, and decoding each demonstration: ``hmmlearn`` does the algorithms (Baum-Welch, Viterbi).

hmmlearn is an optional extra (``pip install -e '.[phases]'``): it is imported here, inside the
functions, so ``import learner`` and every single-phase learn work without it; a multi-phase learn
without it is one line (:data:`HMMLEARN_HINT`).

**EM** (:func:`fit_model`): hmmlearn's ``GaussianHMM`` with full covariances (floor
:data:`MIN_COVAR` on the diagonal), its transition matrix started on the block left-to-right
structure (:func:`learner.phases.model.allowed_transitions`, whose zeros EM keeps) and its
emissions started from a first labelling of every demonstration (:func:`initial_labels`: its
in-contact samples cut into n segments of nearly constant force direction, the best such cut by
dynamic programming, one per phase, each sample moving or still by its speed; cutting by equal
shares of time instead left EM, on 8 human-like demonstrations of the trough whose rests differ
by seconds, in a model that put one side's slide along the notch into the first phase), then
:data:`N_ITER` iterations at most. The fit is deterministic (its starting point
is computed, nothing is drawn).

**The number of phases** (``--phases auto``) is chosen in :mod:`learner.phases.segment` with the
Bayesian information criterion :func:`bic`, BIC = -2 log L + p ln(T) (p free parameters
:func:`n_parameters`, T observations), among the counts every demonstration agrees with.
"""

from __future__ import annotations

import contextlib
import logging
import math
from typing import Sequence

import numpy as np

from ..errors import ComplyError
from .features import N_FEATURES, FeatureConfig
from .model import STATES_PER_PHASE, PhaseModel, allowed_transitions, state_phase

HMMLEARN_HINT = ("the multi-phase learner needs hmmlearn (not installed): "
                 "pip install -e '.[phases]'")
MIN_COVAR = 1e-3  # hmmlearn's floor on every variance of the emission covariances
N_ITER = 100
TOL = 1e-3  # EM stops when the log-likelihood gains less than this
MAX_PHASES = 4  # ``--phases auto`` tries 1 .. MAX_PHASES
STILL_SPEED = 0.25  # a first labelling's still samples: |v| / v_scale below this
SELF_TRANSITION = 0.95  # the starting transition matrix's diagonal
INIT_STEP = 5  # the first labelling's cuts fall on every 5th sample (50 ms at 100 Hz)


def hmm_module():
    """``hmmlearn.hmm``, or one line saying how to install it."""
    try:
        from hmmlearn import hmm
    except ImportError:
        raise ComplyError(HMMLEARN_HINT) from None
    logging.getLogger("hmmlearn").setLevel(logging.ERROR)  # "not converged" notes: the result says
    return hmm


def one_blas_thread():
    """A context in which BLAS runs on one thread: the emissions' 6 × 6 triangular solves are
    far too small to share, and on a loaded machine a threaded BLAS made a fit 6 times slower
    (39 s against 6.7 s for 5099 samples, 4 states, load 10 on 2 cores). threadpoolctl comes
    with hmmlearn (through scikit-learn); without it, nothing changes."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def force_segments(f_hat: np.ndarray, n: int, step: int = INIT_STEP) -> np.ndarray:
    """(n + 1,) the cut points (0 first, T last) of the best split of the force directions
    ``f_hat`` (T, 3) into ``n`` segments of constant mean (least squares), by dynamic
    programming over every ``step``-th sample."""
    T = len(f_hat)
    cuts = np.arange(0, T, step).tolist() + [T]
    m = len(cuts) - 1  # blocks
    if m < n:
        return np.linspace(0, T, n + 1).astype(int)
    s1 = np.vstack([np.zeros(3), np.cumsum(f_hat, axis=0)])[cuts]  # prefix sums at the cuts
    s2 = np.r_[0.0, np.cumsum((f_hat ** 2).sum(axis=1))][cuts]
    size = np.asarray(cuts, dtype=float)

    def cost(i, j):  # blocks i..j-1 (arrays of i)
        k = size[j] - size[i]
        d = s1[j] - s1[i]
        return s2[j] - s2[i] - (d * d).sum(axis=-1) / np.maximum(k, 1)
    best = cost(np.zeros(m + 1, dtype=int), np.arange(m + 1))
    back = np.zeros((n, m + 1), dtype=int)
    for level in range(1, n):
        new = np.full(m + 1, np.inf)
        for j in range(level + 1, m + 1):
            i = np.arange(level, j)
            c = best[i] + cost(i, np.full(i.size, j))
            k = int(np.argmin(c))
            new[j], back[level, j] = c[k], i[k]
        best = new
    out, j = [m], m
    for level in range(n - 1, 0, -1):
        j = back[level, j]
        out.append(j)
    return np.asarray([cuts[b] for b in ([0] + out[::-1])])


def initial_labels(obs: Sequence[np.ndarray], n_phases: int, cut: str = "force"
                   ) -> list[np.ndarray]:
    """A first state for every observation (module docstring): each demonstration cut into
    ``n_phases`` segments of nearly constant force direction (:func:`force_segments`: what a
    phase is; ``cut="time"``: equal shares of time, for measurement), each sample moving or
    still by its speed."""
    out = []
    for o in obs:
        cuts = force_segments(o[:, :3], n_phases) if cut == "force" else \
            np.linspace(0, len(o), n_phases + 1).astype(int)
        phase = np.searchsorted(cuts[1:-1], np.arange(len(o)), side="right")
        still = np.linalg.norm(o[:, 3:], axis=1) < STILL_SPEED
        out.append(STATES_PER_PHASE * phase + still.astype(int))
    return out


def _start_parameters(obs: Sequence[np.ndarray], n_phases: int, cut: str = "force"
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Means (S, 6) and covariances (S, 6, 6) of the first labelling; a state with too few
    samples borrows its phase's, or the batch's."""
    X, labels = np.vstack(obs), np.concatenate(initial_labels(obs, n_phases, cut))
    phases = state_phase(n_phases)
    s = STATES_PER_PHASE * n_phases
    means, covars = np.zeros((s, N_FEATURES)), np.zeros((s, N_FEATURES, N_FEATURES))
    eye = MIN_COVAR * np.eye(N_FEATURES)
    for k in range(s):
        rows = X[labels == k]
        if len(rows) < 2 * N_FEATURES:
            rows = X[phases[labels] == phases[k]]
        if len(rows) < 2 * N_FEATURES:
            rows = X
        means[k] = rows.mean(axis=0)
        covars[k] = np.cov(rows.T) + eye
    return means, covars


def _start_transitions(n_phases: int) -> tuple[np.ndarray, np.ndarray]:
    allowed = allowed_transitions(n_phases).astype(float)
    s = allowed.shape[0]
    T = np.where(allowed, (1 - SELF_TRANSITION), 0.0)
    np.fill_diagonal(T, SELF_TRANSITION)
    T /= T.sum(axis=1, keepdims=True)
    start = np.zeros(s)
    start[:STATES_PER_PHASE] = 1.0 / STATES_PER_PHASE
    return T, start


def fit_model(obs: Sequence[np.ndarray], n_phases: int, v_scale: float,
              features: FeatureConfig = FeatureConfig(), cut: str = "force") -> PhaseModel:
    """EM over the observation sequences ``obs`` (one (T_i, 6) array per demonstration) for
    ``n_phases`` phases (module docstring). hmmlearn's scaled forward pass, the faster one, and
    its log-space one where that underflows or ends in NaN (a demonstration the left-to-right
    order cannot explain: phases in another order). ``cut``: the first labelling's (:func:`initial_labels`)."""
    hmm = hmm_module()
    X, lengths = np.vstack(obs), [len(o) for o in obs]
    for implementation in ("scaling", "log"):
        model = hmm.GaussianHMM(n_components=STATES_PER_PHASE * n_phases,
                                covariance_type="full", min_covar=MIN_COVAR, n_iter=N_ITER,
                                tol=TOL, init_params="", params="stmc",
                                implementation=implementation)
        model.transmat_, model.startprob_ = _start_transitions(n_phases)
        model.means_, model.covars_ = _start_parameters(obs, n_phases, cut)
        try:
            with one_blas_thread(), np.errstate(all="ignore"):
                model.fit(X, lengths)
                score = float(model.score(X, lengths))
            if np.isfinite(score) and np.isfinite(model.means_).all():
                break
        except ValueError:  # "forward pass failed with underflow"
            if implementation == "log":
                raise
    else:
        raise ComplyError(f"segmentation: the {n_phases}-phase model did not fit (EM ended in "
                          "NaN): the demonstrations may hold too few in-contact samples")
    return PhaseModel(n_phases, np.array(model.means_), np.array(model.covars_),
                      np.array(model.transmat_), np.array(model.startprob_), float(v_scale),
                      features, score)


def _as_hmm(model: PhaseModel):
    hmm = hmm_module()
    out = hmm.GaussianHMM(n_components=model.n_states, covariance_type="full",
                          min_covar=MIN_COVAR, init_params="", params="")
    out.startprob_, out.transmat_ = model.startprob, model.transmat
    out.means_, out.covars_ = model.means, model.covars
    return out


def decode(model: PhaseModel, obs: np.ndarray) -> tuple[np.ndarray, float]:
    """(states (T,), log-probability of that path): the Viterbi path of one demonstration."""
    with one_blas_thread():
        log_p, states = _as_hmm(model).decode(np.asarray(obs, dtype=float), algorithm="viterbi")
    return np.asarray(states, dtype=int), float(log_p)


def n_parameters(n_phases: int) -> int:
    """Free parameters of a model: every state's mean and covariance, every allowed transition
    but one per row, and the start (two states)."""
    allowed = allowed_transitions(n_phases)
    s = allowed.shape[0]
    emission = s * (N_FEATURES + N_FEATURES * (N_FEATURES + 1) // 2)
    return emission + int(allowed.sum()) - s + STATES_PER_PHASE - 1


def bic(model: PhaseModel, n_observations: int) -> float:
    """-2 log L + p ln(T) (module docstring)."""
    return -2.0 * model.log_likelihood + n_parameters(model.n_phases) * math.log(n_observations)


__all__ = ["HMMLEARN_HINT", "MAX_PHASES", "bic", "decode", "fit_model", "hmm_module",
           "initial_labels", "n_parameters"]
