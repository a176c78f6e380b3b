"""Reproduction, batch by batch: how much the reproduction depends on which batch taught it
(``results.json`` ``reproduction_by_batch``).

The specs of the first ``reproduction_specs`` taught batches the learner accepts, each replayed
by the reproduction's controllers (:data:`app.bench.reproduction.CONTROLLERS`) from the same
``spec_starts`` seeded inside starts (:meth:`scenes.registry.StartRegion.sample`, valid). Runs
after the reproduction section, only when it produced its figures.
"""

from __future__ import annotations

from typing import TypedDict

import numpy as np

from app.fanout import Engine, ReplayTask, run_replay_task
from learner.evaluation import direction_error_deg
from learner.intervals import wilson_interval
from scenes.registry import scene_info

from . import cells
from .config import REPRODUCTION_SCENES
from .context import Context
from .demos import DemoSet, learn_batch
from .reproduction import CONTROLLERS
from .section import Row, Section, Table
from .stats import Rate

SEED_STREAM = 16  # seed component of the starts


class SpecOutcome(TypedDict):
    batch_index: int
    direction_error_deg: float
    n_compliant_axes: int
    theta: float | None
    warnings: int
    success: dict[str, int]  # per controller
    n: int  # starts


class SceneByBatch(TypedDict):
    impedance: Rate
    isotropic: Rate
    stiff: Rate
    ddT: Rate
    specs: list[SpecOutcome]
    #: the learned impedance's rate per spec, in the specs' order (issue 19: each >= 0.9)
    success_rates: list[float | None]


class ByBatchPart(TypedDict):
    reproduction_by_batch: dict[str, SceneByBatch]


def spec_spread(sets: dict[str, DemoSet], batch_size: int, theta_threshold: float,
                engine: Engine, scenes=tuple(REPRODUCTION_SCENES), n_specs: int = 5,
                n_starts: int = 6, seed: int = 0) -> dict[str, SceneByBatch]:
    """How much the reproduction depends on which batch taught it: the specs of the first
    ``n_specs`` taught batches the learner accepts, each replayed by every controller from the
    same ``n_starts`` seeded inside starts (:meth:`scenes.registry.StartRegion.sample`, valid).
    ``{scene: {controller: {success, n, success_rate, ci95}, "specs": [{batch_index,
    direction_error_deg, n_compliant_axes, theta, success: {controller: k}, n}],
    "success_rates": [the learned impedance's rate of each spec]}}``; the pooled
    Wilson interval treats the spec × start pairs as independent, which they are not quite
    (each spec serves ``n_starts`` of them): read it as a lower bound of the uncertainty."""
    tasks, specs = [], {}
    for k, scene in enumerate(scenes):
        setup_name = REPRODUCTION_SCENES[scene]
        if setup_name not in sets:
            continue
        info = scene_info(scene)
        starts = info.sample_starts(np.random.default_rng([seed, SEED_STREAM, k]), n_starts,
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
    results = engine.map(run_replay_task, tasks, "reproduction by batch")
    out: dict = {}
    for scene, mine in specs.items():
        rs = [r for r in results if r["tag"][0] == scene]
        entry: dict = {}
        for ctrl in CONTROLLERS:
            ok = [r["success"] for r in rs if r["tag"][3] == ctrl]
            entry[ctrl] = {"success": int(sum(ok)), "n": len(ok),
                           "success_rate": sum(ok) / len(ok) if ok else None,
                           "ci95": wilson_interval(int(sum(ok)), len(ok))}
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
        entry["success_rates"] = [sp["success"]["impedance"] / sp["n"] if sp["n"] else None
                                  for sp in entry["specs"]]
        out[scene] = entry
    return out


def n_starts_of(results: list[dict], spec_index: int) -> int:
    return sum(1 for r in results if r["tag"][1] == spec_index and r["tag"][3] == CONTROLLERS[0])


def run(ctx: Context) -> ByBatchPart | None:
    cfg = ctx.cfg
    if "reproduction" not in ctx.doc:
        return None
    sp = ctx.step("reproduction_by_batch", lambda: spec_spread(
        ctx.sets, cfg.batch_size, ctx.threshold[0], ctx.engine, cfg.reproduction_scenes,
        cfg.reproduction_specs, cfg.spec_starts, cfg.seed))
    return {"reproduction_by_batch": sp} if sp else None


def rows(res) -> Table:
    out = []
    for scene, r in res["reproduction_by_batch"].items():
        per = "; ".join(
            f"#{sp['batch_index'] + 1}: {sp['direction_error_deg']:.0f}°, "
            f"{sp['n_compliant_axes']} ax, {sp['success']['impedance']}/"
            f"{sp['success']['isotropic']}/{sp['success']['stiff']}/"
            f"{sp['success'].get('ddT', '–')} of {sp['n']}" for sp in r["specs"])
        out.append([scene, str(len(r["specs"]))] + [cells.rate(r[c]) for c in CONTROLLERS]
                   + [per])
    note = ("The specs of the first taught batches the learner accepts, each replayed by the three "
            "controllers from the same seeded inside starts: how much the reproduction depends on "
            "which batch taught it. Per batch: its d's error, its axis count, and the starts "
            "reached by learned / isotropic / stiff / ddT (k d dᵀ). The Wilson interval counts "
            "spec × start "
            "pairs as independent, which they are not quite: a lower bound of the uncertainty.")
    return Table("Reproduction, batch by batch",
                 ["scene", "specs", "learned", "isotropic", "stiff", "ddT", "per batch"], out, note)


def headline(res) -> list[Row]:
    return [[f"reproduction, {scene}, specs of the first {len(r['specs'])} batches × "
             f"{r['specs'][0]['n'] if r['specs'] else 0} inside starts: learned / "
             "isotropic / stiff / ddT", " / ".join(cells.rate(r[c]) for c in CONTROLLERS), ""]
            for scene, r in res.get("reproduction_by_batch", {}).items()]


SECTION = Section("reproduction_by_batch", run, (rows,), headline)
