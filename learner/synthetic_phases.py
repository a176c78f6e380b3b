"""Synthetic two-phase demonstrations with known phases (no physics), for tests: the trough and
its notch of ``scenes.registry`` (``trough-notch``) as kinematics.

A demonstration, sampled at ``rate_hz`` (100 Hz) with 50 µm of position noise and 0.05 N of
force noise:

1. a free approach (0.4 s, no force);
2. phase **down** (d = -z): the tool slides down a 45° wall from ``side`` (+1/-1) toward the
   floor, across y, pushed down with a force tilted ``wall_tilt_deg`` into the wall (the wall's
   reaction, which the opposite side mirrors) and ``noise_deg`` at random; then it rests on the
   floor ``dwell_s``, pushed straight down;
3. a free travel along +x (0.2 s, no force: the tool leaves the floor's edge);
4. phase **along** (d = +x): it slides along a wall of the notch, +x and toward y = 0, pushed
   along +x tilted into that wall likewise; then it rests in the notch's apex ``rest_s``,
   pushed along +x.

``order`` ("down", "along") is the task; ("down",) leaves the second phase out (a demonstration
missing a phase) and ("along", "down") swaps them (phases in another order). The teacher's own
labels are in meta ``task_phases`` (:data:`learner.evaluation.PHASE_LABELS_KEY`, as the simulated
teachers record them): the learner never reads them.
"""

from __future__ import annotations

import numpy as np

from .demonstration import Demonstration
from .errors import ComplyError
from .evaluation import PHASE_LABELS_KEY
from .synthetic import _tilted

RATE_HZ = 100.0
PHASES = {"down": np.array([0.0, 0.0, -1.0]), "along": np.array([1.0, 0.0, 0.0])}


def _phase(kind: str, side: int, rng: np.random.Generator, noise_deg: float,
           wall_tilt_deg: float, rate_hz: float, rest_s: float):
    """(x (n, 3) relative to the phase's start, f (n, 3)) of one phase: the slide, then the
    rest, and the index where the rest begins."""
    dt = 1.0 / rate_hz
    d = PHASES[kind]
    across = np.array([0.0, -float(side), 0.0])  # toward y = 0
    slide = (d + across) / np.sqrt(2.0)  # down the wall, or along the notch's wall
    length = rng.uniform(0.03, 0.05)
    speed = rng.uniform(0.02, 0.05)
    n = max(int(length / speed / dt), 10)
    s = np.cumsum(speed * dt * rng.uniform(0.7, 1.3, size=n))
    s *= length / s[-1]
    x = s[:, None] * slide
    into_wall = np.cos(np.radians(wall_tilt_deg)) * d - np.sin(np.radians(wall_tilt_deg)) * across
    push = rng.uniform(5.0, 10.0)
    mean = _tilted(into_wall, noise_deg, rng)
    f = np.array([push * _tilted(mean, 2.0, rng) for _ in range(n)])
    n_rest = int(round(rest_s * rate_hz))
    x = np.vstack([x, np.repeat(x[-1:], n_rest, axis=0)])
    rest = np.array([push * _tilted(d, 1.0, rng) for _ in range(n_rest)]).reshape(-1, 3)
    f = np.vstack([f, rest])
    return x, f, n


def phased_demo(rng: np.random.Generator, side: int = 1, order=("down", "along"),
                noise_deg: float = 5.0, wall_tilt_deg: float = 25.0, dwell_s: float = 0.3,
                rest_s: float = 0.5, rate_hz: float = RATE_HZ, name: str = "",
                position_noise_m: float = 5e-5) -> Demonstration:
    """One demonstration of the phases ``order`` (module docstring)."""
    if not order or any(k not in PHASES for k in order):
        raise ComplyError(f"order: expected phases among {', '.join(PHASES)}, got {order!r}")
    dt = 1.0 / rate_hz
    n_free = int(round(0.4 * rate_hz))
    start = np.array([0.0, side * rng.uniform(0.06, 0.08), 0.05])
    xs = [start + np.linspace(0.05, 0.0, n_free, endpoint=False)[:, None] * [0, 0, 1.0]]
    fs = [np.zeros((n_free, 3))]
    starts, at = [], n_free
    for k, kind in enumerate(order):
        if k:  # a free travel to the next surface
            n_go = int(round(0.2 * rate_hz))
            xs.append(xs[-1][-1] + np.linspace(0.0, 0.01, n_go)[:, None] * PHASES[kind])
            fs.append(np.zeros((n_go, 3)))
            at += n_go
        x, f, _ = _phase(kind, side, rng, noise_deg, wall_tilt_deg, rate_hz,
                         dwell_s if k < len(order) - 1 else rest_s)
        starts.append(at if k else 0)
        xs.append(xs[-1][-1] + x)
        fs.append(f)
        at += len(x)
    x, f = np.vstack(xs), np.vstack(fs)
    x = x + position_noise_m * rng.normal(size=x.shape)
    f = f + rng.normal(0.0, 0.05, size=f.shape)
    t = np.arange(x.shape[0]) * dt
    meta = {"synthetic": True, "side": side, "order": list(order),
            PHASE_LABELS_KEY: {"names": list(order), "start_samples": starts}}
    return Demonstration(t, x, f, name=name or f"phased-{'-'.join(order)}", meta=meta)


def phased_batch(n: int, seed: int = 0, **options) -> list[Demonstration]:
    """``n`` demonstrations of the task, the sides alternating +1, -1, ..."""
    rng = np.random.default_rng(seed)
    return [phased_demo(rng, side=1 if i % 2 == 0 else -1, name=f"phased-{i:02d}", **options)
            for i in range(n)]


__all__ = ["phased_demo", "phased_batch", "PHASES"]
