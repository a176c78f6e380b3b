"""``DIR/results.json``: a sweep's runs as they finish, written atomically, and read back to resume.

The file (``format: "comply-sweep"``, ``format_version: 1``)::

    engine, workers, address      the engine of the last session that ran
    wall_s                        wall time of every session, added up [s]
    sessions                      [{engine, workers, address, runs, wall_s, busy_s, cpu_s,
                                    startup_s, started}] one per call that ran something; wall_s
                                    includes startup_s (starting or joining Ray), busy_s and cpu_s
                                    are the replays' own wall and CPU time added over the workers
    plan                          what makes it this sweep (spec SHA-256, scene, lists, seed)
    complete                      every planned run is in ``runs``
    n_planned, n_done
    throughput                    runs_per_s, sim_s_per_wall_s (over the sessions' wall time)
    runs                          [{index, start, class, uv, friction, tilt_deg, pose_error_mm,
                                    fixture_offset_mm, ran, success, goal_distance,
                                    max_contact_force, duration, settled, final_position, error}]
                                  in index order; goal_distance [m], max_contact_force [N],
                                  duration [s] simulated, start/final_position [m] world; a
                                  multi-phase spec's runs add phase and n_phases (the phase
                                  each ended in)
    summary                       :func:`app.sweep.stats.summarize`

While a sweep runs the file is rewritten (atomically: a crash leaves the last whole file) every
few seconds with what has finished, ``complete: false``; ``comply sweep ... --resume`` reads it,
checks that it is the same sweep (``plan``, and every stored run's parameters) and runs only the
missing indices.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

from learner.errors import ComplyError
from learner.formats.files import atomic_write, read_json
from learner.formats.limits import DEFAULT_LIMITS
from learner.formats.validation import json_text as shown
from scenes.registry import scene_info

from .checks import MAX_RUNS, dropped_note, run_problem, session_problem
from .plan import Plan
from .stats import summarize

FORMAT = "comply-sweep"
FORMAT_VERSION = 1
RESULTS = "results.json"
#: Our own file, as large as MAX_RUNS runs make it: about 600 bytes and 30 values each (the
#: values of the sessions and the summary beside them are few)
_LIMITS = dataclasses.replace(DEFAULT_LIMITS, max_json_bytes=MAX_RUNS * 2048 + 16 * 1024 ** 2,
                              max_json_values=MAX_RUNS * 40 + 100_000)
_PARAM_KEYS = ("start", "class", "uv", "friction", "tilt_deg", "pose_error_mm",
               "fixture_offset_mm")


def results_path(out: Path) -> Path:
    return Path(out) / RESULTS


def _expected(plan: Plan, i: int) -> dict:
    p = plan.runs[i]
    return {"start": list(p.start), "class": p.start_class, "uv": list(p.uv),
            "friction": p.friction, "tilt_deg": p.tilt_value,
            "pose_error_mm": p.pose_error_mm,
            "fixture_offset_mm": [1e3 * x for x in p.fixture_offset]}


def load_for_resume(out: Path, plan: Plan) -> tuple[dict[int, dict], list[dict], str | None]:
    """The finished runs (by index) and the earlier sessions of the sweep in ``out``, and a
    one-line note naming the stored runs and session entries not kept (None: all kept); a
    :class:`ComplyError` if ``out`` holds another sweep or no sweep's results.

    Every stored run is checked as a fresh one could be (:mod:`app.sweep.checks`): one whose
    parameters differ from the plan's is another sweep's (refused); one that is not a run of
    the plan, is listed twice or holds values no replay gives is left out, so it runs again."""
    path = results_path(out)
    data = read_json(path, "a sweep's results (JSON)", str(path), _LIMITS)
    _check_same_sweep(path, data, plan)
    done, bad = _stored_runs(path, data.get("runs"), plan)
    sessions, bad_sessions = [], []
    for j, session in enumerate(data.get("sessions") or []):
        problem = session_problem(session)
        if problem is None:
            sessions.append(session)
        else:
            bad_sessions.append((j, problem))
    note = dropped_note(path, bad, bad_sessions) if bad or bad_sessions else None
    return done, sessions, note


def _check_same_sweep(path: Path, data: Any, plan: Plan) -> None:
    """Refuse what is not a comply sweep's results, or another sweep's."""
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ComplyError(f"{path}: not a comply sweep's results; choose another --out")
    if data.get("format_version") != FORMAT_VERSION:
        raise ComplyError(f"{path}: format_version {shown(data.get('format_version'))}, "
                          f"expected {FORMAT_VERSION}; run the sweep again into another --out")
    theirs, mine = data.get("plan"), plan.identity
    if not isinstance(theirs, dict):
        raise ComplyError(f"{path}: plan: expected an object, got {shown(theirs)}; not a "
                          "sweep this comply can resume: use another --out")
    diff = [k for k in mine if theirs.get(k) != mine[k]]
    if diff:
        k = diff[0]
        raise ComplyError(f"--resume: {path} was made with other arguments ({k} "
                          f"{shown(theirs.get(k))}, now {shown(mine[k])}); rerun with the "
                          f"same arguments or another --out")
    if not isinstance(data.get("sessions", []), list):
        raise ComplyError(f"{path}: sessions: expected a list, got "
                          f"{shown(data['sessions'])}; use another --out")


def _stored_runs(path: Path, runs: Any, plan: Plan) -> tuple[dict[int, dict],
                                                               list[tuple[int | str, str]]]:
    """The stored runs kept, by index, and those left out with why."""
    if runs is None:
        runs = []
    if not isinstance(runs, list):
        raise ComplyError(f"{path}: runs: expected a list, got {shown(runs)}; use another --out")
    done: dict[int, dict] = {}
    bad: dict[int | str, str] = {}
    tolerance: dict[str, float] = {}
    for k, run in enumerate(runs):
        i = run.get("index") if isinstance(run, dict) else None
        if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < len(plan.runs):
            bad[f"runs[{k}]"] = f"not a run of this sweep (index {shown(i)})"
            continue
        if {key: run.get(key) for key in _PARAM_KEYS} != _expected(plan, i):
            raise ComplyError(f"--resume: {path}: run {i} does not match this sweep's plan "
                              f"(made by another version of comply?); use another --out")
        problem = "listed twice" if i in done or i in bad else run_problem(
            run, _tolerance(plan, i, tolerance))
        if problem is None:
            done[i] = run
        else:
            done.pop(i, None)
            bad.setdefault(i, problem)
    return done, list(bad.items())


def _tolerance(plan: Plan, i: int, cache: dict[str, float]) -> float:
    """[m] the goal tolerance of run ``i``'s world (what its replay judged against)."""
    p = plan.runs[i]
    key = f"{p.friction}/{p.tilt_deg}"
    if key not in cache:
        cache[key] = scene_info(plan.request.scene, p.friction, p.tilt_deg).tolerance
    return cache[key]


