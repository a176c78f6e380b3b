"""The scene registry: every assembly fixture with its published ground truth (world frame).

Each :class:`SceneInfo` says where the tool tip should end (``goal``, a point, or a segment
``goal ± goal_half_length · goal_axis`` for a groove whose bottom is a line), the direction the
teacher pushes (``expected_direction``, unit), how many compliant axes the learner should find
(``expected_compliant_axes``, for the teacher's ``direct`` style), the region of valid starts and,
for funnels and holes, the opening's rim (``opening_center``, ``opening_radius``).

``wall_angle_deg`` is the angle between a wall and the plane perpendicular to the expected
direction: by Eq. 13 the tool slides down a wall while tan(α) > μ (μ the static friction). The
default friction μ = 0.25 is a plastic/steel pen tip on aluminium (0.2-0.3); μ ≥ 1 sticks on 45°.

Scenes take parameters (``friction``, and ``tilt_deg`` for funnels): :func:`scene_info` gives the
ground truth for any parameters; :data:`SCENES` holds the defaults, sorted by name.

Every scene also takes ``fixture_offset`` (3,) [m]: the fixture stands that far from where it is
published (an error in the fixture's pose), and its goal, start region and opening move with it;
the table, the floor and the arm stay. The default, zero, leaves every scene exactly as published.

**Multi-phase tasks** (issue 21): a scene may be a sequence of compliant motions, each with its
own truth (:class:`PhaseTruth`: a name, the direction the teacher pushes along, its compliant
axes), in ``phases``; ``expected_direction`` and ``expected_compliant_axes`` are then the first
phase's and ``goal`` is where the last one ends. :attr:`SceneInfo.task_phases` gives every scene
its phases (one, from ``expected_direction``, for the single-phase ones); ``comply scenes --json``
lists them (``n_phases``, ``phases``). ``trough-notch`` is the first: slide down a trough's wall
(d = -z), then along its floor into a V-notch at its end (d = +x).

Beyond the paper, ``peg-in-hole`` needs the tool to turn as well: a cylindrical peg (``tool``
``"peg"``) that starts tilted by up to ``max_start_tilt_deg`` about a horizontal axis goes into a
chamfered hole of little clearance only if its orientation is compliant about the horizontal
axes (``rotational``; ``expected_rotational_compliant_axes`` = 2; ``rotational_axis``, the normal
of their plane, +z). Its goal is the peg's tip, the centre of its flat end, on the hole's floor.
``blade-in-slot`` needs the rotational axes themselves (docs/six_d.md): a flat blade (``"blade"``)
that starts tilted across its slot (``start_tilt_axis`` = +x, the slot's length) goes in only if
its wrist is compliant about that axis and stiff about the others
(``expected_rotational_compliant_axes`` = 1, ``rotational_axis`` +x).

``crested-valley`` (:mod:`scenes.crested_valley`) is the scene where the axis count matters: its
floor falls away both ways from a crest under the starts, so a tool free along the valley runs
out to a stop (``runout``, two points) instead of staying at the goal, and the teacher's hand
holds the tool along the valley (``teacher_holds``, the direction it keeps instead of following
the tool). Its friction is its own (0.1, :data:`scenes.crested_valley.FRICTION`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from learner.errors import ComplyError

from . import crested_valley
from .robot import BLADE_HALF_THICKNESS, BLADE_HALF_WIDTH, PEG_RADIUS, TIP_RADIUS

DEFAULT_FRICTION = 0.25
#: Where every fixture stands: its local origin in the world [m] (in front of the arm).
FIXTURE_ORIGIN = np.array([0.55, 0.0, 0.10])
#: A tip within this distance of the goal counts as arrived [m].
SUCCESS_TOLERANCE = 0.006
#: The largest fixture displacement a scene accepts [m] (the table is 0.36 × 0.50 m).
MAX_FIXTURE_OFFSET = 0.1


class SceneError(ComplyError):
    """An unknown scene or a bad scene parameter."""


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def rot_x(deg: float) -> np.ndarray:
    """Rotation (3, 3) about the world x axis by ``deg`` degrees."""
    a = np.deg2rad(deg)
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


@dataclass(frozen=True, eq=False)
class StartRegion:
    """Valid starts: points ``height`` above an entry plane through ``center`` (normal ``axis``,
    pointing out of the fixture) whose projection along the axis lies inside a disk of radius
    ``half_u`` (``shape="disk"``) or a rectangle ``half_u`` × ``half_v`` along ``u_dir`` and
    ``axis × u_dir`` (``shape="box"``). Invalid starts lie at the same heights but project outside
    ``outside_factor`` × the region (over the fixture's outer walls or the table)."""

    center: np.ndarray  # (3,) [m]
    axis: np.ndarray  # (3,) unit
    u_dir: np.ndarray  # (3,) unit, perpendicular to axis
    half_u: float  # [m]
    half_v: float  # [m] (box only)
    shape: str  # "disk" | "box"
    height: tuple[float, float] = (0.02, 0.05)  # [m] above the entry plane
    outside_factor: float = 1.5
    #: box: a valid start's |u| as a share of ``half_u`` (a trough's starts lie over its walls,
    #: not over its floor)
    u_range: tuple[float, float] = (0.3, 0.8)

    @property
    def v_dir(self) -> np.ndarray:
        return np.cross(self.axis, self.u_dir)

    def _plane_coords(self, p) -> tuple[float, float, float]:
        r = np.asarray(p, dtype=float) - self.center
        return float(r @ self.u_dir), float(r @ self.v_dir), float(r @ self.axis)

    def contains(self, p) -> bool:
        """True when ``p`` (3,) [m] projects into the region (any height above the plane)."""
        u, v, h = self._plane_coords(p)
        if h <= 0:
            return False
        if self.shape == "disk":
            return np.hypot(u, v) <= self.half_u
        return abs(u) <= self.half_u and abs(v) <= self.half_v

    def describe(self) -> dict[str, Any]:
        return {"shape": self.shape, "center": self.center.tolist(), "axis": self.axis.tolist(),
                "u_dir": self.u_dir.tolist(), "half_u": self.half_u, "half_v": self.half_v,
                "height": list(self.height)}

    def sample(self, rng: np.random.Generator, n: int = 1, valid: bool = True,
               side: int | None = None) -> np.ndarray:
        """``n`` starts (n, 3) [m]; ``valid=False`` gives starts outside the region. ``side``
        (+1/-1) restricts the sign of the u coordinate (the two sides of a valley)."""
        out = np.empty((n, 3))
        for i in range(n):
            h = rng.uniform(*self.height)
            if self.shape == "disk":
                if valid:
                    r = self.half_u * np.sqrt(rng.uniform(0.05, 0.8))
                else:
                    r = self.half_u * rng.uniform(self.outside_factor, self.outside_factor + 0.4)
                phi = rng.uniform(0, 2 * np.pi)
                u, v = r * np.cos(phi), r * np.sin(phi)
                if side is not None:
                    u = side * abs(u)
            else:
                s = side if side is not None else rng.choice((-1, 1))
                if valid:
                    u = s * self.half_u * rng.uniform(*self.u_range)
                else:
                    f = self.outside_factor
                    u = s * self.half_u * rng.uniform(f, f + 0.4)
                v = self.half_v * rng.uniform(-0.5, 0.5)
            out[i] = self.center + u * self.u_dir + v * self.v_dir + h * self.axis
        return out


@dataclass(frozen=True, eq=False)
class PhaseTruth:
    """One phase of a multi-phase task: its ``name``, the unit ``direction`` a good spec pushes
    along in it (the teacher's intent) and how many compliant axes it needs."""

    name: str
    direction: np.ndarray  # (3,) unit
    compliant_axes: int

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "direction": self.direction.tolist(),
                "compliant_axes": self.compliant_axes}


