"""Reproduction: the Cartesian impedance controller of Eq. 8 / Eq. 14 and a stiff baseline.

Eq. 8 (world frame)::

    F = K (x* - x) - D ẋ + f_dyn          K = R V Rᵀ (Eq. 9-11), from the learned spec

Eq. 14 is how the paper ran it on the LWR through FRI: ``τ = Jᵀ(F_FRI) + f_dyn`` with the KUKA's
own damping (d_FRI = 0.7) and dynamics compensation. Here ``f_dyn`` is pinocchio's
``nonLinearEffects`` (gravity, Coriolis), and D is the KUKA reading of d_FRI = 0.7 as a damping
*ratio*: ``D = 2 · 0.7 · sqrt(k · m_ref) · I`` with k = 500 N/m and m_ref = 1.5 kg, about
38 N·s/m, on every axis (so the compliant axes do not drift). The orientation is held stiff
(k_rot = 60 N·m/rad) at ``R_hold`` (the tool pointing down, the orientation every start of the
paper's scenes has) and the posture is kept in the null space.

**6-D** (a spec learned with ``dof=6``, docs/six_d.md): the rotational block of the same law,
``M = K_rot e_rot - D_rot ω`` about the tool tip, with ``K_rot = R_r V_r R_rᵀ`` [N·m/rad] from the
spec instead of ``k_rot I``, and the hold orientation the start's; when the spec has a rotational
direction d_r the target orientation turns about it at ω_des (Eq. 12 for rotation,
``R*_t = exp(d_r ω_des Δt) R*_{t-1}``), under the same kind of stopping rule (its rotational push
``d_rᵀ K_rot e_rot`` below ``torque_limit``). The rotational damping is isotropic, like D:
``D_rot = c_rot I`` with ``c_rot`` from the spec's rotational k by :func:`rotational_damping_for`:
1.0 N·m·s/rad at 60 N·m/rad, scaled with √k (a constant damping ratio). With the 3-D hold's
3 N·m·s/rad the chamfer turned the peg upright from 21 of 24 tilted starts, with 2 from 23, with
1.5 and 1.0 from all 24 (``python -m app.bench.six_d --only damping``, docs/six_d.md); the arm's
own joint damping adds 1.35-1.41 N·m·s/rad about the horizontal axes through the tip.

Eq. 12, feed-forward at 100 Hz: ``x*_t = x*_{t-1} + d v_des Δt``.

**Stopping rule** (the target must not wind the spring up once the tool has arrived or is
blocked): x* advances only while the spring's push along d, ``dᵀ K (x* - x)``, is below
``push_limit`` = 10 N. A blocked tool thus pushes with at most ~10 N and x* waits for it; the run
ends when the tip has been still (< 2 mm/s) for 0.5 s with the rule engaged.

The stiff baseline is position control along the same line: same start, same x*(t), same stopping
rule, but ``K = 3000 N/m · I`` (stiff in every direction) and matching damping.

**Where J and f_dyn come from** (``dynamics``, :data:`DYNAMICS`). ``"pinocchio"`` (the default):
the controller's own model of the arm, as on a real robot; two pinocchio calls per control step
(``computeFrameJacobian``, ``nonLinearEffects``) on the joint state after the last physics step.
``"mujoco"``: the simulator's own quantities at the very same state: the simulator splits the
control step into ``mj_step1`` (position and velocity stages at the current state: the tip
site's pose, ``qfrc_bias`` = Coriolis, centrifugal and gravity, what ``mj_jacSite`` needs), the
controller, and ``mj_step2`` (bit for bit the step ``mj_step`` makes, Euler integrator). Both are
the same arm (the same MJCF; pinocchio's tip frame and MuJoCo's site ``tip`` are the same point,
no gravity compensation, the armature only in the mass matrix), so the torques agree to rounding
(``tests/test_scenes_recorded_runs.py`` measures how far; docs/scenes.md, Speed, what it costs).
``"mujoco-compiled"``: the ``"mujoco"`` path with its control periods in C
(:mod:`scenes.compiled_control`): :meth:`ImpedanceController.run_periods` runs every period up
to the next 100 Hz tick in one call, the 100 Hz update (Eq. 12, the stopping rule) in Python
between calls; a recording runs the ``"mujoco"`` path's Python (the same law, the same arrays).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

import mujoco

from learner.controller import DAMPING_RATIO, K_ROT_HOLD, PUSH_LIMIT
from learner.errors import ComplyError

from . import compiled_control
from .frames import R_TOOL_DOWN, rotation_about
from .robot import N_JOINTS
from .task_space import TaskSpace, rotation_error_map, small_rotation_error

_frame_jacobian, _nonlinear = pin.computeFrameJacobian, pin.nonLinearEffects
_add, _subtract = np.add, np.subtract  # called with a positional out (cheaper than out=)
_LWA = pin.LOCAL_WORLD_ALIGNED
_jac_site, _step1 = mujoco.mj_jacSite, mujoco.mj_step1
#: Where the controller's Jacobian and bias forces come from (module docstring).
DYNAMICS = ("pinocchio", "mujoco", "mujoco-compiled")

K_PAPER = 500.0  # [N/m] the paper's k (Eq. 10-11)
M_REF = 1.5  # [kg] reference Cartesian mass for D
K_STIFF = 3000.0  # [N/m] stiff baseline
C_ROT_HOLD = 3.0  # [N·m·s/rad] its damping
C_ROT_6D = 1.0  # [N·m·s/rad] a 6-D spec's rotational damping at K_ROT_HOLD (module docstring)
TORQUE_LIMIT = 0.5  # [N·m] the rotational stopping rule's threshold


def damping_for(k: float, ratio: float = DAMPING_RATIO, mass: float = M_REF) -> float:
    """``2 ζ sqrt(k m)`` [N·s/m]."""
    return 2.0 * ratio * np.sqrt(k * mass)


def rotational_damping_for(k_rot: float) -> float:
    """A 6-D spec's rotational damping [N·m·s/rad] for its rotational k [N·m/rad]:
    ``C_ROT_6D · sqrt(k_rot / K_ROT_HOLD)``, i.e. ``2 ζ sqrt(k_rot I)`` with ζ = 0.7 and the
    reference inertia I = 0.0085 kg·m² at which 1.0 N·m·s/rad is that ratio at 60 N·m/rad (a
    value chosen by measurement, module docstring, not a measured inertia)."""
    return C_ROT_6D * float(np.sqrt(max(k_rot, 0.0) / K_ROT_HOLD))


@dataclass(frozen=True)
class ImpedanceParams:
    damping: float = damping_for(K_PAPER)  # [N·s/m] D, isotropic
    push_limit: float = PUSH_LIMIT  # [N]
    k_rot: float = K_ROT_HOLD  # [N·m/rad] the hold, when no rotational stiffness is given
    c_rot: float = C_ROT_HOLD  # [N·m·s/rad]
    torque_limit: float = TORQUE_LIMIT  # [N·m] rotational stopping rule (6-D, with d_r)
    k_null: float = 5.0  # [N·m/rad]
    c_null: float = 1.0  # [N·m·s/rad]


class ImpedanceController:
    """Eq. 8 + Eq. 12, steppable: the simulator calls :meth:`compute` every physics step.

    ``stiffness`` (3, 3) [N/m], ``direction`` (3,) unit d, ``speed`` v_des [m/s]. The target x*
    (:attr:`anchor`) starts at the tip position on :meth:`reset`. ``R_hold`` (3, 3) is the
    orientation held (the start's). ``rotational_stiffness`` (3, 3) [N·m/rad] replaces the
    hold's ``k_rot I`` (6-D); ``rotational_direction`` (3,) unit d_r (or None) and
    ``rotational_speed`` ω_des [rad/s] turn the held orientation (module docstring).
    ``dynamics`` (:data:`DYNAMICS`): where J and f_dyn come from (module docstring)."""

    def __init__(self, stiffness, direction, speed: float,
                 params: ImpedanceParams = ImpedanceParams(), R_hold=R_TOOL_DOWN,
                 rotational_stiffness=None, rotational_direction=None,
                 rotational_speed: float = 0.0, dynamics: str = "pinocchio"):
        if dynamics not in DYNAMICS:
            raise ComplyError(f"dynamics: expected one of {', '.join(DYNAMICS)}, got "
                              f"{dynamics!r}")
        self.dynamics = dynamics
        self._mujoco = dynamics != "pinocchio"
        self._compiled = dynamics == "mujoco-compiled"
        if self._compiled:
            compiled_control.library()  # not built: CompiledControlMissing, here, in one line
        self._periods = None  # the compiled side, bound at reset
        self.K = np.asarray(stiffness, dtype=float).reshape(3, 3)
        d = np.asarray(direction, dtype=float)
        self.d = d / np.linalg.norm(d)
        self._dK = self.d @ self.K  # dᵀ K (3,), for the stopping rule
        self.speed = float(speed)
        self.params = params
        self.R_hold = np.array(R_hold, dtype=float)
        self.K_rot = (params.k_rot * np.eye(3) if rotational_stiffness is None
                      else np.asarray(rotational_stiffness, dtype=float).reshape(3, 3))
        self.d_rot = None
        if rotational_direction is not None and rotational_speed > 0:
            d_r = np.asarray(rotational_direction, dtype=float)
            self.d_rot = d_r / np.linalg.norm(d_r)
        self.rotational_speed = float(rotational_speed)
        # W = K6 e - D6 J q̇ as one product [K6, -D6] @ [e; J q̇] on a preallocated 12-vector
        self._KD = np.zeros((6, 12))
        self._KD[:3, :3] = self.K
        self._KD[3:6, 3:6] = self.K_rot
        self._KD[:, 6:] = -np.diag([params.damping] * 3 + [params.c_rot] * 3)
        # e_rot = A vec(R); MuJoCo's site_xmat is row-major, pinocchio's R column-major
        self._rot_map = rotation_error_map(self.R_hold, row_major=self._mujoco)
        self.R_target = self.R_hold.copy()  # R*, turned about d_r when the spec has one
        self.rotation_holding = False  # the rotational stopping rule is engaged
        self._z = np.zeros(12)
        self._e_pos, self._e_rot, self._twist = self._z[:3], self._z[3:6], self._z[6:]
        self._W = np.zeros(6)
        self._tau = np.zeros(N_JOINTS)
        self.anchor = np.zeros(3)  # x* [m]
        self.holding = False  # the stopping rule is engaged
        self.q_posture = np.zeros(N_JOINTS)

    @property
    def needs_mj_step1(self) -> bool:
        """True when the controller reads MuJoCo's J and bias forces: the simulator then runs
        ``mj_step1`` before :meth:`compute` and ``mj_step2`` after it (:mod:`scenes.sim`)."""
        return self._mujoco

    @property
    def runs_periods(self) -> bool:
        """True when the simulator hands its control periods to :meth:`run_periods` (compiled)."""
        return self._compiled

    @property
    def cartesian_force(self) -> np.ndarray:
        """(3,) [N] ``K (x* - x) - D ẋ`` of the last step (Eq. 8; a copy)."""
        return self._W[:3].copy()

    @property
    def orientation_anchor(self) -> np.ndarray:
        """(3, 3) the target orientation R* (the hold, turning about d_r for a 6-D spec)."""
        return self.R_target.copy()

    @property
    def cartesian_torque(self) -> np.ndarray:
        """(3,) [N·m] ``K_rot e_rot - D_rot ω`` of the last step, about the tip (a copy)."""
        return self._W[3:].copy()

    @classmethod
    def from_spec(cls, spec, params: ImpedanceParams | None = None, R_hold=R_TOOL_DOWN,
                  dynamics: str = "pinocchio"):
        """From a :class:`learner.LearnedSpec` (its K, d and v_des; for a 6-D spec also its
        K_rot, d_r and ω_des, with ``c_rot`` derived from its rotational k), holding
        ``R_hold`` (3, 3)."""
        rot = getattr(spec, "rotational", None)
        if rot is None:
            return cls(spec.stiffness, spec.direction, spec.speed,
                       ImpedanceParams() if params is None else params, R_hold,
                       dynamics=dynamics)
        if params is None:
            params = ImpedanceParams(c_rot=rotational_damping_for(rot.k))
        return cls(spec.stiffness, spec.direction, spec.speed, params, R_hold,
                   rotational_stiffness=rot.stiffness, rotational_direction=rot.direction,
                   rotational_speed=rot.speed, dynamics=dynamics)

    @classmethod
    def twin_of(cls, controller: "ImpedanceController", dynamics: str = "pinocchio"):
        """A controller of this class with ``controller``'s gains, direction, speeds and hold,
        its J and f_dyn from ``dynamics`` (the tests' references)."""
        c = controller
        return cls(c.K, c.d, c.speed, c.params, c.R_hold, rotational_stiffness=c.K_rot,
                   rotational_direction=c.d_rot, rotational_speed=c.rotational_speed,
                   dynamics=dynamics)

    @classmethod
    def stiff_baseline(cls, direction, speed: float, k: float = K_STIFF, R_hold=R_TOOL_DOWN,
                       dynamics: str = "pinocchio"):
        """Position control along d: ``K = k I``, damping ratio 0.7."""
        params = ImpedanceParams(damping=damping_for(k))
        return cls(k * np.eye(3), direction, speed, params, R_hold, dynamics=dynamics)

    def reset(self, sim) -> None:
        data = sim.data
        # views into MjData and pinocchio's data, bound once (the buffers never move)
        self._q, self._qd = data.qpos[:N_JOINTS], data.qvel[:N_JOINTS]
        self._ctrl = data.ctrl[:N_JOINTS]
        self._kin = kin = sim.kin
        self.task = ts = TaskSpace(kin)
        ts.twist = self._twist  # the twist lives in the stacked vector [e; J q̇]
        ts.update(self._q, self._qd)
        self._x = ts.x
        self._R_vec = ts.R.T.reshape(9)  # a view (pinocchio's R is column-major)
        assert np.shares_memory(self._R_vec, ts.R)
        # what compute() reads every call, in one tuple: the views above and the preallocated
        # vectors it fills in place
        self._hot = (self._q, self._qd, kin.model, kin.data, kin.tip_frame, self._twist,
                     self._e_pos, self._e_rot, self._R_vec, self._x, self._z, self._W,
                     self._tau, ts.tau_posture, self._ctrl)
        if self._mujoco:
            self._bind_mujoco(sim)
        self._dx = self.d * (self.speed * sim.control_period)
        self.anchor = sim.tip_position()
        self.q_posture = sim.q
        self.holding = False
        self.rotation_holding = False
        if self.d_rot is not None:  # R* turns: start it at the hold orientation again
            self.R_target = self.R_hold.copy()
            self._rot_map = rotation_error_map(self.R_target, row_major=self._mujoco)
            self._dR = rotation_about(self.d_rot, self.rotational_speed * sim.control_period)
            self._drK = self.d_rot @ self.K_rot
        self._W[:] = 0.0
        if self._compiled:  # bound after q_posture: the C side keeps its own copy of q₀
            self._periods = compiled_control.CompiledPeriods(sim, self, self.task.J, self._W,
                                                             self.task.tau_posture)

    def _bind_mujoco(self, sim) -> None:
        """The MuJoCo path's arrays, bound once (MjData's buffers never move): views of the tip
        site's pose (``_x``, ``_R_vec``: what pinocchio's placement gives the other path), and
        the (8, 7) stack ``[J; f_dyn; N τ_posture]`` whose product with ``[W; 1; 1]`` is the
        torque (``mj_jacSite`` fills J's rows, the posture refresh the last row)."""
        m, d = sim.model, sim.data
        if m.nv != N_JOINTS or m.nu != N_JOINTS:
            raise ComplyError(f"dynamics='mujoco': expected a world whose only joints and motors "
                              f"are the arm's {N_JOINTS}, got nv = {m.nv}, nu = {m.nu}")
        if m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            raise ComplyError("dynamics='mujoco': mj_step1/mj_step2 cannot split an RK4 step")
        site = sim.world.ids.tip_site
        self._Jx = Jx = np.zeros((8, N_JOINTS))
        self._Wx = Wx = np.zeros(8)
        Wx[6:] = 1.0
        self._W = W = Wx[:6]
        self.task.J = J = Jx[:6]  # the posture refresh reads J and writes N τ_posture into Jx[7]
        self.task.tau_posture = Jx[7]
        self._x, self._R_vec = d.site_xpos[site], d.site_xmat[site]
        self._hot_mj = (m, d, site, Jx[:3], Jx[3:6], J, Jx[6], d.qfrc_bias, self._q, self._qd,
                        self._twist, self._e_pos, self._e_rot, self._R_vec, self._x, self._z,
                        W, Wx, Jx, self._ctrl)

    def push(self, x) -> float:
        """The spring's push along d [N]: ``dᵀ K (x* - x)``."""
        return float(self._dK.dot(self.anchor - x))

    def compute(self, sim) -> None:
        """One control step, the hot path: two pinocchio calls and seven numpy products and sums
        into preallocated arrays (nothing allocated but what pinocchio returns).

        The 6-D form of Eq. 8 plus the orientation hold: ``W = K6 e - D6 J q̇`` with
        ``K6 = diag(K, k_rot I)``, ``D6 = diag(D I, c_rot I)``, ``e = [x* - x; rot_err]``, and
        ``τ = Jᵀ W + f_dyn + N τ_posture``. :class:`PlainImpedanceController` is the same law
        written as the equation; a test holds the two to the same torques."""
        if self._mujoco:
            self._compute_mujoco(sim)
            return
        q, qd, model, pdata, frame, twist, e_pos, e_rot, R_vec, x, z, W, tau, tau_posture, \
            ctrl = self._hot
        J = _frame_jacobian(model, pdata, q, frame, _LWA)  # FK, tip placement, J
        self.task.J = J
        J.dot(qd, twist)  # = ts.twist (ndarray.dot: np.dot without its dispatch, same BLAS)
        if sim.control_tick:  # 100 Hz: the posture torque, Eq. 12 and the stopping rule
            p = self.params
            self.task.refresh_posture(q, qd, self.q_posture, p.k_null, p.c_null)
            self._on_tick(x)
        _subtract(self.anchor, x, e_pos)
        self._rot_map.dot(R_vec, e_rot)  # small-angle rotation error [rad]
        self._KD.dot(z, W)
        W.dot(J, tau)  # Jᵀ W
        _add(tau, _nonlinear(model, pdata, q, qd), tau)  # f_dyn (gravity, Coriolis)
        _add(tau, tau_posture, ctrl)

    def _compute_mujoco(self, sim) -> None:
        """The same law on MuJoCo's quantities, between the simulator's ``mj_step1`` and
        ``mj_step2``: one MuJoCo call and six numpy products and copies into preallocated
        arrays. ``mj_jacSite`` gives the tip's Jacobian as pinocchio's ``LOCAL_WORLD_ALIGNED``
        one (translational rows, then rotational, world axes), ``qfrc_bias`` what
        ``nonLinearEffects`` gives."""
        m, d, site, jacp, jacr, J, bias_row, bias, q, qd, twist, e_pos, e_rot, R_vec, x, z, W, \
            Wx, Jx, ctrl = self._hot_mj
        _jac_site(m, d, jacp, jacr, site)
        bias_row[:] = bias  # f_dyn (gravity, Coriolis), at the state mj_step1 saw
        J.dot(qd, twist)
        if sim.control_tick:  # 100 Hz: the posture torque (into Jx[7]), Eq. 12, stopping rule
            p = self.params
            self.task.refresh_posture(q, qd, self.q_posture, p.k_null, p.c_null)
            self._on_tick(x)
        _subtract(self.anchor, x, e_pos)
        self._rot_map.dot(R_vec, e_rot)
        self._KD.dot(z, W)
        Wx.dot(Jx, ctrl)  # [W; 1; 1] @ [J; f_dyn; N τ_posture] = Jᵀ W + f_dyn + N τ_posture

    def run_periods(self, sim, n_steps: int) -> None:
        """``dynamics="mujoco-compiled"``: ``n_steps`` physics steps from a control step, up to
        the next 100 Hz tick at most, in one C call (:mod:`scenes.compiled_control`). At a tick
        ``mj_step1`` runs here first, so that the 100 Hz update (Eq. 12, the stopping rule, R*'s
        turn) reads the tip at the current state, as :meth:`compute` reads it."""
        tick = sim.control_tick
        if tick:
            _step1(sim.model, sim.data)
            self._on_tick(self._x)
        self._periods.run(self, n_steps, sim.control_every, tick)

    def _on_tick(self, x) -> None:
        """The 100 Hz update: Eq. 12 under the stopping rule, and the target orientation's turn."""
        self.holding = self.push(x) >= self.params.push_limit
        if not self.holding:
            self.anchor = self.anchor + self._dx
        if self.d_rot is not None:
            self._turn_target()

    def _turn_target(self) -> None:
        """Eq. 12 for rotation (100 Hz): ``R* <- exp(d_r ω_des Δt) R*`` while the rotational
        push ``d_rᵀ K_rot e_rot`` is below ``torque_limit`` (6-D specs with a direction only)."""
        e_rot = self._rot_map @ self._R_vec
        self.rotation_holding = float(self._drK @ e_rot) >= self.params.torque_limit
        if not self.rotation_holding:
            self.R_target = self._dR @ self.R_target
            self._rot_map = rotation_error_map(self.R_target, row_major=self._mujoco)


class PlainImpedanceController(ImpedanceController):
    """:class:`ImpedanceController` written as its equation, nothing preallocated or bound: the
    reference its hot path is tested against (the same torques step by step, to rounding).

    Eq. 8 / Eq. 14 with the orientation hold and the null-space posture::

        e = [x* - x; rot_err(R*, R)],   [ẋ; ω] = J q̇
        F = K e_pos - D ẋ,   M = K_rot e_rot - D_rot ω
        τ = Jᵀ [F; M] + f_dyn + N (k_q (q₀ - q) - c_q q̇),   N = I - Jᵀ (J Jᵀ + ε)⁻¹ J

    with the posture torque refreshed at 100 Hz and the same 100 Hz update (Eq. 12, stopping
    rule) as the fast controller. Slower (it allocates every quantity): for tests. Always
    pinocchio's dynamics: it is the reference the MuJoCo path is held to as well."""

    def __init__(self, *args, dynamics: str = "pinocchio", **kwargs):
        if dynamics != "pinocchio":
            raise ComplyError("PlainImpedanceController: the reference uses pinocchio's "
                              "dynamics only")
        super().__init__(*args, **kwargs)

    def reset(self, sim) -> None:
        super().reset(sim)
        self.tau_posture = np.zeros(N_JOINTS)  # [N·m] held between 100 Hz refreshes

    def compute(self, sim) -> None:
        kin, p = sim.kin, self.params
        q, qd = sim.data.qpos[:N_JOINTS].copy(), sim.data.qvel[:N_JOINTS].copy()
        J = pin.computeFrameJacobian(kin.model, kin.data, q, kin.tip_frame, _LWA)  # (6, 7)
        tip = kin.data.oMf[kin.tip_frame]
        x, R = tip.translation.copy(), tip.rotation.copy()
        if sim.control_tick:
            N = np.eye(N_JOINTS) - J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(6), J)
            self.tau_posture = N @ (p.k_null * (self.q_posture - q) - p.c_null * qd)
            self._on_tick(x)
        e_pos, e_rot = self.anchor - x, small_rotation_error(self.R_target, R)
        twist = J @ qd
        F = self.K @ e_pos - p.damping * twist[:3]
        M = self.K_rot @ e_rot - p.c_rot * twist[3:]
        W = np.concatenate([F, M])
        self._W[:] = W
        f_dyn = pin.nonLinearEffects(kin.model, kin.data, q, qd)
        sim.data.ctrl[:N_JOINTS] = J.T @ W + f_dyn + self.tau_posture
