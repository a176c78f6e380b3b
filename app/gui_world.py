"""The always-visible top of the control panel: scene picker, physics pause/step, live readouts."""

from __future__ import annotations

from dataclasses import dataclass

import viser


@dataclass
class WorldGui:
    """Handles of the world panel (the builder below creates them; the studio reads and writes them)."""

    status: viser.GuiMarkdownHandle
    scene: viser.GuiDropdownHandle
    friction: viser.GuiSliderHandle
    tilt: viser.GuiSliderHandle
    paused: viser.GuiCheckboxHandle
    step: viser.GuiButtonHandle
    reset: viser.GuiButtonHandle
    readouts: viser.GuiMarkdownHandle


def build_world_gui(gui: viser.GuiApi, scene_names: tuple[str, ...], scene: str) -> WorldGui:
    status = gui.add_markdown("**Comply** · starting…")
    with gui.add_folder("World"):
        scene_dd = gui.add_dropdown("Scene", options=scene_names, initial_value=scene,
                                    hint="The fixture to teach on; changing it resets the arm.")
        friction = gui.add_slider("Friction μ", min=0.0, max=1.0, step=0.05, initial_value=0.25,
                                  hint="Tool-fixture friction (Eq. 13: slides while tan α > μ).")
        tilt = gui.add_slider("Funnel tilt [°]", min=-30.0, max=30.0, step=1.0,
                              initial_value=0.0, hint="Funnels only: tilt sideways about x.")
        paused = gui.add_checkbox("Pause physics", initial_value=False)
        step = gui.add_button("Step", hint="Advance the paused physics by one step.",
                              icon=viser.Icon.PLAYER_TRACK_NEXT)
        reset = gui.add_button("Reset arm", icon=viser.Icon.REFRESH)
        readouts = gui.add_markdown(format_readouts(None))
    return WorldGui(status, scene_dd, friction, tilt, paused, step, reset, readouts)


def format_readouts(r) -> str:
    """Live values as a small table; ``r`` has ``hand_N``, ``wrist_N``, ``speed_m_per_s`` (3,)."""
    if r is None:
        return "hand — N · wrist — N · speed — m/s"
    import numpy as np

    hn = float(np.linalg.norm(r.hand_N))
    wn = float(np.linalg.norm(r.wrist_N))
    sp = float(np.linalg.norm(r.velocity_m_per_s))
    return (f"hand (red) **{hn:.1f} N** · wrist (blue) **{wn:.1f} N** · "
            f"speed (green) **{sp:.3f} m/s**")
