"""Replays and demonstrations end exactly where they ended before the controller was sped up.

``tests/data/scenes_recorded_runs.json`` holds, recorded from the code before the speed-up of
issue 18 (commit 307edcc), the final state of a set of replays (several scenes, seeded starts,
3-D and 6-D specs, the stiff and soft-wrist baselines, tilted starts) and a digest of a set of
demonstrations by both teachers. A replay must end in the same state to 1e-9; a demonstration
must be the same bit for bit (the same seed gives the same demonstration).

Why so strict: three units in the last place of the torques move a peg-in-hole replay's final
tip by up to 3e-5 m and its largest contact force by up to 2 N (contact is chaotic), so only an
optimisation that computes the very same floating-point torques keeps the bench's figures.
The recorded states hold on this machine's numpy/OpenBLAS build and CPU kernel; another BLAS
kernel (another CPU) may round the controller's products differently and move the chaotic cases
for the code before as much as for the code after.

The controller on MuJoCo's own J and bias forces (``dynamics="mujoco"``, not the default) is held
to the plain pinocchio controller's torques at every control step, and to the recorded states
where contact does not amplify rounding (:data:`MUJOCO_SAME_STATE`); the others keep their verdicts
(the last test's docstring says what moved and by how much). Its control periods in C
(``dynamics="mujoco-compiled"``) are held to both, the plain controller and the Python MuJoCo path,
at every control step, and to the same recorded states and verdicts.

``python tests/test_scenes_recorded_runs.py --record`` rewrites the file (only to record a change
of outcome that is meant).
"""

from __future__ import annotations

import hashlib
import json
import sys
from collections.abc import Mapping
from pathlib import Path
from types import SimpleNamespace

import mujoco
import numpy as np
import pytest

from scenes.human_teacher import human_demonstration
from scenes.impedance import ImpedanceController, PlainImpedanceController
from scenes.replay import ReplayRun
from scenes.teacher import scripted_demonstration
from scenes.world import build_world

DATA = Path(__file__).parent / "data" / "scenes_recorded_runs.json"
STATE_TOLERANCE = 1e-9  # [m], [rad], [m/s], [rad/s], [N]
MAX_DURATION = 2.5  # [s] of simulated time per replay (keeps the test cheap)


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _spec3(direction, compliant_axes, speed: float = 0.03, k: float = 500.0):
    """A 3-D spec as the learner gives it: ``K = k (I - Σ a aᵀ)`` over the compliant axes."""
    K = k * np.eye(3)
    for a in compliant_axes:
        K -= k * np.outer(_unit(a), _unit(a))
    return SimpleNamespace(stiffness=K, direction=_unit(direction), speed=speed, rotational=None)


def _spec6(base, rotational_axes, rotational_direction=None, rotational_speed: float = 0.0,
           k_rot: float = 60.0):
    K_rot = k_rot * np.eye(3)
    for a in rotational_axes:
        K_rot -= k_rot * np.outer(_unit(a), _unit(a))
    rot = SimpleNamespace(k=k_rot, stiffness=K_rot, speed=rotational_speed,
                          direction=None if rotational_direction is None
                          else _unit(rotational_direction))
    return SimpleNamespace(stiffness=base.stiffness, direction=base.direction, speed=base.speed,
                           rotational=rot)


_DOWN, _X, _Y = [0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]
_FUNNEL_LIKE = _spec3(_DOWN, [_X, _Y])
#: name: (scene, spec, baseline, start_rpy_deg, seed of the start)
REPLAYS = {
    "funnel-3d": ("funnel", _FUNNEL_LIKE, None, None, 1),
    "valley-3d": ("valley", _spec3([0.05, 0.0, -1.0], [_X]), None, None, 2),
    "groove-stiff": ("groove", _spec3(_DOWN, [_Y]), "stiff", None, 3),
    "chamfered-hole-3d": ("chamfered-hole", _spec3(_DOWN, [_X, _Y], speed=0.04), None, None, 4),
    "funnel-tilted-stiff": ("funnel-tilted", _FUNNEL_LIKE, "stiff", None, 5),
    "peg-6d": ("peg-in-hole", _spec6(_FUNNEL_LIKE, [_X, _Y]), None, (8.0, -5.0, 0.0), 6),
    "peg-6d-turning": ("peg-in-hole", _spec6(_FUNNEL_LIKE, [_X], _X, 0.2), None,
                       (0.0, 6.0, 0.0), 7),
    "peg-3d-tilted": ("peg-in-hole", _FUNNEL_LIKE, None, (-6.0, 0.0, 3.0), 8),
    "peg-soft-wrist": ("peg-in-hole", _FUNNEL_LIKE, "soft-wrist", (5.0, 5.0, 0.0), 9),
}
#: name: (teacher, scene, keyword arguments, seed)
DEMOS = {
    "human-valley": ("human", "valley", {"side": 1}, 3),
    "human-valley-indirect": ("human", "valley", {"side": -1, "style": "indirect"}, 4),
    "human-funnel-random-failure": ("human", "funnel", {}, 5),
    "human-valley-gave-up": ("human", "valley", {"failure": "gave_up"}, 7),
    "scripted-funnel": ("scripted", "funnel", {"side": 1}, 8),
    "scripted-valley-indirect-goal": ("scripted", "valley", {"style": "indirect", "aim": "goal"},
                                      9),
    "scripted-peg-tilted": ("scripted", "peg-in-hole", {"tilt_start_deg": 12.0}, 10),
}


