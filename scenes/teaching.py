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

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .frames import R_TOOL_DOWN
from .robot import HOME_Q, N_JOINTS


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

    ``update(q, qd)`` computes the tip Jacobian J (6, 7), position x (3,) [m], rotation (3, 3)
    and twist J q̇ (6,). On the 100 Hz ticks ``refresh_posture`` recomputes the projector
    ``N = I - Jᵀ (J Jᵀ)⁻¹ J`` (7, 7) and the posture torque ``N (k_q (q₀ - q) - c_q q̇)``, held
    between ticks (it is weak and slow, and the 6×6 solve is the costly part of a step)."""

    def __init__(self, kin):
        self.kin = kin
        self.J = np.zeros((6, 7))
        self.x = np.zeros(3)
        self.R = np.eye(3)
        self.twist = np.zeros(6)
        self.tau_posture = np.zeros(7)
        self._wrench = np.zeros(6)

    def update(self, q, qd) -> None:
        kin = self.kin
        # one call: forward kinematics of the chain, the tip placement and its Jacobian
        self.J = J = pin.computeFrameJacobian(kin.model, kin.data, q, kin.tip_frame,
                                              pin.LOCAL_WORLD_ALIGNED)
        H = kin.data.oMf[kin.tip_frame].homogeneous
        self.x, self.R = H[:3, 3], H[:3, :3]
        self.twist = J @ qd

    def refresh_posture(self, q, qd, q_posture, k_null: float, c_null: float) -> None:
        J = self.J
        N = np.eye(7) - J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(6), J)
        self.tau_posture = N @ (k_null * (q_posture - q) - c_null * qd)

    def torques(self, F, M) -> np.ndarray:
        """``Jᵀ [F; M] + N τ_posture`` (7,) [N·m]."""
        w = self._wrench
        w[:3] = F
        w[3:] = M
        return self.J.T @ w + self.tau_posture


class SpringController:
    """The teaching controller: set :attr:`anchor` (3,) [m] from a hand, a gizmo or a script."""

    def __init__(self, params: SpringParams = SpringParams(), R_hold=R_TOOL_DOWN):
        self.params = params
        self.R_hold = np.asarray(R_hold, dtype=float)
        self.anchor = np.zeros(3)
        self.cartesian_force = np.zeros(3)  # [N] the spring force of the last step
        self.q_posture = HOME_Q.copy()

    def set_anchor(self, anchor) -> None:
        self.anchor = np.asarray(anchor, dtype=float).copy()

    def reset(self, sim) -> None:
        self.task = TaskSpace(sim.kin)
        self.task.update(sim.data.qpos[:N_JOINTS], sim.data.qvel[:N_JOINTS])
        self.anchor = sim.tip_position()
        self.q_posture = sim.q
        self.cartesian_force = np.zeros(3)

    def compute(self, sim) -> None:
        p = self.params
        d = sim.data
        q, qd = d.qpos[:N_JOINTS], d.qvel[:N_JOINTS]
        ts = self.task
        ts.update(q, qd)
        if sim.control_tick:
            ts.refresh_posture(q, qd, self.q_posture, p.k_null, p.c_null)
        F = p.k * (self.anchor - ts.x) - p.c * ts.twist[:3]
        norm = np.linalg.norm(F)
        if norm > p.f_max:
            F *= p.f_max / norm
        self.cartesian_force = F
        M = p.k_rot * small_rotation_error(self.R_hold, ts.R) - p.c_rot * ts.twist[3:]
        d.ctrl[:N_JOINTS] = sim.kin.gravity(q) + ts.torques(F, M)
