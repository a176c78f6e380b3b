"""The shapes drawn over the world: force/velocity arrows, the teaching spring, trails,
ellipsoids, markers (each a few viser nodes, created hidden, set and hidden again).

All positions are world-frame [m]. Arrows carry physical vectors through a display scale
(``m_per_N`` for forces, ``m_per_m_per_s`` for velocities) so a reader can compare lengths.
Quaternions are w, x, y, z (viser's and MuJoCo's order), converted by :mod:`scenes.frames`.
"""

from __future__ import annotations

import numpy as np
import viser

from app.palette import BLUE, GREEN, GREY, INK, ORANGE, PHASE_COLORS, RED, TAUT
from learner.stiffness import right_handed
from scenes.frames import mat_to_quat_wxyz

_HIDDEN = np.zeros((1, 2, 3), dtype=np.float32)


class ArrowSet:
    """A named group of arrows (N, 2, 3) that can be reset each frame; empty means hidden."""

    def __init__(self, scene: viser.SceneApi, name: str, color=RED, shaft_radius=0.004):
        self._handle = scene.add_arrows(name, points=_HIDDEN, colors=color,
                                        shaft_radius=shaft_radius, head_radius=2.5 * shaft_radius,
                                        head_length=6 * shaft_radius, visible=False)
        self._color = np.array(color, dtype=np.uint8)

    def set(self, starts: np.ndarray, vectors: np.ndarray, colors=None) -> None:
        """Arrows from ``starts`` (N, 3) along ``vectors`` (N, 3), already scaled to metres."""
        starts = np.atleast_2d(np.asarray(starts, dtype=np.float32))
        vectors = np.atleast_2d(np.asarray(vectors, dtype=np.float32))
        keep = np.linalg.norm(vectors, axis=1) > 1e-4
        if not keep.any():
            self._handle.visible = False
            return
        pts = np.stack([starts[keep], starts[keep] + vectors[keep]], axis=1)
        cols = self._color if colors is None else np.asarray(colors, dtype=np.uint8)[keep]
        if cols.ndim == 1:
            cols = np.broadcast_to(cols, (pts.shape[0], 3)).copy()
        self._handle.points = pts
        self._handle.colors = cols
        self._handle.visible = True

    def hide(self) -> None:
        self._handle.visible = False


class Spring:
    """The teaching spring between the hand's anchor and the tool, coloured by its tension."""

    def __init__(self, scene: viser.SceneApi, name: str, full_scale_N: float = 30.0):
        self.full_scale_N = full_scale_N
        self._line = scene.add_line_segments(name, points=_HIDDEN, colors=GREEN, thickness=0.003,
                                             visible=False)

    def set(self, anchor: np.ndarray, tool: np.ndarray, tension_N: float) -> None:
        a = min(1.0, abs(tension_N) / self.full_scale_N)
        slack, taut = np.array(GREEN, dtype=float), np.array(TAUT, dtype=float)
        color = (slack + a * (taut - slack)).astype(np.uint8)  # green to red with the tension
        # A zig-zag makes it read as a spring.
        n = 12
        s = np.linspace(0.0, 1.0, n + 1)[:, None]
        pts = tool[None, :] + s * (anchor - tool)[None, :]
        axis = anchor - tool
        length = np.linalg.norm(axis)
        if length > 1e-6:
            side = np.cross(axis / length, [0.0, 0.0, 1.0])
            if np.linalg.norm(side) < 1e-3:
                side = np.array([1.0, 0.0, 0.0])
            side /= np.linalg.norm(side)
            wiggle = 0.006 * ((np.arange(n + 1) % 2) * 2 - 1)
            wiggle[0] = wiggle[-1] = 0.0
            pts = pts + wiggle[:, None] * side[None, :]
        segs = np.stack([pts[:-1], pts[1:]], axis=1).astype(np.float32)
        self._line.points = segs
        self._line.colors = np.broadcast_to(color, (segs.shape[0], 2, 3)).copy()
        self._line.visible = True

    def hide(self) -> None:
        self._line.visible = False


class DropLine:
    """A dashed line from the tip straight down to the surface below it, with a small ring at its
    foot: where the tip would land, and how high above it is."""

    def __init__(self, scene: viser.SceneApi, name: str, color=INK, dash_m: float = 0.006):
        self.dash_m = dash_m
        self._line = scene.add_line_segments(name, points=_HIDDEN, colors=color,
                                             thickness=0.0015, visible=False)
        a = np.linspace(0.0, 2.0 * np.pi, 17)
        circle = np.column_stack([np.cos(a), np.sin(a), np.zeros_like(a)])
        self._circle = circle  # (17, 3) unit circle in the x-y plane
        self._ring = scene.add_line_segments(f"{name}_foot", points=_HIDDEN, colors=color,
                                             thickness=0.002, visible=False)
        self._drawn: np.ndarray | None = None  # (6,) the ends last sent

    def set(self, top: np.ndarray, foot: np.ndarray | None, radius_m: float = 0.006) -> None:
        """From ``top`` (3,) down to ``foot`` (3,) [m] (None: nothing below, hidden). Nothing is
        sent while neither end has moved by 0.2 mm."""
        if foot is None or top[2] - foot[2] < 1e-4:
            self.hide()
            return
        key = np.concatenate([top, foot])
        if self._line.visible and self._drawn is not None \
                and np.max(np.abs(key - self._drawn)) < 2e-4:
            return
        self._drawn = key
        length = float(top[2] - foot[2])
        n = max(1, int(length / (2 * self.dash_m)))
        z0 = top[2] - np.arange(n) * 2 * self.dash_m
        z1 = np.maximum(z0 - self.dash_m, foot[2])
        segs = np.zeros((n, 2, 3), dtype=np.float32)
        segs[:, :, 0], segs[:, :, 1] = top[0], top[1]
        segs[:, 0, 2], segs[:, 1, 2] = z0, z1
        self._line.points = segs
        ring = foot[None, :] + radius_m * self._circle + [0.0, 0.0, 0.0005]
        self._ring.points = np.stack([ring[:-1], ring[1:]], axis=1).astype(np.float32)
        self._line.visible = True
        self._ring.visible = True

    def hide(self) -> None:
        self._line.visible = False
        self._ring.visible = False


