"""The learner's sanity checks on the bench's batches: which warnings, how often, and whether
they fall on the wrong specs.

A real robot has no ground truth, so a learned spec can only *warn* when its data make it doubtful
(``LearnedSpec.warnings``, :mod:`learner.checks`). This section counts, per setup, over the
batches in the order taught (robust estimator, as Table I learns them), how many batches warned
and with which kind of warning (:func:`warning_kind`, from the sentence's opening words), and,
scored against the scene's truth afterwards, how many of the wrong specs (direction error above
``WRONG_DEG``) and of the right ones (below ``RIGHT_DEG``) warned.

**The wrong teacher** (:func:`aim_goal_sets`): the scripted teacher with ``aim="goal"`` pushes
straight at the goal from wherever the tip is instead of along the task direction, so the tool
moves along its own force and no compliance shows; the learner should say so. The same teacher
aiming along the task direction, with the same seeds, is run beside it as the control.

``results.json`` ``warnings``: ``{setup: counts}`` of the bench's sets and ``aim_goal``: ``{setup:
{aim_goal, aim_goal_strict, aim_direction}}``.
"""

from __future__ import annotations

from typing import TypedDict

import numpy as np

from app.fanout import Engine
from learner.evaluation import direction_error_deg

from .config import REPRODUCTION_SCENES, SETUP_BY_NAME, Setup
from .context import Context
from .demos import DemoSet, generate, learn_batches
from .section import Row, Section, Table
from .table1 import expected

SEED_STREAM = 14
WRONG_DEG = 15.0  # [deg] a spec this far off is wrong
RIGHT_DEG = 10.0  # [deg] a spec this close is right

#: Warning kinds by the opening words of the learner's sentences (learner/checks.py, spec.py).
KINDS = (
    ("skipped", "left out (skip_unusable)"),
    ("speed:", "speed too small"),
    ("ends:", "ends far apart along d"),
    ("no compliant motion seen", "no compliant motion seen"),
    ("no compliant motion in", "no compliant motion in some"),
    ("d points against", "d against the force"),
    ("d is uncertain", "d uncertain (v_f spread)"),
    ("d points away", "d away from every motion"),
    ("d:", "forces cancel"),
    ("d is", "d away from the mean force"),
    ("one-sided", "one-sided batch"),
    ("one line", "one line of approach"),
)


def warning_kind(sentence: str) -> str:
    """The kind of a warning sentence (:data:`KINDS`), by its opening words; "other" if none."""
    for prefix, kind in KINDS:
        if sentence.startswith(prefix):
            return kind
    if ": little motion in contact" in sentence:  # "<demo>: little motion in contact: ..."
        return "little motion in contact"
    return "other"


def warning_counts(demo_set: DemoSet, batch_size: int, theta_threshold: float,
                   estimator: str = "robust", batching: str = "taught",
                   skip_unusable: bool = True) -> dict:
    """``{batches, refused, warned, said_so, kinds: {kind: batches}, wrong, wrong_warned, right,
    right_warned, pointing_away}`` over one set's batches; ``said_so``: refused (nothing usable
    left: the learner's strongest "no") or warned."""
    ref, _n = expected(demo_set.setup)
    out = {"batches": 0, "refused": 0, "warned": 0, "kinds": {}, "wrong": 0, "wrong_warned": 0,
           "right": 0, "right_warned": 0, "pointing_away": 0, "said_so": 0}
    for spec in learn_batches(demo_set, batch_size, estimator, theta_threshold, batching,
                              skip_unusable=skip_unusable):
        out["batches"] += 1
        if spec is None:
            out["refused"] += 1
            out["said_so"] += 1
            continue
        kinds = sorted({warning_kind(w) for w in spec.warnings})
        real = [k for k in kinds if k != "left out (skip_unusable)"]
        for k in kinds:
            out["kinds"][k] = out["kinds"].get(k, 0) + 1
        warned = bool(real)
        out["warned"] += warned
        out["said_so"] += warned
        err = direction_error_deg(spec.direction, ref)
        out["pointing_away"] += err > 90.0
        if err > WRONG_DEG:
            out["wrong"] += 1
            out["wrong_warned"] += warned
        elif err < RIGHT_DEG:
            out["right"] += 1
            out["right_warned"] += warned
    return out


def warnings_by_setup(sets: dict[str, DemoSet], batch_size: int, theta_threshold: float
                      ) -> dict:
    """``{setup: warning_counts}`` for the bench's own sets. "warned" leaves out the sentence
    that only names a demonstration the learner skipped (counted under its kind)."""
    return {name: warning_counts(s, batch_size, theta_threshold) for name, s in sets.items()}


