"""Reproduction: the Cartesian impedance controller of Eq. 8 / Eq. 14 and a stiff baseline.

Eq. 8 (world frame)::

    F = K (x* - x) - D ẋ + f_dyn          K = R V Rᵀ (Eq. 9-11), from the learned spec

Eq. 14 is how the paper ran it on the LWR through FRI: ``τ = Jᵀ(F_FRI) + f_dyn`` with the KUKA's
own damping (d_FRI = 0.7) and dynamics compensation. Here ``f_dyn`` is pinocchio's
``nonLinearEffects`` (gravity, Coriolis), and D is the KUKA reading of d_FRI = 0.7 as a damping
*ratio*: ``D = 2 · 0.7 · sqrt(k · m_ref) · I`` with k = 500 N/m and m_ref = 1.5 kg, about
38 N·s/m, on every axis (so the compliant axes do not drift). The orientation is held stiff
(k_rot = 60 N·m/rad) and the posture is kept in the null space.

Eq. 12, feed-forward at 100 Hz: ``x*_t = x*_{t-1} + d v_des Δt``.

**Stopping rule** (the target must not wind the spring up once the tool has arrived or is
blocked): x* advances only while the spring's push along d, ``dᵀ K (x* - x)``, is below
``push_limit`` = 10 N. A blocked tool thus pushes with at most ~10 N and x* waits for it; the run
ends when the tip has been still (< 2 mm/s) for 0.5 s with the rule engaged.

The stiff baseline is position control along the same line: same start, same x*(t), same stopping
rule, but ``K = 3000 N/m · I`` (stiff in every direction) and matching damping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .frames import R_TOOL_DOWN
from .robot import N_JOINTS
from .teaching import TaskSpace

K_PAPER = 500.0  # [N/m] the paper's k (Eq. 10-11)
DAMPING_RATIO = 0.7  # the paper's d_FRI, read as a damping ratio
M_REF = 1.5  # [kg] reference Cartesian mass for D
PUSH_LIMIT = 10.0  # [N] stopping rule threshold
K_STIFF = 3000.0  # [N/m] stiff baseline
_VEE_ROWS, _VEE_COLS = np.array([2, 0, 1]), np.array([1, 2, 0])  # vee of a skew matrix


def damping_for(k: float, ratio: float = DAMPING_RATIO, mass: float = M_REF) -> float:
    """``2 ζ sqrt(k m)`` [N·s/m]."""
    return 2.0 * ratio * np.sqrt(k * mass)


@dataclass(frozen=True)
class ImpedanceParams:
    damping: float = damping_for(K_PAPER)  # [N·s/m] D, isotropic
    push_limit: float = PUSH_LIMIT  # [N]
    k_rot: float = 60.0  # [N·m/rad]
    c_rot: float = 3.0  # [N·m·s/rad]
    k_null: float = 5.0  # [N·m/rad]
    c_null: float = 1.0  # [N·m·s/rad]


class ImpedanceController:
    """Eq. 8 + Eq. 12, steppable: the simulator calls :meth:`compute` every physics step.

    ``stiffness`` (3, 3) [N/m], ``direction`` (3,) unit d, ``speed`` v_des [m/s]. The target x*
    (:attr:`anchor`) starts at the tip position on :meth:`reset`."""

    def __init__(self, stiffness, direction, speed: float,
                 params: ImpedanceParams = ImpedanceParams(), R_hold=R_TOOL_DOWN):
        self.K = np.asarray(stiffness, dtype=float).reshape(3, 3)
        d = np.asarray(direction, dtype=float)
        self.d = d / np.linalg.norm(d)
        self.speed = float(speed)
        self.params = params
        self._K6 = np.zeros((6, 6))
        self._K6[:3, :3] = self.K
        self._K6[3:, 3:] = params.k_rot * np.eye(3)
        self._D6 = np.diag([params.damping] * 3 + [params.c_rot] * 3)
        self._e6 = np.zeros(6)
        self.R_hold = np.asarray(R_hold, dtype=float)
        self.anchor = np.zeros(3)  # x* [m]
        self.cartesian_force = np.zeros(3)  # [N] K (x* - x) - D ẋ of the last step
        self.holding = False  # the stopping rule is engaged
        self.q_posture = np.zeros(N_JOINTS)

    @classmethod
    def from_spec(cls, spec, params: ImpedanceParams = ImpedanceParams()):
        """From a :class:`learner.LearnedSpec` (its K, d and v_des)."""
        return cls(spec.stiffness, spec.direction, spec.speed, params)

    @classmethod
    def stiff_baseline(cls, direction, speed: float, k: float = K_STIFF):
        """Position control along d: ``K = k I``, damping ratio 0.7."""
        params = ImpedanceParams(damping=damping_for(k))
        return cls(k * np.eye(3), direction, speed, params)

    def reset(self, sim) -> None:
        self.task = TaskSpace(sim.kin)
        self.task.update(sim.data.qpos[:N_JOINTS], sim.data.qvel[:N_JOINTS])
        self.anchor = sim.tip_position()
        self.q_posture = sim.q
        self.holding = False
        self.cartesian_force = np.zeros(3)

    def push(self, x) -> float:
        """The spring's push along d [N]: ``dᵀ K (x* - x)``."""
        return float(self.d @ self.K @ (self.anchor - x))

    def compute(self, sim) -> None:
        """One control step (hot path: ~30 numpy/pinocchio calls, no allocation of matrices).

        The 6-D form of Eq. 8 plus the orientation hold: ``W = K6 e - D6 J q̇`` with
        ``K6 = diag(K, k_rot I)``, ``D6 = diag(D I, c_rot I)``, ``e = [x* - x; rot_err]``, and
        ``τ = Jᵀ W + f_dyn + N τ_posture``."""
        p = self.params
        data = sim.data
        q, qd = data.qpos[:N_JOINTS], data.qvel[:N_JOINTS]
        ts = self.task
        ts.update(q, qd)
        x = ts.x
        if sim._step_count % sim._steps_per_sample == 0:  # 100 Hz: Eq. 12 + stopping rule
            ts.refresh_posture(q, qd, self.q_posture, p.k_null, p.c_null)
            self.holding = self.push(x) >= p.push_limit
            if not self.holding:
                self.anchor = self.anchor + self.d * (self.speed * sim.control_period)
        e = self._e6
        e[:3] = self.anchor - x
        E = self.R_hold @ ts.R.T
        e[3:] = 0.5 * (E - E.T)[_VEE_ROWS, _VEE_COLS]  # small-angle rotation error [rad]
        W = self._K6 @ e - self._D6 @ ts.twist
        self.cartesian_force = W[:3]  # Eq. 8 [N]
        data.ctrl[:N_JOINTS] = ts.J.T @ W + sim.kin.nonlinear(q, qd) + ts.tau_posture