def document(plan: Plan, runs: dict[int, dict], sessions: list[dict], command: str,
             spec_path: str) -> dict:
    """The whole results object of ``plan`` with the finished ``runs``."""
    ordered = [runs[i] for i in sorted(runs)]
    wall = sum(float(s.get("wall_s", 0.0)) for s in sessions)
    sim = sum(float(r["duration"] or 0.0) for r in ordered)
    last = sessions[-1] if sessions else {}
    computed = sum(int(s.get("runs", 0)) for s in sessions)
    return {
        "format": FORMAT, "format_version": FORMAT_VERSION, "command": command,
        "spec": spec_path, "scene": plan.request.scene,
        "engine": last.get("engine"), "workers": last.get("workers"),
        "address": last.get("address"), "wall_s": wall, "sessions": sessions,
        "plan": plan.identity, "complete": len(ordered) == len(plan.runs),
        "n_planned": len(plan.runs), "n_done": len(ordered),
        "throughput": {"runs_per_s": computed / wall if wall > 0 else None,
                       "sim_s_per_wall_s": sim / wall if wall > 0 else None, "sim_s": sim},
        "runs": ordered,
        "summary": summarize(ordered),
    }


def save(out: Path, doc: dict) -> None:
    atomic_write(results_path(out), (json.dumps(doc, indent=1) + "\n").encode())


__all__ = ["load_for_resume", "document", "save", "results_path", "RESULTS", "FORMAT"]
