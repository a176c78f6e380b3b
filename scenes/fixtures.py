"""Assembly fixtures built from convex pieces (MuJoCo collides a mesh as its convex hull).

Every fixture is a static body whose local origin is the floor of the fixture (the funnel's floor,
the valley's apex line, the groove's and the hole's bottom) and whose local z axis points out of it;
the body stands at ``FIXTURE_ORIGIN + base`` (+ the scene's ``fixture_offset``) and is tilted by ``rot_x(tilt_deg)`` for funnels.

Walls of revolution are rings of thin boxes (:func:`add_ring`): box *i* lies on the tangent plane
of the cone at azimuth *i*, solid on the outside of that plane. The hollow inside is then exactly
the intersection of the inner half-spaces, an n-sided pyramid, whatever the boxes' overlap, so
boxes made a little wider than the circumscribed polygon leave no gap and never intrude.
"""

from __future__ import annotations

import mujoco
import numpy as np

from .frames import mat_to_quat_wxyz
from . import crested_valley
from .registry import FIXTURE_ORIGIN, SceneInfo, rot_x
from .robot import FIXTURE_CONAFFINITY, FIXTURE_CONTYPE

WALL = 0.004  # [m] wall thickness
RING_SEGMENTS = 24
ALUMINIUM = (0.78, 0.80, 0.84, 1.0)
TABLE = (0.55, 0.42, 0.30, 1.0)


def _box(body, name: str, center, R, half_sizes, friction: float, rgba=ALUMINIUM) -> None:
    body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=list(map(float, center)),
                  quat=list(mat_to_quat_wxyz(R)), size=list(map(float, half_sizes)),
                  friction=[friction, 0.005, 0.0001], rgba=rgba, contype=FIXTURE_CONTYPE,
                  conaffinity=FIXTURE_CONAFFINITY, group=0)


def _panel(body, name, p0, p1, width_dir, half_width, friction, extend=(0.0, 0.0)) -> None:
    """A thin box whose inner face spans the segment p0 -> p1 (local, (3,)) and ``±half_width``
    along ``width_dir``; the solid lies on the side ``cross(width_dir, p1 - p0)``."""
    p0, p1, w = (np.asarray(a, dtype=float) for a in (p0, p1, width_dir))
    t = p1 - p0
    L = np.linalg.norm(t)
    t /= L
    n_out = np.cross(w, t)
    p0 = p0 - extend[0] * t
    L = L + extend[0] + extend[1]
    center = p0 + 0.5 * L * t + 0.5 * WALL * n_out
    R = np.column_stack([w, t, n_out])
    _box(body, name, center, R, (half_width, 0.5 * L, 0.5 * WALL), friction)


def add_ring(body, prefix: str, r0: float, z0: float, r1: float, z1: float, friction: float,
             n: int = RING_SEGMENTS, extend=(0.0, 0.0)) -> None:
    """A wall of revolution from radius ``r0`` at height ``z0`` to ``r1`` at ``z1`` [m]."""
    half_width = 1.04 * max(r0, r1) * np.tan(np.pi / n)
    for i in range(n):
        phi = 2 * np.pi * i / n
        radial = np.array([np.cos(phi), np.sin(phi), 0.0])
        tangent = np.array([-np.sin(phi), np.cos(phi), 0.0])
        p0 = r0 * radial + [0, 0, z0]
        p1 = r1 * radial + [0, 0, z1]
        # width along +tangent makes cross(width, p1 - p0) point away from the axis/downward
        _panel(body, f"{prefix}{i}", p0, p1, tangent, half_width, friction, extend)


def _slab(body, name: str, half_x: float, half_y: float, thickness: float, friction: float) -> None:
    _box(body, name, (0, 0, -thickness / 2), np.eye(3), (half_x, half_y, thickness / 2), friction)


def build_valley(body, g, friction):
    """Two plates at 45° meeting in a line along y at the local origin."""
    hw, half_len = g["half_width"], g["length"] / 2
    for sign, name in ((1, "valley_plate_pos"), (-1, "valley_plate_neg")):
        p0, p1 = np.zeros(3), np.array([sign * hw, 0, hw])
        w = np.array([0, sign * 1.0, 0])  # solid below the plate
        _panel(body, name, p0, p1, w, half_len, friction, extend=(0.006, 0.0))
    _slab(body, "valley_base", hw + 0.02, half_len, g["base"], friction)


