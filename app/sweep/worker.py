"""What a worker runs: a batch of a sweep's runs, each a replay judged as ``comply replay`` judges
it (:func:`app.fanout.run_replay_task`, which calls :func:`scenes.replay.run_replay`).

The same module-level function runs in this process, in a spawned worker process and as a Ray
task (:mod:`app.fanout`); it takes plain picklable values and returns plain dicts. A run does not
depend on which worker ran it, or on what ran before it there: worlds are compiled once per
process (:func:`scenes.world.build_world` caches them) and every replay starts a simulator of its
own.
"""

from __future__ import annotations

import time

from app.fanout import ReplayTask, run_replay_task

from .plan import RunParams


def run_record(p: RunParams, r: dict) -> dict:
    """One run of ``results.json``: its parameters and how the replay ended (``ran`` false: it
    could not start, ``error`` says why; then it did not succeed); a chain's run also says the
    phase it ended in (``phase`` of ``n_phases``)."""
    ran = bool(r["ran"])
    return {
        "index": p.index, "start": list(p.start), "class": p.start_class, "uv": list(p.uv),
        "friction": p.friction, "tilt_deg": p.tilt_value, "pose_error_mm": p.pose_error_mm,
        "fixture_offset_mm": [1e3 * x for x in p.fixture_offset],
        "ran": ran, "success": bool(r["success"]),
        "goal_distance": r.get("goal_distance"), "max_contact_force": r.get("max_contact_force"),
        "duration": r.get("duration"), "settled": r.get("settled"),
        "final_position": r.get("final_position"), "error": r.get("error"),
        **({"phase": r["phase"], "n_phases": r["n_phases"]} if "phase" in r else {}),
    }


def run_batch(spec, scene: str, runs: list[RunParams]) -> dict:
    """Run ``runs`` of ``spec`` in ``scene``: ``{"runs": [record, ...], "busy_s": wall time of
    the replays [s], "cpu_s": this process's CPU time for them [s]}`` (on a shared machine the
    CPU time says what a run costs, the wall time what it took)."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = []
    for p in runs:
        p = RunParams(*p)  # a tuple again after some transports
        task = ReplayTask(scene, spec, tuple(p.start), None, friction=p.friction,
                          tilt_deg=p.tilt_deg, fixture_offset=p.fixture_offset)
        out.append(run_record(p, run_replay_task(task)))
    return {"runs": out, "busy_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0}
