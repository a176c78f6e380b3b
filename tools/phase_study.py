"""The measurements behind docs/method.md's "Multi-phase tasks" decisions, on the bench's own
demonstrations of ``trough-notch`` (``app.bench.phases``: seed 2016, 16 per teacher):

- ``count``: how many phases plain BIC picks and how many the rule Comply uses (BIC among the
  counts the batch agrees with), and what the 2-phase fit gives from each first labelling
  (force-direction cuts, the default, against equal shares of time): agreement with the
  teacher's labels;
- ``rules``: the chain replayed with each transition rule set (the learned forward
  probability or settle, each alone), success and the median time of the switch;
- ``failures``: 12 demonstrations by the human-like teacher (seeds (77, i)) of which the first
  three fail on purpose, one of each of its failure modes: what the segmentation names and
  leaves out, the agreement, each phase's d error.

Run: ``python3 tools/phase_study.py [--demos 16] [--starts 24] [--only count rules failures]``
(a few minutes on 2 cores).
"""

from __future__ import annotations

import argparse

import numpy as np

from app.bench.demos import robot_view
from app.bench.phases import SCENE, SEED_STREAM, demonstrations
from app.fanout import make_engine
from learner.evaluation import phase_agreement, teacher_phase_labels
from learner.formats.chain_learning import chain_of, segmentation_features
from learner.phases.features import observations, speed_scale
from learner.phases.fit import MAX_PHASES, bic, fit_model
from learner.phases.segment import decode_demo, order_problem, segment
from scenes.chain_replay import RULE_SETS, run_chain_replay
from scenes.registry import scene_info
from scenes.world import build_world


def agreement(model, demos) -> float:
    pairs = [phase_agreement(decode_demo(model, robot_view(d)), teacher_phase_labels(d))
             for d in demos]
    return sum(a for a, _ in pairs) / max(sum(n for _, n in pairs), 1)


def count_study(teacher, demos) -> None:
    seen = [robot_view(d) for d in demos]
    vs = speed_scale(seen)
    obs = [observations(d, vs)[1] for d in seen]
    n_obs = sum(map(len, obs))
    scores = {n: bic(fit_model(obs, n, vs), n_obs) for n in range(1, MAX_PHASES + 1)}
    chosen = segment(seen, "auto").n_phases
    print(f"{teacher}: plain BIC picks {min(scores, key=scores.get)} phases "
          f"({', '.join(f'{n}: {s:.0f}' for n, s in scores.items())}); Comply's rule: {chosen}")
    for cut in ("force", "time"):
        m = fit_model(obs, 2, vs, cut=cut)
        bad = sum(order_problem(m, o) is not None for o in obs)
        print(f"  2 phases, first labelling by {cut}: agreement {agreement(m, demos):.3f}, "
              f"{bad} of {len(obs)} demonstrations out of order or without a turn")


def rule_study(teacher, demos, n_starts: int, seed: int) -> None:
    seen = [robot_view(d) for d in demos]
    kwargs = dict(skip_unusable=True)
    chain = chain_of(segment(seen, "auto", segmentation_features(kwargs), True), seen, "auto",
                     **kwargs)
    world = build_world(SCENE)
    starts = scene_info(SCENE).sample_starts(np.random.default_rng([seed, SEED_STREAM, 9]),
                                             n_starts)
    for rules in RULE_SETS:
        runs = [run_chain_replay(world, chain, p, rules=rules) for p in starts]
        t_switch = [r.switches[0]["t"] for r in runs if r.switches]
        by = [s["rule"] for r in runs for s in r.switches]
        print(f"{teacher}, rules {rules}: {sum(r.success for r in runs)}/{len(runs)} reached the "
              f"goal, switched in {len(t_switch)} (median at {np.median(t_switch):.2f} s; "
              f"forward {by.count('forward')}, settled {by.count('settled')})"
              if t_switch else f"{teacher}, rules {rules}: "
              f"{sum(r.success for r in runs)}/{len(runs)}, never switched")


def failure_study() -> None:
    from learner import Demonstration, learn_phases
    from learner.evaluation import direction_error_deg
    from scenes.human_teacher import FAILURE_MODES, human_demonstration
    world = build_world(SCENE)
    demos = [human_demonstration(world, np.random.default_rng([77, i]), 6.0,
                                 side=1 if i % 2 else -1, name=f"h{i}",
                                 failure=FAILURE_MODES[i] if i < 3 else None) for i in range(12)]
    seen = [Demonstration(d.t, d.x, d.f, None, {}, d.name, {}) for d in demos]
    chain = learn_phases(seen, "auto", skip_unusable=True)
    truth = [p.direction for p in scene_info(SCENE).phases]
    errors = [direction_error_deg(p.spec.direction, t) for p, t in zip(chain.phases, truth)]
    print(f"failures (h0-h2: {', '.join(FAILURE_MODES)}): {chain.n_phases} phases, agreement "
          f"{agreement(chain.model, demos):.3f}, d error {' / '.join(f'{e:.1f}' for e in errors)}"
          f" deg; named: {'; '.join(chain.warnings) or 'none'}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--demos", type=int, default=16)
    p.add_argument("--starts", type=int, default=24)
    p.add_argument("--seed", type=int, default=2016)
    p.add_argument("--only", nargs="+", default=["count", "rules", "failures"])
    args = p.parse_args()
    if "failures" in args.only:
        failure_study()
    if not {"count", "rules"} & set(args.only):
        return
    with make_engine("local", 2) as engine:
        sets = {t: demonstrations(t, args.demos, 6.0, args.seed, engine)[0]
                for t in ("human", "scripted")}
    for t, demos in sets.items():
        if "count" in args.only:
            count_study(t, demos)
        if "rules" in args.only:
            rule_study(t, demos, args.starts, args.seed)


if __name__ == "__main__":
    main()