@dataclass(frozen=True, eq=False)
class SceneInfo:
    """Ground truth of one scene, world frame. See the module docstring."""

    name: str
    title: str
    kind: str  # fixture: "valley" | "funnel" | "groove" | "hole" | "peg_hole" | "crested_valley"
    #            | "trough_notch"
    goal: np.ndarray  # (3,) [m] tool-tip centre at the end
    expected_direction: np.ndarray  # (3,) unit
    expected_compliant_axes: int
    start_region: StartRegion
    wall_angle_deg: float
    friction: float = DEFAULT_FRICTION
    tilt_deg: float = 0.0
    opening_center: np.ndarray | None = None  # (3,) [m]
    opening_radius: float | None = None  # [m]
    goal_axis: np.ndarray | None = None  # (3,) unit, a line goal (groove bottoms)
    goal_half_length: float = 0.0  # [m]
    geometry: dict[str, float] = field(default_factory=dict)  # fixture dimensions [m]
    tolerance: float = SUCCESS_TOLERANCE  # [m]
    fixture_offset: np.ndarray = field(default_factory=lambda: np.zeros(3))  # (3,) [m]
    tool: str = "pen"  # the tool the arm holds (scenes.robot.TOOLS)
    rotational: bool = False  # the task needs rotational compliance
    expected_rotational_compliant_axes: int | None = None  # for the rotational ones
    max_start_tilt_deg: float = 0.0  # [deg] starts tilted up to this about a horizontal axis
    #: (3,) unit: the teacher's hand keeps its place along this direction instead of following
    #: the tool across its push (the crested valley: a person keeps the pen where it came down)
    teacher_holds: np.ndarray | None = None
    #: (n, 3) [m] where a tool left free along the fixture comes to rest (the crested valley's
    #: stops), away from the goal; a free ball dropped in ends at one of them
    runout: np.ndarray | None = None
    phases: tuple[PhaseTruth, ...] = ()  # a multi-phase task's phases, in order (module doc)

    @property
    def task_phases(self) -> tuple[PhaseTruth, ...]:
        """The task's phases in order: ``phases``, or the one phase of a single-phase scene."""
        if self.phases:
            return self.phases
        return (PhaseTruth(self.title, self.expected_direction, self.expected_compliant_axes),)
    #: (3,) unit: the starts tilt about this horizontal axis only (None: about any)
    start_tilt_axis: np.ndarray | None = None
    #: (3,) unit: the rotational compliant axis (one axis), or the normal of the plane of the
    #: two (two axes); None for scenes that are not rotational
    rotational_axis: np.ndarray | None = None

    @property
    def params(self) -> dict[str, float]:
        p = {"friction": self.friction}
        if self.kind == "funnel":
            p["tilt_deg"] = self.tilt_deg
        return p

    def goal_distance(self, p) -> float:
        """Distance [m] from ``p`` (3,) to the goal point, or to the goal segment."""
        r = np.asarray(p, dtype=float) - self.goal
        if self.goal_axis is not None:
            s = np.clip(r @ self.goal_axis, -self.goal_half_length, self.goal_half_length)
            r = r - s * self.goal_axis
        return float(np.linalg.norm(r))

    def sample_starts(self, rng, n=1, valid=True, side=None) -> np.ndarray:
        return self.start_region.sample(rng, n, valid, side)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (``comply scenes --json``)."""
        d: dict[str, Any] = {
            "name": self.name, "title": self.title,
            "goal": self.goal.tolist(),
            "expected_direction": self.expected_direction.tolist(),
            "expected_compliant_axes": self.expected_compliant_axes,
            "wall_angle_deg": self.wall_angle_deg, "friction": self.friction,
            "params": self.params, "tolerance": self.tolerance,
            "start_region": self.start_region.describe(),
        }
        if self.opening_center is not None:
            d["opening_center"] = self.opening_center.tolist()
            d["opening_radius"] = self.opening_radius
        if self.goal_axis is not None:
            d["goal_axis"] = self.goal_axis.tolist()
            d["goal_half_length"] = self.goal_half_length
        if self.fixture_offset.any():
            d["fixture_offset"] = self.fixture_offset.tolist()
        if self.teacher_holds is not None:
            d["teacher_holds"] = self.teacher_holds.tolist()
        if self.runout is not None:
            d["runout"] = self.runout.tolist()
        d["tool"] = self.tool
        d["rotational"] = self.rotational
        d["n_phases"] = len(self.task_phases)
        d["phases"] = [p.to_dict() for p in self.task_phases]
        if self.rotational:
            d["expected_rotational_compliant_axes"] = self.expected_rotational_compliant_axes
            d["max_start_tilt_deg"] = self.max_start_tilt_deg
            d["rotational_axis"] = self.rotational_axis.tolist()
            d["start_tilt_axis"] = (None if self.start_tilt_axis is None
                                    else self.start_tilt_axis.tolist())
        return d


# ---- geometry of each fixture (local frame: origin on the table, z up) ----------------------
VALLEY = dict(half_width=0.07, length=0.30, base=0.01)  # 45° plates, bottom line along y
FUNNEL = dict(rim_radius=0.06, bottom_radius=0.006, base=0.01, half_angle_deg=45.0)
GROOVE = dict(half_width=0.035, wall_angle_deg=60.0, length=0.24, base=0.01)  # V along x
HOLE = dict(chamfer_radius=0.03, hole_radius=0.003, hole_depth=0.015, base=0.01)
#: The peg's hole: 0.6 mm of diametral clearance around the 10 mm peg (docs/six_d.md), a 45°
#: chamfer out to 15 mm, 20 mm deep.
PEG_HOLE = dict(chamfer_radius=0.015, hole_radius=PEG_RADIUS + 0.0003, hole_depth=0.020,
                base=0.01)
#: The peg counts as in when its tip is within this of the hole's floor centre [m].
PEG_TOLERANCE = 0.003
#: A trough along x whose flat floor leads into a V-notch (a V of vertical walls): walls rise
#: from |y| = ``half_width`` at ``wall_angle_deg`` up to ``wall_height`` over ``length`` before the
#: mouth at local x = ``mouth_x``; beyond it the notch, its mouth ``notch_half_width`` wide each
#: side (wider than the floor: a tool that rode a little up a wall still meets the notch's walls,
#: not the block beside it), its walls at ``notch_wall_angle_deg`` from its axis +x, meeting in
#: the apex, ``notch_height`` tall (below the pen's shaft: only its ball touches them). A tool
#: pushed down slides down a wall onto the floor (phase 1); pushed along +x it travels the
#: floor, meets a wall of the notch and slides along it into the apex (phase 2). The walls lean
#: 30° from the push they guide (60° from it, the notch's), not 45° as the valley's: the force a
#: wall returns tilts from the push by the wall's lean less the friction angle (31° at 45°, 16°
#: at 30° with μ = 0.25), and an uneven number of demonstrations from the two sides tilts d by
#: that share (docs/scenes.md).
TROUGH_NOTCH = dict(half_width=0.035, wall_angle_deg=30.0, wall_height=0.03, length=0.14,
                    mouth_x=0.03, notch_half_width=0.047, notch_wall_angle_deg=60.0,
                    notch_height=0.009, base=0.01)
#: The blade's slot (docs/six_d.md, scenes.fixtures.build_slot): 0.6 mm wider and longer than the
#: 60 × 6 mm blade, 20 mm deep; above it 23° ramps rising 4 mm at both ends, a channel as narrow
#: as the slot 8 mm higher, and a funnel chamfered at 45° by 8 mm.
SLOT = dict(half_x=BLADE_HALF_WIDTH + 0.0003, half_y=BLADE_HALF_THICKNESS + 0.0003,
            depth=0.020, ramp_deg=23.0, ramp_h=0.004, channel_h=0.008, chamfer=0.008,
            base=0.01)


def _valley(name: str, friction: float, **_) -> SceneInfo:
    g = VALLEY
    apex = FIXTURE_ORIGIN + [0, 0, g["base"]]
    goal = apex + [0, 0, TIP_RADIUS * np.sqrt(2.0)]  # a ball in a 90° V
    top = apex + [0, 0, g["half_width"]]
    region = StartRegion(top, np.array([0, 0, 1.0]), np.array([1.0, 0, 0]),
                         g["half_width"] - 0.01, g["length"] / 2 - 0.04, "box")
    return SceneInfo(name, "Valley: two plates at 45°", "valley", goal, np.array([0, 0, -1.0]), 1,
                     region, 45.0, friction, goal_axis=np.array([0, 1.0, 0]),
                     goal_half_length=g["length"] / 2 - 0.02, geometry=dict(g))


def _funnel(name: str, friction: float, tilt_deg: float = 0.0, **_) -> SceneInfo:
    g = FUNNEL
    R = rot_x(tilt_deg)
    floor = FIXTURE_ORIGIN + [0, 0, g["base"]]
    goal = floor + R @ [0, 0, TIP_RADIUS]
    height = (g["rim_radius"] - g["bottom_radius"]) / np.tan(np.deg2rad(g["half_angle_deg"]))
    axis = R @ [0, 0, 1.0]
    rim = floor + height * axis
    region = StartRegion(rim, axis, R @ [1.0, 0, 0], g["rim_radius"] - 0.012, 0.0, "disk")
    title = "Funnel, upward" if tilt_deg == 0 else f"Funnel tilted {tilt_deg:g}° sideways"
    return SceneInfo(name, title, "funnel", goal, -axis, 2, region,
                     90.0 - g["half_angle_deg"], friction, tilt_deg, rim, g["rim_radius"],
                     geometry=dict(g, height=height))


def _groove(name: str, friction: float, **_) -> SceneInfo:
    g = GROOVE
    a = np.deg2rad(g["wall_angle_deg"])
    apex = FIXTURE_ORIGIN + [0, 0, g["base"]]
    goal = apex + [0, 0, TIP_RADIUS / np.cos(a)]  # a ball in a V of walls at a to horizontal
    top = apex + [0, 0, g["half_width"] * np.tan(a)]
    region = StartRegion(top, np.array([0, 0, 1.0]), np.array([0, 1.0, 0]),
                         g["half_width"] - 0.008, g["length"] / 2 - 0.05, "box")
    return SceneInfo(name, "V-groove along x, 60° walls (one compliant axis)", "groove", goal,
                     np.array([0, 0, -1.0]), 1, region, g["wall_angle_deg"], friction,
                     goal_axis=np.array([1.0, 0, 0]), goal_half_length=g["length"] / 2 - 0.03,
                     geometry=dict(g))


def _hole(name: str, friction: float, **_) -> SceneInfo:
    g = HOLE
    edge = FIXTURE_ORIGIN + [0, 0, g["base"] + g["hole_depth"]]  # where chamfer meets hole
    # the ball (radius > hole radius) seats on the hole's edge circle
    goal = edge + [0, 0, np.sqrt(TIP_RADIUS**2 - g["hole_radius"] ** 2)]
    rim = edge + [0, 0, g["chamfer_radius"] - g["hole_radius"]]
    region = StartRegion(rim, np.array([0, 0, 1.0]), np.array([1.0, 0, 0]),
                         g["chamfer_radius"] - 0.008, 0.0, "disk")
    return SceneInfo(name, "Chamfered hole: the ball tip seats in a 6 mm hole", "hole", goal,
                     np.array([0, 0, -1.0]), 2, region, 45.0, friction, opening_center=rim,
                     opening_radius=g["chamfer_radius"], geometry=dict(g))


def _peg_hole(name: str, friction: float, **_) -> SceneInfo:
    g = PEG_HOLE
    floor = FIXTURE_ORIGIN + [0, 0, g["base"]]  # the goal: the peg's flat end on the floor
    rim = floor + [0, 0, g["hole_depth"] + g["chamfer_radius"] - g["hole_radius"]]
    # starts from which the peg lands on the chamfer, not on the flat top around it, even when
    # pushed 6-8° off the axis: 4 mm off the axis at most, 10-25 mm above the rim (a drift of
    # up to 3.5 mm on the way down leaves the peg's edge within 12.5 of the chamfer's 15 mm)
    # (invalid starts: 22-24 mm off the axis, the whole peg over the flat top beyond the chamfer)
    region = StartRegion(rim, np.array([0, 0, 1.0]), np.array([1.0, 0, 0]), 0.004, 0.0, "disk",
                         height=(0.01, 0.025), outside_factor=5.5)
    return SceneInfo(name, "Peg in a chamfered hole: a 10 mm peg, 0.6 mm of clearance, tilted "
                     "starts", "peg_hole", floor, np.array([0, 0, -1.0]), 2, region, 45.0,
                     friction, opening_center=rim, opening_radius=g["chamfer_radius"],
                     geometry=dict(g, peg_radius=PEG_RADIUS), tolerance=PEG_TOLERANCE,
                     tool="peg", rotational=True, expected_rotational_compliant_axes=2,
                     max_start_tilt_deg=15.0, rotational_axis=np.array([0, 0, 1.0]))


def _slot(name: str, friction: float, **_) -> SceneInfo:
    g = SLOT
    floor = FIXTURE_ORIGIN + [0, 0, g["base"]]
    rim = floor + [0, 0, g["depth"] + g["ramp_h"] + g["channel_h"] + g["chamfer"]]
    # starts over the funnel: 4-11 mm off the slot's middle along it (x, either end: the blade's
    # end over a ramp), within ±3 mm across it (y), 10-25 mm above the rim (invalid: 84-90 mm
    # along it, the blade's near end over the flat top)
    region = StartRegion(rim, np.array([0, 0, 1.0]), np.array([1.0, 0, 0]), 0.014, 0.006,
                         "box", height=(0.01, 0.025), outside_factor=6.0)
    half_length = g["half_x"] + g["ramp_h"] / np.tan(np.deg2rad(g["ramp_deg"])) + g["chamfer"]
    return SceneInfo(name, "Blade in a slot: a 60 × 6 mm blade, a channel and ramps over a slot "
                     "0.6 mm wider, tilted across it", "slot", floor, np.array([0, 0, -1.0]), 2,
                     region, g["ramp_deg"], friction, opening_center=rim,
                     opening_radius=half_length,
                     geometry=dict(g, blade_half_width=BLADE_HALF_WIDTH,
                                   blade_half_thickness=BLADE_HALF_THICKNESS),
                     tolerance=PEG_TOLERANCE, tool="blade", rotational=True,
                     expected_rotational_compliant_axes=1, max_start_tilt_deg=15.0,
                     start_tilt_axis=np.array([1.0, 0, 0]),
                     rotational_axis=np.array([1.0, 0, 0]))


def _crested_valley(name: str, friction: float, **_) -> SceneInfo:
    g = crested_valley.geometry()
    origin = FIXTURE_ORIGIN + [0, 0, g["base"]]
    goal = origin + [0, 0, crested_valley.goal_height(g)]
    top = origin + [0, 0, g["top"]]  # the walls' top edges, over the crest
    region = StartRegion(top, np.array([0, 0, 1.0]), np.array([1.0, 0, 0]),
                         g["half_width"] - 0.01, g["region_half_v"], "box")
    return SceneInfo(name, f"Crested valley: {g['wall_angle_deg']:g}° walls on a floor falling "
                     f"{g['slope_deg']:g}° both ways from a crest (one compliant axis, not two)",
                     "crested_valley", goal, np.array([0, 0, -1.0]), 1, region,
                     g["wall_angle_deg"], friction, goal_axis=np.array([0, 1.0, 0]),
                     goal_half_length=g["goal_half_length"], geometry=g,
                     teacher_holds=np.array([0, 1.0, 0]),
                     runout=origin + crested_valley.runouts(g))


def _trough_notch(name: str, friction: float, **_) -> SceneInfo:
    g = TROUGH_NOTCH
    w, h, wn = g["half_width"], g["wall_height"], g["notch_half_width"]
    run = h / np.tan(np.deg2rad(g["wall_angle_deg"]))  # a wall's width across the trough
    psi = np.deg2rad(g["notch_wall_angle_deg"])
    origin = FIXTURE_ORIGIN + [g["mouth_x"], 0, g["base"]]  # the mouth's centre on the floor
    apex = wn / np.tan(psi)  # past the mouth
    goal = origin + [apex - TIP_RADIUS / np.sin(psi), 0.0, TIP_RADIUS]  # the ball in the notch
    x_c = -0.035  # starts over the walls, 25-45 mm before the mouth
    top = origin + [x_c, 0.0, h]
    region = StartRegion(top, np.array([0, 0, 1.0]), np.array([0, 1.0, 0]), w + run, 0.04, "box",
                         u_range=((w + 0.012) / (w + run), (w + run - 0.008) / (w + run)))
    phases = (PhaseTruth("slide down the wall", np.array([0, 0, -1.0]), 2),
              PhaseTruth("slide along into the notch", np.array([1.0, 0, 0]), 1))
    return SceneInfo(name, "Trough into a V-notch: slide down, then along (2 phases)",
                     "trough_notch", goal, phases[0].direction, phases[0].compliant_axes, region,
                     g["wall_angle_deg"], friction, geometry=dict(g), phases=phases)


_BUILDERS = {
    "blade-in-slot": (_slot, {}),
    "chamfered-hole": (_hole, {}),
    "crested-valley": (_crested_valley, {"friction": crested_valley.FRICTION}),
    "funnel": (_funnel, {"tilt_deg": 0.0}),
    "funnel-tilted": (_funnel, {"tilt_deg": 19.0}),
    "groove": (_groove, {}),
    "peg-in-hole": (_peg_hole, {}),
    "trough-notch": (_trough_notch, {}),
    "valley": (_valley, {}),
}


def scene_info(name: str, friction: float | None = None, tilt_deg: float | None = None,
               fixture_offset=None) -> SceneInfo:
    """Ground truth of scene ``name`` with parameters (None: the scene's default; no offset)."""
    if name not in _BUILDERS:
        raise SceneError(f"unknown scene {name!r}; expected one of {', '.join(sorted(_BUILDERS))}")
    builder, defaults = _BUILDERS[name]
    kwargs = dict(defaults)
    default_mu = kwargs.pop("friction", DEFAULT_FRICTION)  # a scene may have its own
    mu = default_mu if friction is None else float(friction)
    if not 0.0 <= mu <= 2.0 or not np.isfinite(mu):
        raise SceneError(f"friction: expected a coefficient in [0, 2], got {friction!r}")
    if tilt_deg is not None:
        if "tilt_deg" not in defaults:
            raise SceneError(f"scene {name!r} takes no tilt_deg (only funnels tilt)")
        if not -40.0 <= float(tilt_deg) <= 40.0:
            raise SceneError(f"tilt_deg: expected -40..40 degrees, got {tilt_deg!r}")
        kwargs["tilt_deg"] = float(tilt_deg)
    info = builder(name, mu, **kwargs)
    return info if fixture_offset is None else displaced(info, fixture_offset)


def displaced(info: SceneInfo, fixture_offset) -> SceneInfo:
    """``info`` with its fixture moved by ``fixture_offset`` (3,) [m] from where it is published:
    the goal, the start region and the opening move with it."""
    try:
        o = np.asarray(fixture_offset, dtype=float)
    except (TypeError, ValueError):
        o = np.full(1, np.nan)
    if o.shape != (3,) or not np.isfinite(o).all() or np.linalg.norm(o) > MAX_FIXTURE_OFFSET:
        raise SceneError(f"fixture_offset: expected three finite numbers [m] within "
                         f"{MAX_FIXTURE_OFFSET} m of the published pose, got {fixture_offset!r}")
    if not o.any():
        return info
    region = dataclasses.replace(info.start_region, center=info.start_region.center + o)
    return dataclasses.replace(
        info, goal=info.goal + o, start_region=region, fixture_offset=info.fixture_offset + o,
        opening_center=None if info.opening_center is None else info.opening_center + o,
        runout=None if info.runout is None else info.runout + o)


#: Default ground truth of every scene, sorted by name.
SCENES: dict[str, SceneInfo] = {name: scene_info(name) for name in sorted(_BUILDERS)}


def with_params(info: SceneInfo, **params) -> SceneInfo:
    """``info`` rebuilt with other parameters (``friction``, ``tilt_deg``, ``fixture_offset``)."""
    return scene_info(info.name, params.get("friction", info.friction),
                      params.get("tilt_deg", info.tilt_deg if info.kind == "funnel" else None),
                      params.get("fixture_offset", info.fixture_offset))


__all__ = ["SCENES", "SceneInfo", "StartRegion", "PhaseTruth", "SceneError", "scene_info",
           "with_params", "displaced", "DEFAULT_FRICTION", "SUCCESS_TOLERANCE", "MAX_FIXTURE_OFFSET"]