def build_funnel(body, g, friction):
    """A 45° cone from the floor (radius ``bottom_radius``) up to the rim, on a floor disk."""
    height = (g["rim_radius"] - g["bottom_radius"]) / np.tan(np.deg2rad(g["half_angle_deg"]))
    add_ring(body, "funnel_wall", g["bottom_radius"], 0.0, g["rim_radius"], height, friction,
             extend=(0.004, 0.0))
    _slab(body, "funnel_floor", g["rim_radius"] + 0.01, g["rim_radius"] + 0.01, g["base"],
          friction)


def build_groove(body, g, friction):
    """A V-groove along x: two plates at ``wall_angle_deg`` to the horizontal."""
    hw, half_len = g["half_width"], g["length"] / 2
    top = hw * np.tan(np.deg2rad(g["wall_angle_deg"]))
    for sign, s in ((1, "pos"), (-1, "neg")):
        w = np.array([-sign * 1.0, 0, 0])  # width along x; solid below the plate
        _panel(body, f"groove_wall_{s}", [0, 0, 0], [0, sign * hw, top], w, half_len, friction,
               extend=(0.006, 0.0))
        _panel(body, f"groove_top_{s}", [0, sign * hw, top], [0, sign * (hw + 0.03), top], w,
               half_len, friction)
    _slab(body, "groove_base", half_len, hw + 0.03, g["base"], friction)


def build_hole(body, g, friction):
    """A cylindrical hole (narrower than the ball tip) with a 45° chamfer and a flat top."""
    rh, rc, depth = g["hole_radius"], g["chamfer_radius"], g["hole_depth"]
    top = depth + rc - rh
    add_ring(body, "hole_wall", rh, 0.0, rh, depth, friction, extend=(0.004, 0.0))
    add_ring(body, "hole_chamfer", rh, depth, rc, top, friction)
    add_ring(body, "hole_top", rc, top, rc + 0.03, top, friction)
    _slab(body, "hole_floor", rc + 0.03, rc + 0.03, g["base"], friction)


def build_peg_hole(body, g, friction):
    """The peg's hole: :func:`build_hole`'s rings at the peg's sizes (a cylindrical hole with a
    45° chamfer, a flat top and a floor); the walls are 24 flat strips, so the hole is a 24-gon
    whose flats lie at ``hole_radius`` (its corners 0.9 % further out)."""
    build_hole(body, g, friction)


def _face(body, name: str, corner, a, b, thickness: float, friction: float) -> None:
    """A box whose face is the rectangle ``corner + α a + β b`` (α, β in [0, 1]; ``a`` ⟂
    ``b``, local (3,) each) and whose solid lies on the side ``cross(a, b)`` of it."""
    corner, a, b = (np.asarray(v, dtype=float) for v in (corner, a, b))
    la, lb = np.linalg.norm(a), np.linalg.norm(b)
    n = np.cross(a, b) / (la * lb)
    R = np.column_stack([a / la, b / lb, n])
    _box(body, name, corner + 0.5 * a + 0.5 * b + 0.5 * thickness * n, R,
         (0.5 * la, 0.5 * lb, 0.5 * thickness), friction)


NOTCH_STEP = 0.002  # [m] the notch's upper walls stand back this far from its lower walls
NOTCH_UPPER = 0.035  # [m] their height


