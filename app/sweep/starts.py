"""Starts over and around a scene's opening, seeded, each classed like the bench's map.

A sweep's starts lie in the scene's start plane (:class:`scenes.registry.StartRegion`: plane
coordinates u along ``u_dir``, v along ``v_dir``), at a height above the entry plane drawn
uniformly from the region's ``height`` range. Half of them (starts 0, 2, 4, ...) are uniform over
the region itself (the disk of a round opening, the rectangle of a valley or groove), the other
half uniform over the ring around it that reaches ``EXTENT`` = 1.8 times the region's half-size
(the disk or rectangle 1.8 times as large, less the region). So the rates inside the opening,
where the paper says the tool reaches the bottom, rest on half the runs, and the map shows where
beyond the rim the spec stops working.

Each start is classed by the rule of :mod:`app.bench.reproduction` (the bench's grid): with
``r`` the start's distance from the centre in units of the region's half-size (the largest of
``|u|/half_u`` and ``|v|/half_v`` for a box), ``inside`` for r <= 1 (the fixture's opening, where
the paper says the tool reaches the bottom), ``outside`` for r >= ``outside_factor`` (1.5: over
the fixture's outer walls or the table) and ``margin`` in between.

The classes and plane coordinates are those of the region as published, where the spec was
learned: a sweep's pose error moves the fixture, not the starts (:mod:`app.sweep.plan`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from scenes.registry import StartRegion

EXTENT = 1.8  # sample half-size, in units of the region's half-size (as the bench's grid)
CLASSES = ("inside", "margin", "outside")


class Start(NamedTuple):
    position_m: tuple[float, float, float]  # tool tip, world frame [m]
    start_class: str  # "inside" | "margin" | "outside"
    uv_m: tuple[float, float]  # plane coordinates from the region's centre [m]


def classify(region: StartRegion, a: float, b: float) -> str:
    """The class of a start at ``(a, b)`` = ``(u / half_u, v / half_v)`` (disk: both over
    ``half_u``)."""
    r = np.hypot(a, b) if region.shape == "disk" else max(abs(a), abs(b))
    if r <= 1.0:
        return "inside"
    return "outside" if r >= region.outside_factor else "margin"


def sample_starts(region: StartRegion, n: int, rng: np.random.Generator) -> list[Start]:
    """``n`` starts over and around ``region`` (module docstring), drawn from ``rng``."""
    hu = region.half_u
    hv = region.half_v if region.shape == "box" else region.half_u
    out = []
    for i in range(n):
        around = i % 2 == 1
        if region.shape == "disk":  # uniform over the unit disk, or the ring 1..EXTENT
            r = np.sqrt(rng.uniform(1.0, EXTENT ** 2)) if around else np.sqrt(rng.uniform())
            phi = rng.uniform(0.0, 2.0 * np.pi)
            a, b = r * np.cos(phi), r * np.sin(phi)
        else:  # uniform over the unit square, or the square of EXTENT less it (rejection)
            a, b = rng.uniform(-1.0, 1.0, 2)
            while around and max(abs(a), abs(b)) <= 1.0:
                a, b = rng.uniform(-EXTENT, EXTENT, 2)
        h = rng.uniform(*region.height)
        u, v = a * hu, b * hv
        p = region.center + u * region.u_dir + v * region.v_dir + h * region.axis
        cls = classify(region, a, b)
        if cls == "inside" and not region.contains(p):  # as the bench: never for a flat region
            cls = "margin"
        out.append(Start(tuple(float(x) for x in p), cls, (float(u), float(v))))
    return out
