"""Teaching physics: the gravity-compensated arm pulled by a virtual spring (the operator's hand).

The spring acts on the arm above the wrist sensor (as a hand on the robot does), so the sensor
reads only what the tool exerts on the world. Force on the arm, world frame [N]::

    F = k (anchor - x) - c ẋ,   capped at |F| <= f_max (the whole vector is rescaled: a hand)

The hand also holds the pen upright (a rotational spring, k_rot [N·m/rad], c_rot [N·m·s/rad]) and
the elbow drifts nowhere (a weak joint spring toward the home posture in the Jacobian's null
space). Joint torques: ``τ = g(q) + Jᵀ [F; M] + N (k_q (q_home - q) - c_q q̇)``, g from pinocchio
(the posture term is refreshed at 100 Hz, see :class:`TaskSpace`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgesv as _gesv

from .frames import R_TOOL_DOWN
from .robot import HOME_Q, N_JOINTS

_frame_jacobian = pin.computeFrameJacobian
_LWA = pin.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class SpringParams:
    k: float = 300.0  # [N/m] spring stiffness
    c: float = 25.0  # [N·s/m] spring damping
    f_max: float = 40.0  # [N] force cap
    k_rot: float = 40.0  # [N·m/rad] hand holding the pen upright
    c_rot: float = 2.0  # [N·m·s/rad]
    k_null: float = 5.0  # [N·m/rad] posture spring in the null space
    c_null: float = 1.0  # [N·m·s/rad]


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
        self._eps = 1e-6 * np.eye(6)

    def update(self, q, qd) -> None:
        self.J = J = _frame_jacobian(self._model, self._data, q, self._frame, _LWA)
        np.dot(J, qd, out=self.twist)

    def refresh_posture(self, q, qd, q_posture, k_null: float, c_null: float) -> None:
        # N v = v - Jᵀ (J Jᵀ + ε)⁻¹ J v: the same projector applied without forming N
        # (LAPACK's gesv called directly: np.linalg.solve's own checks cost 4 µs of 5)
        J = self.J
        v = k_null * (q_posture - q) - c_null * qd
        y, info = _gesv(np.dot(J, J.T) + self._eps, np.dot(J, v))[2:]
        if info != 0:
            raise np.linalg.LinAlgError("refresh_posture: singular J Jᵀ")
        np.subtract(v, np.dot(y, J), out=self.tau_posture)

    def torques(self, F, M) -> np.ndarray:
        """``Jᵀ [F; M] + N τ_posture`` (7,) [N·m]."""
        w = self._wrench
        w[:3] = F
        w[3:] = M
        return self.J.T @ w + self.tau_posture


def rotation_error_map(R_desired) -> np.ndarray:
    """(3, 9) matrix A with ``A @ R.T.reshape(9) == small_rotation_error(R_desired, R)`` (the
    error is linear in R): one product per step instead of a 3×3 product and an index."""
    A = np.empty((3, 9))
    for k in range(9):
        basis = np.zeros(9)
        basis[k] = 1.0
        A[:, k] = small_rotation_error(R_desired, basis.reshape(3, 3).T)
    return A


class SpringController:
    """The teaching controller: set :attr:`anchor` (3,) [m] from a hand, a gizmo or a script."""

    def __init__(self, params: SpringParams = SpringParams(), R_hold=R_TOOL_DOWN):
        self.params = params
        self.R_hold = np.asarray(R_hold, dtype=float)
        self.anchor = np.zeros(3)
        self.q_posture = HOME_Q.copy()
        # [F; M] = KD [anchor - x; rot_err; J q̇] on a preallocated 12-vector (as the impedance
        # controller does), the cap applied to F afterwards
        self._KD = np.zeros((6, 12))
        self._KD[:3, :3] = params.k * np.eye(3)
        self._KD[3:6, 3:6] = params.k_rot * np.eye(3)
        self._KD[:, 6:] = -np.diag([params.c] * 3 + [params.c_rot] * 3)
        self._rot_map = rotation_error_map(self.R_hold)
        self._z = np.zeros(12)
        self._e_pos, self._e_rot, self._twist = self._z[:3], self._z[3:6], self._z[6:]
        self._W = np.zeros(6)
        self._F = self._W[:3]
        self._tau = np.zeros(N_JOINTS)

    @property
    def cartesian_force(self) -> np.ndarray:
        """(3,) [N] the (capped) spring force of the last step (a copy)."""
        return self._F.copy()

    def set_anchor(self, anchor) -> None:
        self.anchor = np.asarray(anchor, dtype=float).copy()

    def reset(self, sim) -> None:
        data = sim.data
        self._q, self._qd = data.qpos[:N_JOINTS], data.qvel[:N_JOINTS]
        self._ctrl = data.ctrl[:N_JOINTS]
        self._kin = sim.kin
        self._every = sim._steps_per_sample
        self.task = ts = TaskSpace(sim.kin)
        ts.twist = self._twist
        ts.update(self._q, self._qd)
        self._R_vec = ts.R.T.reshape(9)  # a view (pinocchio's R is column-major)
        assert np.shares_memory(self._R_vec, ts.R)
        self.anchor = sim.tip_position()
        self.q_posture = sim.q
        self._W[:] = 0.0

    def compute(self, sim) -> None:
        p = self.params
        q, qd = self._q, self._qd
        ts = self.task
        ts.update(q, qd)  # J, and J q̇ into self._twist
        if sim._step_count % self._every == 0:
            ts.refresh_posture(q, qd, self.q_posture, p.k_null, p.c_null)
        np.subtract(self.anchor, ts.x, out=self._e_pos)
        np.dot(self._rot_map, self._R_vec, out=self._e_rot)
        W, F = self._W, self._F
        np.dot(self._KD, self._z, out=W)  # [F; M]
        norm = math.sqrt(np.dot(F, F))
        if norm > p.f_max:
            F *= p.f_max / norm
        tau = self._tau
        np.dot(W, ts.J, out=tau)  # Jᵀ [F; M]
        tau += self._kin.gravity(q)
        np.add(tau, ts.tau_posture, out=self._ctrl)
