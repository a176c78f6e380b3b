"""Success rates with 95 % intervals: the Wilson score interval, and a sweep's summary.

For k successes in n runs, p̂ = k / n and z = 1.959964 (the 97.5 % normal quantile)::

    centre = (p̂ + z²/2n) / (1 + z²/n)
    half   = z / (1 + z²/n) · sqrt(p̂(1 - p̂)/n + z²/4n²)

Unlike the normal ("Wald") interval it stays inside [0, 1] and does not shrink to nothing at
k = 0 or k = n: 10 successes in 10 runs give [0.722, 1], not [1, 1].

A run that could not start (the arm cannot reach the start, the tool would start inside the
fixture) counts as a run that did not succeed, as in the bench's reproduction; ``not_run`` says
how many there were and why.
"""

from __future__ import annotations

import math
from collections import Counter
from typing import Iterable

from .starts import CLASSES

Z95 = 1.959963984540054
INTERVAL = "Wilson score interval, 95 % (z = 1.96)"
PARAMETERS = ("friction", "tilt_deg", "pose_error_mm")


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval (lo, hi) of k successes in n > 0 trials."""
    if n <= 0 or not 0 <= k <= n:
        raise ValueError(f"wilson: expected 0 <= k <= n and n > 0, got k={k}, n={n}")
    p = k / n
    d = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z / d * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    lo = 0.0 if k == 0 else max(0.0, centre - half)  # exact at the ends (rounding aside)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return lo, hi


def rate(runs: list[dict]) -> dict:
    """``{n, success, rate, ci95}`` of ``runs`` (rate and interval None when there are none)."""
    n, k = len(runs), sum(bool(r["success"]) for r in runs)
    return {"n": n, "success": k, "rate": k / n if n else None,
            "ci95": list(wilson(k, n)) if n else None}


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
    return out


__all__ = ["wilson", "rate", "summarize", "value_key", "INTERVAL", "PARAMETERS"]
