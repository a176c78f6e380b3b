"""What every teacher's hand shares: where it starts, how it tilts its aim, what it feels.

Both teachers (:mod:`scenes.teacher`, the scripted one, and :mod:`scenes.human_teacher`, the
human-like one) hold the tool through the teaching spring (:mod:`scenes.teaching`) and use these:
a start over the scene's opening, an aim tilted from the fixture's axis, the touch felt through the
tared wrist sensor, and the time constant with which the hand follows the tool across its push
(:func:`followed`: except along a direction the scene says the person holds).
"""

from __future__ import annotations

import numpy as np

from learner.errors import ComplyError

from .frames import R_TOOL_DOWN, rotation_about
from .sim import Simulator

FOLLOW_TAU = 0.03  # [s] the hand follows the tool across the push direction
TOUCH_FORCE = 1.0  # [N] the operator feels the contact
#: [s] a hand holding the tool loosely lets it turn: its grip follows the tool's orientation
FOLLOW_TAU_ROT = 0.05


class TeacherError(ComplyError):
    """A bad teacher setting (teacher, style, aim, failure mode, count)."""


def check_tilt(tilt_start_deg: float) -> None:
    """A one-line :class:`TeacherError` unless ``tilt_start_deg`` is a number in [0, 45]."""
    if not (np.isfinite(tilt_start_deg) and 0.0 <= tilt_start_deg <= 45.0):
        raise TeacherError(f"tilt-start-deg: expected 0..45 degrees, got {tilt_start_deg}")


def _tilt(u: np.ndarray, angle_rad: float, azimuth: float) -> np.ndarray:
    """``u`` tilted by ``angle_rad`` toward azimuth ``azimuth`` [rad] around it."""
    a = np.cross(u, [1.0, 0, 0])
    if np.linalg.norm(a) < 1e-6:
        a = np.cross(u, [0, 1.0, 0])
    a /= np.linalg.norm(a)
    b = np.cross(u, a)
    w = np.cos(azimuth) * a + np.sin(azimuth) * b
    return np.cos(angle_rad) * u + np.sin(angle_rad) * w


def tilted_start_rotation(rng: np.random.Generator, max_tilt_deg: float,
                          axis_azimuth: float | None = None
                          ) -> tuple[np.ndarray, float, np.ndarray]:
    """A start orientation (3, 3) tilted from pointing down by an angle drawn uniformly in
    [``max_tilt_deg`` / 3, ``max_tilt_deg``] [deg] (5-15° for 15°: a start barely tilted shows
    the learner no turn) about a horizontal axis of uniform azimuth, or of ``axis_azimuth``
    [rad]; returns it, the angle [deg] and the axis (3,)."""
    angle = float(rng.uniform(max_tilt_deg / 3.0, max_tilt_deg))
    phi = rng.uniform(0.0, 2 * np.pi)
    if axis_azimuth is not None:
        phi = float(axis_azimuth)
    axis = np.array([np.cos(phi), np.sin(phi), 0.0])
    return rotation_about(axis, np.deg2rad(angle)) @ R_TOOL_DOWN, angle, axis


def follow_orientation(R_anchor: np.ndarray, R_tool: np.ndarray, dt: float,
                       tau: float = FOLLOW_TAU_ROT) -> np.ndarray:
    """The grip's orientation (3, 3) after ``dt`` [s] of following the tool's pivot with time
    constant ``tau`` [s]: the grip's tool axis (its z column) turns toward the tool's by the
    fraction ``dt / tau`` of the angle between them, about their common perpendicular (a swing,
    no twist: the grip keeps the twist it holds)."""
    a, b = R_anchor[:, 2], R_tool[:, 2]
    n = np.cross(a, b)
    s, c = float(np.linalg.norm(n)), float(a @ b)
    if s < 1e-12:
        return R_anchor
    angle = np.arctan2(s, c)
    return rotation_about(n / s, angle * min(1.0, dt / tau)) @ R_anchor


def followed(holds: np.ndarray | None, offset: np.ndarray) -> np.ndarray:
    """The part (3,) of the hand's ``offset`` from the tool across its push that the hand takes
    up (at ``1 / FOLLOW_TAU``): all of it, a hand that lets a sliding tool go where the fixture
    takes it, except along ``holds`` (3,) unit (the scene's ``teacher_holds``), where the hand
    keeps its place (the crested valley: a person keeps the pen where it came down, against
    the slope). ``holds`` None (every other scene): ``offset`` itself, the very same array."""
    if holds is None:
        return offset
    return offset - (offset @ holds) * holds


def felt_force(sim: Simulator) -> float:
    """|f| [N] as the hand feels it: the tared sensor once physics has run. Before the first
    step the sensor holds ``mj_forward``'s reading of an arm without torques (about 1.2 N of the
    tool's free fall), which no hand feels; it used to latch the touch at t = 0, so the hand
    ramped up (the scripted teacher's ``RAMP_SPEED``) in free space and the tool landed at 130-200 mm/s."""
    if sim.t <= 0.0:
        return 0.0
    return float(np.linalg.norm(sim.sensor_wrench()[0]))


def sample_start(info, rng: np.random.Generator, side: int | None = None,
                 azimuth: float | None = None) -> np.ndarray:
    """A valid start (3,) [m]; for round openings ``azimuth`` [rad] (about the opening's axis,
    from its ``u_dir``) fixes the side of the opening the start lies over."""
    region = info.start_region
    if region.shape != "disk" or azimuth is None:
        return info.sample_starts(rng, 1, valid=True, side=side)[0]
    r = region.half_u * rng.uniform(0.45, 0.85)
    h = rng.uniform(*region.height)
    return (region.center + r * (np.cos(azimuth) * region.u_dir + np.sin(azimuth) * region.v_dir)
            + h * region.axis)
