"""What the segmentation of a multi-phase task observes: per in-contact sample, the direction of
the force and the velocity, from the wrist's force and the tool's position only.

**In-contact samples.** The force hysteresis of :mod:`learner.segmentation` (contact from
|f| > 2 N until |f| < 1 N, losses of at most 50 ms bridged), never a file's contact column: a
robot has none. Unlike the single-phase learner, which keeps the longest run, *every* run of at
least ``min_samples`` counts: a multi-phase demonstration may leave contact between two phases
(the tool travels free from one surface to the next). The free samples between runs are left out.

**The observation** at an in-contact sample i, 6 numbers::

    o(i) = [ f(i) / |f(i)| ,  v(i) / v_scale ]
    v(i) = (x(i) - x(j)) / (t(i) - t(j)),   j the first sample with t(i) - t(j) <= window_s

``v`` looks back only (what a robot knows at i, so a replay computes the same thing online,
:class:`FeatureStream`), over 0.1 s like the motion rule's window (:mod:`learner.motion`): a
physiological tremor of 0.3 mm at 10 Hz moves a 10 ms backward difference by 20 mm/s, a 0.1 s
chord by 6 mm/s. ``v_scale`` [m/s] is the batch's median in-contact speed over the samples that
move faster than :data:`MOVING_SPEED` (:func:`speed_scale`), so that a moving sample (|v| about
v_scale) and a still one (about 0) lie as far apart as two force directions do. The magnitude of
the force is left out on purpose: a robot replaying a spec pushes with its own force (at most
the stopping rule's 10 N), not with the teacher's.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..demonstration import Demonstration
from ..segmentation import SegmentationConfig, bridge_gaps, hysteresis_mask

#: [m/s] samples faster than this set the speed scale
MOVING_SPEED = 0.005
#: [m/s] the speed scale when a batch has no moving sample at all
DEFAULT_SPEED_SCALE = 0.03
N_FEATURES = 6


@dataclass(frozen=True)
class FeatureConfig:
    """How the observations are made (module docstring): the contact rule (the file's contact
    column is never used) and the velocity's window [s]."""

    segmentation: SegmentationConfig = field(
        default_factory=lambda: SegmentationConfig(use_file_mask=False))
    window_s: float = 0.1

    def to_dict(self) -> dict:
        s = self.segmentation
        return {"on_threshold_n": s.on_threshold_n, "off_threshold_n": s.off,
                "max_gap_s": s.max_gap_s, "min_samples": s.min_samples,
                "window_s": self.window_s}

    @classmethod
    def from_dict(cls, d: dict) -> "FeatureConfig":
        seg = SegmentationConfig(on_threshold_n=float(d["on_threshold_n"]),
                                 off_threshold_n=float(d["off_threshold_n"]),
                                 max_gap_s=float(d["max_gap_s"]),
                                 min_samples=int(d["min_samples"]), use_file_mask=False)
        return cls(seg, float(d["window_s"]))


def contact_runs(demo: Demonstration, config: FeatureConfig = FeatureConfig()) -> list[slice]:
    """The in-contact runs of ``demo`` (module docstring), in time order."""
    seg = config.segmentation
    mask = hysteresis_mask(np.linalg.norm(demo.f, axis=1), seg.on_threshold_n, seg.off)
    mask = bridge_gaps(mask, demo.t, seg.max_gap_s)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return [slice(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2])
            if b - a >= seg.min_samples]


def in_contact_indices(demo: Demonstration, config: FeatureConfig = FeatureConfig()
                       ) -> np.ndarray:
    """(n,) int: the samples of every in-contact run, in order."""
    runs = contact_runs(demo, config)
    if not runs:
        return np.zeros(0, dtype=int)
    return np.concatenate([np.arange(r.start, r.stop) for r in runs])


def window_velocity(t: np.ndarray, x: np.ndarray, window_s: float) -> np.ndarray:
    """(N, 3) [m/s]: v(i) over the past ``window_s`` (module docstring); 0 at the first sample."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    j = np.searchsorted(t, t - window_s - 1e-9, side="left")
    j = np.minimum(j, np.arange(t.size))
    dt = t - t[j]
    v = np.zeros_like(x)
    ok = dt > 0
    v[ok] = (x[ok] - x[j[ok]]) / dt[ok, None]
    return v


def observations(demo: Demonstration, v_scale: float, config: FeatureConfig = FeatureConfig()
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(idx (n,), obs (n, 6)): the in-contact samples of ``demo`` and their observations."""
    idx = in_contact_indices(demo, config)
    f = np.asarray(demo.f, dtype=float)[idx]
    v = window_velocity(demo.t, demo.x, config.window_s)[idx]
    norm = np.maximum(np.linalg.norm(f, axis=1, keepdims=True), 1e-12)
    return idx, np.hstack([f / norm, v / v_scale])


def speed_scale(demos: Sequence[Demonstration], config: FeatureConfig = FeatureConfig()
                ) -> float:
    """[m/s] the batch's median in-contact window speed over its moving samples (module
    docstring); :data:`DEFAULT_SPEED_SCALE` when nothing moves."""
    speeds = []
    for demo in demos:
        idx = in_contact_indices(demo, config)
        s = np.linalg.norm(window_velocity(demo.t, demo.x, config.window_s)[idx], axis=1)
        speeds.append(s[s > MOVING_SPEED])
    s = np.concatenate(speeds) if speeds else np.zeros(0)
    return float(np.median(s)) if s.size else DEFAULT_SPEED_SCALE


class FeatureStream:
    """The observations of :func:`observations`, one sample at a time, for a replay: ``push(t,
    x, f)`` returns the sample's observation (6,), or None while the tool is not in contact
    (the force hysteresis, without the bridging of short losses, which needs the future)."""

    def __init__(self, v_scale: float, config: FeatureConfig = FeatureConfig()):
        self.v_scale = float(v_scale)
        self.config = config
        self._past: deque[tuple[float, np.ndarray]] = deque()
        self._inside = False

    def push(self, t: float, x, f) -> np.ndarray | None:
        x, f = np.asarray(x, dtype=float), np.asarray(f, dtype=float)
        self._past.append((float(t), x))
        while self._past and float(t) - self._past[0][0] > self.config.window_s + 1e-9:
            self._past.popleft()
        seg = self.config.segmentation
        norm = float(np.linalg.norm(f))
        self._inside = norm >= seg.off if self._inside else norm > seg.on_threshold_n
        if not self._inside:
            return None
        t0, x0 = self._past[0]
        v = (x - x0) / (float(t) - t0) if float(t) > t0 else np.zeros(3)
        return np.concatenate([f / max(norm, 1e-12), v / self.v_scale])


__all__ = ["FeatureConfig", "FeatureStream", "contact_runs", "in_contact_indices",
           "observations", "speed_scale", "window_velocity", "N_FEATURES", "MOVING_SPEED"]
