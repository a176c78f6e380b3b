"""Force segmentation against the simulator's contact flag, on the same batches.

Every figure of the bench is learned from force and position only (:data:`app.bench.demos.
FORCE_SEGMENTATION`: |f| above 2 N with hysteresis, gaps up to 50 ms bridged), as a robot's data
would be. The simulator also records a contact flag (the tool touched a fixture in the 10 ms
before the sample), which a real robot does not have; this section learns the very same batches
(in the order taught, robust estimator) a second time with that flag as the in-contact phase and
puts the two side by side:

- the direction error (mean, bootstrap 95 % interval over the batches);
- θ's separation on the valley (smallest direct, largest indirect, each view's own threshold by
  the Fig. 5 rule) and the axis count right with that threshold;
- how far the phases differ: per demonstration, the start and the end of the in-contact phase by
  each rule [ms] (median and 90th percentile of the absolute difference), and how many
  demonstrations have a phase by one rule but not the other.
"""

from __future__ import annotations

import numpy as np

from learner.errors import LearningError
from learner.segmentation import contact_phase

from .demos import FLAG_SEGMENTATION, FORCE_SEGMENTATION, VIEWS, DemoSet
from .table1 import error_row
from .theta import calibration, theta_result

SECTION = 15


def phase_differences(demo_set: DemoSet) -> dict:
    """``{start_ms: {median, p90}, end_ms: {...}, force_only, flag_only, neither, n}``."""
    d_start, d_end = [], []
    force_only = flag_only = neither = 0
    for demo in demo_set.recorded:
        phases = []
        for seg in (FORCE_SEGMENTATION, FLAG_SEGMENTATION):
            try:
                phases.append(contact_phase(demo, seg))
            except LearningError:
                phases.append(None)
        a, b = phases
        if a is None and b is None:
            neither += 1
        elif b is None:
            force_only += 1
        elif a is None:
            flag_only += 1
        else:
            t = np.asarray(demo.t)
            d_start.append(1e3 * abs(t[a.start] - t[b.start]))
            d_end.append(1e3 * abs(t[a.stop - 1] - t[b.stop - 1]))

    def q(v):
        return ({"median": float(np.median(v)), "p90": float(np.percentile(v, 90))}
                if v else None)
    return {"start_ms": q(d_start), "end_ms": q(d_end), "force_only": force_only,
            "flag_only": flag_only, "neither": neither, "n": len(demo_set.recorded)}


def compare(sets: dict[str, DemoSet], batch_size: int, seed: int) -> dict:
    """``{"setups": {setup: {force: {...}, flag: {...}, phases: {...}}}, "theta": {force: {...},
    flag: {...}}}`` (module docstring)."""
    out: dict = {"setups": {}, "theta": {}}
    thresholds = {}
    for view in VIEWS:
        if "valley-direct" in sets and "valley-indirect" in sets:
            try:
                t = theta_result(calibration(sets["valley-direct"], sets["valley-indirect"],
                                             batch_size, view=view))
            except LearningError:
                t = None
            out["theta"][view] = t and {k: t[k] for k in ("min_direct", "max_indirect",
                                                          "threshold", "separable")}
            thresholds[view] = (t or {}).get("threshold") or 8.4
        else:
            thresholds[view] = 8.4
    for k, (name, s) in enumerate(sets.items()):
        row = {}
        for j, view in enumerate(VIEWS):
            r = error_row(s, batch_size, "robust", max(1.0, thresholds[view]),
                          (seed, SECTION, k, j), view=view)
            row[view] = {key: r[key] for key in ("mean", "std", "n", "ci95", "axes_correct",
                                                 "axes_correct_ci95", "batches", "refused")}
        row["phases"] = phase_differences(s)
        out["setups"][name] = row
    return out
