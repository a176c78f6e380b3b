"""What batching does: the same demonstrations cut into batches three ways, each learned with
every estimator (``results.json`` ``batchings``).

*taught* (consecutive batches of 4 in the order taught, every other figure), *balanced* (dealt
over the start's group, which the operator must plan), *sides* (two per valley side: the
paper's protocol as printed; on a funnel the order taught) and *one-sided* (every batch from one
valley side or one funnel quadrant): :meth:`app.bench.demos.DemoSet.
batches`. The errors and axis counts are Table I's (:func:`app.bench.table1.error_row`), with
the run's threshold.
"""

from __future__ import annotations

from typing import TypedDict

from learner.combine import ESTIMATORS

from . import cells
from .cells import ESTIMATOR_LABELS
from .context import Context
from .demos import BATCHINGS, DemoSet
from .section import Row, Section, Table
from .table1 import SEED_STREAM, ErrorRow, error_row

KEYS = ("mean", "std", "n", "ci95", "axes_correct", "axes_correct_ci95", "batches", "refused")


class BatchingsPart(TypedDict):
    #: {batching: {setup: {estimator: ErrorRow without errors and axes}}}
    batchings: dict[str, dict[str, dict[str, ErrorRow]]]


def batchings(sets: dict[str, DemoSet], batch_size: int, theta_threshold: float,
              seed: int = 0) -> dict[str, dict[str, dict[str, ErrorRow]]]:
    """``{batching: {setup: {estimator: {mean, std, n, ci95, axes_correct, axes_correct_ci95,
    batches, refused}}}}`` for the batchings of :data:`app.bench.demos.BATCHINGS`, over the same
    demonstrations (Table I's seed stream, 20 + the batching's index)."""
    out: dict = {}
    for b, batching in enumerate(BATCHINGS):
        out[batching] = {}
        for k, (name, s) in enumerate(sets.items()):
            out[batching][name] = {}
            for j, est in enumerate(ESTIMATORS):
                r = error_row(s, batch_size, est, theta_threshold,
                              (seed, SEED_STREAM, 20 + b, k, j), batching)
                out[batching][name][est] = {key: r[key] for key in KEYS}
    return out


def run(ctx: Context) -> BatchingsPart | None:
    if not ctx.sets:
        return None
    bt = ctx.step("batchings", lambda: batchings(ctx.sets, ctx.cfg.batch_size,
                                                 ctx.threshold[0], ctx.cfg.seed))
    return {"batchings": bt} if bt else None


LABELS = {"sides": "sides (the paper's: two per side)"}


def rows(res) -> Table:
    bt = res["batchings"]
    setups = list(next(iter(bt.values())))
    out = []
    for setup in setups:
        for b, by in bt.items():
            r = by[setup]
            out.append([setup if b == next(iter(bt)) else "", LABELS.get(b, b),
                        f"{r['robust']['n']}/{r['robust']['batches']}"]
                       + [cells.mean_ci(r[est]) for est, _l in ESTIMATOR_LABELS]
                       + [cells.pct_ci(r["robust"]["axes_correct"],
                                       r["robust"]["axes_correct_ci95"]),
                          cells.paper_error(setup) if b == "sides" else ""])
    note = ("The same demonstrations, batched four ways: *taught*: consecutive batches of 4 in "
            "the order taught (every other figure); *balanced*: dealt over the start's group "
            "(valley: side × direction along the valley; funnel: quadrant of the opening), which "
            "the operator must plan; *sides*: two per valley side, the paper's batching (on a "
            "funnel: the order taught); *one-sided*: every batch from one valley side or one "
            "funnel quadrant. Mean [bootstrap 95 %] of the direction error "
            "[deg]; axis count right by the learner's default count (θ⊥; Table I's θ threshold "
            "reported only) [Wilson 95 %].")
    return Table("What batching does", ["setup", "batching", "batches"]
                 + [f"{lab} [deg]" for _e, lab in ESTIMATOR_LABELS]
                 + ["axis count right (robust)", "paper (two per side)"], out, note)


def headline(res) -> list[Row]:
    bt = res.get("batchings")
    if not bt:
        return []
    return [[f"{s}, {est}: {' / '.join(bt)} batches [deg]",
             " / ".join(cells.mean_ci(bt[b][s][est]) for b in bt), ""]
            for est in ("robust", "geometric")
            for s in ("valley-direct", "valley-indirect", "funnel")
            if all(s in v and est in v[s] for v in bt.values())]


SECTION = Section("batchings", run, (rows,), headline)
