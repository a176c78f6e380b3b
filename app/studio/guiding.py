"""Guiding modes, as on a real robot's hand-guiding: where the hand may move the spring's anchor.

A mode allows a set through an origin ``o`` (the anchor when the mode was chosen), world frame:

=====================  =========================  ===========================================
mode                   allowed set                the gizmo shows
=====================  =========================  ===========================================
``free``               everywhere                 the three arrows and the three planes
``vertical only``      the line o + s e_z         the z arrow
``horizontal plane``   the plane z = o_z          the x and y arrows and the x-y plane
``along x only``       the line o + s e_x         the x arrow
``along y only``       the line o + s e_y         the y arrow
=====================  =========================  ===========================================

Beside the set, a mode says whether the hand may turn the tool (``rotation``, :data:`ROTATIONS`):
**translation only** (the default on the paper's scenes, which learn translation only): the gizmo
has no rotation rings and the hand holds the tool pointing down, firmly (the spring's 40 N·m/rad);
**with rotation** (the default on a scene whose task needs rotational compliance,
``rotational: true`` in :mod:`scenes.registry`, e.g. ``peg-in-hole``): the gizmo shows its rotation
rings, their orientation is the spring's orientation anchor, and the hand holds the tool loosely
(:data:`scenes.teaching.SOFT_HOLD`: 2 N·m/rad across the tool, the twist about it firm) so the
fixture can turn it, as a hand holding a peg loosely lets the chamfer right it.

Every anchor the hand asks for is projected onto the set (:meth:`Guiding.project`): the gizmo's
own drag, a nudge, and a drag of the tool itself, whose pointer ray from the camera meets the set
where the ray passes closest to it (:meth:`Guiding.on_ray`), so the tool follows the pointer
along what the mode allows. Pure numpy; positions [m].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FREE, VERTICAL, HORIZONTAL, ALONG_X, ALONG_Y = ("free", "vertical only", "horizontal plane",
                                                "along x only", "along y only")
MODES = (FREE, VERTICAL, HORIZONTAL, ALONG_X, ALONG_Y)
TRANSLATION_ONLY, WITH_ROTATION = "translation only", "with rotation (loose grip)"
ROTATIONS = (TRANSLATION_ONLY, WITH_ROTATION)
_E = np.eye(3)
#: The world axes along which each mode lets the anchor move.
_ALLOWED = {FREE: (0, 1, 2), VERTICAL: (2,), HORIZONTAL: (0, 1), ALONG_X: (0,), ALONG_Y: (1,)}
PARALLEL_EPS = 1e-6  # a ray this close to parallel with the allowed plane leaves the anchor


@dataclass(frozen=True)
class Guiding:
    """A mode (one of :data:`MODES`), the origin (3,) [m] its set passes through, and whether
    the hand may turn the tool (``rotation``)."""

    mode: str = FREE
    origin_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation: bool = False

    @property
    def rotation_label(self) -> str:
        """The rotation choice as the Teach tab names it (:data:`ROTATIONS`)."""
        return WITH_ROTATION if self.rotation else TRANSLATION_ONLY

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"guiding mode: expected one of {', '.join(MODES)}, got "
                             f"{self.mode!r}")

    @property
    def axes(self) -> tuple[int, ...]:
        """Indices of the world axes along which the anchor may move."""
        return _ALLOWED[self.mode]

    @property
    def active_axes(self) -> tuple[bool, bool, bool]:
        """The gizmo's ``active_axes`` (x, y, z): only the handles the mode allows."""
        return tuple(i in self.axes for i in range(3))  # type: ignore[return-value]

    def allows(self, direction) -> bool:
        """True when a move along ``direction`` (3,) stays in the set."""
        d = np.asarray(direction, dtype=float)
        return bool(np.linalg.norm(self.project_vector(d)) > 0.999 * np.linalg.norm(d))

    def project_vector(self, v) -> np.ndarray:
        """The part (3,) of a displacement ``v`` (3,) the mode allows."""
        v = np.asarray(v, dtype=float)
        out = np.zeros(3)
        for i in self.axes:
            out[i] = v[i]
        return out

    def project(self, p) -> np.ndarray:
        """The point (3,) of the set nearest to ``p`` (3,) [m]."""
        o = np.asarray(self.origin_m, dtype=float)
        return o + self.project_vector(np.asarray(p, dtype=float) - o)

    def on_ray(self, ray_origin, through, fallback) -> np.ndarray:
        """Where the pointer ray from ``ray_origin`` (the camera) through ``through`` (3,) [m]
        meets the set: the point of a line nearest to the ray, the ray's crossing of a plane, the
        point itself in free mode. ``fallback`` (3,) when the ray is parallel to the set."""
        c = np.asarray(ray_origin, dtype=float)
        p = np.asarray(through, dtype=float)
        if self.mode == FREE:
            return p
        o = np.asarray(self.origin_m, dtype=float)
        u = p - c
        u /= max(np.linalg.norm(u), 1e-12)
        axes = self.axes
        if len(axes) == 1:  # a line o + s e: minimise |o + s e - (c + t u)|
            e = _E[axes[0]]
            w = o - c
            b = float(e @ u)
            denom = 1.0 - b * b
            if denom < PARALLEL_EPS:
                return np.asarray(fallback, dtype=float)
            s = (b * float(w @ u) - float(w @ e)) / denom
            return o + s * e
        n = _E[({0, 1, 2} - set(axes)).pop()]  # a plane through o with normal n
        un = float(u @ n)
        if abs(un) < PARALLEL_EPS:
            return np.asarray(fallback, dtype=float)
        t = float((o - c) @ n) / un
        if t <= 0:  # the plane is behind the camera along this ray
            return np.asarray(fallback, dtype=float)
        return c + t * u


__all__ = ["Guiding", "MODES", "FREE", "VERTICAL", "HORIZONTAL", "ALONG_X", "ALONG_Y",
           "ROTATIONS", "TRANSLATION_ONLY", "WITH_ROTATION"]
