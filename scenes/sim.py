"""The stepping simulator: one object owns MjData; a controller is plugged in and called every step.

The studio calls :meth:`Simulator.step` from its loop (real time), the run-to-completion helpers
(:mod:`scenes.replay`, :mod:`scenes.teacher`) call it in a tight loop. Physics runs at 1 kHz, the
controller at 500 Hz (``control_every=2``, torques held in between), x* updates and recording at
100 Hz. A controller is any object
with ``reset(sim)`` and ``compute(sim)``; ``compute`` writes ``sim.data.ctrl`` (joint torques
[N·m]) from the state it reads (through ``sim.kin``, pinocchio, as a real robot controller would).
A controller whose ``needs_mj_step1`` is true reads MuJoCo's own position- and velocity-dependent
quantities instead (``scenes.impedance``, ``dynamics="mujoco"``): its control steps run as
``mj_step1``, ``compute``, ``mj_step2``, which is bit for bit the step ``mj_step`` makes (Euler
integrator), with those quantities computed at the current state first. A controller whose
``runs_periods`` is true (``dynamics="mujoco-compiled"``) is handed the control periods up to
each 100 Hz tick instead (``run_periods(sim, n)``, one call into C), except while recording.

Sensor convention (see :mod:`learner.demonstration`): MuJoCo's force sensor on site ``ft`` gives
the force the sensor body exerts on the tool, in the site frame. The tool's equation of motion is
``f_sensor + f_env_on_tool + m g = m a``; with ``a ≈ 0`` the force the tool exerts on the
environment is ``f = -f_env_on_tool = R_site f_sensor + m_tool g`` (tared: the tool weight is
removed). Pushing down into a funnel gives ``f_z < 0``.

Torques: the ``torque`` channel is MuJoCo's torque sensor as it reads, in world axes: the torque
the sensor exerts on the tool about the sensor site ``ft`` (not tared). The learner's torque is
``torque_tip``, the torque the tool exerts on the environment about the **tool tip**, tared like
f (the same statics, moments taken about the tip)::

    τ_tip = τ_sensor + (p_ft - p_tip) × F_sensor + (c_tool - p_tip) × m_tool g

with F_sensor = R_site f_sensor (world) and c_tool the tool's centre of mass. About the tip
because the impedance controller's rotational stiffness acts about the tip: a push through the
tip reads no torque, a contact on the peg's rim reads its lever (docs/formats.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import mujoco
import numpy as np

from learner.demonstration import Demonstration
from learner.errors import ComplyError

from .frames import mat_to_quat_wxyz
from .kinematics import Kinematics
from .robot import HOME_Q, N_JOINTS
from .world import RECORD_HZ, World

GRAVITY = np.array([0.0, 0.0, -9.81])
_BAD_WARNINGS = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQPOS,
                 mujoco.mjtWarning.mjWARN_BADQVEL)
_OBJ_SITE = mujoco.mjtObj.mjOBJ_SITE
_BAD_WARNING_INDEX = tuple(int(w) for w in _BAD_WARNINGS)
_add, _subtract = np.add, np.subtract
MAX_TIP_SPEED = 5.0  # [m/s] above this the simulation is called unstable
#: The controller runs every CONTROL_EVERY physics steps (500 Hz torque updates held over two
#: 1 kHz physics steps); this keeps simulation + control within 2x of raw stepping.
CONTROL_EVERY = 2
#: The channels of a recording beside t, x, f and contact (:meth:`Simulator.start_recording`).
CHANNELS = ("spring_force", "anchor", "q", "quat_tool", "torque", "torque_tip", "anchor_quat")
#: Everything a recording holds, each sampled at 100 Hz.
RECORDED = ("t", "x", "f", "contact") + CHANNELS
_RECORDED_TAIL = {"t": (), "x": (3,), "f": (3,), "spring_force": (3,), "anchor": (3,),
                  "q": (N_JOINTS,), "quat_tool": (4,), "torque": (3,), "torque_tip": (3,),
                  "anchor_quat": (4,)}


def _cross(a, b) -> np.ndarray:
    """``np.cross`` of two 3-vectors, the same products and differences on Python floats (a
    tenth of its time: a replay of a tilted start reads the tip torque every 10 ms)."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


class SimulationUnstable(ComplyError):
    """The physics blew up (NaN, MuJoCo warning, runaway speed); the run was stopped."""


class Controller(Protocol):
    def reset(self, sim: "Simulator") -> None: ...
    def compute(self, sim: "Simulator") -> None: ...


