"""Reproduction: run a learned spec from a grid of starts, against the stiff baseline (Eq. 8, 12).

Each scene's spec is learned from the first batch of 4 of its setup (valley: valley-direct). The
starts form a ``grid × grid`` square over the scene's start plane (:class:`scenes.registry.StartRegion`),
at the middle of the start heights, reaching 1.8 times the region's half-size in each direction.
Each start is classed:

- ``inside``: inside the valid region (the fixture's opening), where the paper says the tool
  reaches the bottom; the success rate in ``results.json`` is over these;
- ``outside``: beyond ``outside_factor`` (1.5) times the region, over the fixture's outer walls or
  the table, where it should not;
- ``margin``: in between (near the rim); drawn on the map, counted apart.

Both controllers run from every start: the learned impedance (K = R V Rᵀ, k = 500 N/m) and the stiff
baseline (K = 3000 N/m · I along the same x*(t)). Success: the final tip within the scene's
tolerance of the goal (:mod:`scenes.replay`).
"""

from __future__ import annotations

import numpy as np

from learner import learn
from learner.evaluation import direction_error_deg
from scenes.registry import scene_info

from . import parallel
from .backend import ReplayTask, run_replay_task
from .config import REPRODUCTION_SCENES
from .demos import DemoSet

EXTENT = 1.8  # grid half-size, in units of the region's half-size
CONTROLLERS = ("impedance", "stiff")


def grid_starts(scene: str, n: int) -> list[tuple[np.ndarray, str, tuple[float, float]]]:
    """``n × n`` starts (3,) [m] with their class and plane coordinates (u, v) [m]."""
    region = scene_info(scene).start_region
    hu = region.half_u
    hv = region.half_v if region.shape == "box" else region.half_u
    h = float(np.mean(region.height))
    out = []
    for a in np.linspace(-EXTENT, EXTENT, n):
        for b in np.linspace(-EXTENT, EXTENT, n):
            u, v = a * hu, b * hv
            p = region.center + u * region.u_dir + v * region.v_dir + h * region.axis
            if region.shape == "disk":
                r = np.hypot(a, b)
                cls = "inside" if r <= 1.0 else ("outside" if r >= region.outside_factor
                                                 else "margin")
            else:
                r = max(abs(a), abs(b))
                cls = "inside" if r <= 1.0 else ("outside" if r >= region.outside_factor
                                                 else "margin")
            if cls == "inside" and not region.contains(p):
                cls = "margin"
            out.append((p, cls, (float(u), float(v))))
    return out


def learn_scene_spec(demo_set: DemoSet, batch_size: int, theta_threshold: float):
    batch = demo_set.batches(batch_size)[0]
    return learn(batch, theta_threshold=theta_threshold), batch


def _summary(results: list[dict]) -> dict:
    ran = [r for r in results if r["ran"]]
    ok = [r for r in ran if r["success"]]
    err = [r["goal_distance"] for r in ran]
    force = [r["max_contact_force"] for r in ran]
    return {
        "n": len(results), "ran": len(ran), "success": len(ok),
        "success_rate": (len(ok) / len(results)) if results else None,
        "final_error_mm": ({"median": 1e3 * float(np.median(err)), "mean": 1e3 * float(np.mean(err)),
                            "max": 1e3 * float(np.max(err))} if err else None),
        "peak_contact_force_n": ({"median": float(np.median(force)),
                                  "max": float(np.max(force))} if force else None),
        "not_run": [r["error"] for r in results if not r["ran"]][:5],
    }


def reproduction(sets: dict[str, DemoSet], grid: int, batch_size: int, theta_threshold: float,
                 workers: int, keep_trajectories: bool = False,
                 scenes=tuple(REPRODUCTION_SCENES)) -> dict:
    """``{scene: {spec, impedance: {...}, stiff: {...}, starts: [...]}}``; rates over the inside
    starts, with the outside and margin starts beside."""
    specs, tasks = {}, []
    for scene in scenes:
        setup_name = REPRODUCTION_SCENES[scene]
        if setup_name not in sets:
            continue
        spec, batch = learn_scene_spec(sets[setup_name], batch_size, theta_threshold)
        specs[scene] = (spec, batch)
        for i, (p, cls, uv) in enumerate(grid_starts(scene, grid)):
            for ctrl in CONTROLLERS:
                tasks.append(ReplayTask(scene, spec, tuple(p), None if ctrl == "impedance" else ctrl,
                                        keep_trajectory=keep_trajectories,
                                        tag=(scene, i, cls, uv, ctrl)))
    results = parallel.run_all(run_replay_task, tasks, workers, "reproduction")
    out: dict = {}
    for scene, (spec, batch) in specs.items():
        mine = [r for r in results if r["tag"][0] == scene]
        entry: dict = {"spec": {"setup": REPRODUCTION_SCENES[scene],
                                "demonstrations": [d.name for d in batch],
                                "direction": spec.direction.tolist(),
                                "direction_error_deg": direction_error_deg(
                                    spec.direction, scene_info(scene).expected_direction),
                                "n_compliant_axes": int(spec.n_compliant_axes),
                                "theta": float(spec.theta) if np.isfinite(spec.theta) else None,
                                "speed": float(spec.speed)},
                       "spec_object": spec, "demos": batch}
        for ctrl in CONTROLLERS:
            rs = [r for r in mine if r["tag"][4] == ctrl]
            by = {c: [r for r in rs if r["tag"][2] == c] for c in ("inside", "margin", "outside")}
            s_in = _summary(by["inside"])
            entry[ctrl] = {**s_in, "outside": _summary(by["outside"]),
                           "margin": _summary(by["margin"])}
        entry["starts"] = [{"index": r["tag"][1], "class": r["tag"][2], "uv": r["tag"][3],
                            "controller": r["tag"][4], "start": r["start"], "ran": r["ran"],
                            "success": r["success"], "goal_distance": r.get("goal_distance"),
                            "max_contact_force": r.get("max_contact_force"),
                            "duration": r.get("duration"), "error": r.get("error"),
                            **({"trajectory": r["trajectory"]} if "trajectory" in r else {})}
                           for r in mine]
        out[scene] = entry
    return out
