"""A sweep's summary: success rates with 95 % intervals, overall, per parameter value and per
start class.

The interval is the Wilson score interval (:func:`learner.intervals.wilson_interval`, its one
owner, with the formula): unlike the normal ("Wald") interval it stays inside [0, 1] and does not
shrink to nothing at k = 0 or k = n: 10 successes in 10 runs give [0.722, 1], not [1, 1].

A run that could not start (the arm cannot reach the start, the tool would start inside the
fixture) counts as a run that did not succeed, as in the bench's reproduction; ``not_run`` says
how many there were and why.
"""

from __future__ import annotations

from collections import Counter
from typing import Iterable

from learner.intervals import wilson_interval

from .starts import CLASSES

INTERVAL = "Wilson score interval, 95 % (z = 1.96)"
PARAMETERS = ("friction", "tilt_deg", "pose_error_mm")


def rate(runs: list[dict]) -> dict:
    """``{n, success, rate, ci95}`` of ``runs`` (rate and interval None when there are none)."""
    n, k = len(runs), sum(bool(r["success"]) for r in runs)
    return {"n": n, "success": k, "rate": k / n if n else None,
            "ci95": list(wilson_interval(k, n)) if n else None}


def by_class(runs: list[dict]) -> dict:
    """The rate over all ``runs`` and over each start class."""
    return {"all": rate(runs), **{c: rate([r for r in runs if r["class"] == c]) for c in CLASSES}}


def value_key(v: float) -> str:
    """The JSON key of a parameter value: ``0.25``, ``19``, ``2.5``."""
    return f"{v:g}"


def summarize(runs: Iterable[dict]) -> dict:
    """Success rate overall and per value of each parameter, each over all starts and per start
    class, with Wilson 95 % intervals (module docstring)."""
    runs = list(runs)
    out: dict = {"interval": INTERVAL, "overall": by_class(runs)}
    for p in PARAMETERS:
        values = sorted({r[p] for r in runs})
        out[p] = {value_key(v): by_class([r for r in runs if r[p] == v]) for v in values}
    missed = [r for r in runs if not r["ran"]]
    reasons = Counter(str(r["error"]).split(":")[0] for r in missed)
    out["not_run"] = {"n": len(missed), "reasons": dict(reasons.most_common())}
    if any("phase" in r for r in runs):  # a chain: how many runs ended in each phase
        ended = Counter(int(r["phase"]) for r in runs if r["ran"] and "phase" in r)
        out["ended_in_phase"] = {str(k): ended[k] for k in sorted(ended)}
    return out


__all__ = ["rate", "summarize", "value_key", "INTERVAL", "PARAMETERS"]
