"""Fig. 5: θ = λ_c,1 / λ_c,2 (Eq. 7) over batches of valley-direct against valley-indirect, the
threshold it gives, and that threshold judged out of sample.

The rule and the folds are :mod:`app.bench.threshold`'s; the calibration on all valley batches
is the run's shared threshold (:attr:`app.bench.context.Context.threshold`), which this section
reports (``results.json`` ``theta_threshold_used``, always) beside ``theta`` (the batches' θ in
the order taught, the threshold, in sample and held out) and ``theta_sides_only`` (the same
demonstrations batched by valley side only, the paper's protocol as printed), drawn as Fig. 5.

``theta.heldout_accuracy``, ``heldout_ci95`` and ``heldout_wilson_low`` (issue 19) are the
default learner's axis count, θ⊥ at its shipped threshold (:mod:`learner.perpendicular`), on
``heldout_demos`` fresh demonstrations per setup (40 batches of 4 in a full run, seeds neither
the statistic nor its threshold saw) in the order taught, with the paper's two-per-side
batching beside (``heldout_by_batching``): :func:`app.bench.axis_count.heldout`. Eq. 7's θ
judged by k-fold over the run's own batches keeps its figures under ``kfold_heldout_accuracy``
and ``kfold_heldout_ci95`` (``insample_*``, ``per_setup``, ``folds``, ``thresholds``: the
folds').
"""

from __future__ import annotations

from typing import TypedDict

import numpy as np

from . import cells
from .config import PAPER
from .context import ONE_AXIS, TWO_AXES, Context
from .plotting import pyplot, save
from .section import Figure, Row, Section, Table
from .table1 import expected
from .axis_count import heldout
from .threshold import batch_records, calibration, kfold, theta_result


class ThresholdUsed(TypedDict):
    value: float
    why: str


class Theta(TypedDict, total=False):
    """:func:`app.bench.threshold.theta_result`, and with the folds
    :func:`app.bench.threshold.kfold`'s keys."""

    min_direct: float | None
    max_indirect: float | None
    threshold: float | None
    separable: bool
    batch_size: int
    direct: list[float | None]
    indirect: list[float | None]
    folds: int
    thresholds: list[float]
    insample_threshold: float
    kfold_heldout_accuracy: float | None  # Eq. 7's θ, k-fold over the run's batches
    kfold_heldout_ci95: tuple[float, float] | None
    heldout_accuracy: float | None  # θ⊥ (the default count) on fresh batches, taught order
    heldout_ci95: tuple[float, float] | None
    heldout_wilson_low: float | None
    heldout_batches: int
    heldout_by_batching: dict[str, dict]  # taught, sides: {right, n, accuracy, ci95, per_setup}
    insample_accuracy: float | None
    insample_ci95: tuple[float, float] | None
    per_setup: dict[str, dict]
    batches: int


class ThetaPart(TypedDict, total=False):
    theta_threshold_used: ThresholdUsed
    theta_sides_only: Theta
    theta: Theta


def run(ctx: Context) -> ThetaPart:
    value, why = ctx.threshold
    part: ThetaPart = {"theta_threshold_used": {"value": value, "why": why}}
    cal, sets, cfg = ctx.calibration, ctx.sets, ctx.cfg
    if cal is None:
        return part
    sides = ctx.step("theta_sides_only", lambda: calibration(
        sets[ONE_AXIS], sets[TWO_AXES], cfg.batch_size, batching="sides"))
    if sides is not None:
        part["theta_sides_only"] = theta_result(sides)
    part["theta"] = theta_result(cal)
    folds = ctx.step("theta_kfold", lambda: kfold(
        {name: batch_records(s, cfg.batch_size) for name, s in sets.items()},
        {name: expected(s.setup)[1] for name, s in sets.items()}, cfg.folds, cfg.seed,
        cfg.batch_size))
    if folds:
        folds["kfold_heldout_accuracy"] = folds.pop("heldout_accuracy")
        folds["kfold_heldout_ci95"] = folds.pop("heldout_ci95")
        part["theta"].update(folds)
    if cfg.heldout_demos > 0:
        fresh = ctx.step("theta_heldout", lambda: heldout(
            ctx.engine, cfg.heldout_demos, cfg.noise_deg, cfg.teacher))
        if fresh:
            part["theta"].update(fresh)
    return part