def aim_goal_sets(setups: list[Setup], n_demos: int, noise_deg: float, batch_size: int,
                  theta_threshold: float, seed: int, engine: Engine) -> dict:
    """``{setup: {"aim_goal": warning_counts + errors, "aim_goal_strict": ..., "aim_direction":
    ...}}``: the scripted teacher aiming at the goal, learned as the bench learns (unusable
    demonstrations left out) and as ``comply learn`` does by default (``skip_unusable=False``:
    every demonstration learned from, with warnings), and aiming along the task direction with
    the same seeds."""
    requests = []
    for k, s in enumerate(setups):
        for aim in ("goal", "direction"):
            requests.append((s, n_demos, noise_deg, (seed, SEED_STREAM, k), "scripted", aim))
    sets = generate(requests, engine, "aim at the goal")
    out: dict = {}
    for req, ds in zip(requests, sets):
        setup, aim = req[0], req[5]
        ref, _n = expected(setup)
        for strict in ((False, True) if aim == "goal" else (False,)):
            row = warning_counts(ds, batch_size, theta_threshold, skip_unusable=not strict)
            row["errors"] = [direction_error_deg(sp.direction, ref)
                             for sp in learn_batches(ds, batch_size, "robust", theta_threshold,
                                                     skip_unusable=not strict)
                             if sp is not None]
            row["demos"] = len(ds.demos)
            out.setdefault(setup.name, {})[f"aim_{aim}" + ("_strict" if strict else "")] = row
    return out


class WarningsPart(TypedDict):
    #: {setup: warning_counts, "aim_goal": {setup: {aim_goal, aim_goal_strict, aim_direction}}}
    warnings: dict[str, dict]


def run(ctx: Context) -> WarningsPart | None:
    cfg, part = ctx.cfg, {}
    if ctx.sets:
        wn = ctx.step("warnings", lambda: warnings_by_setup(ctx.sets, cfg.batch_size,
                                                            ctx.threshold[0]))
        if wn:
            part["warnings"] = wn
    if cfg.aim_goal_demos > 0:
        ag = ctx.step("aim_goal", lambda: aim_goal_sets(
            [SETUP_BY_NAME[REPRODUCTION_SCENES[s]] for s in cfg.aim_goal_scenes],
            cfg.aim_goal_demos, 5.0, cfg.batch_size, ctx.threshold[0], cfg.seed, ctx.engine))
        if ag:
            part.setdefault("warnings", {})["aim_goal"] = ag
    return part or None


def _kinds(r: dict) -> str:
    return ", ".join(f"{k} {v}" for k, v in sorted(r["kinds"].items(), key=lambda kv: -kv[1]))


def _line(label: str, r: dict, extra: str = "") -> Row:
    return [label, f"{r['batches']}" + (f" ({r['refused']} refused)" if r["refused"] else ""),
            f"{r['said_so']}", _kinds(r) or "–",
            f"{r['wrong_warned']} of {r['wrong']}", f"{r['right_warned']} of {r['right']}",
            extra]


def _aim_goal_rows(wn: dict) -> list[Row]:
    out = []
    for setup, pair in wn.get("aim_goal", {}).items():
        for aim, label in (("aim_goal", "aiming at the goal"),
                           ("aim_goal_strict", "aiming at the goal, strict"),
                           ("aim_direction", "control")):
            r = pair.get(aim)
            if r:
                err = r.get("errors") or []
                out.append(_line(f"{setup}, scripted, {label}", r,
                                 f"error {np.mean(err):.0f}° (max {np.max(err):.0f}°), "
                                 f"{r['pointing_away']} pointing away" if err else ""))
    return out


def rows(res) -> Table:
    wn = res["warnings"]
    out = [_line(setup, r) for setup, r in wn.items() if setup != "aim_goal"]
    out += _aim_goal_rows(wn)
    note = ("The learner's own warnings (`LearnedSpec.warnings`, from positions and forces only) "
            "over the batches of 4 in the order taught, robust estimator. *refused or warned*: "
            "batches the learner refused (nothing usable left) or that got at least one warning "
            "other than a demonstration left out; kinds: batches per kind. "
            "Scored afterwards against the truth: *wrong* = more than 15° off, *right* = less "
            "than 10°. The last rows: the scripted teacher pushing straight at the goal instead "
            "of along the task direction (no compliance shows), learned as the bench learns and "
            "*strict* (`comply learn`'s default: no demonstration left out, every one learned "
            "from with a warning), and the same teacher with the same seeds pushing along the "
            "task direction.")
    return Table("Sanity checks: the learner's warnings",
                 ["set", "batches", "refused or warned", "kinds (batches)", "wrong specs warned",
                  "right specs warned", ""], out, note)


def headline(res) -> list[Row]:
    out = []
    for s, pair in res.get("warnings", {}).get("aim_goal", {}).items():
        g, gs, c = pair.get("aim_goal"), pair.get("aim_goal_strict"), pair.get("aim_direction")
        if g and gs and c:
            out.append([f"sanity, {s}, teacher aiming at the goal: batches refused or warned "
                        "(wrong), bench / strict / control",
                        f"{g['said_so']}/{g['batches']} ({g['wrong']}) / "
                        f"{gs['said_so']}/{gs['batches']} ({gs['wrong']}) / "
                        f"{c['said_so']}/{c['batches']} ({c['wrong']})", ""])
    return out


SECTION = Section("warnings", run, (rows,), headline)
