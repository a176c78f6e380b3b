"""The Replay tab's work in the studio loop: one replay on the live world, batches from random
starts on their own simulators, and the map of outcomes (a green or red marker at each start)."""

from __future__ import annotations

import numpy as np

from learner.errors import ComplyError

from .gui_replay import outcome_markdown

OK_COLOR = np.array([60, 170, 60], np.uint8)
FAIL_COLOR = np.array([220, 50, 47], np.uint8)


def after_step(studio) -> None:
    """Judge the running replay after each physics step; when it ends, record its outcome."""
    w = studio.world
    studio.replay_x.append(w.tool_position())
    done, ok, msg = w.replay_state()
    if not done:
        return
    studio.replay_running = False
    stiff = studio.gui.replay.baseline.value
    studio.replay_results.append((bool(ok), stiff, msg))
    studio.replay_trails.append((np.array(studio.replay_x), bool(ok)))
    studio.replay_map.append((studio.replay_x[0], bool(ok)))
    studio.gui.replay.outcome.content = outcome_markdown(studio.replay_results)
    draw_map(studio)
    studio.replay_trail.set(np.array(studio.replay_x))
    studio.hand.move_to(w.tool_position())
    w.set_anchor(w.tool_position())


def do_replay(studio, intent) -> None:
    if studio.spec is None:
        raise ComplyError("nothing to replay: Learn first")
    if studio.recorder is not None:
        raise ComplyError("stop recording first")
    start = np.array(studio.start_gizmo.position, dtype=float)
    studio.world.start_replay(studio.spec, start, stiff=bool(studio.gui.replay.baseline.value))
    studio.replay_running = True
    studio.replay_x = [studio.world.tool_position()]
    studio.gui.replay.outcome.content = "Replaying…"


def do_replay_many(studio, intent) -> None:
    if studio.spec is None:
        raise ComplyError("nothing to replay: Learn first")
    if studio.batch is not None:
        raise ComplyError("a batch of replays is already running")
    g = studio.gui.replay
    studio.batch = studio.world.start_batch(studio.spec, int(g.n_starts.value),
                                            float(g.spread_m.value),
                                            np.array(studio.start_gizmo.position, dtype=float),
                                            stiff=bool(g.baseline.value))
    g.outcome.content = f"Replaying from {int(g.n_starts.value)} random starts…"


def poll_batch(studio) -> None:
    """Collect finished replays of a running batch (they run on their own MjData)."""
    if studio.batch is None:
        return
    for start, ok, x, msg in studio.batch.collect():
        studio.replay_map.append((start, ok))
        studio.replay_trails.append((x, ok))
        studio.replay_results.append((ok, bool(studio.gui.replay.baseline.value), msg))
        draw_map(studio)
        studio.gui.replay.outcome.content = outcome_markdown(studio.replay_results)
    if studio.batch.done():
        studio.batch = None


def draw_map(studio) -> None:
    if not studio.replay_map:
        studio.markers.hide()
        return
    pts = np.array([p for p, _ in studio.replay_map])
    cols = np.array([OK_COLOR if ok else FAIL_COLOR for _, ok in studio.replay_map])
    studio.markers.set(pts, cols)


def do_clear_map(studio, intent) -> None:
    studio.replay_map.clear()
    studio.replay_results.clear()
    studio.replay_trails.clear()
    studio.markers.hide()
    studio.replay_trail.hide()
    studio.gui.replay.outcome.content = outcome_markdown([])


