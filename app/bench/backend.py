"""The bench's calls into the simulated world, as picklable tasks for worker processes.

Each task is a plain tuple in, a plain dict out (a :class:`learner.Demonstration` holds read-only
mappings that do not pickle, so demonstrations travel as their arrays). Every task seeds its own
generator from a tuple of integers, so a result does not depend on which worker ran it or when.
Worlds are compiled once per worker process (:func:`scenes.world.build_world` caches them).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from learner.demonstration import Demonstration
from learner.errors import ComplyError


@dataclass(frozen=True)
class DemoTask:
    """One simulated demonstration: scene (with friction, tilt), teacher, style, side, noise.

    ``teacher``: ``"scripted"`` or ``"human"`` (:data:`scenes.teacher.TEACHERS`); for the human-like
    teacher ``noise_deg`` is the RMS of its aim error. ``aim="goal"`` (scripted teacher only)
    pushes at the goal instead of along the task direction (the sanity check's wrong teacher).
    ``side``, ``azimuth`` and ``along`` None: the teacher picks its start itself."""

    scene: str
    style: str
    side: int | None
    noise_deg: float
    seed: tuple[int, ...]
    name: str
    friction: float | None = None
    azimuth: float | None = None  # [rad] funnels: where over the opening the start lies
    along: int | None = None  # valleys: the sign of the start's offset along the valley, which
    #                           sets the indirect drift's direction (toward the middle)
    teacher: str = "scripted"
    aim: str = "direction"


def valley_start(info, rng: np.random.Generator, side: int, along: int) -> np.ndarray:
    """A valid valley start on ``side`` (+1/-1 across) whose offset along the valley has the sign
    ``along`` (the registry's sampler, mirrored along the valley when needed)."""
    region = info.start_region
    p = info.sample_starts(rng, 1, valid=True, side=side)[0]
    v = (p - region.center) @ region.v_dir
    if np.sign(v) != along:
        p = p - 2.0 * v * region.v_dir
    if abs(v) < 0.1 * region.half_v:  # away from the middle, so the drift has a direction
        p = p + along * 0.1 * region.half_v * region.v_dir
    return p


ISOTROPIC_K = 500.0  # [N/m] the isotropic baseline's stiffness on every axis (the paper's k)
BASELINES = ("stiff", "isotropic")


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


@dataclass(frozen=True)
class ReplayTask:
    """One reproduction: a learned spec (or a baseline along it) from a start."""

    scene: str
    spec: Any  # learner.LearnedSpec (picklable)
    start: tuple[float, float, float]
    baseline: str | None  # None: learned impedance; "stiff": 3000 N/m; "isotropic": 500 N/m
    friction: float | None = None
    keep_trajectory: bool = False
    tag: Any = None  # passed back untouched
    tilt_deg: float | None = None  # funnels; None: the scene's own
    fixture_offset: tuple[float, float, float] | None = None  # [m] the fixture displaced


def demo_to_arrays(d: Demonstration) -> dict:
    return {"t": np.asarray(d.t), "x": np.asarray(d.x), "f": np.asarray(d.f),
            "contact": None if d.contact is None else np.asarray(d.contact),
            "name": d.name, "meta": dict(d.meta)}


def demo_from_arrays(a: dict) -> Demonstration:
    return Demonstration(a["t"], a["x"], a["f"], a["contact"], {}, a["name"], a["meta"])


def world(scene: str, friction: float | None = None, tilt_deg: float | None = None,
          fixture_offset=None):
    from scenes.world import build_world
    return build_world(scene, friction=friction, tilt_deg=tilt_deg, fixture_offset=fixture_offset)


def run_demo(task: DemoTask) -> dict:
    """Run one simulated demonstration (in a worker); returns its arrays and the wall time."""
    from scenes.teacher import demonstration_function
    w = world(task.scene, task.friction)
    rng = np.random.default_rng(list(task.seed))
    t0 = time.perf_counter()
    start = None
    if task.along is not None and task.side is not None:
        start = valley_start(w.scene, rng, task.side, task.along)
    kwargs = {} if task.aim == "direction" else {"aim": task.aim}
    try:
        demo = demonstration_function(task.teacher)(
            w, rng, task.noise_deg, side=task.side, style=task.style, name=task.name,
            start=start, azimuth=task.azimuth, **kwargs)
    except ComplyError as exc:  # unreachable start, unstable physics: recorded, not fatal
        return {"ok": False, "error": str(exc), "name": task.name}
    out = demo_to_arrays(demo)
    out.update(ok=True, wall_s=time.perf_counter() - t0)
    return out


def run_replay_task(task: ReplayTask) -> dict:
    """Run one reproduction (in a worker). Outcome ``ok``/``failed`` or the reason it could not
    run (``unreachable``, ``inside fixture``, ``unstable``)."""
    from scenes.replay import run_replay
    w = world(task.scene, task.friction, task.tilt_deg, task.fixture_offset)
    t0 = time.perf_counter()
    base = {"tag": task.tag, "start": list(task.start),
            "controller": task.baseline or "impedance"}
    spec, baseline = task.spec, task.baseline
    if baseline == "isotropic":
        spec, baseline = IsotropicSpec.along(task.spec), None
    try:
        r = run_replay(w, spec, np.asarray(task.start, dtype=float), baseline=baseline)
    except ComplyError as exc:
        kind = type(exc).__name__
        return {**base, "ran": False, "success": False, "error": f"{kind}: {exc}",
                "wall_s": time.perf_counter() - t0}
    out = {**base, "ran": True, "success": bool(r.success), "goal_distance": float(r.goal_distance),
           "max_contact_force": float(r.max_contact_force), "duration": float(r.duration),
           "settled": bool(r.settled), "final_position": np.asarray(r.final_position).tolist(),
           "wall_s": time.perf_counter() - t0}
    if task.keep_trajectory:
        out["trajectory"] = np.asarray(r.trajectory)
    return out
