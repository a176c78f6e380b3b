"""The bench, claim by claim: the sections in the order they run and ``report.md`` shows them.

Adding a claim is one module (its measurement, its ``TypedDict`` part of ``results.json``, its
rows, its figure and ``SECTION``, :mod:`app.bench.section`) and one line here; its counts go in
:class:`app.bench.config.BenchConfig`. A section may use what the sections above it published
(:class:`app.bench.context.Context`).
"""

from __future__ import annotations

from . import (axis_scene, batch_size, batchings, contact, demonstrations, friction,
               friction_study, noise, phases, reproduction, reproduction_by_batch, sanity, seeds,
               segmentation, speed, table1, theta)
from .section import Section
from .six_d import section as six_d

SECTIONS: tuple[Section, ...] = (
    demonstrations.SECTION,  # the demonstrations and what the learner left out
    contact.SECTION,  # contact quality of those demonstrations (diagnosis)
    theta.SECTION,  # Fig. 5: θ, the threshold in and out of sample
    table1.SECTION,  # Table I: the error of d, every estimator
    batchings.SECTION,  # taught, balanced, one-sided, two per side: the same demonstrations
    segmentation.SECTION,  # force segmentation against the contact flag
    sanity.SECTION,  # the learner's warnings; a teacher who aims at the goal
    batch_size.SECTION,  # batch size 2..5
    reproduction.SECTION,  # learned impedance against the isotropic and stiff baselines
    reproduction_by_batch.SECTION,  # the first batches' specs, each replayed
    axis_scene.SECTION,  # the crested valley: one learned axis against k d dᵀ (issue 19)
    seeds.SECTION,  # repeatability of Table I and Fig. 5 over seeds
    noise.SECTION,  # the teacher's aim error
    friction.SECTION,  # friction against Eq. 13, where the push lands and along the path
    friction_study.SECTION,  # friction taught in: the force's tilt and every estimator (issue 20)
    six_d.SECTION,  # 6-D: peg-in-hole (issue 14)
    phases.SECTION,  # multi-phase tasks: the chain against one spec (issue 21)
    speed.SECTION,  # steps/s against raw mj_step, replays/s, learning time
)
