"""Friction against Eq. 13: the tool slides down a wall only while tan(α) > μ.

For a push straight down on a wall sloped at 45° (the valley plates and the funnel's walls,
``SceneInfo.wall_angle_deg``) α = 45°, so Eq. 13 predicts success for μ < tan(45°) = 1 and
sticking above. The spec is learned once at the default friction (the reproduction section's spec)
and replayed with the tool's and fixture's friction set to each μ, from the same seeded valid
starts, so only μ changes.

The learned spec does not push exactly straight down, and a tilt ε toward or away from the wall
the tool lands on changes the angle to α ± ε. So beside the nominal line tan(45°) = μ each start
also gets its own prediction (:func:`eq13_predicts_success`). The push is that of Eq. 8 on a
blocked tool: x* runs ahead along d, so x* - x ∥ d and F = K (x* - x) ∥ K d, the learned d with
its component along the compliant axes removed (``push="Kd"``, the default; ``push="d"`` uses the
learned d itself, for comparison); in free space the tool moves along that push too. Following
it from the start (:func:`landing`) gives where the tool first touches: a wall, the bottom (within
the goal's tolerance: it arrives whatever μ), or nothing (it passes the opening's edge: it misses
whatever μ). On a wall, α_i is the angle between the push and that wall's normal, and the tool
slides on while tan(α_i) > μ (tangential over normal force). A push well off d (a stiff axis far
from d, as a poor batch of 4 can learn) lands on another wall than the one below the start, which
is why the landing is followed rather than assumed.

``eq13_agreement`` (results.json ``friction``, beside ``mu``, the swept values): the fraction of
all replays (every scene, μ and start) whose outcome, reached the goal or not, Eq. 13 predicted
with the push K d, with its Wilson 95 % interval; each scene has its own beside.
"""

from __future__ import annotations

import numpy as np

from scenes.registry import scene_info

from . import parallel
from .backend import ReplayTask, run_replay_task
from .stats import wilson_ci

SECTION = 6


def wall_normal(info, start) -> np.ndarray:
    """Unit normal (3,), out of the wall, of the wall below ``start`` (valley plate or funnel
    wall), from the registry's start region: the wall slopes by ``wall_angle_deg`` away from the
    plane perpendicular to the expected direction."""
    region = info.start_region
    a = np.deg2rad(info.wall_angle_deg)
    r = np.asarray(start, dtype=float) - region.center
    r = r - (r @ region.axis) * region.axis
    if region.shape == "box":  # a valley: the plate on the start's side of the bottom line
        outward = np.sign(r @ region.u_dir) * region.u_dir
    else:  # a funnel: radially outward
        outward = r / max(np.linalg.norm(r), 1e-9)
    return -np.sin(a) * outward + np.cos(a) * region.axis


def push_direction(spec, push: str = "Kd") -> np.ndarray:
    """The direction (3,) a blocked tool is pushed along: K d (Eq. 8) or d."""
    d = np.asarray(spec.direction, dtype=float)
    if push == "d":
        return d
    f = np.asarray(spec.stiffness, dtype=float) @ d
    return f / np.linalg.norm(f) if np.linalg.norm(f) > 1e-9 else d


def push_angle_deg(direction, info, start) -> float:
    """α_i [deg]: the angle between a push along ``direction`` and the normal (into it) of the
    wall below ``start``."""
    n = wall_normal(info, start)
    d = np.asarray(direction, dtype=float)
    c = float(-(d @ n)) / np.linalg.norm(d)
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def landing(info, start, direction, step_m: float = 2e-4, max_travel_m: float = 0.3
            ) -> tuple[str, np.ndarray]:
    """Where a tool tip (the ball, ``TIP_RADIUS``) moving from ``start`` (3,) [m] along
    ``direction`` (3,) first touches the fixture, from the registry's geometry: (``"wall"``, the
    contact point), (``"bottom"``, point) when it touches within the goal's tolerance, or
    (``"miss"``, point) when it passes beyond the opening's edge or never touches. The walls are
    the cone (funnel) or the two plates (valley) at ``wall_angle_deg`` from the entry plane, from
    the opening's edge down to the bottom."""
    from scenes.robot import TIP_RADIUS
    region = info.start_region
    a = np.deg2rad(info.wall_angle_deg)
    if region.shape == "disk":
        edge_m = float(info.opening_radius)
        depth_m = (edge_m - float(info.geometry["bottom_radius"])) * np.tan(a)
    else:
        edge_m = float(info.geometry["half_width"])
        depth_m = edge_m * np.tan(a)
    half_length_m = float(info.geometry.get("length", np.inf)) / 2
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    p = np.asarray(start, dtype=float)
    for _ in range(int(max_travel_m / step_m)):
        p = p + step_m * d
        r_vec = p - region.center
        h = float(r_vec @ region.axis)
        across = r_vec - h * region.axis
        r = (abs(float(across @ region.u_dir)) if region.shape == "box"
             else float(np.linalg.norm(across)))
        if h <= TIP_RADIUS and r > edge_m + TIP_RADIUS:
            return "miss", p
        if region.shape == "box" and abs(float(r_vec @ region.v_dir)) > half_length_m:
            return "miss", p
        if info.goal_distance(p) < info.tolerance:
            return "bottom", p
        if h <= -depth_m + TIP_RADIUS:  # the funnel's floor, beside the goal
            return "wall", p
        # the wall's line in the (r, h) plane runs from the edge (edge_m, 0) down and inward
        below_edge = -(r - edge_m) * np.cos(a) - h * np.sin(a)  # along the wall, from the edge
        if below_edge >= 0.0:
            if -(r - edge_m) * np.sin(a) + h * np.cos(a) <= TIP_RADIUS:
                return "wall", p
        elif np.hypot(r - edge_m, h) <= TIP_RADIUS:  # on the edge itself
            return ("wall" if r < edge_m else "miss"), p
    return "miss", p