def build_trough_notch(body, g, friction):
    """A trough along x into a V-notch (:data:`scenes.registry.TROUGH_NOTCH`): the floor strip
    |y| < w, walls rising from its edges at ``wall_angle_deg`` up to the mouth at x =
    ``mouth_x``; beyond it a flat floor and a V of vertical walls at ``notch_wall_angle_deg``
    from +x, ``notch_height`` tall (the ball's, below the shaft), with :data:`NOTCH_UPPER` of wall
    set back :data:`NOTCH_STEP` above them; the block beside and behind the notch
    ``notch_height`` tall."""
    w, h, hn, m = g["half_width"], g["wall_height"], g["notch_height"], g["mouth_x"]
    wn, psi = g["notch_half_width"], np.deg2rad(g["notch_wall_angle_deg"])
    run = h / np.tan(np.deg2rad(g["wall_angle_deg"]))
    apex = wn / np.tan(psi)  # the apex's x past the mouth
    along = np.array([g["length"], 0.0, 0.0])
    foot0 = np.array([m - g["length"], 0.0, 0.0])
    for sign, s in ((1, "pos"), (-1, "neg")):
        up = np.array([0.0, sign * run, h])  # up the wall, away from the floor
        a, b = (along, up) if sign < 0 else (up, along)  # solid below the wall
        _face(body, f"trough_wall_{s}", foot0 + [0, sign * w, 0], a, b, WALL, friction)
        # the front of the block beside the notch: a face at the mouth for |y| >= wn, hn tall
        side = 0.5 * (w + run + 0.02 - wn)
        _box(body, f"notch_block_{s}", (m + 0.03, sign * (wn + side), 0.5 * hn - 0.005),
             np.eye(3), (0.03, side, 0.5 * hn + 0.005), friction)
        # a vertical wall of the V from the mouth's corner (m, ±wn) to the apex (m + apex, 0),
        # and above it the same wall set back NOTCH_STEP (the pen's shaft, 1 mm wider than its
        # ball, never touches it; a tool lifted off the floor is still guided)
        t2 = np.array([apex, -sign * wn, 0.0])
        back = np.array([NOTCH_STEP / np.sin(psi), 0.0, 0.0])  # along x: the V's offset
        for part, z0, zh in (("", -0.005, hn + 0.005), ("_upper", hn, NOTCH_UPPER)):
            z = np.array([0.0, 0.0, zh])
            a, b = (z, t2) if sign > 0 else (t2, z)
            corner = np.array([m, sign * wn, z0]) + (back if part else 0.0)
            _face(body, f"notch_wall_{s}{part}", corner, a, b, 0.03, friction)
    _box(body, "notch_back", (m + apex + 0.015, 0, 0.5 * hn - 0.005), np.eye(3),
         (0.015, wn, 0.5 * hn + 0.005), friction)
    _face(body, "trough_floor", foot0 + [0, -w - 0.004, 0], [0, 2 * w + 0.008, 0],
          along + [0.002, 0, 0], 0.01, friction)
    _box(body, "notch_floor", (m + 0.5 * (apex + 0.03), 0, -0.005), np.eye(3),
         (0.5 * (apex + 0.03), wn + 0.01, 0.005), friction)
    _slab(body, "trough_base", 0.12, w + run + 0.02, g["base"], friction)


def build_crested_valley(body, g, friction):
    """The crested valley (:mod:`scenes.crested_valley`): two walls along y with flat tops
    beyond, four floor panels (each half of each slope holds the floor's bottom line from the
    crest to a stop), a stop across each end and a base slab. The floor's panels meet exactly at
    the crest and reach under the walls, the walls reach below the floor and the panels into the
    stops, so the boxes overlap where they meet and leave no gap."""
    hw, reach, top = g["half_width"], g["reach"], g["top"]
    for sign, s in ((1, "pos"), (-1, "neg")):
        w = np.array([0.0, sign, 0.0])  # solid below and outside the wall
        _panel(body, f"crest_wall_{s}", [0, 0, 0], [sign * hw, 0, top], w, reach, friction,
               extend=(0.006, 0.0))
        _panel(body, f"crest_top_{s}", [sign * hw, 0, top], [sign * (hw + 0.03), 0, top], w,
               reach, friction)
    crest = np.array([0.0, 0.0, g["crest_height"]])
    for side, s in ((1, "pos"), (-1, "neg")):
        line = crested_valley.floor_line(g, side)
        half = 0.5 * reach / line[1] * side + 0.001  # the crest to just inside the stop
        middle = crest + half * line
        for across, a in ((1, "pos"), (-1, "neg")):
            up = crested_valley.floor_half(g, side, across)
            w = line if np.cross(line, up)[2] < 0 else -line  # solid below the floor
            _panel(body, f"crest_floor_{s}_{a}", middle, middle + 0.035 * up, w, half,
                   friction, extend=(0.002, 0.0))
        _box(body, f"crest_stop_{s}", (0, side * (reach + WALL), 0.5 * (top - g["base"])),
             np.eye(3), (hw + 0.03, WALL, 0.5 * (top + g["base"])), friction)
    _box(body, "crest_base", (0, 0, -0.5 * g["base"]), np.eye(3),
         (hw + 0.03, reach + 2 * WALL, 0.5 * g["base"]), friction)