def run_recorded_replay(name: str) -> ReplayRun:
    run = start_recorded_replay(name)
    while not run.done:
        run.tick()
    return run


def start_recorded_replay(name: str, max_duration: float = MAX_DURATION,
                          dynamics: str = "pinocchio") -> ReplayRun:
    scene, spec, baseline, rpy, seed = REPLAYS[name]
    world = build_world(scene)
    start = world.scene.sample_starts(np.random.default_rng(seed), 1, valid=True)[0]
    return ReplayRun(world, spec, start, baseline, max_duration, start_rpy_deg=rpy,
                     dynamics=dynamics)


def replay_state(run: ReplayRun) -> dict:
    r = run.result()
    d = run.sim.data
    return {"qpos": d.qpos.tolist(), "qvel": d.qvel.tolist(), "time": float(d.time),
            "final_position": r.final_position.tolist(), "max_contact_force": r.max_contact_force,
            "max_tip_torque": r.max_tip_torque, "settled": r.settled, "success": r.success,
            "anchor": run.controller.anchor.tolist(),
            "trajectory_sha256": _digest([r.trajectory])}


def _digest(arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str((a.dtype.str, a.shape)).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def make_recorded_demo(name: str):
    teacher, scene, kw, seed = DEMOS[name]
    make = human_demonstration if teacher == "human" else scripted_demonstration
    return make(build_world(scene), np.random.default_rng(seed), name=name, **kw)


def _plain(value):
    """A demonstration's meta (read-only mappings, numpy scalars) as JSON values."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value.item() if isinstance(value, np.generic) else value


def demo_digest(demo) -> dict:
    arrays = [demo.t, demo.x, demo.f, demo.contact] + [demo.channels[k]
                                                      for k in sorted(demo.channels)]
    return {"n_samples": int(demo.n_samples), "final_x": demo.x[-1].tolist(),
            "final_f": demo.f[-1].tolist(), "meta": _plain(demo.meta),
            "sha256": _digest(arrays)}


@pytest.fixture(scope="module")
def recorded() -> dict:
    return json.loads(DATA.read_text())


@pytest.mark.parametrize("name", sorted(REPLAYS))
def test_a_replay_ends_in_the_state_recorded_before_the_speed_up(recorded, name):
    want, got = recorded["replays"][name], replay_state(run_recorded_replay(name))
    for key in ("qpos", "qvel", "final_position", "anchor"):
        np.testing.assert_allclose(got[key], want[key], rtol=0, atol=STATE_TOLERANCE,
                                   err_msg=f"{name}: {key}")
    for key in ("time", "max_contact_force", "max_tip_torque"):
        assert abs(got[key] - want[key]) <= STATE_TOLERANCE, (name, key, got[key], want[key])
    assert (got["settled"], got["success"]) == (want["settled"], want["success"])


@pytest.mark.parametrize("name", sorted(DEMOS))
def test_a_demonstration_is_bit_for_bit_the_one_recorded_before(recorded, name):
    want, got = recorded["demos"][name], demo_digest(make_recorded_demo(name))
    assert got["n_samples"] == want["n_samples"]
    assert got["meta"] == want["meta"]
    assert got["final_x"] == want["final_x"] and got["final_f"] == want["final_f"]
    assert got["sha256"] == want["sha256"]


class _PlainBeside:
    """A controller that runs the plain reference on the simulator's state, then the fast
    controller (whose torques drive the arm), and keeps how far apart they came out (the
    largest torque difference [N·m], also relative to that step's largest torque)."""

    def __init__(self, fast):
        self.fast, self.plain = fast, PlainImpedanceController.twin_of(fast)
        self.max_torque_difference = self.max_wrench_difference = 0.0
        self.max_relative_torque_difference = 0.0
        self.calls = 0

    @property
    def needs_mj_step1(self) -> bool:
        return self.fast.needs_mj_step1

    def reset(self, sim) -> None:
        self.fast.reset(sim)
        self.plain.reset(sim)

    def compute(self, sim) -> None:
        self.plain.compute(sim)
        tau_plain = sim.data.ctrl.copy()
        self.fast.compute(sim)
        fast, plain = self.fast, self.plain
        self.calls += 1
        difference = float(np.abs(sim.data.ctrl - tau_plain).max())
        self.max_torque_difference = max(self.max_torque_difference, difference)
        self.max_relative_torque_difference = max(self.max_relative_torque_difference,
                                                  difference / float(np.abs(tau_plain).max()))
        self.max_wrench_difference = max(self.max_wrench_difference, float(np.abs(
            np.r_[fast.cartesian_force, fast.cartesian_torque]
            - np.r_[plain.cartesian_force, plain.cartesian_torque]).max()))
        assert fast.holding == plain.holding and np.array_equal(fast.anchor, plain.anchor)
        assert np.array_equal(fast.R_target, plain.R_target)


@pytest.mark.parametrize("name", ["funnel-3d", "groove-stiff", "peg-6d-turning", "peg-soft-wrist"])
def test_the_fast_controller_gives_the_plain_ones_torques_at_every_step(name):
    run = start_recorded_replay(name, max_duration=1.0)
    beside = _PlainBeside(run.controller)
    run.sim.set_controller(beside)
    while not run.done:
        run.tick()
    assert beside.calls >= 500  # every control step of 1 s at 500 Hz
    # rounding apart (7e-15 N·m measured, of torques up to ~36 N·m)
    assert beside.max_torque_difference < 1e-11  # [N·m]
    assert beside.max_wrench_difference < 1e-11  # [N], [N·m]



#: With ``dynamics="mujoco"`` these recorded replays end in the recorded state to 1e-9 (measured:
#: 5e-13 at most, over joint positions and velocities, final tip, anchor, largest contact force).
MUJOCO_SAME_STATE = ("funnel-3d", "funnel-tilted-stiff", "groove-stiff", "valley-3d")


@pytest.mark.parametrize("name", sorted(REPLAYS))
def test_with_mujoco_dynamics_the_torques_are_the_plain_ones_and_the_replay_ends_as_before(
        recorded, name):
    """The controller on MuJoCo's J (``mj_jacSite``) and bias forces (``qfrc_bias``) against
    the plain controller on pinocchio's, at every control step of the recorded replays, the
    MuJoCo path driving. Measured on this machine: at most 1.3e-10 N·m apart, 4.1e-12 of that
    step's largest torque (peg-6d; 5e-13 to 2e-11 N·m on the others): rounding, the two models
    being the same arm. Where the replays end: the four of :data:`MUJOCO_SAME_STATE` within
    1e-9; the others move, by contact's sensitivity to rounding (docs/scenes.md, Speed), with
    the same verdicts: chamfered-hole-3d's final tip by 3.8e-9 m (its joint velocities by
    3.6e-7), the peg's by 7.6e-6 to 6.0e-5 m, their largest contact forces by up to 5.0 N and
    tip torques by up to 0.57 N·m; so those are held to their verdicts and to 1 mm."""
    run = start_recorded_replay(name, dynamics="mujoco")
    beside = _PlainBeside(run.controller)
    run.sim.set_controller(beside)
    while not run.done:
        run.tick()
    assert beside.calls >= 500
    assert beside.max_relative_torque_difference < 1e-10
    assert beside.max_wrench_difference < 1e-11  # [N], [N·m]
    _ends_as_mujocos_dynamics(recorded["replays"][name], replay_state(run), name)


def _ends_as_mujocos_dynamics(want: dict, got: dict, name: str) -> None:
    """Every verdict as recorded; the replays of :data:`MUJOCO_SAME_STATE` end within
    ``STATE_TOLERANCE`` of the recorded states, the others (contact amplifies rounding) within
    1 mm."""
    assert (got["settled"], got["success"]) == (want["settled"], want["success"])
    if name in MUJOCO_SAME_STATE:
        for key in ("qpos", "qvel", "final_position", "anchor"):
            np.testing.assert_allclose(got[key], want[key], rtol=0, atol=STATE_TOLERANCE,
                                       err_msg=f"{name}: {key}")
        assert abs(got["max_contact_force"] - want["max_contact_force"]) <= STATE_TOLERANCE
    else:
        np.testing.assert_allclose(got["final_position"], want["final_position"], rtol=0,
                                   atol=1e-3)


def _compiled_against_the_references(name: str) -> dict:
    """The recorded replay on the compiled control periods, stepped one control period at a
    time for its whole ``MAX_DURATION`` (stepping by periods or by 10 ms ticks gives the same
    run bit for bit: tests/test_scenes_dynamics.py), and before each period, at the same state,
    the plain controller (pinocchio) and the Python MuJoCo path (after an ``mj_step1`` of its
    own, which changes nothing: MuJoCo recomputes the same stages). The largest differences."""
    run = start_recorded_replay(name, dynamics="mujoco-compiled")
    sim, fast, ctrl = run.sim, run.controller, run.sim.data.ctrl
    plain = PlainImpedanceController.twin_of(fast)
    python = ImpedanceController.twin_of(fast, dynamics="mujoco")
    plain.reset(sim)
    python.reset(sim)
    out = dict.fromkeys(("plain", "plain_relative", "python", "wrench_plain", "wrench_python"),
                        0.0)
    periods = 0
    while sim.t < run.max_duration - 1e-9:
        plain.compute(sim)
        tau_plain = ctrl.copy()
        mujoco.mj_step1(sim.model, sim.data)
        python.compute(sim)
        tau_python = ctrl.copy()
        sim.step(sim.control_every)  # the compiled period writes ctrl and steps
        periods += 1
        w = np.r_[fast.cartesian_force, fast.cartesian_torque]
        for key, tau, ref in (("plain", tau_plain, plain), ("python", tau_python, python)):
            out[key] = max(out[key], float(np.abs(ctrl - tau).max()))
            out["wrench_" + key] = max(out["wrench_" + key], float(np.abs(
                w - np.r_[ref.cartesian_force, ref.cartesian_torque]).max()))
            assert fast.holding == ref.holding and np.array_equal(fast.anchor, ref.anchor)
            assert np.array_equal(fast.R_target, ref.R_target)
        out["plain_relative"] = max(out["plain_relative"], float(
            np.abs(ctrl - tau_plain).max() / np.abs(tau_plain).max()))
    assert periods == round(run.max_duration / (sim.control_every * sim.dt))
    return out


@pytest.mark.parametrize("name", sorted(REPLAYS))
def test_the_compiled_periods_give_the_references_torques_at_every_control_step(name):
    """Measured on this machine over the nine replays (1250 control steps each): against the
    plain controller at most 1.3e-10 N·m, 4.1e-12 of that step's largest torque (peg-6d; the
    Python MuJoCo path's own distance from it); against the Python MuJoCo path at most 1.4e-14
    N·m, its wrench 1.8e-15 (the same law in another order of additions, C loops against
    numpy's BLAS, and a Cholesky solve for the posture instead of LAPACK's LU)."""
    got = _compiled_against_the_references(name)
    assert got["plain_relative"] < 1e-10 and got["wrench_plain"] < 1e-11, got
    assert got["python"] < 1e-12 and got["wrench_python"] < 1e-12, got  # [N·m], [N]


@pytest.mark.parametrize("name", sorted(REPLAYS))
def test_with_the_compiled_periods_a_replay_ends_as_with_mujocos_dynamics_from_python(recorded,
                                                                                       name):
    """The replay as it runs (10 ms ticks, one C call each) keeps every verdict; the replays
    of :data:`MUJOCO_SAME_STATE` end within 1e-9 of the recorded states, the others within 1 mm
    (contact amplifies rounding there: the previous test's docstring)."""
    run = start_recorded_replay(name, dynamics="mujoco-compiled")
    while not run.done:
        run.tick()
    _ends_as_mujocos_dynamics(recorded["replays"][name], replay_state(run), name)


def record() -> None:
    """Rewrite :data:`DATA` from the code as it is."""
    out = {"recorded_from": "the code before the controller's speed-up (issue 18)",
           "replays": {n: replay_state(run_recorded_replay(n)) for n in sorted(REPLAYS)},
           "demos": {n: demo_digest(make_recorded_demo(n)) for n in sorted(DEMOS)}}
    DATA.parent.mkdir(exist_ok=True)
    DATA.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {DATA}")


if __name__ == "__main__":
    if sys.argv[1:] != ["--record"]:
        sys.exit("usage: python tests/test_scenes_recorded_runs.py --record")
    record()
