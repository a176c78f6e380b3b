"""Reproduction: run a learned spec from starts over the fixture, against two baselines (Eq. 8, 12).

Each scene's spec is learned from the first batch of 4 of its set, in the order taught, that the
learner accepts (valley: valley-direct), as a robot would (force segmentation,
:func:`app.bench.demos.learn_batch`). The starts are a ``grid × grid`` square over the scene's
start plane (:class:`scenes.registry.StartRegion`), at the middle of the start heights, reaching
1.5 times the region's half-size in each direction, plus ``outside_starts`` starts just beyond the
opening's edge (:func:`outside_starts`). Each start is classed by where its line along the
fixture's axis meets the entry plane (:func:`start_class`):

- ``inside``: inside the valid region, where the paper says the tool reaches the bottom; the
  success rates in ``results.json`` (and ``baselines``) are over these;
- ``margin``: over the opening but outside the valid region (near the rim, inside it);
- ``outside``: beyond the opening's edge by at most ``OUTSIDE_BAND_M`` (8 mm; the funnel's rim at
  60 mm from its axis, the valley plates' top edges at ±70 mm across it): the opening is missed,
  but only just: the tool's 8 mm ball lands on the rim itself, a few millimetres from the way in,
  so a controller that slid the tool inward over the rim would succeed. Over the valley only
  across it (the band along the valley's open ends is not a rim);
- ``far``: further out (over the fixture's outer side, the floor slab or the table), where no
  controller along d can succeed; drawn on the map, counted apart, and run with the learned
  impedance only (a success there would mean a d far off the task, or a bug).

Three controllers run from every start, all along the same x*(t) with the same stopping rule:
the learned impedance (K = R V Rᵀ, k = 500 N/m), the **isotropic** baseline (K = 500 N/m · I:
the learned d and the same stiffness scale, compliant in no chosen direction,
:class:`app.bench.backend.IsotropicSpec`) and the **stiff** baseline (K = 3000 N/m · I).
Success: the final tip within the scene's tolerance of the goal (:mod:`scenes.replay`); rates
carry a Wilson 95 % interval over the starts (the spec is one; its own spread is not in it).
"""

from __future__ import annotations

import numpy as np

from learner.errors import LearningError
from learner.evaluation import direction_error_deg
from scenes.registry import scene_info

from . import parallel
from .backend import ReplayTask, run_replay_task
from .config import REPRODUCTION_SCENES
from .demos import DemoSet, learn_batch
from .stats import wilson_ci

EXTENT = 1.5  # grid half-size, in units of the region's half-size
OUTSIDE_BAND_M = 0.008  # [m] beyond the opening's edge, still "outside" (else "far")
CONTROLLERS = ("impedance", "isotropic", "stiff")
SECTION = 16  # seed component of the spec-spread starts
CLASSES = ("inside", "margin", "outside", "far")


def _plane(info, p) -> tuple[float, float]:
    region = info.start_region
    r = np.asarray(p, dtype=float) - region.center
    return float(r @ region.u_dir), float(r @ region.v_dir)


def edge(info) -> tuple[float, float]:
    """The opening's edge in the start plane [m]: (radius, 0) of a round opening (its rim), or
    (half-width across, half-length along) of a valley or groove."""
    g = info.geometry
    if info.start_region.shape == "disk":
        return float(info.opening_radius), 0.0
    return float(g["half_width"]), float(g["length"]) / 2


def start_class(info, p) -> str:
    """``inside``, ``margin``, ``outside`` or ``far`` for a start (3,) [m] (module docstring)."""
    region = info.start_region
    u, v = _plane(info, p)
    if region.contains(p):
        return "inside"
    a, b = edge(info)
    band = OUTSIDE_BAND_M + 1e-9  # the 8 mm starts of outside_starts, whatever the rounding
    if region.shape == "disk":
        beyond = float(np.hypot(u, v)) - a
        return "margin" if beyond <= 0 else ("outside" if beyond <= band else "far")
    if abs(v) > b:
        return "far"
    beyond = abs(u) - a
    if beyond <= 0:
        return "margin"
    return "outside" if beyond <= band and abs(v) <= region.half_v else "far"


def grid_starts(scene: str, n: int) -> list[tuple[np.ndarray, str, tuple[float, float]]]:
    """``n × n`` starts (3,) [m] with their class and plane coordinates (u, v) [m]."""
    info = scene_info(scene)
    region = info.start_region
    hu = region.half_u
    hv = region.half_v if region.shape == "box" else region.half_u
    h = float(np.mean(region.height))
    out = []
    for a in np.linspace(-EXTENT, EXTENT, n):
        for b in np.linspace(-EXTENT, EXTENT, n):
            u, v = a * hu, b * hv
            p = region.center + u * region.u_dir + v * region.v_dir + h * region.axis
            out.append((p, start_class(info, p), (float(u), float(v))))
    return out