def build_slot(body, g, friction):
    """The blade's slot, from the floor up (docs/six_d.md has the drawing):

    - the **slot**, ``2 half_x`` × ``2 half_y`` [m], ``depth`` deep, square-edged;
    - at each of its ends a **ramp** rising outward at ``ramp_deg`` from the slot's edge by
      ``ramp_h``: the floor of a
    - **channel** as narrow as the slot (``2 half_y``) and as long as the slot and the ramps,
      its side walls ``channel_h`` above the ramps' tops;
    - a rectangular **funnel**, all four sides chamfered at 45° out by ``chamfer``, on the
      channel; a flat top around it.

    Each wall, ramp and chamfer is a thin box on its plane, solid on the side away from the
    hollow (as :func:`add_ring`'s strips)."""
    hx, hy, depth, c = g["half_x"], g["half_y"], g["depth"], g["chamfer"]
    run = g["ramp_h"] / np.tan(np.deg2rad(g["ramp_deg"]))  # the ramps' horizontal length
    lx = hx + run  # the channel's half length
    z_ramp, z_ch = depth + g["ramp_h"], depth + g["ramp_h"] + g["channel_h"]
    top = z_ch + c
    up = np.array([0, 0, 1.0])
    for sign, s in ((1.0, "p"), (-1.0, "n")):
        ex, ey = np.array([sign, 0, 0]), np.array([0, sign, 0])
        wx, wy = np.cross(up, ex), np.cross(up, ey)  # solid away from the hollow
        _panel(body, f"slot_side_{s}y", hy * ey, hy * ey + z_ch * up, wy, lx + WALL, friction,
               extend=(0.004, 0.0))  # the slot's and the channel's long side, one plane
        _panel(body, f"slot_end_{s}x", hx * ex, hx * ex + depth * up, wx, hy + WALL, friction,
               extend=(0.004, 0.0))
        _panel(body, f"slot_ramp_{s}x", hx * ex + depth * up, lx * ex + z_ramp * up, wx,
               hy + WALL, friction)
        _panel(body, f"slot_channel_end_{s}x", lx * ex + z_ramp * up, lx * ex + z_ch * up, wx,
               hy + WALL, friction, extend=(0.002, 0.0))
        _panel(body, f"slot_chamfer_{s}y", hy * ey + z_ch * up, (hy + c) * ey + top * up, wy,
               lx + c + WALL, friction)
        _panel(body, f"slot_chamfer_{s}x", lx * ex + z_ch * up, (lx + c) * ex + top * up, wx,
               hy + c + WALL, friction)
    margin = 0.03  # the flat top's width around the funnel
    ox, oy = lx + c, hy + c
    for name, (cx, cy, sx, sy) in {
            "py": (0, oy + margin / 2, ox + margin, margin / 2),
            "ny": (0, -(oy + margin / 2), ox + margin, margin / 2),
            "px": (ox + margin / 2, 0, margin / 2, oy),
            "nx": (-(ox + margin / 2), 0, margin / 2, oy)}.items():
        _box(body, f"slot_top_{name}", (cx, cy, top - WALL / 2), np.eye(3),
             (sx, sy, WALL / 2), friction)
    _slab(body, "slot_floor", ox + margin, oy + margin, g["base"], friction)


_KINDS = {"valley": build_valley, "funnel": build_funnel, "groove": build_groove,
          "hole": build_hole, "peg_hole": build_peg_hole,
          "crested_valley": build_crested_valley, "trough_notch": build_trough_notch,
          "slot": build_slot}


def add_fixture(spec: mujoco.MjSpec, info: SceneInfo) -> None:
    """Add the table and ``info``'s fixture (static, world frame as published) to ``spec``."""
    g = info.geometry
    table_top = FIXTURE_ORIGIN[2]
    table = spec.worldbody.add_body(name="table", pos=[FIXTURE_ORIGIN[0], 0, table_top / 2])
    table.add_geom(name="table_top", type=mujoco.mjtGeom.mjGEOM_BOX,
                   size=[0.18, 0.25, table_top / 2 - 0.001], rgba=TABLE,
                   friction=[info.friction, 0.005, 0.0001],
                   contype=FIXTURE_CONTYPE, conaffinity=FIXTURE_CONAFFINITY)
    pos = FIXTURE_ORIGIN + info.fixture_offset + [0, 0, g["base"]]  # the table stays
    body = spec.worldbody.add_body(name="fixture", pos=list(pos),
                                   quat=list(mat_to_quat_wxyz(rot_x(info.tilt_deg))))
    _KINDS[info.kind](body, g, info.friction)


def add_floor_and_light(spec: mujoco.MjSpec, friction: float = 0.25) -> None:
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2, 2, 0.1],
                            rgba=(0.3, 0.32, 0.35, 1), friction=[friction, 0.005, 0.0001],
                            contype=FIXTURE_CONTYPE,
                            conaffinity=FIXTURE_CONAFFINITY)
    spec.worldbody.add_light(name="sun", pos=[0.5, -0.5, 2.0], dir=[0, 0.3, -1])
