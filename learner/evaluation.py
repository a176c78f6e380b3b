"""Batching demonstrations for evaluation and the direction error (the paper's Sec. IV).

The paper splits 30 demonstrations into batches of 4 and, on the valley, puts two demonstrations
from each side in each batch. :func:`make_batches` does that: with ``groups`` (a label per item,
for example the side) it deals the items round-robin over the groups before cutting batches, so
each batch draws evenly from every group. An incomplete last batch is dropped (``drop_last``).
"""

from __future__ import annotations

from typing import Hashable, Sequence, TypeVar

import numpy as np

from .errors import ComplyError

T = TypeVar("T")


def make_batches(items: Sequence[T], batch_size: int, groups: Sequence[Hashable] | None = None,
                 drop_last: bool = True) -> list[list[T]]:
    """Split ``items`` into consecutive batches of ``batch_size``, balanced over ``groups``."""
    if batch_size < 1:
        raise ComplyError(f"batch_size: expected at least 1, got {batch_size}")
    items = list(items)
    if groups is not None:
        if len(groups) != len(items):
            raise ComplyError("groups: expected one label per item")
        buckets: dict[Hashable, list[T]] = {}
        for item, g in zip(items, groups):
            buckets.setdefault(g, []).append(item)
        order: list[T] = []
        queues = list(buckets.values())
        while any(queues):
            for q in queues:
                if q:
                    order.append(q.pop(0))
        items = order
    batches = [items[i:i + batch_size] for i in range(0, len(items), batch_size)]
    if drop_last and batches and len(batches[-1]) < batch_size:
        batches.pop()
    return batches


def angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    """Angle between two vectors [deg], in [0, 180]."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    c = float(a @ b) / (np.linalg.norm(a) * np.linalg.norm(b))
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def direction_error_deg(direction: np.ndarray, reference: np.ndarray) -> float:
    """The paper's Table I error: the angle between learned d and the reference direction [deg]."""
    return angle_deg(direction, reference)


def axis_error_deg(a: np.ndarray, b: np.ndarray) -> float:
    """Angle between two axes (no sign) [deg], in [0, 90]."""
    e = angle_deg(a, b)
    return min(e, 180.0 - e)


def plane_error_deg(axes: np.ndarray, normal: np.ndarray) -> float:
    """How far a plane spanned by two axes (2, 3) is from the plane with ``normal`` [deg]."""
    n = np.cross(axes[0], axes[1])
    return axis_error_deg(n, normal)


#: The meta key of a teacher's own phase labels in a multi-phase recording (the simulated
#: teachers, ``scenes.phase_teacher``; ``learner.synthetic_phases``): ``names`` and
#: ``start_samples``, the first sample of each phase. The learner never reads it; it scores.
PHASE_LABELS_KEY = "task_phases"


def teacher_phase_labels(demo) -> np.ndarray | None:
    """(N,) int, the teacher's phase (0 = the first) at every sample of ``demo`` from its meta
    (:data:`PHASE_LABELS_KEY`); None when the recording has none."""
    entry = demo.meta.get(PHASE_LABELS_KEY)
    if not entry or "start_samples" not in entry:
        return None
    starts = np.asarray(entry["start_samples"], dtype=int)
    return np.searchsorted(starts, np.arange(demo.n_samples), side="right") - 1


def phase_agreement(predicted: np.ndarray, truth: np.ndarray) -> tuple[int, int]:
    """(agreeing, scored): how many samples a segmentation (``predicted`` (N,), -1 where it
    saw no contact) puts in the teacher's phase (``truth`` (N,)), over the samples it scored
    (in contact by its own rule)."""
    predicted, truth = np.asarray(predicted), np.asarray(truth)
    scored = predicted >= 0
    return int((predicted[scored] == truth[scored]).sum()), int(scored.sum())