def outside_starts(scene: str, n: int) -> list[tuple[np.ndarray, str, tuple[float, float]]]:
    """``n`` starts just beyond the opening's edge, at 2, 4, 6 and 8 mm in turn, at the middle
    of the start heights: around a round opening at evenly spaced azimuths; across a valley on
    alternate sides, evenly along the valid region's length."""
    info = scene_info(scene)
    region = info.start_region
    a, _b = edge(info)
    h = float(np.mean(region.height))
    out = []
    for k in range(n):
        beyond = OUTSIDE_BAND_M * ((k % 4) + 1) / 4
        if region.shape == "disk":
            phi = 2 * np.pi * (k + 0.5) / n
            u, v = (a + beyond) * np.cos(phi), (a + beyond) * np.sin(phi)
        else:
            u = (1 if k % 2 == 0 else -1) * (a + beyond)
            v = region.half_v * (-0.8 + 1.6 * (k + 0.5) / n)
        p = region.center + u * region.u_dir + v * region.v_dir + h * region.axis
        out.append((p, start_class(info, p), (float(u), float(v))))
    return out


def learn_scene_spec(demo_set: DemoSet, batch_size: int, theta_threshold: float):
    """The spec of the first taught batch the learner accepts, the batch and its index."""
    reasons = []
    for i, batch in enumerate(demo_set.batches(batch_size)):
        spec, why = learn_batch(batch, "robust", theta_threshold)
        if spec is not None:
            return spec, batch, i
        reasons.append(why)
    raise LearningError(f"{demo_set.setup.name}: no batch to learn from ({'; '.join(reasons)})")


def _summary(results: list[dict]) -> dict:
    ran = [r for r in results if r["ran"]]
    ok = [r for r in ran if r["success"]]
    err = [r["goal_distance"] for r in ran]
    force = [r["max_contact_force"] for r in ran]
    return {
        "n": len(results), "ran": len(ran), "success": len(ok),
        "success_rate": (len(ok) / len(results)) if results else None,
        "ci95": wilson_ci(len(ok), len(results)),
        "final_error_mm": ({"median": 1e3 * float(np.median(err)),
                            "mean": 1e3 * float(np.mean(err)),
                            "max": 1e3 * float(np.max(err))} if err else None),
        "peak_contact_force_n": ({"median": float(np.median(force)),
                                  "max": float(np.max(force))} if force else None),
        "not_run": [r["error"] for r in results if not r["ran"]][:5],
    }


def baselines(repro: dict) -> dict:
    """``{scene: {impedance|isotropic|stiff: {success_rate, ci95, success, n}}}``: the inside
    starts' rates of the reproduction section, the controllers side by side."""
    return {scene: {ctrl: {k: r[ctrl][k] for k in ("success_rate", "ci95", "success", "n")}
                    for ctrl in CONTROLLERS} for scene, r in repro.items()}


def reproduction(sets: dict[str, DemoSet], grid: int, batch_size: int, theta_threshold: float,
                 workers: int, keep_trajectories: bool = False,
                 scenes=tuple(REPRODUCTION_SCENES), n_outside: int = 0) -> dict:
    """``{scene: {spec, impedance: {...}, isotropic: {...}, stiff: {...}, starts: [...]}}``;
    rates over the inside starts, with the margin, outside and far starts beside."""
    specs, tasks = {}, []
    for scene in scenes:
        setup_name = REPRODUCTION_SCENES[scene]
        if setup_name not in sets:
            continue
        spec, batch, index = learn_scene_spec(sets[setup_name], batch_size, theta_threshold)
        specs[scene] = (spec, batch, index)
        starts = grid_starts(scene, grid) + outside_starts(scene, n_outside)
        for i, (p, cls, uv) in enumerate(starts):
            for ctrl in CONTROLLERS if cls != "far" else CONTROLLERS[:1]:
                tasks.append(ReplayTask(scene, spec, tuple(p),
                                        None if ctrl == "impedance" else ctrl,
                                        keep_trajectory=keep_trajectories,
                                        tag=(scene, i, cls, uv, ctrl)))
    results = parallel.run_all(run_replay_task, tasks, workers, "reproduction")
    out: dict = {}
    for scene, (spec, batch, index) in specs.items():
        mine = [r for r in results if r["tag"][0] == scene]
        entry: dict = {"spec": {"setup": REPRODUCTION_SCENES[scene], "batch_index": index,
                                "demonstrations": [d.name for d in batch],
                                "learned_from": list(spec.demonstrations),
                                "warnings": list(spec.warnings),
                                "direction": spec.direction.tolist(),
                                "direction_error_deg": direction_error_deg(
                                    spec.direction, scene_info(scene).expected_direction),
                                "n_compliant_axes": int(spec.n_compliant_axes),
                                "theta": float(spec.theta) if np.isfinite(spec.theta) else None,
                                "speed": float(spec.speed)},
                       "spec_object": spec, "demos": batch}
        for ctrl in CONTROLLERS:
            rs = [r for r in mine if r["tag"][4] == ctrl]
            by = {c: [r for r in rs if r["tag"][2] == c] for c in CLASSES}
            s_in = _summary(by["inside"])
            entry[ctrl] = {**s_in, **{c: _summary(by[c]) for c in CLASSES[1:]}}
        entry["starts"] = [{"index": r["tag"][1], "class": r["tag"][2], "uv": r["tag"][3],
                            "controller": r["tag"][4], "start": r["start"], "ran": r["ran"],
                            "success": r["success"], "goal_distance": r.get("goal_distance"),
                            "max_contact_force": r.get("max_contact_force"),
                            "duration": r.get("duration"), "error": r.get("error"),
                            **({"trajectory": r["trajectory"]} if "trajectory" in r else {})}
                           for r in mine]
        out[scene] = entry
    return out


