"""Friction against Eq. 13: the tool slides down a wall only while tan(α) > μ.

α is the angle between the push (the learned d, straight down) and the wall's surface, 45° for the
valley plates and the funnel's walls (``SceneInfo.wall_angle_deg``), so Eq. 13 predicts success
for μ < tan(45°) = 1 and sticking above. The spec is learned once at the default friction (the
reproduction section's spec) and replayed with the tool's and fixture's friction set to each μ,
from the same seeded valid starts, so only μ changes.
"""

from __future__ import annotations

import numpy as np

from scenes.registry import scene_info

from . import parallel
from .backend import ReplayTask, run_replay_task

SECTION = 6


def friction_sweep(specs: dict, scenes, frictions, n_starts: int, seed: int,
                   workers: int) -> dict:
    """``{scene: {"alpha_deg", "mu_predicted", "points": [{mu, success_rate, n}]}}``."""
    tasks = []
    for k, scene in enumerate(scenes):
        if scene not in specs:
            continue
        info = scene_info(scene)
        rng = np.random.default_rng([seed, SECTION, k])
        starts = []
        for i in range(n_starts):
            side = 1 if i % 2 == 0 else -1
            starts.append(info.sample_starts(rng, 1, valid=True, side=side)[0])
        for mu in frictions:
            for i, p in enumerate(starts):
                tasks.append(ReplayTask(scene, specs[scene], tuple(p), None, friction=float(mu),
                                        tag=(scene, float(mu), i)))
    results = parallel.run_all(run_replay_task, tasks, workers, "friction")
    out: dict = {}
    for scene in scenes:
        if scene not in specs:
            continue
        info = scene_info(scene)
        alpha = float(info.wall_angle_deg)
        pts = []
        for mu in frictions:
            rs = [r for r in results if r["tag"][0] == scene and r["tag"][1] == float(mu)]
            ok = sum(r["success"] for r in rs)
            err = [r["goal_distance"] for r in rs if r["ran"]]
            pts.append({"mu": float(mu), "n": len(rs), "success": int(ok),
                        "success_rate": ok / len(rs) if rs else None,
                        "median_final_error_mm": 1e3 * float(np.median(err)) if err else None,
                        "predicted_slides": bool(np.tan(np.deg2rad(alpha)) > mu)})
        out[scene] = {"alpha_deg": alpha, "mu_predicted": float(np.tan(np.deg2rad(alpha))),
                      "points": pts}
    return out
