"""The Replay tab: start-pose gizmo, replay the learned motion, a map of outcomes from random starts."""

from __future__ import annotations

from dataclasses import dataclass

import viser


@dataclass
class ReplayGui:
    replay: viser.GuiButtonHandle
    n_starts: viser.GuiSliderHandle
    spread_m: viser.GuiSliderHandle
    replay_many: viser.GuiButtonHandle
    baseline: viser.GuiCheckboxHandle
    outcome: viser.GuiMarkdownHandle
    clear: viser.GuiButtonHandle


def build_replay_gui(gui: viser.GuiApi) -> ReplayGui:
    gui.add_markdown("Move the **start gizmo** (cyan), then **Replay** the learned impedance "
                     "motion from there.")
    replay = gui.add_button("Replay", color="blue", icon=viser.Icon.PLAYER_PLAY)
    baseline = gui.add_checkbox("Stiff baseline", initial_value=False,
                                hint="Replay with full stiffness on every axis, for comparison.")
    n_starts = gui.add_slider("Random starts", min=2, max=30, step=1, initial_value=8)
    spread_m = gui.add_slider("Start spread [m]", min=0.005, max=0.1, step=0.005,
                              initial_value=0.04)
    replay_many = gui.add_button("Replay from N random starts", icon=viser.Icon.GRID_DOTS)
    outcome = gui.add_markdown("No replay yet.")
    clear = gui.add_button("Clear outcome map", color="gray", icon=viser.Icon.ERASER)
    return ReplayGui(replay, n_starts, spread_m, replay_many, baseline, outcome, clear)


def outcome_markdown(results) -> str:
    """``results``: list of (success, stiff, message); the latest one is described first."""
    if not results:
        return "No replay yet."
    ok, stiff, msg = results[-1]
    head = ("**SUCCESS** ✓" if ok else "**FAILURE** ✗") + (" (stiff baseline)" if stiff else "")
    n_ok = sum(1 for r in results if r[0])
    return f"{head} — {msg}  \n{n_ok}/{len(results)} replays succeeded on the map."
