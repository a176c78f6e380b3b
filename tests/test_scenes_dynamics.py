"""The impedance controller on MuJoCo's own J and bias forces (``dynamics="mujoco"``, and its
control periods in C, ``"mujoco-compiled"``): the split step is MuJoCo's own step, the compiled
periods run the same however the simulator is stepped, a recording reads what it reads with
pinocchio's, bad input and a missing build are refused in one line.

The torques, step by step against the pinocchio reference, and where the recorded replays end
are in ``tests/test_scenes_recorded_runs.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

from learner.errors import ComplyError
from scenes import compiled_control
from scenes.impedance import ImpedanceController, PlainImpedanceController
from scenes.replay import ReplayRun
from scenes.sim import RECORDED, Simulator
from scenes.world import build_world

_DOWN = np.array([0.0, 0.0, -1.0])


class _Torques:
    """Writes a fixed torque sequence, one row per control step; ``needs_mj_step1`` as given."""

    def __init__(self, torques, split: bool):
        self.torques, self.needs_mj_step1 = torques, split

    def reset(self, sim) -> None:
        self.i = 0

    def compute(self, sim) -> None:
        sim.data.ctrl[:] = self.torques[self.i % len(self.torques)]
        self.i += 1


def test_a_split_control_step_is_bit_for_bit_the_step_mj_step_makes():
    # the peg landing in the chamfer from a tilted start: contacts, the no-slip pass, the
    # implicit joint damping; the torques a replay computed, replayed with and without the split
    world = build_world("peg-in-hole")
    start = world.scene.sample_starts(np.random.default_rng(6), 1, valid=True)[0]
    run = ReplayRun(world, _FUNNEL_SPEC, start, start_rpy_deg=(8.0, -5.0, 0.0))
    q0, u = run.sim.q, []
    inner = run.controller

    class Logged:
        def reset(self, sim):
            inner.reset(sim)

        def compute(self, sim):
            inner.compute(sim)
            u.append(sim.data.ctrl.copy())

    run.sim.set_controller(Logged())
    for _ in range(100):
        run.tick()
    assert run.sim.data.ncon > 0
    ends = []
    for split in (False, True):
        sim = Simulator(world, _Torques(u, split), q=q0)
        sim.step(1000)
        ends.append(np.r_[sim.data.qpos, sim.data.qvel, sim.data.sensordata])
    assert np.array_equal(ends[0], ends[1])


def test_the_compiled_periods_run_the_same_whatever_the_simulator_is_stepped_by():
    # by 10 ms ticks (one C call each, as a replay steps), by control periods, by 3 steps
    # (across periods and ticks) and by single steps: the very same run, contact included
    world = build_world("peg-in-hole")
    start = world.scene.sample_starts(np.random.default_rng(6), 1, valid=True)[0]
    ends = []
    for chunk in (10, 2, 3, 1):
        run = ReplayRun(world, _FUNNEL_SPEC, start, start_rpy_deg=(8.0, -5.0, 0.0),
                        dynamics="mujoco-compiled")
        for _ in range(1000 // chunk):
            run.sim.step(chunk)
        run.sim.step(1000 % chunk)
        assert run.sim.data.time == pytest.approx(1.0)
        ends.append(np.r_[run.sim.data.qpos, run.sim.data.qvel, run.sim.data.ctrl,
                          run.controller.anchor])
    assert run.sim.data.ncon > 0
    for end in ends[1:]:
        assert np.array_equal(end, ends[0])


def test_a_recording_reads_the_same_with_either_dynamics():
    # what is sampled, and when (MuJoCo's readings of the step's start, the controller's fields
    # of this control step), must not depend on where the controller's J comes from; the
    # compiled periods hand over to the Python MuJoCo path while recording and take back after
    world = build_world("funnel")
    start = world.scene.opening_center + [0.05, 0.0, 0.005]  # over the wall, near the rim
    recordings, ends = [], []
    for dynamics in ("pinocchio", "mujoco", "mujoco-compiled"):
        run = ReplayRun(world, _FUNNEL_SPEC, start, dynamics=dynamics)
        run.tick()
        run.sim.start_recording()
        for _ in range(80):
            run.tick()
        demo = run.sim.stop_recording()
        for _ in range(20):
            run.tick()
        recordings.append({k: demo.channels[k] if k in demo.channels else getattr(demo, k)
                           for k in RECORDED})
        ends.append(np.r_[run.sim.data.qpos, run.sim.data.qvel])
    pin = recordings[0]
    assert len(pin["t"]) == 80 and pin["contact"].any()
    for mj in recordings[1:]:
        assert len(mj["t"]) == 80 and np.array_equal(pin["contact"], mj["contact"])
        for key in RECORDED:
            np.testing.assert_allclose(mj[key], pin[key], rtol=0, atol=1e-10, err_msg=key)
    np.testing.assert_allclose(ends[2], ends[1], rtol=0, atol=1e-12)


def test_without_the_compiled_library_the_compiled_dynamics_is_refused_in_one_line(monkeypatch):
    # no fallback to the Python path (scenes.compiled_control: it would be slower and round
    # differently, silently): one line that says how to build it
    compiled_control.library.cache_clear()
    monkeypatch.setattr(compiled_control, "LIBRARY", "scenes._not_built")
    try:
        with pytest.raises(compiled_control.CompiledControlMissing) as e:
            ReplayRun(build_world("funnel"), _FUNNEL_SPEC, [0.58, 0.02, 0.2],
                      dynamics="mujoco-compiled")
        assert "\n" not in str(e.value) and "pip install -e ." in str(e.value)
        assert isinstance(e.value, ComplyError)
    finally:
        compiled_control.library.cache_clear()


def test_a_failed_compiled_posture_solve_raises_instead_of_going_on():
    # J Jᵀ + ε made indefinite (ε < 0): the Cholesky solve refuses, the run stops with an error
    world = build_world("funnel")
    run = ReplayRun(world, _FUNNEL_SPEC, [0.58, 0.02, 0.2], dynamics="mujoco-compiled")
    run.controller._periods._s.eps = -1.0
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
        run.tick()


class _Spec:
    stiffness = 500.0 * np.outer(_DOWN, _DOWN)
    direction = _DOWN
    speed = 0.03
    rotational = None


_FUNNEL_SPEC = _Spec()


def test_an_unknown_dynamics_is_refused_in_one_line():
    with pytest.raises(ComplyError, match="dynamics: expected one of pinocchio, mujoco"):
        ImpedanceController(np.eye(3), _DOWN, 0.03, dynamics="bullet")
    with pytest.raises(ComplyError, match="reference uses pinocchio"):
        PlainImpedanceController(np.eye(3), _DOWN, 0.03, dynamics="mujoco")
