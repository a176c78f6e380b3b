"""Teaching physics: the gravity-compensated arm pulled by a virtual spring (the operator's hand).

The spring acts on the arm above the wrist sensor (as a hand on the robot does), so the sensor
reads only what the tool exerts on the world. Force on the arm, world frame [N]::

    F = k (anchor - x) - c ẋ,   capped at |F| <= f_max (the whole vector is rescaled: a hand)

The hand also holds the pen upright (a rotational spring, k_rot [N·m/rad], c_rot [N·m·s/rad]) and
the elbow drifts nowhere (a weak joint spring toward the home posture in the Jacobian's null
space). Joint torques: ``τ = g(q) + Jᵀ [F; M] + N (k_q (q_home - q) - c_q q̇)``, g from pinocchio.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .frames import R_TOOL_DOWN, orientation_error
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


def task_torques(kin, q, qd, F, M, q_posture, k_null, c_null) -> np.ndarray:
    """``Jᵀ [F; M] + N τ_posture`` (7,) [N·m] with ``N = I - Jᵀ J⁺ᵀ`` (after ``kin.update``)."""
    J = kin.jacobian()
    tau = J.T @ np.concatenate([F, M])
    JJt = J @ J.T + 1e-6 * np.eye(6)
    tau_post = k_null * (q_posture - q) - c_null * qd
    tau += tau_post - J.T @ np.linalg.solve(JJt, J @ tau_post)
    return tau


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
        self.anchor = sim.tip_position()
        self.q_posture = sim.q
        self.cartesian_force = np.zeros(3)

    def compute(self, sim) -> None:
        p = self.params
        d = sim.data
        q, qd = d.qpos[:N_JOINTS], d.qvel[:N_JOINTS]
        kin = sim.kin
        kin.update(q)
        J = kin.jacobian()
        x = kin.tip_position()
        twist = J @ qd
        F = p.k * (self.anchor - x) - p.c * twist[:3]
        norm = np.linalg.norm(F)
        if norm > p.f_max:
            F *= p.f_max / norm
        self.cartesian_force = F
        M = p.k_rot * orientation_error(self.R_hold, kin.tip_rotation()) - p.c_rot * twist[3:]
        tau = kin.gravity(q) + task_torques(kin, q, qd, F, M, self.q_posture, p.k_null,
                                            p.c_null)
        d.ctrl[:N_JOINTS] = tau
