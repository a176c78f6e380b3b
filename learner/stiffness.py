"""Eq. 9-11: the stiffness K = R V Rᵀ of the impedance controller (Eq. 8), by one of two rules.

    R  = W_c if det(W_c) = +1, else W_c diag(1, 1, -1)       (9)   right-handed
    V1 = diag(0, k, k)     one compliant axis                 (10)
    V2 = diag(0, 0, k)     two compliant axes                 (11)
    V0 = diag(k, k, k)     no compliant motion (Comply's addition: stiff everywhere)

**Rules** (:data:`STIFFNESS_RULES`, ``learn(stiffness=...)``, ``comply learn --stiffness``):

``perpendicular`` (the default, Comply's deviation, issue 19): d is stiff and the compliant axes
           lie in the plane perpendicular to d. R = [c1, c2, d], c1 and c2 the eigenvectors of the
           compliant moment restricted to that plane (:func:`perpendicular_frame`, P = I - d dᵀ),
           c2 flipped if needed so that R is right-handed. Then two axes give K = k d dᵀ, one
           axis K = k (c2 c2ᵀ + d dᵀ), none K = k I: the push K (x* - x) of a target running
           ahead along d is along d whatever Σ_c looks like.
``paper``  Eq. 9-11 exactly as printed: R = W_c, the eigenvectors of Σ_c (largest eigenvalue
           first), so the stiff axis of a two-axis spec is Σ_c's least eigenvector, which need not
           be d: where it is far from d the push presses the tool into a wall (docs/method.md
           gives the replays that made ``perpendicular`` the default).

The first n columns of R are the compliant axes; K [N/m] is symmetric positive semi-definite and
zero along them.
"""

from __future__ import annotations

import numpy as np

from .errors import ComplyError

DEFAULT_K = 500.0  # [N/m], the paper's value
STIFFNESS_RULES = ("perpendicular", "paper")
DEFAULT_STIFFNESS_RULE = "perpendicular"
#: What a spec file without ``stiffness_rule`` was made by (every Comply before issue 19).
LEGACY_STIFFNESS_RULE = "paper"


def check_rule(rule: str) -> str:
    """``rule`` if it is one of :data:`STIFFNESS_RULES`, else a one-line :class:`ComplyError`."""
    if rule not in STIFFNESS_RULES:
        raise ComplyError(f"stiffness: expected one of {', '.join(STIFFNESS_RULES)}, got {rule!r}")
    return rule


def right_handed(W: np.ndarray) -> np.ndarray:
    """Eq. 9: W (3, 3) with orthonormal columns, its third column flipped if det(W) = -1."""
    W = np.array(W, dtype=float)
    if np.linalg.det(W) < 0:
        W[:, 2] = -W[:, 2]
    return W


def plane_basis(d: np.ndarray) -> np.ndarray:
    """(3, 2) orthonormal columns spanning the plane perpendicular to the unit ``d``."""
    d = np.asarray(d, dtype=float) / np.linalg.norm(d)
    helper = np.eye(3)[int(np.argmin(np.abs(d)))]
    e1 = np.cross(d, helper)
    e1 /= np.linalg.norm(e1)
    return np.column_stack([e1, np.cross(d, e1)])


def perpendicular_frame(d: np.ndarray, moment: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(R (3, 3), eigenvalues (2,)): R = [c1, c2, d] right-handed, c1 and c2 the eigenvectors of
    P ``moment`` P (P = I - d dᵀ) in the plane perpendicular to the unit ``d``, largest eigenvalue
    first; c2 is flipped if det [c1, c2, d] would be -1. ``moment`` (3, 3) symmetric."""
    d = np.asarray(d, dtype=float) / np.linalg.norm(d)
    E = plane_basis(d)
    values, vectors = np.linalg.eigh(E.T @ np.asarray(moment, dtype=float) @ E)
    order = np.argsort(values)[::-1]
    c = E @ vectors[:, order]  # (3, 2)
    R = np.column_stack([c[:, 0], c[:, 1], d])
    if np.linalg.det(R) < 0:
        R[:, 1] = -R[:, 1]
    return R, np.clip(values[order], 0.0, None)


def stiffness_diagonal(n_compliant_axes: int, k: float = DEFAULT_K) -> np.ndarray:
    """Eq. 10-11: the diagonal of V (3,) [N/m] for 0, 1 or 2 compliant axes."""
    if n_compliant_axes not in (0, 1, 2):
        raise ComplyError(f"n_compliant_axes: expected 0, 1 or 2, got {n_compliant_axes}")
    diag = np.full(3, float(k))
    diag[:n_compliant_axes] = 0.0
    return diag


def stiffness_matrix(R: np.ndarray, n_compliant_axes: int, k: float = DEFAULT_K) -> np.ndarray:
    """K = R V Rᵀ (3, 3) [N/m], Eq. 9-11, exactly symmetric."""
    K = R @ np.diag(stiffness_diagonal(n_compliant_axes, k)) @ R.T
    return 0.5 * (K + K.T)


def stiff_subspace_angle_deg(K: np.ndarray, d: np.ndarray, share: float = 0.5) -> float:
    """The angle [deg] between d and K's stiff subspace (the span of K's eigenvectors whose
    eigenvalue exceeds ``share`` × the largest): 0 when d lies in it, 90 when d is compliant.
    The push K (x* - x) of a target running ahead along d is along d only when this is 0."""
    values, vectors = np.linalg.eigh(0.5 * (np.asarray(K, dtype=float) + np.asarray(K).T))
    stiff = vectors[:, values > share * max(float(values.max()), 1e-300)]
    d = np.asarray(d, dtype=float) / np.linalg.norm(d)
    inside = float(np.linalg.norm(stiff.T @ d))
    return float(np.degrees(np.arccos(np.clip(inside, -1.0, 1.0))))
