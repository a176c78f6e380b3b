"""The Teach tab's "How to teach" steps, in the words of the scene on screen (issue 25 item 6: the
peg's page said the funnel's steps and nothing of tilting or the rings; the valley has no
opening). One text per kind of fixture; a kind without its own gets the fixture's plain words.
"""

from __future__ import annotations

HEADER = "**How to teach** (a few minutes)\n\n"
LAST = " and repeat. With 4 good ones, go to **Learn**."

#: a fixture with an opening over its goal (funnels, the chamfered hole)
OPENING = (HEADER +
           "1. Move the hand about 2 cm off the middle of the opening (drag the red x or green y "
           "arrow, or **Nudge**: a wall must guide the tip), then press **Record**.\n"
           "2. Drag the hand down into the fixture: grab the **blue arrow along the pen** (or the "
           "wrist above it) and pull it down. The spring pulls the tip after it; the walls guide "
           "it to the bottom (tick **X-ray fixture** above to see the tip inside).\n"
           "3. Keep pushing a moment, then press **Stop**: the list below the buttons judges it.\n"
           "4. Lift the hand (the blue arrow, up), move it over another part of the opening (the "
           "red and green arrows)" + LAST)

#: two plates meeting at a groove (the valley, the groove, the crested valley)
GROOVE = (HEADER +
          "1. Move the hand about 2 cm to one side of the groove's bottom, over a plate (drag the "
          "red x or green y arrow, or **Nudge**: a plate must guide the tip), then press "
          "**Record**.\n"
          "2. Drag the hand down onto the plate: grab the **blue arrow along the pen** (or the "
          "wrist above it) and pull it down. The spring pulls the tip after it; the plate guides "
          "it down into the groove (the magenta dot is the goal).\n"
          "3. Keep pushing a moment, then press **Stop**: the list below the buttons judges it.\n"
          "4. Lift the hand (the blue arrow, up), move it over the other plate or elsewhere "
          "along the groove (the red and green arrows)" + LAST)

#: a rotational scene (the peg and its chamfered hole, the blade and its slot): a 6-D task, the
#: hand holds the tool loosely; the rings, the typed Tilt
ROTATION = (
    "**How to teach with rotation** (a few minutes): the tool starts tilted and the fixture "
    "turns it upright.\n\n"
    "1. **Hand rotation** below is *with rotation (loose grip)*: the hand has **rotation rings** "
    "(the wide arcs around the arrows). Tilt the tool by 5-15°: drag a ring (the red one turns "
    "it about x, the green about y; a blade: about x, across its slot), or type roll and pitch "
    "in **Tilt** below; the readouts show its tilt from straight down. The hand holds it "
    "loosely, as fingers hold a peg.\n"
    "2. Move the hand about 3 mm off the middle of the opening (the red x or green y arrow, or "
    "**Nudge**), then press **Record**.\n"
    "3. Drag the hand down: grab the **blue arrow** (or the wrist) and pull it down. The tool "
    "lands tilted, the fixture's chamfers turn it upright and the hand lets them (the rings "
    "straighten with it; the gold arrow is the hand's torque). Keep pushing a moment at the "
    "bottom, then press **Stop**: the list below the buttons judges it.\n"
    "4. Lift the hand (the blue arrow, up), tilt another way, move over another part of the "
    "opening and repeat. With 4 good ones, go to **Learn** (6 degrees of freedom, the default "
    "here).")

#: any other fixture, in the fixture's plain words
FIXTURE = (HEADER +
           "1. Move the hand about 2 cm off the fixture's middle (drag the red x or green y "
           "arrow, or **Nudge**), then press **Record**.\n"
           "2. Drag the hand down into the fixture: grab the **blue arrow along the pen** (or the "
           "wrist above it) and pull it down. The spring pulls the tip after it; the fixture "
           "guides it to the goal (the magenta dot).\n"
           "3. Keep pushing a moment, then press **Stop**: the list below the buttons judges it.\n"
           "4. Lift the hand (the blue arrow, up), move it elsewhere over the fixture" + LAST)

BY_KIND = {"funnel": OPENING, "hole": OPENING, "valley": GROOVE, "groove": GROOVE,
           "crested_valley": GROOVE, "peg_hole": ROTATION, "slot": ROTATION}


def steps_markdown(kind: str) -> str:
    """The steps for a fixture of ``kind`` (:attr:`scenes.registry.SceneInfo.kind`)."""
    return BY_KIND.get(kind, FIXTURE)