def rows(res) -> Table:
    t, p = res["theta"], PAPER["theta"]
    s = res.get("theta_sides_only")

    def col(t, key):
        return cells.num(t[key], ".2f", "inf") if t else "–"

    def sep(t):
        return "–" if not t else ("yes" if t["separable"] else "NO (the sets overlap)")

    out = [["smallest direct θ", col(t, "min_direct"), col(s, "min_direct"),
            str(p["min_direct"])],
           ["largest indirect θ", col(t, "max_indirect"), col(s, "max_indirect"),
            str(p["max_indirect"])],
           ["threshold", col(t, "threshold"), col(s, "threshold"), str(p["threshold"])],
           ["separable", sep(t), sep(s), "yes"],
           ["batches direct / indirect", f"{len(t['direct'])} / {len(t['indirect'])}",
            f"{len(s['direct'])} / {len(s['indirect'])}" if s else "–", "7 / 7"]]
    if "kfold_heldout_accuracy" in t:
        out += _fold_rows(t)
    if "heldout_by_batching" in t:
        out += _fresh_rows(t)
    note = (f"θ = λc,1/λc,2 (Eq. 7) over batches of {t['batch_size']} in the order taught, "
            "learned from force and position only. Threshold: the paper's midpoint when the sets "
            "separate, else the threshold that counts the most valley batches right "
            "(app.bench.threshold). "
            "`sides only`: the same demonstrations balanced over the valley's sides only, as the "
            "paper prints its protocol. *In sample*: every batch judged with the threshold chosen "
            "on all valley batches; *held out*: batches of all four setups dealt into folds "
            "(stratified by setup), each fold judged with the threshold chosen on the other folds' "
            "valley batches [Wilson 95 %]. Funnel batches never train. Figure: "
            f"`{res['figures'].get('theta', 'fig5_theta.png')}`.")
    return Table("Fig. 5: θ, valley direct against indirect",
                 ["", "ours", "ours, sides only", "paper"], out, note)


def _fold_rows(t: Theta) -> list[Row]:
    per = t.get("per_setup", {})
    return [["axis count right, in sample (all setups)",
             cells.pct_ci(t["insample_accuracy"], t["insample_ci95"]), "",
             "right on all setups"],
            [f"axis count right, held out ({t['folds']}-fold)",
             cells.pct_ci(t["kfold_heldout_accuracy"], t["kfold_heldout_ci95"]), "",
             "not reported"],
            ["  per setup, held out / in sample",
             "; ".join(f"{k} {cells.pct(v['heldout'])} / {cells.pct(v['insample'])}"
                       for k, v in per.items()), "", ""],
            ["  the folds' thresholds", ", ".join(cells.num(v, ".1f") for v in t["thresholds"]),
             "", ""]]


def _fresh_rows(t: Theta) -> list[Row]:
    """The default count (θ⊥) on fresh batches, per batching (issue 19)."""
    label = {"taught": "in the order taught", "sides": "two per side (the paper's batching)"}
    out = []
    for batching, r in t["heldout_by_batching"].items():
        per = "; ".join(f"{k} {v['right']}/{v['n']}" for k, v in r["per_setup"].items())
        out.append([f"θ⊥ (default count, threshold {t['heldout_threshold']:g}) right on fresh "
                    f"batches, {label.get(batching, batching)}",
                    f"{r['right']}/{r['n']} ({cells.pct_ci(r['accuracy'], r['ci95'])}): {per}",
                    "", "not reported"])
    return out