@dataclass(frozen=True)
class Contact:
    """One tool-fixture contact, world frame: point [m], normal (unit, from fixture to tool),
    force [N] the fixture exerts on the tool."""

    position: np.ndarray
    normal: np.ndarray
    force: np.ndarray


@dataclass(frozen=True, eq=False)
class SimState:
    """A snapshot for drawing and recording, all world frame."""

    t: float  # [s]
    tip_position: np.ndarray  # (3,) [m]
    tip_quat_wxyz: np.ndarray  # (4,)
    tip_velocity: np.ndarray  # (3,) [m/s]
    force: np.ndarray  # (3,) [N] tool on environment, tared (the learner's f)
    torque: np.ndarray  # (3,) [N·m] sensor torque, world axes
    spring_force: np.ndarray  # (3,) [N] the controller's Cartesian force (spring or impedance)
    anchor: np.ndarray  # (3,) [m] the spring anchor or the impedance target x*
    in_contact: bool
    q: np.ndarray  # (7,) [rad]
    torque_tip: np.ndarray  # (3,) [N·m] tool on environment about the tip, tared, world axes
    anchor_quat_wxyz: np.ndarray  # (4,) the controller's orientation anchor (or the tool's)


class Simulator:
    """Owns ``data`` (MjData) for ``world``; ``step()`` runs controller + physics."""

    def __init__(self, world: World, controller: Controller | None = None, q=None,
                 control_every: int = CONTROL_EVERY):
        self.world = world
        self.model = world.model
        self.data = world.new_data()
        self.kin = Kinematics(world.pin_model, world.ids.pin_tip_frame)
        self.controller = controller
        self._record: dict[str, list] | None = None
        self._steps_per_sample = max(1, int(round(1.0 / (RECORD_HZ * self.model.opt.timestep))))
        if control_every < 1 or self._steps_per_sample % control_every:
            raise ComplyError(f"control_every: expected a divisor of {self._steps_per_sample} "
                              f"(physics steps per 100 Hz tick), got {control_every}")
        self.control_every = int(control_every)
        self._step_count = 0
        self._touched = False
        # bound once for check_stable (MjData's buffers never move)
        self._v6 = np.empty(6)
        self._contact_buf = np.empty(6)
        self._v_lin = self._v6[3:]
        self._tip_site = world.ids.tip_site
        self._qpos, self._qvel = self.data.qpos, self.data.qvel
        self._warning_numbers = self.data.warning.number
        self.reset(q)

    # ---- lifecycle -------------------------------------------------------------------------
    def reset(self, q=None) -> None:
        """Arm at rest at ``q`` (7,) [rad] (default: home), time 0, controller reset."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:N_JOINTS] = HOME_Q if q is None else np.asarray(q, dtype=float)
        mujoco.mj_forward(self.model, self.data)
        self._step_count = 0
        self._touched = False
        if self.controller is not None:
            self.controller.reset(self)

    def set_controller(self, controller: Controller | None) -> None:
        self.controller = controller
        if controller is not None:
            controller.reset(self)

    @property
    def t(self) -> float:
        return float(self.data.time)

    @property
    def dt(self) -> float:
        return float(self.model.opt.timestep)

    @property
    def control_period(self) -> float:
        """[s] between 100 Hz ticks (recording, x* updates)."""
        return self._steps_per_sample * self.dt

    @property
    def steps_per_tick(self) -> int:
        """Physics steps per 100 Hz tick (10 at 1 kHz)."""
        return self._steps_per_sample

    @property
    def control_tick(self) -> bool:
        """True on the physics steps where a 100 Hz update is due (x* of Eq. 12, recording)."""
        return self._step_count % self._steps_per_sample == 0

    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics steps; raises :class:`SimulationUnstable` on a blow-up."""
        if self._record is None:
            self._run(n)
        else:
            self._run_recording(n)
        self.check_stable()

    def _run(self, n: int) -> None:
        """``n`` physics steps, the controller at every ``control_every``-th: one ``mj_step``
        call per control period (MuJoCo's ``nstep``, the very same steps as one call each)."""
        d, m, every, mj_step = self.data, self.model, self.control_every, mujoco.mj_step
        k, end = self._step_count, self._step_count + n
        compute = None if self.controller is None else self.controller.compute
        if compute is None:
            if n > 0:
                mj_step(m, d, n)
            self._step_count = end
            return
        lead = min(-k % every, n)  # physics steps before the next control step
        if lead:
            mj_step(m, d, lead)
            k += lead
        if getattr(self.controller, "runs_periods", False):
            self._run_periods(k, end)
            return
        if getattr(self.controller, "needs_mj_step1", False):
            self._run_split(k, end)
            return
        while k < end:
            self._step_count = k  # the controller reads it (100 Hz ticks)
            compute(self)
            mj_step(m, d, min(every, end - k))
            k += every
        self._step_count = end

    def _run_split(self, k: int, end: int) -> None:
        """:meth:`_run`'s control periods from step ``k`` (a control step) to ``end`` for a
        controller that reads ``mj_step1``'s quantities: ``mj_step1``, the controller,
        ``mj_step2``, then the period's other steps in one ``mj_step`` call."""
        d, m, every, compute = self.data, self.model, self.control_every, self.controller.compute
        step1, step2, mj_step = mujoco.mj_step1, mujoco.mj_step2, mujoco.mj_step
        while k < end:
            self._step_count = k
            step1(m, d)
            compute(self)
            step2(m, d)
            rest = min(every, end - k) - 1
            if rest:
                mj_step(m, d, rest)
            k += every
        self._step_count = end

    def _run_periods(self, k: int, end: int) -> None:
        """:meth:`_run_split`'s periods for a controller that runs them itself (compiled:
        ``run_periods(sim, n)``), one call per stretch up to the next 100 Hz tick, so that its
        100 Hz update runs in Python between calls."""
        per, run = self._steps_per_sample, self.controller.run_periods
        while k < end:
            stop = min(end, k - k % per + per)
            self._step_count = k
            run(self, stop - k)
            k = stop
        self._step_count = end

    def _run_recording(self, n: int) -> None:
        d, m = self.data, self.model
        compute = None if self.controller is None else self.controller.compute
        every, per, mj_step = self.control_every, self._steps_per_sample, mujoco.mj_step
        split = getattr(self.controller, "needs_mj_step1", False)
        k = self._step_count
        for _ in range(n):
            self._step_count = k
            control = compute is not None and k % every == 0
            if control and split:
                self._split_step_recording(compute, k % per == 0)
            else:
                if control:
                    compute(self)
                if k % per == 0:
                    self._sample()
                    self._touched = False
                mj_step(m, d)
            # only the tool collides (arm geoms have contype 0, fixtures are static), so
            # any contact is a tool-fixture contact; sliding contacts can drop out for a
            # single 1 ms step, so the 100 Hz flag means "touched during this 10 ms window"
            # (tracked only while recording: nothing else reads it)
            self._touched = self._touched or d.ncon > 0
            k += 1
        self._step_count = k

    def _split_step_recording(self, compute, sample: bool) -> None:
        """One control step of a ``needs_mj_step1`` controller while recording. The sample reads
        MuJoCo's quantities before ``mj_step1`` recomputes them at the current state (as every
        other sample reads them: those of the step's start), and the controller's fields after
        it computed (as every other sample reads them)."""
        m, d = self.model, self.data
        if sample:
            self._sample()
            self._touched = False
        mujoco.mj_step1(m, d)
        compute(self)
        if sample:
            r, ctrl = self._record, self.controller
            r["spring_force"][-1] = np.array(getattr(ctrl, "cartesian_force",
                                                     r["spring_force"][-1]), dtype=float)
            r["anchor"][-1] = np.array(getattr(ctrl, "anchor", r["anchor"][-1]), dtype=float)
            if hasattr(ctrl, "orientation_anchor"):
                r["anchor_quat"][-1] = mat_to_quat_wxyz(ctrl.orientation_anchor)
        mujoco.mj_step2(m, d)

    def check_stable(self) -> None:
        # run once per step() call (the replay's 100 Hz tick): views and indices are bound once
        d, numbers = self.data, self._warning_numbers
        i, j, k = _BAD_WARNING_INDEX
        if numbers[i] or numbers[j] or numbers[k]:
            w = next(w for w in _BAD_WARNINGS if numbers[int(w)] > 0)
            raise SimulationUnstable(
                f"simulation unstable at t = {d.time:.3f} s ({mujoco.mjtWarning(w).name}); "
                f"stopped")
        # a NaN or inf anywhere makes the sum of squares non-finite (cheaper than isfinite)
        qpos, qvel = self._qpos, self._qvel
        if not math.isfinite(qpos.dot(qpos) + qvel.dot(qvel)):
            raise SimulationUnstable(f"simulation unstable at t = {d.time:.3f} s (NaN); stopped")
        mujoco.mj_objectVelocity(self.model, d, _OBJ_SITE, self._tip_site, self._v6, 0)
        v = self._v_lin
        if v.dot(v) > MAX_TIP_SPEED ** 2:
            raise SimulationUnstable(
                f"simulation unstable at t = {d.time:.3f} s (tool tip faster than "
                f"{MAX_TIP_SPEED} m/s); stopped")

    # ---- readings (MuJoCo truth, world frame) -----------------------------------------------
    @property
    def q(self) -> np.ndarray:
        return self.data.qpos[:N_JOINTS].copy()

    def tip_position(self) -> np.ndarray:
        return self.data.site_xpos[self.world.ids.tip_site].copy()

    def tip_rotation(self) -> np.ndarray:
        return self.data.site_xmat[self.world.ids.tip_site].reshape(3, 3).copy()

    def tip_velocity(self) -> np.ndarray:
        v = np.empty(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_SITE,
                                 self.world.ids.tip_site, v, 0)
        return v[3:].copy()

    def sensor_wrench(self) -> tuple[np.ndarray, np.ndarray]:
        """Tared force (3,) [N] the tool exerts on the environment and sensor torque (3,) [N·m],
        both world frame (module docstring)."""
        ids, d = self.world.ids, self.data
        R = d.site_xmat[ids.ft_site].reshape(3, 3)
        f = R @ d.sensordata[ids.force_adr:ids.force_adr + 3] + self.world.tool_mass * GRAVITY
        torque = R @ d.sensordata[ids.torque_adr:ids.torque_adr + 3]
        return f, torque

    def tip_torque(self, f=None, torque=None) -> np.ndarray:
        """The torque (3,) [N·m] the tool exerts on the environment about the tool tip, tared,
        world axes (module docstring); ``f``, ``torque``: :meth:`sensor_wrench`'s, if at hand."""
        if f is None or torque is None:
            f, torque = self.sensor_wrench()
        ids, d, m = self.world.ids, self.data, self.world.tool_mass
        tip = d.site_xpos[ids.tip_site]
        weight = m * GRAVITY
        lever_ft = d.site_xpos[ids.ft_site] - tip
        lever_com = d.subtree_com[ids.tool_body] - tip
        return torque + _cross(lever_ft, f - weight) + _cross(lever_com, weight)

    def contacts(self) -> list[Contact]:
        """Tool-fixture contacts with their forces (world frame)."""
        ids, d, m = self.world.ids, self.data, self.model
        out, buf = [], np.empty(6)
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if g1 in ids.tool_geoms and g2 in ids.fixture_geoms:
                sign = -1.0  # frame normal points from geom1 (tool) to geom2 (fixture)
            elif g2 in ids.tool_geoms and g1 in ids.fixture_geoms:
                sign = 1.0
            else:
                continue
            mujoco.mj_contactForce(m, d, i, buf)
            frame = c.frame.reshape(3, 3)
            f_world = frame.T @ buf[:3]  # the force geom1 exerts on geom2 (normal: 1 -> 2)
            f_on_tool = f_world if g2 in ids.tool_geoms else -f_world
            out.append(Contact(c.pos.copy(), sign * frame[0].copy(), f_on_tool))
        return out

    def in_contact(self) -> bool:
        ids, d = self.world.ids, self.data
        for i in range(d.ncon):
            g1, g2 = int(d.contact[i].geom1), int(d.contact[i].geom2)
            if (g1 in ids.tool_geoms and g2 in ids.fixture_geoms) or (
                    g2 in ids.tool_geoms and g1 in ids.fixture_geoms):
                return True
        return False

    def contact_force(self) -> np.ndarray:
        """Sum (3,) [N] of the fixture's contact forces on the tool (the sum of
        :meth:`contacts`' forces, without building them: a replay reads it every 10 ms)."""
        d = self.data
        total = np.zeros(3)
        if d.ncon == 0:
            return total
        ids, m, buf = self.world.ids, self.model, self._contact_buf
        tool, fixture, force = ids.tool_geoms, ids.fixture_geoms, buf[:3]
        con = d.contact
        frames = con.frame.reshape(-1, 3, 3)
        for i, (g1, g2) in enumerate(con.geom.tolist()):
            if g2 in tool and g1 in fixture:
                on_tool = _add  # the force geom1 exerts on geom2 is the force on the tool
            elif g1 in tool and g2 in fixture:
                on_tool = _subtract
            else:
                continue
            mujoco.mj_contactForce(m, d, i, buf)
            on_tool(total, force.dot(frames[i]), total)  # frame.T @ f: contact -> world
        return total

    def state(self) -> SimState:
        f, torque = self.sensor_wrench()
        ctrl = self.controller
        spring = getattr(ctrl, "cartesian_force", np.zeros(3))
        anchor = getattr(ctrl, "anchor", self.tip_position())
        R = self.tip_rotation()
        R_anchor = getattr(ctrl, "orientation_anchor", R)
        return SimState(self.t, self.tip_position(), mat_to_quat_wxyz(R),
                        self.tip_velocity(), f, torque, np.array(spring, dtype=float),
                        np.array(anchor, dtype=float), self.in_contact(), self.q,
                        self.tip_torque(f, torque), mat_to_quat_wxyz(R_anchor))

    # ---- recording at 100 Hz ----------------------------------------------------------------
    def start_recording(self) -> None:
        """Record every 100 Hz tick from now on: :data:`RECORDED` (core fields and channels)."""
        self._touched = False  # the contact window starts now
        self._record = {k: [] for k in RECORDED}

    @property
    def recording(self) -> bool:
        """True between :meth:`start_recording` and :meth:`stop_recording`."""
        return self._record is not None

    @property
    def n_recorded(self) -> int:
        """Samples recorded so far (0 when not recording)."""
        return 0 if self._record is None else len(self._record["t"])

    def recorded(self, key: str, start: int = 0) -> np.ndarray:
        """The samples of ``key`` (one of :data:`RECORDED`) so far, from sample ``start`` on, as
        a new array: ``t`` (N,) [s] of simulated time, ``x`` (N, 3) [m], ``f`` (N, 3) [N],
        ``contact`` (N,) bool, or a channel. For live views of a recording under way (and the
        studio's journal of it, which takes only the new samples); empty when not recording."""
        if key not in RECORDED:
            raise ComplyError(f"recorded: expected one of {', '.join(RECORDED)}, got {key!r}")
        rows = [] if self._record is None else self._record[key][start:]
        if key == "contact":
            return np.array(rows, dtype=bool)
        return np.array(rows, dtype=float).reshape((len(rows),) + _RECORDED_TAIL[key])

    def _sample(self) -> None:
        s = self.state()
        r = self._record
        for key, value in (("t", s.t), ("x", s.tip_position), ("f", s.force),
                           ("contact", s.in_contact or self._touched),
                           ("spring_force", s.spring_force),
                           ("anchor", s.anchor), ("q", s.q), ("quat_tool", s.tip_quat_wxyz),
                           ("torque", s.torque), ("torque_tip", s.torque_tip),
                           ("anchor_quat", s.anchor_quat_wxyz)):
            r[key].append(value)

    def stop_recording(self, name: str = "", meta: dict | None = None) -> Demonstration:
        """The samples since :meth:`start_recording` as a :class:`Demonstration`
        (:func:`recorded_demonstration`)."""
        r, self._record = self._record, None
        n = 0 if r is None else len(r["t"])
        arrays = {k: np.array(r[k], dtype=bool if k == "contact" else float) for k in RECORDED} \
            if n else {}
        return recorded_demonstration(arrays, name, meta)


def recorded_demonstration(arrays: dict[str, np.ndarray], name: str = "",
                           meta: dict | None = None) -> Demonstration:
    """A recording's samples (:data:`RECORDED`, each (N, ...), ``contact`` bool) as a
    :class:`Demonstration`, its time ``t`` [s] counted from the first sample. Samples from the
    first one holding a non-finite value on are left out (a blow-up keeps what was recorded
    before it). ComplyError when fewer than 2 remain."""
    n = len(arrays["t"]) if arrays else 0
    for k, a in arrays.items():
        if k != "contact":
            bad = ~np.isfinite(a.reshape(len(a), -1)).all(axis=1)
            if bad.any():
                n = min(n, int(np.argmax(bad)))
    if n < 2:
        raise ComplyError("recording: fewer than 2 samples were recorded")
    a = {k: v[:n] for k, v in arrays.items()}
    channels = {k: a[k] for k in CHANNELS}
    return Demonstration(a["t"] - a["t"][0], a["x"], a["f"], a["contact"], channels, name,
                         meta or {})
