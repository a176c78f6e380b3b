"""The readouts box: a few lines of live values in a fixed place over the scene's bottom-left
corner, of a fixed height, out of the control panel's flow (issue 25 item 4).

It is one viser HTML element whose content is a ``position: fixed`` box, so the panel's layout
never depends on the values (the buttons below them no longer jump when a line wraps), the
panel's scroll does not take it away, and the panel's tooltips, which open beside the panel's
controls, do not cover it. Every line is one line (``nowrap``, cut with an ellipsis when too
long) and the box always has :data:`LINES` of them; digits are tabular, so a changing number does
not shift its line. It lets the pointer through to the scene (``pointer-events: none``).
Right of viser's small axes in the corner, whose colours are the gizmo's.

The content is built here from the studio's own strings (numbers, the scene's title escaped);
no user text goes in unescaped.
"""

from __future__ import annotations

import html

LINES = 6  # the status line and five lines of readouts
LINE_PX = 18
WIDTH_PX = 470
#: The gizmo's axis colours (drei's PivotControls: x, y, z), for the axes the readouts name.
AXIS_COLORS = ("#ff2060", "#20df80", "#2080ff")
_BOX = ("position:fixed;left:64px;bottom:10px;z-index:20;pointer-events:none;"
        f"width:{WIDTH_PX}px;height:{LINES * LINE_PX}px;padding:5px 10px;box-sizing:content-box;"
        "border-radius:6px;background:rgba(255,255,255,0.92);color:#333;"
        "box-shadow:0 1px 4px rgba(0,0,0,0.25);font-size:12.5px;"
        f"line-height:{LINE_PX}px;font-variant-numeric:tabular-nums")
_LINE = f"height:{LINE_PX}px;white-space:nowrap;overflow:hidden;text-overflow:ellipsis"


def escape(text: str) -> str:
    return html.escape(str(text), quote=True)


def axis(i: int) -> str:
    """The name of world axis ``i`` (0 x, 1 y, 2 z) in its gizmo colour."""
    return f'<b style="color:{AXIS_COLORS[i]}">{"xyz"[i]}</b>'


def box(lines: list[str]) -> str:
    """The box's HTML: exactly :data:`LINES` lines (missing ones empty, extra ones dropped)."""
    rows = (list(lines) + [""] * LINES)[:LINES]
    return (f'<div id="comply-readouts" style="{_BOX}">'
            + "".join(f'<div style="{_LINE}">{row or "&nbsp;"}</div>' for row in rows)
            + "</div>")
