"""The compliant axes and their count in the plane perpendicular to d (Comply's reading of Eq. 7
and Eq. 9, issue 19).

The paper decides the axis count from Σ_c (Eq. 7, θ = λ_c,1 / λ_c,2) and takes the axes from its
eigenvectors (Eq. 9), in all three dimensions, centred on μ_c. Two things go wrong with
demonstrations as a person gives them (docs/method.md has the measurements):

- the part of v_c along d (the force tilted by friction on the walls it slides on) mixes into the
  axes, and the stiff axis of Eq. 9-11 need not be d;
- centring on μ_c removes the compliance every demonstration of a batch shares: a batch that saw
  the valley from one side keeps only its noise, and θ then says anything.

So Comply computes, from the v_c (N, 3) and the learned d:

    P = I - d dᵀ
    M = 1/N Σ (P v_c,i)(P v_c,i)ᵀ                 uncentred, in the plane ⊥ d
    μ1 >= μ2 its two eigenvalues in that plane, c1, c2 their eigenvectors
    θ⊥ = μ1 / μ2                                   (inf when μ2 = 0)
    θ⊥ > threshold -> 1 compliant axis, else 2     (0 without compliant motion, 1 for N = 1)

and R = [c1, c2, d] (right-handed: c2 flipped if needed) for the ``perpendicular`` stiffness
(:mod:`learner.stiffness`). θ⊥ was chosen by held-out measurement among several statistics, and
its threshold :data:`DEFAULT_AXIS_THRESHOLD` by the calibration rule of
:func:`learner.calibration.choose_threshold` on training batches only
(``python -m app.bench.axis_count``). The paper's θ is still computed and reported beside it.

**Axis-count rules** (:data:`AXIS_COUNTS`, ``learn(axis_count=...)``,
``comply learn --axis-count``): ``perpendicular`` (θ⊥ against ``axis_threshold``, the default) or
``theta`` (Eq. 7 as printed, θ against ``theta_threshold``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .combine import count_compliant_axes, theta
from .errors import ComplyError
from .stiffness import perpendicular_frame

AXIS_COUNTS = ("perpendicular", "theta")
DEFAULT_AXIS_COUNT = "perpendicular"
#: What a spec file without ``axis_count`` was decided by (every Comply before issue 19).
LEGACY_AXIS_COUNT = "theta"
#: θ⊥ above this: one compliant axis (chosen on training batches, docs/method.md).
DEFAULT_AXIS_THRESHOLD = 21.8


class Perpendicular(NamedTuple):
    """The compliant motion seen in the plane perpendicular to d."""

    moment: np.ndarray  # (3, 3) M = 1/N Σ (P v_c)(P v_c)ᵀ [(m/s)²]
    eigenvalues: np.ndarray  # (2,) μ1 >= μ2 [(m/s)²]
    rotation: np.ndarray  # (3, 3) R = [c1, c2, d], right-handed
    ratio: float  # θ⊥ = μ1 / μ2 (inf when μ2 = 0, nan when there is no compliant motion)


def projector(d: np.ndarray) -> np.ndarray:
    """P = I - d dᵀ (3, 3) for the unit ``d``."""
    d = np.asarray(d, dtype=float) / np.linalg.norm(d)
    return np.eye(3) - np.outer(d, d)


def ratio(eigenvalues: np.ndarray) -> float:
    """θ⊥ = μ1 / μ2 of the two in-plane eigenvalues (largest first): inf when μ2 is zero, nan
    when μ1 is (no compliant motion at all); the same ratio as Eq. 7's θ
    (:func:`learner.combine.theta`), of other eigenvalues."""
    return theta(eigenvalues)


def perpendicular(v_c: np.ndarray, d: np.ndarray) -> Perpendicular:
    """M, its eigenvalues, R and θ⊥ (module docstring) from v_c (N, 3) [m/s] and the unit d."""
    v_c = np.asarray(v_c, dtype=float).reshape(-1, 3)
    p = v_c @ projector(d)  # P is symmetric
    moment = p.T @ p / max(p.shape[0], 1)
    R, values = perpendicular_frame(d, moment)
    return Perpendicular(moment, values, R, ratio(values))


def check_axis_count(rule: str) -> str:
    """``rule`` if it is one of :data:`AXIS_COUNTS`, else a one-line :class:`ComplyError`."""
    if rule not in AXIS_COUNTS:
        raise ComplyError(f"axis count: expected one of {', '.join(AXIS_COUNTS)}, got {rule!r}")
    return rule


def count_axes(rule: str, theta_value: float, theta_threshold: float, ratio_value: float,
               axis_threshold: float, n_demos: int, has_compliance: bool) -> int:
    """The number of compliant axes by ``rule``: θ⊥ against ``axis_threshold``
    (``perpendicular``) or θ against ``theta_threshold`` (``theta``, Eq. 7); 0 without compliant
    motion and 1 for one demonstration either way."""
    if rule == "theta":
        return count_compliant_axes(theta_value, theta_threshold, n_demos, has_compliance)
    return count_compliant_axes(ratio_value, axis_threshold, n_demos, has_compliance)
