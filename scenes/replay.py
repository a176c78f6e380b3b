"""Run a learned spec (or the stiff baseline) from a start to completion and judge it.

A start is the tool tip's position in the world frame [m]; the arm is put there by IK with the
tool pointing down. A start the arm cannot reach raises :class:`UnreachableStart`; a start where
the tool would be inside a fixture raises :class:`StartInsideFixture` (both exit 2 on the CLI).

The run ends when the tip has been still (< 2 mm/s) for 0.5 s with the stopping rule engaged
(:mod:`scenes.impedance`), or at ``max_duration``. Success: the final tip within the scene's
tolerance (6 mm) of the goal (point, or the bottom line of a groove).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from learner.errors import ComplyError

from .impedance import ImpedanceController
from .kinematics import UnreachableStart
from .sim import Simulator
from .world import World

STILL_SPEED = 0.002  # [m/s]
STILL_TIME = 0.5  # [s]


class StartInsideFixture(ComplyError):
    """The requested start puts the tool inside a fixture or the table."""


@dataclass(frozen=True)
class ReplayResult:
    success: bool
    final_position: np.ndarray  # (3,) [m] tool tip at the end, world
    goal_distance: float  # [m]
    max_contact_force: float  # [N] largest total contact force on the tool (100 Hz samples)
    duration: float  # [s] simulated
    settled: bool  # ended by the stillness rule (else by max_duration)
    controller: str  # "impedance" | "stiff"
    trajectory: np.ndarray  # (N, 3) [m] tip at 100 Hz

    def to_dict(self) -> dict:
        return {"success": self.success, "final_position": self.final_position.tolist(),
                "goal_distance": self.goal_distance, "max_contact_force": self.max_contact_force,
                "duration": self.duration, "settled": self.settled,
                "controller": self.controller}


def place_at_start(sim: Simulator, start) -> np.ndarray:
    """Put the arm at rest with the tip at ``start`` (3,) [m]; returns q (7,) [rad]."""
    start = np.asarray(start, dtype=float)
    if start.shape != (3,) or not np.isfinite(start).all():
        raise ComplyError(f"start: expected three finite numbers X Y Z in metres, got {start}")
    q = sim.kin.solve_ik(start)
    sim.reset(q)
    for i in range(sim.data.ncon):
        c = sim.data.contact[i]
        ids = sim.world.ids
        pair = {int(c.geom1), int(c.geom2)}
        if pair & ids.tool_geoms and pair & ids.fixture_geoms and c.dist < 0:
            name = mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_GEOM,
                                     int((pair & ids.fixture_geoms).pop())) or "fixture"
            raise StartInsideFixture(
                f"start {np.round(start, 4).tolist()} m puts the tool inside the fixture "
                f"({name}); start above the fixture, e.g. "
                f"{np.round(sim.world.scene.start_region.center + 0.03 * sim.world.scene.start_region.axis, 3).tolist()}")
    return q


def make_controller(spec, baseline: str | None = None) -> ImpedanceController:
    if baseline is None:
        return ImpedanceController.from_spec(spec)
    if baseline == "stiff":
        return ImpedanceController.stiff_baseline(spec.direction, spec.speed)
    raise ComplyError(f"baseline: expected 'stiff', got {baseline!r}")


def run_replay(world: World, spec, start, baseline: str | None = None,
               max_duration: float | None = None) -> ReplayResult:
    """Reproduce ``spec`` (a :class:`learner.LearnedSpec`) from ``start`` (3,) [m]."""
    sim = Simulator(world)
    place_at_start(sim, start)
    ctrl = make_controller(spec, baseline)
    sim.set_controller(ctrl)
    if max_duration is None:
        travel = np.linalg.norm(world.scene.goal - np.asarray(start, dtype=float))
        max_duration = min(30.0, 2.0 * travel / max(spec.speed, 1e-3) + 3.0)
    n_tick = int(round(sim.control_period / sim.dt))
    still, fmax, traj = 0.0, 0.0, []
    settled = False
    while sim.t < max_duration:
        sim.step(n_tick)
        x = sim.tip_position()
        traj.append(x)
        fmax = max(fmax, float(np.linalg.norm(sim.contact_force())))
        speed = np.linalg.norm(sim.tip_velocity())
        still = still + sim.control_period if (speed < STILL_SPEED and ctrl.holding) else 0.0
        if still >= STILL_TIME:
            settled = True
            break
    final = sim.tip_position()
    dist = world.scene.goal_distance(final)
    return ReplayResult(bool(dist <= world.scene.tolerance), final, dist, fmax, sim.t, settled,
                        "impedance" if baseline is None else baseline, np.array(traj))


__all__ = ["ReplayResult", "run_replay", "place_at_start", "make_controller",
           "StartInsideFixture", "UnreachableStart"]
