"""What a teacher does in a multi-phase task (issue 21), beside its hand: which phase it is in,
when it moves on, and the labels it leaves in the recording.

A multi-phase scene (:attr:`scenes.registry.SceneInfo.phases`) is a sequence of compliant
motions, each pushed along its own direction. A teacher starts in the first phase and moves on
when it **feels** the phase end, the way a person does: the tool has stopped under its push
(slower than ``still_speed`` for ``still_s`` after the touch), so it turns its push toward the
next phase's direction. It never reads where the tool is against the fixture. The last phase ends
as a single-phase demonstration ends (the scripted teacher's hold at the goal, the human-like
teacher's rest and release).

:class:`TaskPlan` keeps the phase and the sample at which each phase began; the teachers
(:mod:`scenes.teacher`, :mod:`scenes.human_teacher`) ask it for the direction to push along and
tell it every tick what the hand feels. In a phase after the first the hand holds the tool on the
surface the phase before reached, at the level the tool had when it moved on, along that phase's
direction: its aim error (:meth:`TaskPlan.aimed`) lies across both directions, none of it along
the previous one, and where the hand follows the tool across its push it holds that level instead
(:meth:`TaskPlan.follow`): a person sliding a pen along a floor neither lifts it nor digs it in
(lifted, the pen would ride over the notch's low walls). The recording's meta ``task_phases``
(multi-phase scenes only) holds ``names`` and ``start_samples`` (the first sample of each phase,
0 for the first): the teacher's own labels (:data:`learner.evaluation.PHASE_LABELS_KEY`), which
score a segmentation (:func:`learner.evaluation.teacher_phase_labels`) and which the learner
never reads.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from learner.evaluation import PHASE_LABELS_KEY as META_KEY
from learner.evaluation import teacher_phase_labels

from .teacher_hand import _tilt


class TaskPlan:
    """The phases of ``info``'s task as a teacher goes through them (module docstring).

    ``still_speed`` [m/s] and ``still_s`` [s]: a phase other than the last ends once the tool has
    been slower than that for that long while the hand presses (:meth:`feel`)."""

    def __init__(self, info, still_speed: float, still_s: float):
        self.phases = info.task_phases
        self.still_speed = float(still_speed)
        self.still_s = float(still_s)
        self.index = 0
        self.start_samples = [0]
        self._still = 0.0
        self._level = 0.0  # the tool's coordinate along the previous phase's direction [m]

    @property
    def multi(self) -> bool:
        """True for a multi-phase task (a single-phase demonstration records no labels)."""
        return len(self.phases) > 1

    @property
    def last(self) -> bool:
        """True in the task's last phase."""
        return self.index == len(self.phases) - 1

    @property
    def direction(self) -> np.ndarray:
        """(3,) unit: the direction the teacher pushes along in the current phase."""
        return np.asarray(self.phases[self.index].direction, dtype=float)

    def aimed(self, tilt_rad: float, azimuth: float) -> np.ndarray:
        """(3,) unit: the current phase's direction tilted by ``tilt_rad`` toward ``azimuth``
        [rad] (:func:`scenes.teacher_hand._tilt`); after the first phase only the part of the
        tilt across the previous phase's direction (module docstring)."""
        d = self.direction
        if self.index == 0:
            return _tilt(d, tilt_rad, azimuth)
        across = np.cross(np.asarray(self.phases[self.index - 1].direction, dtype=float), d)
        norm = float(np.linalg.norm(across))
        if norm < 1e-9:  # the same direction again: an ordinary tilt
            return _tilt(d, tilt_rad, azimuth)
        angle = tilt_rad * float(np.cos(azimuth))
        return np.cos(angle) * d + np.sin(angle) * across / norm

    def feel(self, pressing: bool, speed: float, dt: float) -> bool:
        """One tick of what the hand feels: ``pressing`` (touched, pushing), the tool's
        ``speed`` [m/s], the tick ``dt`` [s]. True once the current phase has ended (the tool
        still under the push for ``still_s``) and there is a next one; call :meth:`advance`."""
        if self.last:
            return False
        self._still = self._still + dt if pressing and speed < self.still_speed else 0.0
        return self._still >= self.still_s

    def advance(self, sample: int, x) -> None:
        """Move on to the next phase from recorded sample ``sample`` on, the tool at ``x`` (3,)
        [m]."""
        self._level = float(np.asarray(x, dtype=float) @ self.direction)
        self.index += 1
        self.start_samples.append(int(sample))
        self._still = 0.0

    def follow(self, across: np.ndarray, anchor: np.ndarray) -> np.ndarray:
        """What the hand's ``anchor`` (3,) [m] relaxes by, given the part ``across`` (3,) [m] of
        its offset from the tool across the push: all of it in the first phase (the hand follows
        the tool); after it, along the previous phase's direction the offset from the level the
        tool had when it moved on (module docstring)."""
        if self.index == 0:
            return across
        prev = np.asarray(self.phases[self.index - 1].direction, dtype=float)
        return across - (across @ prev) * prev + (float(anchor @ prev) - self._level) * prev

    def meta(self) -> dict[str, Any]:
        """The recording's meta entry (empty for a single-phase task)."""
        if not self.multi:
            return {}
        return {META_KEY: {"names": [p.name for p in self.phases],
                           "start_samples": list(self.start_samples)}}


__all__ = ["TaskPlan", "teacher_phase_labels", "META_KEY"]
