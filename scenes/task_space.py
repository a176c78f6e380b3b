"""Task-space plumbing shared by the controllers: the tip Jacobian and twist from pinocchio, the
null-space posture torque, and the small-angle rotation error that holds the tool's orientation.

Both the teaching spring (:mod:`scenes.teaching`) and the reproduction controller
(:mod:`scenes.impedance`) compute ``τ = Jᵀ W + bias + N τ_posture`` and differ only in how the
wrench W is formed; this module is the ``J``, ``N τ_posture`` and rotation-error part.
World frame throughout (pinocchio's ``LOCAL_WORLD_ALIGNED``); rotations are (3, 3) matrices.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgesv as _gesv

_frame_jacobian = pin.computeFrameJacobian
_add, _subtract, _multiply = np.add, np.subtract, np.multiply
_LWA = pin.LOCAL_WORLD_ALIGNED
#: ε of the posture projector's ``(J Jᵀ + ε I)⁻¹`` (keeps it defined at a singular J)
POSTURE_EPS = 1e-6


def small_rotation_error(R_desired: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Rotation vector (3,) [rad] turning ``R`` into ``R_desired`` (exact to first order: the
    vee of the skew part of ``R_d Rᵀ``; the orientation is held stiff so errors stay small)."""
    E = R_desired @ R.T
    return 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])


class TaskSpace:
    """Per-step task-space quantities from pinocchio, and the null-space posture torque.

    ``update(q, qd)`` computes the tip Jacobian J (6, 7) (one pinocchio call: forward kinematics
    of the chain, the tip placement and its Jacobian), and the twist J q̇ (6,). ``x`` (3,) [m] and
    ``R`` (3, 3) are views of pinocchio's tip placement (updated in place by every kinematics
    call on ``kin.data``: copy them to keep them). On the 100 Hz ticks ``refresh_posture``
    recomputes the posture torque ``N (k_q (q₀ - q) - c_q q̇)`` with
    ``N = I - Jᵀ (J Jᵀ)⁻¹ J`` (7, 7), held between ticks (it is weak and slow, and the 6×6
    solve is the costly part of a step). The hot path allocates nothing but the Jacobian
    pinocchio returns."""

    def __init__(self, kin):
        self.kin = kin
        self._model, self._data, self._frame = kin.model, kin.data, kin.tip_frame
        self.J = np.zeros((6, 7))
        placement = kin.data.oMf[kin.tip_frame]  # a reference into pinocchio's data
        self.x = placement.translation  # (3,) view, kept current by pinocchio
        self.R = placement.rotation  # (3, 3) view
        self.twist = np.zeros(6)
        self.tau_posture = np.zeros(7)
        self._wrench = np.zeros(6)
        self._eps = POSTURE_EPS * np.eye(6)
        self._v, self._w = np.zeros(7), np.zeros(7)  # posture refresh scratch

    def update(self, q, qd) -> None:
        self.J = J = _frame_jacobian(self._model, self._data, q, self._frame, _LWA)
        J.dot(qd, self.twist)

    def refresh_posture(self, q, qd, q_posture, k_null: float, c_null: float) -> None:
        # N v = v - Jᵀ (J Jᵀ + ε)⁻¹ J v: the same projector applied without forming N, into
        # preallocated vectors (ndarray.dot, ufuncs with a positional out); LAPACK's gesv called
        # directly (np.linalg.solve's own checks cost 4 µs of 5) on J Jᵀ + ε in place: numpy
        # forms J Jᵀ with syrk and mirrors it, so the matrix is exactly symmetric and its
        # transpose is the Fortran-ordered array gesv wants, without a copy
        J, v, w = self.J, self._v, self._w
        _multiply(_subtract(q_posture, q, v), k_null, v)
        _subtract(v, _multiply(qd, c_null, w), v)  # v = k_q (q₀ - q) - c_q q̇
        A = J.dot(J.T)
        _add(A, self._eps, A)
        y, info = _gesv(A.T, J.dot(v), overwrite_a=1, overwrite_b=1)[2:]
        if info != 0:
            raise np.linalg.LinAlgError("refresh_posture: singular J Jᵀ")
        _subtract(v, y.dot(J), self.tau_posture)

    def torques(self, F, M) -> np.ndarray:
        """``Jᵀ [F; M] + N τ_posture`` (7,) [N·m]."""
        w = self._wrench
        w[:3] = F
        w[3:] = M
        return self.J.T @ w + self.tau_posture


def rotation_error_map(R_desired, row_major: bool = False) -> np.ndarray:
    """(3, 9) matrix A with ``A @ R.T.reshape(9) == small_rotation_error(R_desired, R)`` (the
    error is linear in R): one product per step instead of a 3×3 product and an index.
    ``row_major``: for ``R.reshape(9)`` instead (MuJoCo's ``site_xmat``; pinocchio's R is
    column-major, so ``R.T.reshape(9)`` is a view of it).

    Closed form (a few µs, so an orientation anchor can move at 100 Hz): with ``r = vec(Rᵀ)``,
    ``r[3k + j] = R[j, k]`` and ``E = R_d Rᵀ``, ``E[i, j] = Σ_k R_d[i, k] r[3k + j]``;
    :func:`rotation_error_map_reference` builds it column by column from the error itself."""
    Rd = np.asarray(R_desired, dtype=float)
    A = np.zeros((3, 3, 3))  # [component, k, j]
    A[0, :, 1], A[0, :, 2] = Rd[2], -Rd[1]  # e_x = (E21 - E12) / 2
    A[1, :, 2], A[1, :, 0] = Rd[0], -Rd[2]  # e_y = (E02 - E20) / 2
    A[2, :, 0], A[2, :, 1] = Rd[1], -Rd[0]  # e_z = (E10 - E01) / 2
    if row_major:  # [component, j, k]: r[3j + k] = R[j, k]
        return 0.5 * np.ascontiguousarray(A.transpose(0, 2, 1)).reshape(3, 9)
    return 0.5 * A.reshape(3, 9)


def rotation_error_map_reference(R_desired) -> np.ndarray:
    """:func:`rotation_error_map` built from :func:`small_rotation_error`, one column per basis
    matrix (the plain version the test compares the closed form with)."""
    A = np.empty((3, 9))
    for k in range(9):
        basis = np.zeros(9)
        basis[k] = 1.0
        A[:, k] = small_rotation_error(R_desired, basis.reshape(3, 3).T)
    return A
