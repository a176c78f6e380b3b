"""Multi-phase tasks (issue 21): the chain learned from demonstrations of ``trough-notch`` against
one spec learned from the very same demonstrations, replayed from the same inside starts, and the
segmentation against the teacher's own phase labels (``results.json`` ``phases``).

Per teacher (the bench's own first, then the other; ``BenchConfig.phases_teachers``):

1. ``phases_demos`` demonstrations of the scene, each seeded from (seed, 21, teacher, index);
   the teacher picks its starts itself (either side of the trough), keeps its failures;
2. the learner sees what a robot records (:func:`app.bench.demos.robot_view`: t, x, f): the
   chain is :func:`learner.phases.segment.segment` with ``phases="auto"`` (BIC among the counts
   the batch agrees with) and :func:`learner.formats.chain_learning.chain_of` (every phase
   through ``learner.learn``, force segmentation, ``skip_unusable``, the bench's θ threshold);
   the single spec is ``learner.learn`` on the same demonstrations with the same settings;
3. **segmentation agreement**: every demonstration with contact decoded with the chain's model
   (those the segmentation left out too), the share of its in-contact samples (by the
   segmentation's own force rule) whose phase is the teacher's label (meta ``task_phases``,
   read only here): over all samples (Wilson; the samples of one demonstration are not
   independent, so read it as a lower bound of the uncertainty) and per demonstration;
4. each phase's d against the scene's per-phase truth [deg];
5. both specs replayed from ``phases_starts`` seeded inside starts
   (:meth:`scenes.registry.StartRegion.sample`), the same for both, on the run's engine
   (:mod:`app.fanout`); the chain as ``comply replay`` runs it (its learned transitions), with the
   phase each run ended in and which rule moved it on.

``phases`` itself holds the bench teacher's figures (``scene``, ``chain``, ``single``,
``segmentation_agreement`` and the rest), ``by_teacher`` every teacher's.
"""

from __future__ import annotations

from collections import Counter
from typing import TypedDict

import numpy as np

from app.fanout import Engine, ReplayTask, run_replay_task
from learner import learn
from learner.evaluation import direction_error_deg, phase_agreement, teacher_phase_labels
from learner.formats.chain_learning import chain_of, segmentation_features
from learner.formats.files import atomic_write
from learner.phases.segment import decode_demo, segment
from scenes.registry import scene_info

from . import cells
from .context import Context
from .demo_task import DemoTask, demo_from_arrays, run_demo
from .demos import FORCE_SEGMENTATION, robot_view
from .section import Row, Section, Table
from .stats import rate, summary

SCENE = "trough-notch"
SEED_STREAM = 21
TEACHER_INDEX = {"scripted": 0, "human": 1}


class PhasesPart(TypedDict):
    #: the bench teacher's {scene, teacher, chain: Rate, single: Rate, segmentation_agreement,
    #: direction_error_deg, ...}, and "by_teacher": {teacher: the same}
    phases: dict


def demonstrations(teacher: str, n: int, noise_deg: float, seed: int, engine: Engine):
    """``n`` seeded demonstrations of the scene by ``teacher`` (module docstring, 1)."""
    tasks = [DemoTask(SCENE, "direct", None, noise_deg, (seed, SEED_STREAM,
                                                          TEACHER_INDEX[teacher], i),
                      f"{SCENE}-{teacher}-{i:02d}", teacher=teacher) for i in range(n)]
    results = engine.map(run_demo, tasks, f"phases: {teacher} demonstrations")
    return [demo_from_arrays(r) for r in results if r["ok"]], \
        [f"{r['name']}: {r['error']}" for r in results if not r["ok"]]


def agreement(model, demos) -> dict:
    """The segmentation against the teacher's labels (module docstring, 3)."""
    agree = scored = 0
    per_demo = []
    for demo in demos:
        truth = teacher_phase_labels(demo)
        a, n = phase_agreement(decode_demo(model, robot_view(demo)), truth)
        if n:
            agree, scored = agree + a, scored + n
            per_demo.append(a / n)
    out = dict(rate(agree, scored))
    out["per_demo"] = {"min": min(per_demo, default=None),
                       "median": float(np.median(per_demo)) if per_demo else None,
                       "n": len(per_demo)}
    return out


