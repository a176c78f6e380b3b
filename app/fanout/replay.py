"""The replay task: one reproduction of a learned spec from a start, as a picklable value in and a
plain dict out, for any engine (the bench's reproductions, ``comply sweep``'s runs).

:func:`run_replay_task` judges a run as ``comply replay`` judges it (:func:`scenes.replay.
run_replay`: the arm put at the start by IK, Eq. 8 with the feed-forward target of Eq. 12 until
the tip has been still for 0.5 s with the stopping rule engaged, success within the scene's
tolerance of the goal); a multi-phase spec runs as a chain (:func:`scenes.chain_replay.
run_chain_replay`) and its result says which phase it ended in. It reads only the spec, the
tip's position and the wrist force. The world
(scene, friction, tilt, fixture offset) is compiled once per process
(:func:`scenes.world.build_world` caches it) and every replay starts a simulator of its own, so a
result does not depend on which worker ran it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from learner.errors import ComplyError

ISOTROPIC_K = 500.0  # [N/m] the isotropic baseline's stiffness on every axis (the paper's k)
BASELINES = ("stiff", "isotropic", "ddT")


@dataclass(frozen=True)
class IsotropicSpec:
    """The isotropic baseline: the learned d and v_des with K = k I (k = the learned spec's k,
    500 N/m): the same stiffness scale as the learned impedance, but compliant in no particular
    direction. It runs through the learned impedance's own controller (Eq. 8 with this K, the
    same damping, x*(t) and stopping rule), which reads ``stiffness``, ``direction``, ``speed``."""

    stiffness: np.ndarray  # (3, 3) [N/m]
    direction: np.ndarray  # (3,) unit
    speed: float  # [m/s]

    @classmethod
    def along(cls, spec, k: float = ISOTROPIC_K) -> "IsotropicSpec":
        return cls(k * np.eye(3), np.asarray(spec.direction, dtype=float), float(spec.speed))

    @classmethod
    def only_d(cls, spec) -> "IsotropicSpec":
        """The ``ddT`` baseline (issue 19): K = k d dᵀ from the learned d and k, stiff along d
        only, both directions perpendicular to it compliant (no compliant axis learned)."""
        d = np.asarray(spec.direction, dtype=float)
        return cls(float(spec.k) * np.outer(d, d), d, float(spec.speed))


@dataclass(frozen=True)
class ReplayTask:
    """One reproduction: a learned spec (or a baseline along it) from a start."""

    scene: str
    spec: Any  # learner.LearnedSpec (picklable)
    start: tuple[float, float, float]  # [m] tool tip, world
    baseline: str | None  # None: learned impedance; "stiff": 3000 N/m; "isotropic": 500 N/m;
    #: "ddT": k d dᵀ
    friction: float | None = None
    keep_trajectory: bool = False
    tag: Any = None  # passed back untouched
    tilt_deg: float | None = None  # funnels; None: the scene's own
    fixture_offset: tuple[float, float, float] | None = None  # [m] the fixture displaced
    start_rpy_deg: tuple[float, float, float] | None = None  # [deg] the tool tilted at the start


def world(scene: str, friction: float | None = None, tilt_deg: float | None = None,
          fixture_offset=None):
    """The compiled world of a task (cached per process)."""
    from scenes.world import build_world
    return build_world(scene, friction=friction, tilt_deg=tilt_deg, fixture_offset=fixture_offset)


def run_replay_task(task: ReplayTask) -> dict:
    """Run one reproduction (in a worker): ``{tag, start, controller, ran, success,
    goal_distance [m], max_contact_force [N], duration [s simulated], settled, final_position
    [m], wall_s}`` (and ``trajectory`` (N, 3) [m] with ``keep_trajectory``; a chain's
    ``phase``, ``n_phases`` and ``switches``), or ``ran: false`` and ``error``, the reason it
    could not run (unreachable, inside the fixture, unstable)."""
    from scenes.chain_replay import replay_any
    w = world(task.scene, task.friction, task.tilt_deg, task.fixture_offset)
    t0 = time.perf_counter()
    base = {"tag": task.tag, "start": list(task.start),
            "controller": task.baseline or "impedance"}
    spec, baseline = task.spec, task.baseline
    if baseline == "isotropic":
        spec, baseline = IsotropicSpec.along(task.spec), None
    elif baseline == "ddT":
        spec, baseline = IsotropicSpec.only_d(task.spec), None
    try:
        r = replay_any(w, spec, np.asarray(task.start, dtype=float), baseline=baseline,
                       start_rpy_deg=task.start_rpy_deg)
    except ComplyError as exc:
        kind = type(exc).__name__
        return {**base, "ran": False, "success": False, "error": f"{kind}: {exc}",
                "wall_s": time.perf_counter() - t0}
    out = {**base, "ran": True, "success": bool(r.success), "goal_distance": float(r.goal_distance),
           "max_contact_force": float(r.max_contact_force), "duration": float(r.duration),
           "settled": bool(r.settled), "final_position": np.asarray(r.final_position).tolist(),
           "wall_s": time.perf_counter() - t0}
    if r.phase is not None:
        out.update(phase=r.phase, n_phases=r.n_phases, switches=[dict(x) for x in r.switches])
    if task.keep_trajectory:
        out["trajectory"] = np.asarray(r.trajectory)
    return out


__all__ = ["ReplayTask", "IsotropicSpec", "run_replay_task", "world", "ISOTROPIC_K", "BASELINES"]
