"""Does the axis count matter? The crested valley's learned one-axis spec against K = k d dᵀ
(issue 19, item 3; ``results.json`` ``axis_scene``).

The measurement is :func:`scenes.measure_axis_scene.measure` (its protocol is the bench's: the
human-like teacher picking its starts, batches of 4 in the order taught, learned from t, x, f
only): the specs of the first ``axis_scene_specs`` taught batches of ``axis_scene_demos``
demonstrations (seeded from the run's seed), each replayed from ``axis_scene_grid`` ×
``axis_scene_grid`` inside starts by the learned one-axis spec and by K = k d dᵀ from the same d.
``axis_scene`` is :func:`scenes.measure_axis_scene.bench_section` of it (``{scene, learned,
ddT}``, each ``{success_rate, ci95, success, n}``), with ``as_learned`` (the spec's own K, the
default learner's) and the axis count of each spec beside.
"""

from __future__ import annotations

from typing import TypedDict

from scenes import measure_axis_scene

from . import cells
from .context import Context
from .section import Row, Section, Table


class AxisScenePart(TypedDict):
    #: {scene, learned: Rate, ddT: Rate, as_learned: Rate, n_compliant_axes: [per spec], ...}
    axis_scene: dict


def run(ctx: Context) -> AxisScenePart | None:
    cfg = ctx.cfg
    if cfg.axis_scene_demos <= 0:
        return None
    result = ctx.step("axis_scene", lambda: measure_axis_scene.measure(
        teacher=cfg.teacher, n_demos=cfg.axis_scene_demos, n_specs=cfg.axis_scene_specs,
        grid=cfg.axis_scene_grid, seed=cfg.seed, noise_deg=cfg.noise_deg,
        workers=cfg.workers))
    if result is None:
        return None
    keys = ("success_rate", "ci95", "success", "n")
    part = measure_axis_scene.bench_section(result)
    part["as_learned"] = {k: result["as_learned"][k] for k in keys}
    part["n_compliant_axes"] = [s["n_compliant_axes"] for s in result["specs"]]
    part["specs"], part["starts"] = len(result["specs"]), result["starts"]
    part["refused"] = len(result["refused"])
    return {"axis_scene": part}


def rows(res) -> Table:
    a = res["axis_scene"]
    out = [[a["scene"], name, cells.rate(a[key])] for key, name in (
        ("learned", "learned one-axis spec, k (c2 c2ᵀ + d dᵀ)"),
        ("ddT", "k d dᵀ from the same d (no compliant axis learned)"),
        ("as_learned", "the spec's own K (the default learner)"))]
    note = (f"{a['specs']} specs (the first taught batches of 4 the learner accepts; "
            f"{a['refused']} refused), axis counts {a['n_compliant_axes']}, each replayed from "
            f"{a['starts']} inside starts. The crested valley's bottom slopes down along its "
            "length to the goal's notch, so compliance along the valley lets the tool run past it: "
            "issue 19 asks >= 90 % learned where k d dᵀ gets <= 50 %. Wilson 95 % over spec × "
            "start pairs (not quite independent: a lower bound of the uncertainty).")
    return Table("Axis count matters: the crested valley", ["scene", "controller",
                                                             "inside: success"], out, note)


def headline(res) -> list[Row]:
    a = res.get("axis_scene")
    if not a:
        return []
    return [[f"axis count matters, {a['scene']}: learned one-axis / k d dᵀ",
             f"{cells.rate(a['learned'])} / {cells.rate(a['ddT'])}", ""]]


SECTION = Section("axis_scene", run, (rows,), headline)