def learn_both(demos, theta_threshold: float):
    """(chain or single spec, its segmentation, the single spec) from what a robot records."""
    seen = [robot_view(d) for d in demos]
    kwargs = dict(segmentation=FORCE_SEGMENTATION, skip_unusable=True,
                  theta_threshold=theta_threshold)
    seg = segment(seen, "auto", segmentation_features(kwargs), skip_unusable=True)
    return chain_of(seg, seen, "auto", **kwargs), seg, learn(seen, **kwargs)


def replays(chain, single, starts, engine: Engine, label: str) -> dict:
    """Both specs from the same starts (module docstring, 5)."""
    tasks = [ReplayTask(SCENE, spec, tuple(map(float, p)), None, tag=(name, i))
             for name, spec in (("chain", chain), ("single", single))
             for i, p in enumerate(starts)]
    results = engine.map(run_replay_task, tasks, f"phases: {label} replays")
    out = {}
    for name in ("chain", "single"):
        mine = [r for r in results if r["tag"][0] == name]
        out[name] = dict(rate(sum(r["success"] for r in mine), len(mine)))
        out[name]["goal_distance_mm"] = summary([1e3 * r["goal_distance"] for r in mine
                                                 if r["ran"]], (SEED_STREAM, len(name)))
        if any("phase" in r for r in mine):
            out[name]["ended_in_phase"] = dict(Counter(str(r["phase"]) for r in mine
                                                       if r["ran"]))
            out[name]["switched_by"] = dict(Counter(s["rule"] for r in mine if r["ran"]
                                                    for s in r["switches"]))
        out[name]["not_run"] = [r["error"] for r in mine if not r["ran"]]
    return out


def measure(teacher: str, n_demos: int, n_starts: int, seed: int, noise_deg: float,
            theta_threshold: float, engine: Engine) -> dict:
    """One teacher's figures (module docstring)."""
    info = scene_info(SCENE)
    demos, failed = demonstrations(teacher, n_demos, noise_deg, seed, engine)
    chain, seg, single = learn_both(demos, theta_threshold)
    phases = getattr(chain, "phases", None)
    specs = [p.spec for p in phases] if phases else [chain]
    truth = info.task_phases
    errors = [direction_error_deg(s.direction, t.direction) for s, t in zip(specs, truth)]
    starts = info.sample_starts(np.random.default_rng([seed, SEED_STREAM, 9]), n_starts)
    out = {"scene": SCENE, "teacher": teacher, "n_demos": len(demos),
           "demo_errors": failed, "n_phases_true": len(truth), "n_phases": seg.n_phases,
           "bic": None if seg.bic is None else {str(k): v for k, v in seg.bic.items()},
           "left_out": list(seg.warnings),
           "failed_demonstrations": sum(bool(d.meta.get("failed")) for d in demos),
           "segmentation_agreement": agreement(seg.model, demos),
           "direction_error_deg": errors,
           "compliant_axes": [int(s.n_compliant_axes) for s in specs],
           "speed_m_per_s": [float(s.speed) for s in specs],
           "phase_warnings": [list(s.warnings) for s in specs],
           "single_direction": np.asarray(single.direction).tolist(),
           "n_starts": len(starts)}
    if phases:
        out["transition_agreement"] = [p.transition.agreement for p in phases[:-1]]
    out.update(replays(chain, single, starts, engine, teacher))
    return out


def run(ctx: Context) -> PhasesPart | None:
    cfg = ctx.cfg
    if cfg.phases_demos <= 0:
        return None
    threshold = ctx.threshold[0]
    teachers = [cfg.teacher] + [t for t in cfg.phases_teachers if t != cfg.teacher]
    by = {}
    for t in teachers:
        r = ctx.step(f"phases_{t}", lambda t=t: measure(
            t, cfg.phases_demos, cfg.phases_starts, cfg.seed, cfg.noise_deg, threshold,
            ctx.engine))
        if r is not None:
            by[t] = r
    if cfg.teacher not in by:
        return None
    return {"phases": {**by[cfg.teacher], "by_teacher": by}}