class Trail:
    """A polyline through past tool positions; segments in the contact phase are coloured apart."""

    def __init__(self, scene: viser.SceneApi, name: str, free_color=GREY, contact_color=ORANGE,
                 thickness_m: float = 0.0025):
        self._line = scene.add_line_segments(name, points=_HIDDEN, colors=free_color,
                                             thickness=thickness_m, visible=False)
        self.free_color = np.array(free_color, dtype=np.uint8)
        self.contact_color = np.array(contact_color, dtype=np.uint8)

    def set(self, x: np.ndarray, contact: np.ndarray | None = None, max_points: int = 600,
            phases: np.ndarray | None = None) -> None:
        """Draw ``x`` (N, 3); ``contact`` (N,) bool marks the in-contact phase; ``phases`` (N,)
        int (a multi-phase task's, -1 out of contact) colours each phase apart
        (:data:`app.palette.PHASE_COLORS`)."""
        x = np.asarray(x, dtype=np.float32)
        if x.shape[0] < 2:
            self._line.visible = False
            return
        idx = np.unique(np.linspace(0, x.shape[0] - 1, min(max_points, x.shape[0])).astype(int))
        x = x[idx]
        segs = np.stack([x[:-1], x[1:]], axis=1)
        cols = np.broadcast_to(self.free_color, (segs.shape[0], 2, 3)).copy()
        if contact is not None:
            c = np.asarray(contact, dtype=bool)[idx]
            cols[c[1:]] = self.contact_color
        if phases is not None and len(phases) > int(idx[-1]):
            p = np.asarray(phases, dtype=int)[idx][1:]
            for j in np.unique(p[p >= 0]):
                cols[p == j] = PHASE_COLORS[int(j) % len(PHASE_COLORS)]
        self._line.points = segs
        self._line.colors = cols
        self._line.visible = True

    def set_many(self, xs, contacts, max_points_each: int = 200) -> None:
        """Several polylines at once: ``xs`` list of (N_i, 3), ``contacts`` list of (N_i,) bool."""
        segs, cols = [], []
        for x, c in zip(xs, contacts):
            x = np.asarray(x, dtype=np.float32)
            if x.shape[0] < 2:
                continue
            idx = np.unique(np.linspace(0, x.shape[0] - 1,
                                        min(max_points_each, x.shape[0])).astype(int))
            s = np.stack([x[idx][:-1], x[idx][1:]], axis=1)
            col = np.broadcast_to(self.free_color, (s.shape[0], 2, 3)).copy()
            if c is not None:
                col[np.asarray(c, dtype=bool)[idx][1:]] = self.contact_color
            segs.append(s)
            cols.append(col)
        if not segs:
            self._line.visible = False
            return
        self._line.points = np.concatenate(segs)
        self._line.colors = np.concatenate(cols)
        self._line.visible = True

    def hide(self) -> None:
        self._line.visible = False


class Ellipsoid:
    """A translucent ellipsoid: centre (3,), principal axes = columns of W (3, 3), half sizes (3,)."""

    def __init__(self, scene: viser.SceneApi, name: str, color=BLUE, opacity: float = 0.35):
        self._mesh = scene.add_icosphere(name, radius=1.0, color=color, opacity=opacity,
                                         subdivisions=3, visible=False, cast_shadow=False)

    def set(self, center: np.ndarray, W: np.ndarray, half_sizes: np.ndarray) -> None:
        self._mesh.position = np.asarray(center, dtype=float)
        self._mesh.wxyz = mat_to_quat_wxyz(right_handed(W))
        self._mesh.scale = tuple(float(max(h, 1e-4)) for h in half_sizes)
        self._mesh.visible = True

    def hide(self) -> None:
        self._mesh.visible = False


class Markers:
    """Coloured spheres at points (the map of replay outcomes)."""

    def __init__(self, scene: viser.SceneApi, name: str, point_size: float = 0.012):
        self._cloud = scene.add_point_cloud(name, points=np.zeros((1, 3), np.float32),
                                            colors=(0, 0, 0), point_size=point_size,
                                            point_shape="circle", visible=False)

    def set(self, points: np.ndarray, colors: np.ndarray) -> None:
        points = np.asarray(points, dtype=np.float32).reshape(-1, 3)
        if points.shape[0] == 0:
            self._cloud.visible = False
            return
        self._cloud.points = points
        self._cloud.colors = np.asarray(colors, dtype=np.uint8).reshape(-1, 3)
        self._cloud.visible = True

    def hide(self) -> None:
        self._cloud.visible = False

