"""The one colour palette of Comply's pictures: the studio's scene and plots, the Rerun recording.

RGB triples, 0-255. What each colour means, everywhere:

| colour | meaning |
|---|---|
| :data:`RED` | the hand's force; the learned direction d; a failed replay; the θ threshold line |
| :data:`GREEN` → :data:`TAUT` | the teaching spring, from slack to full tension |
| :data:`BLUE` | the wrist sensor's force; Σ_c; the θ histogram's bars |
| :data:`GREEN` | velocity; the compliant axes; a successful replay; the current θ line |
| :data:`ORANGE` | the in-contact phase of a trail; per-demonstration v_f; Σ_f |
| :data:`CYAN` | the replay: its start gizmo, its trail; per-demonstration v_c |
| :data:`PURPLE` | the learned stiffness along the axes of R |
| :data:`GREY` | a trail in free space |
| :data:`LIGHT_GREY`, :data:`LIGHT_ORANGE` | the kept demonstrations' trails under a learned spec |
| :data:`INK`, :data:`MUTED` | |f| in the force plot; placeholder text; the drop line |
| :data:`GOAL` | the simulated goal (a teaching aid: the learner never sees it) |
| :data:`TORQUE` | the hand's torque on the tool about its tip (the spring's rotational part) |
| :data:`PHASE_COLORS` | the phases of a multi-phase task, in order (trails, the timeline) |
"""

from __future__ import annotations

RED = (220, 50, 47)
GREEN = (60, 170, 60)
BLUE = (38, 110, 220)
ORANGE = (240, 140, 20)
PURPLE = (150, 80, 200)
GREY = (140, 140, 140)
CYAN = (20, 170, 190)
LIGHT_GREY = (190, 190, 190)
LIGHT_ORANGE = (250, 180, 90)
TAUT = (240, 50, 40)
INK = (51, 51, 51)
MUTED = (102, 102, 102)
GOAL = (200, 40, 160)
TORQUE = (205, 165, 20)
#: phase 1, 2, 3, ... of a multi-phase task (issue 21); a later phase reuses them in turn
PHASE_COLORS = ((38, 110, 220), (240, 140, 20), (150, 80, 200), (20, 170, 190))


def hex_color(rgb: tuple[int, int, int]) -> str:
    """``"#rrggbb"`` for plots that take CSS or matplotlib colours."""
    return "#" + "".join(f"{int(c):02x}" for c in rgb)
