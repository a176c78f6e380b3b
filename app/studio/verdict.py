"""A studio demonstration judged at Stop: the learner's :func:`learner.judge` (contact, motion,
the rest left out), plus what only a simulator knows, the distance of its end from the goal.

Verdicts, the first that applies:

- **no contact**: no in-contact phase was found from the force (the learner's rule);
- **no sliding**: the tool moved too little in contact (:data:`learner.motion.MIN_MOVING_S`,
  :data:`learner.motion.MIN_PATH_LENGTH_M`): its velocity is mostly noise;
- **did not reach the goal**: the end of the in-contact phase lies farther from the scene's goal
  than a replay may end for a success (the scene's tolerance, 6 mm): stuck on a wall;
- **good**.

A demonstration with no contact or no sliding starts unkept (the learner would skip it anyway,
:func:`learner.learn` with ``skip_unusable``); one that did not reach the goal is kept, with the
verdict shown, because its direction is still a real push (the spec's ``warnings`` say when ends
lie far apart). The goal is the scene's ground truth: the studio shows it to the operator as a
teaching aid; the learner never sees it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learner import Demonstration, judge
from learner.errors import ComplyError
from learner.motion import GOOD, NO_CONTACT, NO_SLIDING, DemoReport
from learner.segmentation import contact_phase
from scenes.registry import SCENES, SceneInfo, scene_info

NOT_REACHED = "did not reach the goal"
VERDICTS = (GOOD, NOT_REACHED, NO_CONTACT, NO_SLIDING)
UNKEPT = (NO_CONTACT, NO_SLIDING)  # start unkept


@dataclass(frozen=True)
class DemoVerdict:
    """One demonstration's figures for the Teach tab's list.

    ``report``: the learner's :class:`learner.motion.DemoReport`; ``end_m`` (3,) [m]: the last
    in-contact sample (the last sample without contact); ``goal_distance_m`` [m] from the goal
    of the scene it was recorded in (None when that scene is unknown)."""

    report: DemoReport
    end_m: np.ndarray
    goal_distance_m: float | None
    verdict: str

    @property
    def keep_by_default(self) -> bool:
        return self.verdict not in UNKEPT

    @property
    def sentence(self) -> str:
        """What to do about it, in a few words ("" when good)."""
        return {NO_CONTACT: "it never pushed into the fixture",
                NO_SLIDING: "the tool did not slide along the fixture",
                NOT_REACHED: "it ended stuck on the way",
                GOOD: ""}[self.verdict]


def scene_of(*candidates) -> SceneInfo | None:
    """The scene a demonstration was recorded in, from the first dict that names a registered
    scene: a studio recording's meta (``name``, ``friction``, ``tilt_deg``), a ``comply teach``
    demonstration's meta (``scene``, ``params``) or a session's scene (``name``, ``params``)."""
    for d in candidates:
        if not isinstance(d, dict):
            continue
        name = d.get("scene") if isinstance(d.get("scene"), str) else d.get("name")
        if not isinstance(name, str) or name not in SCENES:
            continue
        params = d.get("params") if isinstance(d.get("params"), dict) else d
        tilt = params.get("tilt_deg") if "tilt_deg" in SCENES[name].params else None
        try:
            return scene_info(name, params.get("friction"), tilt)
        except (ComplyError, TypeError, ValueError):
            continue
    return None


def judge_demo(demo: Demonstration, scene: dict | None = None) -> DemoVerdict:
    """``demo`` judged (module docstring); its scene from its meta, else ``scene``."""
    report = judge(demo)
    try:
        end = demo.x[contact_phase(demo).stop - 1]
    except ComplyError:
        end = demo.x[-1]
    info = scene_of(demo.meta, scene)
    dist = None if info is None else info.goal_distance(end)
    verdict = report.verdict
    if verdict == GOOD and dist is not None and dist > info.tolerance:
        verdict = NOT_REACHED
    return DemoVerdict(report, np.asarray(end, dtype=float).copy(), dist, verdict)


__all__ = ["DemoVerdict", "judge_demo", "scene_of", "VERDICTS", "NOT_REACHED", "UNKEPT"]