def spec_spread(sets: dict[str, DemoSet], batch_size: int, theta_threshold: float,
                workers: int, scenes=tuple(REPRODUCTION_SCENES), n_specs: int = 5,
                n_starts: int = 6, seed: int = 0) -> dict:
    """How much the reproduction depends on which batch taught it: the specs of the first
    ``n_specs`` taught batches the learner accepts, each replayed by every controller from the
    same ``n_starts`` seeded inside starts (:meth:`scenes.registry.StartRegion.sample`, valid).
    ``{scene: {controller: {success, n, success_rate, ci95}, "specs": [{batch_index,
    direction_error_deg, n_compliant_axes, theta, success: {controller: k}, n}]}}``; the pooled
    Wilson interval treats the spec × start pairs as independent, which they are not quite
    (each spec serves ``n_starts`` of them): read it as a lower bound of the uncertainty."""
    tasks, specs = [], {}
    for k, scene in enumerate(scenes):
        setup_name = REPRODUCTION_SCENES[scene]
        if setup_name not in sets:
            continue
        info = scene_info(scene)
        starts = info.sample_starts(np.random.default_rng([seed, SECTION, k]), n_starts,
                                    valid=True)
        mine = []
        for i, batch in enumerate(sets[setup_name].batches(batch_size)):
            if len(mine) >= n_specs:
                break
            spec, _why = learn_batch(batch, "robust", theta_threshold)
            if spec is None:
                continue
            mine.append((i, spec))
            for j, p in enumerate(starts):
                for ctrl in CONTROLLERS:
                    tasks.append(ReplayTask(scene, spec, tuple(p),
                                            None if ctrl == "impedance" else ctrl,
                                            tag=(scene, len(mine) - 1, j, ctrl)))
        specs[scene] = mine
    results = parallel.run_all(run_replay_task, tasks, workers, "reproduction by batch")
    out: dict = {}
    for scene, mine in specs.items():
        rs = [r for r in results if r["tag"][0] == scene]
        entry: dict = {}
        for ctrl in CONTROLLERS:
            ok = [r["success"] for r in rs if r["tag"][3] == ctrl]
            entry[ctrl] = {"success": int(sum(ok)), "n": len(ok),
                           "success_rate": sum(ok) / len(ok) if ok else None,
                           "ci95": wilson_ci(int(sum(ok)), len(ok))}
        entry["specs"] = [
            {"batch_index": i,
             "direction_error_deg": direction_error_deg(spec.direction,
                                                        scene_info(scene).expected_direction),
             "n_compliant_axes": int(spec.n_compliant_axes),
             "theta": float(spec.theta) if np.isfinite(spec.theta) else None,
             "warnings": len(spec.warnings),
             "success": {ctrl: int(sum(r["success"] for r in rs
                                       if r["tag"][1] == m and r["tag"][3] == ctrl))
                         for ctrl in CONTROLLERS},
             "n": n_starts_of(rs, m)}
            for m, (i, spec) in enumerate(mine)]
        out[scene] = entry
    return out


def n_starts_of(results: list[dict], spec_index: int) -> int:
    return sum(1 for r in results if r["tag"][1] == spec_index and r["tag"][3] == CONTROLLERS[0])