def headline(res) -> list[Row]:
    if "theta" not in res:
        return []
    t, p = res["theta"], PAPER["theta"]
    out = [["Fig. 5: smallest direct / largest indirect θ / threshold",
            f"{cells.num(t['min_direct'], '.1f', 'inf')} / "
            f"{cells.num(t['max_indirect'], '.2f', 'inf')} / "
            f"{cells.num(t['threshold'], '.1f', 'inf')}"
            + ("" if t["separable"] else " (OVERLAP)"),
            f"{p['min_direct']} / {p['max_indirect']} / {p['threshold']}"]]
    if "kfold_heldout_accuracy" in t:
        out.append([f"θ (Eq. 7) axis count right, all setups: in sample / held out "
                    f"({t['folds']}-fold)",
                    f"{cells.pct_ci(t['insample_accuracy'], t['insample_ci95'])} / "
                    f"{cells.pct_ci(t['kfold_heldout_accuracy'], t['kfold_heldout_ci95'])}",
                    "right on all setups (in sample)"])
    if "heldout_by_batching" in t:
        by = t["heldout_by_batching"]
        out.append(["axis count (θ⊥, the default) right on fresh batches, all setups: taught / "
                     "two per side", " / ".join(cells.pct_ci(by[b]["accuracy"], by[b]["ci95"])
                                                 for b in ("taught", "sides") if b in by), ""])
    return out


def draw(res, path) -> None:
    """Fig. 5: θ per batch, direct against indirect, our threshold and the paper's; the batches
    of the paper's printed protocol (``theta_sides_only``) as outlines."""
    theta, sides_only = res["theta"], res.get("theta_sides_only")
    plt = pyplot()

    def arr(t, key):
        return np.array([np.inf if v is None else v for v in t[key]], dtype=float)

    one, two = arr(theta, "direct"), arr(theta, "indirect")
    extra = [arr(sides_only, "direct"), arr(sides_only, "indirect")] if sides_only else []
    finite = np.concatenate([a[np.isfinite(a)] for a in [one, two, *extra]] + [[20.0]])
    top = float(finite.max()) * 1.2
    clip = lambda a: np.where(np.isfinite(a), a, top)  # noqa: E731
    bins = np.logspace(0, np.log10(max(top, 2.0)) + 0.05, 30)
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    ax.hist(clip(one), bins=bins, color="tab:blue", alpha=0.75, label="valley direct (1 axis)")
    ax.hist(clip(two), bins=bins, color="tab:red", alpha=0.75, label="valley indirect (2 axes)")
    if extra:
        ax.hist(clip(extra[0]), bins=bins, histtype="step", color="navy", lw=1.5,
                label="direct, batched by side only")
        ax.hist(clip(extra[1]), bins=bins, histtype="step", color="darkred", lw=1.5, ls="--",
                label="indirect, batched by side only")
    _thresholds(ax, theta)
    ax.set_xscale("log")
    ax.set_xlabel("θ = λc,1 / λc,2 (Eq. 7)")
    ax.set_ylabel("batches")
    title = f"Fig. 5 in simulation: θ over batches of {theta['batch_size']}"
    if theta.get("kfold_heldout_accuracy") is not None:
        title += (f"\nθ's axis count right: {100 * theta['insample_accuracy']:.0f}% in sample, "
                  f"{100 * theta['kfold_heldout_accuracy']:.0f}% held out "
                  f"({theta['folds']}-fold)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    save(fig, path)


def _thresholds(ax, theta: Theta) -> None:
    if theta.get("threshold") is not None:
        ax.axvline(theta["threshold"], color="k", ls="--",
                   label=f"our threshold {theta['threshold']:.2f}")
    p = PAPER["theta"]
    ax.axvline(p["threshold"], color="0.5", ls=":", label=f"paper's threshold {p['threshold']}")
    ax.axvspan(p["max_indirect"], p["min_direct"], color="0.85", alpha=0.5, zorder=0,
               label=f"paper's gap {p['max_indirect']}..{p['min_direct']}")


SECTION = Section("theta", run, (rows,), headline, Figure("theta", "fig5_theta.png", draw))