def _row(p: dict) -> Row:
    errs = " / ".join(cells.num(e) for e in p["direction_error_deg"])
    sa = p["segmentation_agreement"]
    per = sa["per_demo"]
    return [p["teacher"], f"{p['n_phases']} (truth {p['n_phases_true']})",
            f"{cells.rate(sa)}; per demonstration median {cells.pct(per['median'])}, "
            f"min {cells.pct(per['min'])}", errs,
            " / ".join(str(a) for a in p["compliant_axes"]),
            cells.rate(p["chain"]), cells.rate(p["single"]),
            str(len(p["left_out"]))]


def table(res) -> Table:
    ph = res["phases"]
    rows = [_row(p) for p in ph["by_teacher"].values()]
    note = (f"Scene {ph['scene']}: slide down a trough's wall (d = -z), then along its floor "
            "into a V-notch (d = +x). Demonstrations by each teacher (its own starts, failures "
            f"kept; {ph['n_demos']} by the {ph['teacher']} teacher), learned from force and "
            "position only: the chain with the number of phases chosen by BIC among the counts "
            "the batch agrees with, every phase by the single-phase learner; *single*: one spec "
            "learned from the same demonstrations. *agreement*: in-contact samples whose decoded "
            "phase is the teacher's own label, k/n [Wilson 95 %, over samples, which are not "
            "independent]; *d error*: each phase against its true direction; replays from "
            f"{ph['n_starts']} seeded inside starts, the same for both specs, k/n [Wilson 95 %]. "
            "*left out*: demonstrations the segmentation named and left out (a phase missing, "
            "another order).")
    return Table("Multi-phase tasks: the chain against one spec (issue 21)",
                 ["teacher", "phases found", "segmentation agreement", "d error per phase [deg]",
                  "compliant axes per phase", "chain reached the goal", "single spec",
                  "left out"], rows, note)


def headline(res) -> list[Row]:
    ph = res.get("phases")
    if not ph:
        return []
    return [[f"multi-phase {ph['scene']}, {ph['n_starts']} inside starts: chain / one spec "
             "from the same demonstrations",
             f"{cells.rate(ph['chain'])} / {cells.rate(ph['single'])}",
             "the 2018 follow-up (arXiv 1809.00686); not in the 2016 paper"],
            ["multi-phase segmentation: in-contact samples in the teacher's phase; d error "
             "per phase [deg]",
             f"{cells.rate(ph['segmentation_agreement'])}; "
             + " / ".join(cells.num(e) for e in ph["direction_error_deg"]), ""]]


SECTION = Section("phases", run, (table,), headline)


def main(argv=None) -> int:
    """``python -m app.bench.phases``: this section's table on its own (the paper's θ threshold,
    8.4, where the bench uses the one it calibrates)."""
    import argparse
    import json

    from rich.console import Console

    from app.fanout import make_engine
    from learner.spec import DEFAULT_THETA_THRESHOLD
    p = argparse.ArgumentParser(prog="python -m app.bench.phases", description=main.__doc__)
    p.add_argument("--teachers", nargs="+", default=["human", "scripted"],
                   choices=sorted(TEACHER_INDEX))
    p.add_argument("--demos", type=int, default=16)
    p.add_argument("--starts", type=int, default=24)
    p.add_argument("--seed", type=int, default=2016)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    args = p.parse_args(argv)
    by = {}
    with make_engine("local", args.workers) as engine:
        for t in args.teachers:
            by[t] = measure(t, args.demos, args.starts, args.seed, 6.0,
                            DEFAULT_THETA_THRESHOLD, engine)
    res = {"phases": {**by[args.teachers[0]], "by_teacher": by}}
    table(res).print(Console(width=160))
    if args.json:
        atomic_write(args.json, json.dumps(res, indent=2, default=float).encode())
    return 0


__all__ = ["SECTION", "measure", "PhasesPart", "SCENE"]

if __name__ == "__main__":
    raise SystemExit(main())

