"""Seeded sets of scripted demonstrations, and learning them in batches (the paper's Sec. IV).

A set is ``n`` demonstrations of one :class:`~app.bench.config.Setup` by the simulated scripted
teacher (:func:`scenes.teacher.scripted_demonstration`). On the valley the sides alternate +1, -1
and batches are dealt over the sides (:func:`learner.evaluation.make_batches` with ``groups``), so a
batch of 4 holds 2 demonstrations from each side, as in the paper.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learner import LearnedSpec, learn
from learner.demonstration import Demonstration
from learner.errors import LearningError
from learner.evaluation import make_batches

from . import parallel
from .backend import DemoTask, demo_from_arrays, run_demo
from .config import Setup


@dataclass(frozen=True)
class DemoSet:
    """The demonstrations of one setup that ran, with the side of each and what failed."""

    setup: Setup
    demos: tuple[Demonstration, ...]
    sides: tuple[int, ...]
    failed: tuple[str, ...]  # error messages of the demonstrations that could not run
    noise_deg: float
    reached_goal: int  # demonstrations whose tool reached the goal
    wall_s: float  # worker time spent simulating them [s]

    def batches(self, batch_size: int) -> list[list[Demonstration]]:
        groups = list(self.sides) if self.setup.two_sided else None
        return make_batches(self.demos, batch_size, groups)


def demo_tasks(setup: Setup, n: int, noise_deg: float, seed: tuple[int, ...]) -> list[DemoTask]:
    tasks = []
    for i in range(n):
        side = (1 if i % 2 == 0 else -1) if setup.two_sided else None
        tasks.append(DemoTask(setup.scene, setup.style, side, float(noise_deg), (*seed, i),
                              f"{setup.name}-{i:02d}"))
    return tasks


def generate(requests: list[tuple[Setup, int, float, tuple[int, ...]]], workers: int,
             desc: str = "demonstrations") -> list[DemoSet]:
    """Run several sets at once (one pool pass): ``(setup, n, noise_deg, seed)`` each."""
    tasks, owner = [], []
    for k, (setup, n, noise, seed) in enumerate(requests):
        ts = demo_tasks(setup, n, noise, seed)
        tasks += ts
        owner += [k] * len(ts)
    results = parallel.run_all(run_demo, tasks, workers, desc)
    sets = []
    for k, (setup, n, noise, _seed) in enumerate(requests):
        mine = [(t, r) for t, r, o in zip(tasks, results, owner) if o == k]
        ok = [(t, r) for t, r in mine if r["ok"]]
        demos = tuple(demo_from_arrays(r) for _t, r in ok)
        sides = tuple(int(r["meta"].get("side", 0)) for _t, r in ok)
        sets.append(DemoSet(setup, demos, sides,
                            tuple(f"{r['name']}: {r['error']}" for _t, r in mine if not r["ok"]),
                            noise, sum(bool(r["meta"].get("reached_goal")) for _t, r in ok),
                            float(sum(r["wall_s"] for _t, r in ok))))
    return sets


def learn_batches(demo_set: DemoSet, batch_size: int, estimator: str,
                  theta_threshold: float) -> list[LearnedSpec | None]:
    """One spec per batch (None where the learner refused the batch)."""
    out: list[LearnedSpec | None] = []
    for batch in demo_set.batches(batch_size):
        try:
            out.append(learn(batch, estimator=estimator, theta_threshold=theta_threshold))
        except LearningError:
            out.append(None)
    return out


def mean_std(values) -> dict:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"mean": None, "std": None, "n": 0}
    return {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
            "n": int(v.size)}