def eq13_predicts_success(info, start, direction, mu: float) -> tuple[bool, float | None]:
    """Eq. 13 for one start: (the tool reaches the goal, α_i [deg] or None) for a push along
    ``direction``, following :func:`landing`: the bottom succeeds, a miss fails, a wall slides
    while tan(α_i) > μ."""
    kind, p = landing(info, start, direction)
    if kind != "wall":
        return kind == "bottom", None
    alpha = push_angle_deg(direction, info, p)
    return bool(np.tan(np.deg2rad(alpha)) > mu), alpha


def _predict(alpha_deg: float | None, kind: str, mu: float) -> bool:
    if kind != "wall" or alpha_deg is None:
        return kind == "bottom"
    return bool(np.tan(np.deg2rad(alpha_deg)) > mu)


def scene_entries(fric: dict) -> dict:
    """The per-scene entries of a ``friction`` result (without ``mu``, ``eq13_agreement``...)."""
    return {k: v for k, v in fric.items() if isinstance(v, dict) and "points" in v}


def friction_sweep(specs: dict, scenes, frictions, n_starts: int, seed: int,
                   workers: int) -> dict:
    """``{"mu": [...], "eq13_agreement", "eq13_ci95", scene: {"alpha_deg", "mu_predicted",
    "eq13_agreement", "points": [{mu, success_rate, n, ...}]}}``."""
    tasks, alphas, landings = [], {}, {}
    for k, scene in enumerate(scenes):
        if scene not in specs:
            continue
        info = scene_info(scene)
        rng = np.random.default_rng([seed, SECTION, k])
        starts = []
        for i in range(n_starts):
            side = 1 if i % 2 == 0 else -1
            starts.append(info.sample_starts(rng, 1, valid=True, side=side)[0])
        for push in ("Kd", "d"):
            u = push_direction(specs[scene], push)
            alphas[scene, push] = [eq13_predicts_success(info, p, u, 0.0)[1] for p in starts]
            landings[scene, push] = [landing(info, p, u)[0] for p in starts]
        for mu in frictions:
            for i, p in enumerate(starts):
                tasks.append(ReplayTask(scene, specs[scene], tuple(p), None, friction=float(mu),
                                        tag=(scene, float(mu), i)))
    results = parallel.run_all(run_replay_task, tasks, workers, "friction")
    out: dict = {"mu": [float(m) for m in frictions]}
    agree_all = n_all = 0
    for scene in scenes:
        if scene not in specs:
            continue
        info = scene_info(scene)
        alpha = float(info.wall_angle_deg)
        pts = []
        agree_scene = n_scene = 0
        for mu in frictions:
            rs = [r for r in results if r["tag"][0] == scene and r["tag"][1] == float(mu)]
            ok = sum(r["success"] for r in rs)
            err = [r["goal_distance"] for r in rs if r["ran"]]
            point = {"mu": float(mu), "n": len(rs), "success": int(ok),
                     "success_rate": ok / len(rs) if rs else None,
                     "ci95": wilson_ci(int(ok), len(rs)),
                     "median_final_error_mm": 1e3 * float(np.median(err)) if err else None,
                     "predicted_slides": bool(np.tan(np.deg2rad(alpha)) > mu)}
            for push, key in (("Kd", "push"), ("d", "learned_d")):
                pred = [_predict(alphas[scene, push][r["tag"][2]],
                                 landings[scene, push][r["tag"][2]], mu) for r in rs]
                agree = sum(p == bool(r["success"]) for p, r in zip(pred, rs))
                point[f"predicted_rate_{key}"] = float(np.mean(pred)) if pred else None
                point[f"agreement_{key}"] = agree / len(rs) if rs else None
                if key == "push":
                    agree_scene, n_scene = agree_scene + agree, n_scene + len(rs)
            pts.append(point)
        agree_all, n_all = agree_all + agree_scene, n_all + n_scene
        out[scene] = {"alpha_deg": alpha, "mu_predicted": float(np.tan(np.deg2rad(alpha))),
                      "eq13_agreement": agree_scene / n_scene if n_scene else None,
                      "eq13_ci95": wilson_ci(agree_scene, n_scene),
                      "alpha_push_deg": [a for a in alphas[scene, "Kd"] if a is not None],
                      "alpha_learned_d_deg": [a for a in alphas[scene, "d"] if a is not None],
                      "landing_push": landings[scene, "Kd"],
                      "landing_learned_d": landings[scene, "d"],
                      "points": pts}
    out["eq13_agreement"] = agree_all / n_all if n_all else None
    out["eq13_ci95"] = wilson_ci(agree_all, n_all)
    out["replays"] = n_all
    return out
