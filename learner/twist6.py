"""The road not taken, kept for measurement: Eq. 1-7 on one weighted 6-D twist and wrench.

Comply learns rotation as a second 3-D problem beside translation (:mod:`learner.spec6`). The
alternative is one 6-D problem: with a length ℓ [m] that makes the units agree,

    ν̄ = [v̄; ℓ ω̄] [m/s]     w̄ = [f̄; τ̄ / ℓ] [N]     (ν̄ · w̄ = f̄ · v̄ + τ̄ · ω̄, a power)
    ŵ = w̄ / |w̄|,  ν_f = (ν̄ · ŵ) ŵ,  ν_c = ν̄ - ν_f              (Eq. 1-3 in 6-D)
    Σ_c = cov(ν_c) (6, 6), its eigenvectors the 6-D compliant directions (screws)

Twists have no unit-free inner product, so the answer depends on ℓ; :func:`compliant_subspace`
returns the top-k eigenvectors for a given ℓ and :func:`subspace_angles_deg` compares a subspace
with the decoupled truth (``app.bench.six_d`` measures both readings on the same demonstrations,
docs/six_d.md). Nothing in Comply's learner uses this module.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .combine import pca
from .demonstration import Demonstration
from .single import DemoFeatures, demo_features
from .spec6 import rotational_means


def weighted_twists(demos: Sequence[Demonstration], length_m: float,
                    features: Sequence[DemoFeatures] | None = None
                    ) -> tuple[np.ndarray, np.ndarray]:
    """ν_f and ν_c (N, 6) [m/s] of Eq. 1-3 in 6-D with the weighting length ``length_m``."""
    if features is None:
        features = [demo_features(d) for d in demos]
    nu_f, nu_c = [], []
    for demo, ft in zip(demos, features):
        w_bar, t_bar, _ = rotational_means(demo, ft)
        nu = np.r_[ft.v_mean, length_m * w_bar]
        wrench = np.r_[ft.f_mean, t_bar / length_m]
        w_hat = wrench / np.linalg.norm(wrench)
        f_part = float(nu @ w_hat) * w_hat
        nu_f.append(f_part)
        nu_c.append(nu - f_part)
    return np.array(nu_f), np.array(nu_c)


def compliant_subspace(demos: Sequence[Demonstration], length_m: float, k: int = 4,
                       features: Sequence[DemoFeatures] | None = None) -> np.ndarray:
    """The top-``k`` eigenvectors (6, k) of the 6-D Σ_c (Eq. 4-5 in 6-D), in the weighted
    coordinates [v; ℓ ω]."""
    _, nu_c = weighted_twists(demos, length_m, features)
    return pca(nu_c).eigenvectors[:, :k]


def subspace_angles_deg(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Principal angles [deg] between the column spaces of ``A`` (n, k) and ``B`` (n, m),
    smallest first."""
    qa, _ = np.linalg.qr(np.asarray(A, dtype=float))
    qb, _ = np.linalg.qr(np.asarray(B, dtype=float))
    s = np.clip(np.linalg.svd(qa.T @ qb, compute_uv=False), -1.0, 1.0)
    return np.degrees(np.arccos(s))


def rotation_share(vectors: np.ndarray) -> np.ndarray:
    """For each column (6,) of ``vectors`` (6, k), the share of its squared length in the
    rotational coordinates (0: pure translation, 1: pure rotation)."""
    v = np.asarray(vectors, dtype=float)
    return np.sum(v[3:] ** 2, axis=0) / np.sum(v ** 2, axis=0)


__all__ = ["weighted_twists", "compliant_subspace", "subspace_angles_deg", "rotation_share"]
