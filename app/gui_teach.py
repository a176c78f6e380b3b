"""The Teach tab: record and stop, the list of demonstrations to keep or discard, force/speed plots."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser
import viser.uplot as uplot


@dataclass
class TeachGui:
    record: viser.GuiButtonHandle
    stop: viser.GuiButtonHandle
    state: viser.GuiMarkdownHandle
    demos: viser.GuiMarkdownHandle
    selected: viser.GuiDropdownHandle
    keep: viser.GuiCheckboxHandle
    rerun: viser.GuiButtonHandle
    delete: viser.GuiButtonHandle
    force_plot: viser.GuiUplotHandle
    speed_plot: viser.GuiUplotHandle


NO_DEMO = "(none)"


def _empty_plot(gui: viser.GuiApi, title: str, labels: tuple[str, ...], colors: tuple[str, ...],
                unit: str) -> viser.GuiUplotHandle:
    t = np.array([0.0, 1.0])
    data = (t,) + tuple(np.zeros(2) for _ in labels)
    series = (uplot.Series(label="t [s]"),) + tuple(
        uplot.Series(label=lab, stroke=col, width=2) for lab, col in zip(labels, colors))
    return gui.add_uplot(data=data, series=series, title=title, aspect=2.0,
                         scales={"x": uplot.Scale(time=False, auto=True)},
                         axes=(uplot.Axis(label="t [s]"), uplot.Axis(label=unit)))


def build_teach_gui(gui: viser.GuiApi) -> TeachGui:
    gui.add_markdown("Drag the **gizmo at the tool**: a spring pulls the tool toward your hand. "
                     "**Record**, push into the fixture, **Stop**.")
    record = gui.add_button("Record", color="red", icon=viser.Icon.PLAYER_RECORD)
    stop = gui.add_button("Stop", icon=viser.Icon.PLAYER_STOP, disabled=True)
    state = gui.add_markdown("Not recording.")
    demos = gui.add_markdown("No demonstrations yet.")
    selected = gui.add_dropdown("Demonstration", options=(NO_DEMO,), initial_value=NO_DEMO)
    keep = gui.add_checkbox("Keep for learning", initial_value=True)
    rerun = gui.add_button("Re-run anchor path", icon=viser.Icon.REPEAT,
                           hint="Replay this demonstration's hand path in the current scene "
                                "(e.g. after changing friction or tilt): a new demonstration.")
    delete = gui.add_button("Discard", icon=viser.Icon.TRASH, color="gray")
    force_plot = _empty_plot(gui, "wrist force [N]", ("fx", "fy", "fz", "|f|"),
                             ("#dc322f", "#3caa3c", "#266edc", "#333333"), "N")
    speed_plot = _empty_plot(gui, "tool speed [m/s]", ("|v|", "contact"),
                             ("#3caa3c", "#f08c14"), "m/s")
    return TeachGui(record, stop, state, demos, selected, keep, rerun, delete, force_plot,
                    speed_plot)


def demo_table(rows: list[tuple[str, bool, float, int]], last: int = 6) -> str:
    """Markdown summary and the ``last`` rows of (name, kept, duration [s], samples in contact)."""
    if not rows:
        return "No demonstrations yet."
    n_kept = sum(1 for r in rows if r[1])
    lines = [f"**{len(rows)}** demonstrations, **{n_kept}** kept"
             + (f" (the last {last} below; pick any in the list)" if len(rows) > last else ""),
             "", "| | demo | s | contact samples |", "|---|---|---|---|"]
    for name, kept, dur, nc in rows[-last:]:
        lines.append(f"| {'✓' if kept else '✗'} | {name} | {dur:.1f} | {nc} |")
    return "\n".join(lines)


def plot_data(t: np.ndarray, f: np.ndarray, v: np.ndarray, contact: np.ndarray | None,
              max_points: int = 400) -> tuple[tuple, tuple]:
    """Uplot data tuples for the force and speed plots of one demonstration."""
    idx = np.unique(np.linspace(0, len(t) - 1, min(max_points, len(t))).astype(int))
    t = np.asarray(t)[idx] - t[0]
    f = np.asarray(f)[idx]
    speed = np.linalg.norm(np.asarray(v)[idx], axis=1)
    c = np.zeros_like(t) if contact is None else np.asarray(contact, float)[idx] * speed.max()
    return ((t, f[:, 0], f[:, 1], f[:, 2], np.linalg.norm(f, axis=1)), (t, speed, c))
