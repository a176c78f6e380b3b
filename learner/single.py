"""Eq. 1-3: the desired motion v_f and the compliant motion v_c of one demonstration.

Over the in-contact phase (world frame), with the backward difference v(i) = (x(i) - x(i-1)) / τ_i:

    v̄ = mean_i v(i),  f̄ = mean_i f(i)
    f̂   = f̄ / |f̄|                     (1)
    v_f = (v̄ · f̂) f̂                   (2)   the velocity along the teacher's force
    v_c = v̄ - v_f                      (3)   the velocity where no force was applied

τ_i = t(i) - t(i-1) [s] is taken from the time stamps, so uneven sampling is handled.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .demonstration import Demonstration
from .errors import LearningError
from .segmentation import SegmentationConfig, contact_phase


class DemoFeatures(NamedTuple):
    """What one demonstration contributes to learning (all world frame)."""

    v_mean: np.ndarray  # (3,) v̄ [m/s]
    f_mean: np.ndarray  # (3,) f̄ [N]
    f_hat: np.ndarray  # (3,) f̂, Eq. 1
    v_f: np.ndarray  # (3,) Eq. 2 [m/s]
    v_c: np.ndarray  # (3,) Eq. 3 [m/s]
    phase: slice  # the in-contact samples used


def backward_velocity(x: np.ndarray, t: np.ndarray) -> np.ndarray:
    """v(i) = (x(i) - x(i-1)) / τ_i for i = 1..n-1: (n-1, 3) [m/s] from x (n, 3), t (n,)."""
    return np.diff(x, axis=0) / np.diff(t)[:, None]


def velocity_and_force_means(x: np.ndarray, f: np.ndarray, t: np.ndarray
                             ) -> tuple[np.ndarray, np.ndarray]:
    """v̄ (3,) [m/s] by backward differences and f̄ (3,) [N] over samples already in contact.

    v(i) exists for i >= 1 only (it needs x(i-1) inside the phase), so f̄ is taken over the same
    samples 1..n-1 to keep both means on one time base.
    """
    v = backward_velocity(x, t)  # (n-1, 3)
    return v.mean(axis=0), f[1:].mean(axis=0)


def split_velocity(v_mean: np.ndarray, f_mean: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                      np.ndarray]:
    """Eq. 1-3: (f̂, v_f, v_c) from v̄ and f̄. ``f_mean`` must not be zero."""
    f_hat = f_mean / np.linalg.norm(f_mean)  # (1)
    v_f = float(v_mean @ f_hat) * f_hat  # (2)
    v_c = v_mean - v_f  # (3)
    return f_hat, v_f, v_c


def demo_features(demo: Demonstration, config: SegmentationConfig = SegmentationConfig()
                  ) -> DemoFeatures:
    """Eq. 1-3 for one demonstration, on its in-contact phase only."""
    phase = contact_phase(demo, config)
    v_mean, f_mean = velocity_and_force_means(demo.x[phase], demo.f[phase], demo.t[phase])
    label = demo.label
    if np.linalg.norm(f_mean) < 1e-9:
        raise LearningError(f"{label}: the mean contact force is zero; no direction to learn")
    f_hat, v_f, v_c = split_velocity(v_mean, f_mean)
    return DemoFeatures(v_mean, f_mean, f_hat, v_f, v_c, phase)
