"""The human-like teacher holding a peg (or a blade) loosely: how a hand turns the tool.

:mod:`scenes.human_teacher` moves the hand's position as a person does (aim error, wander,
tremor, hesitation, rest, release, lift-off, some failures); this module adds what the hand does
with the tool's orientation, as a :class:`LooseGrip` that the demonstration turns every 10 ms
(``human_demonstration(..., grip=...)``). :class:`GripParams` holds the distributions,
:class:`GripPlan` one demonstration's draw (meta ``grip``). The hand does not know the scene's
rotational axes: it knows which way is up, and what its fingers feel.

1. **The start is tilted** by an angle drawn uniformly in [MAX/3, MAX] (``tilt_start_deg`` =
   MAX, ``comply teach --teacher human --tilt-start-deg MAX``) about a horizontal axis: the
   scene's ``start_tilt_axis`` when it has one (the blade's lean across its slot, either way:
   the lean along the slot a person sees and straightens before starting), else of uniform
   azimuth. No quarter turns from one demonstration to the next as the scripted teacher's
   batches have: a person does not balance their tilts.
2. **The fingers give**: the spring about the tool tip is soft across the tool (``pivot_k``,
   2-3 N·m/rad: a 10° lag is 0.35-0.5 N·m) and firm about the tool's own axis (``twist_k``,
   40 N·m/rad: a hand lets a peg pivot in its fingers, not spin), as
   :data:`scenes.teaching.SOFT_HOLD` (the scripted teacher's grip).
3. **The hand tilts**: its own orientation wanders (an Ornstein-Uhlenbeck process of
   ``wander_deg`` about the horizontal axes and ``twist_wander_deg`` about the vertical, 0.5 s),
   all along the demonstration.
4. **...and recovers**: on the way down it straightens what it sees of the tilt, slowly
   (``recover_deg_s``, 0-3 °/s); from the touch on it **yields toward upright**: when the tool
   stands more upright than the hand holds it (the chamfer is righting it), the hand straightens
   too, about its own tilt axis, within ``yield_tau_s`` (50-150 ms). A turn away from upright
   (the tool tipped over by a contact) it does not follow: the fingers resist it with
   ``pivot_k``. It never adopts the tool's tilt direction, only how upright it stands.
5. **Rest, hesitation** are the position's (the hand holds its grip through them); at the
   **release** the hand **lets go**: its grip follows the tool's pivot (50 ms), so lifting off
   does not turn the tool.

The scene's own behaviour decides the rest: on ``peg-in-hole`` the chamfer rights the peg about
any horizontal axis; on ``blade-in-slot`` the channel rights the blade's lean across the slot,
and the ramps at the slot's ends would tip it in its own plane, which the fingers resist
(docs/six_d.md).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

from learner.demonstration import Demonstration

from .frames import R_TOOL_DOWN, mat_to_quat_wxyz, rotation_about
from .human_teacher import HumanParams, human_demonstration
from .teacher_hand import check_tilt, follow_orientation, tilted_start_rotation
from .teaching import SOFT_HOLD, SpringParams
from .world import World

DOWN = np.array([0.0, 0.0, -1.0])  # the tool's axis (mount to tip) when it stands upright
#: [rad/s] a tool turning faster than this has not arrived, whatever its tip does (2 °/s)
TURNING_RAD_S = np.deg2rad(2.0)
WANDER_TAU = 0.5  # [s] the hand's orientation wander's time constant
#: The phases of :mod:`scenes.human_teacher` in which the hand has let go of its grip.
LET_GO = ("release", "lift", "after")


@dataclass(frozen=True)
class GripParams:
    """The distributions a :class:`GripPlan` is drawn from (ranges are uniform, [low, high])."""

    pivot_k: tuple[float, float] = (10.0, 15.0)  # [N·m/rad] across the tool
    pivot_c: float = SOFT_HOLD.c_rot  # [N·m·s/rad]
    twist_k: float = SOFT_HOLD.k_twist  # [N·m/rad] about the tool's own axis
    twist_c: float = SOFT_HOLD.c_twist  # [N·m·s/rad]
    wander_deg: float = 0.3  # [deg] std of the hand's tilt wander, per horizontal axis
    twist_wander_deg: float = 0.3  # [deg] std of its twist wander
    recover_deg_s: tuple[float, float] = (0.0, 1.0)  # [deg/s] straightening before the touch
    yield_tau_s: tuple[float, float] = (0.05, 0.15)  # [s] straightening with the tool
    correct_tau_s: tuple[float, float] = (0.3, 0.6)  # [s] turning back a tip-over it sees


@dataclass(frozen=True)
class GripPlan:
    """One demonstration's draw from :class:`GripParams` (recorded in meta ``grip``)."""

    tilt_deg: float  # the start's tilt from upright
    tilt_axis: tuple[float, float, float]  # (3,) unit, horizontal
    pivot_k: float
    recover_deg_s: float
    yield_tau_s: float
    correct_tau_s: float


def draw_grip(rng: np.random.Generator, info, tilt_start_deg: float,
              params: GripParams = GripParams()) -> tuple[GripPlan, np.ndarray]:
    """A :class:`GripPlan` and the start orientation (3, 3) it gives on scene ``info``."""
    check_tilt(tilt_start_deg)
    axis_azimuth = None
    if info.start_tilt_axis is not None:  # the scene's one tilt axis, either way
        ax = np.asarray(info.start_tilt_axis, dtype=float)
        axis_azimuth = float(np.arctan2(ax[1], ax[0]) + (np.pi if rng.uniform() < 0.5 else 0.0))
    R, tilt, axis = R_TOOL_DOWN, 0.0, np.array([1.0, 0.0, 0.0])
    if tilt_start_deg > 0:
        R, tilt, axis = tilted_start_rotation(rng, tilt_start_deg, axis_azimuth)
    u = lambda r: float(rng.uniform(*r))  # noqa: E731
    plan = GripPlan(tilt_deg=float(tilt), tilt_axis=tuple(float(a) for a in axis),
                    pivot_k=u(params.pivot_k), recover_deg_s=u(params.recover_deg_s),
                    yield_tau_s=u(params.yield_tau_s), correct_tau_s=u(params.correct_tau_s))
    return plan, R


def straighten(R: np.ndarray, angle: float) -> np.ndarray:
    """``R`` (3, 3) turned by ``angle`` [rad] (at most its tilt) toward upright, about the
    horizontal axis its tool axis tilts about (a swing: no twist)."""
    a = R[:, 2]
    n = np.cross(a, DOWN)
    s = float(np.linalg.norm(n))
    if s < 1e-12 or angle <= 0:
        return R
    tilt = float(np.arctan2(s, a @ DOWN))
    return rotation_about(n / s, min(angle, tilt)) @ R


def _turn_back(R_hand: np.ndarray, R_tool: np.ndarray, share: float) -> np.ndarray:
    """The hand's orientation turned away from the tool's by ``share`` of the angle between
    their axes (a swing about their common perpendicular): the spring then pulls the tool back
    harder, until it stands where the hand held it (a person turning back a tool that tips)."""
    a, b = R_hand[:, 2], R_tool[:, 2]
    n = np.cross(b, a)
    s = float(np.linalg.norm(n))
    if s < 1e-12:
        return R_hand
    return rotation_about(n / s, min(share, 1.0) * float(np.arctan2(s, a @ b))) @ R_hand


def tilt_from_upright(R: np.ndarray) -> float:
    """The angle [rad] between the tool's axis (column z of ``R``) and straight down."""
    return float(np.arccos(np.clip(R[:, 2] @ DOWN, -1.0, 1.0)))


class LooseGrip:
    """The hand's rotation through one demonstration (module docstring): ``R_start`` (3, 3),
    :meth:`tick` every 10 ms, :meth:`meta` for the recording."""

    def __init__(self, plan: GripPlan, R_start: np.ndarray, rng: np.random.Generator,
                 params: GripParams = GripParams()):
        self.plan, self.params, self.rng = plan, params, rng
        self.R_start = np.array(R_start, dtype=float)
        self.R_hand = self.R_start.copy()  # the hand's orientation without its wander
        self.wander = np.zeros(3)  # [rad] OU state: tilt (x, y) and twist (z), world axes
        self.R_tool_last: np.ndarray | None = None
        #: the tool turned faster than :data:`TURNING_RAD_S` over the last tick: the hand feels
        #: it settling (the position's stillness waits for it)
        self.turning = False

    def spring(self, spring: SpringParams = SpringParams()) -> SpringParams:
        """``spring`` with the grip's rotational stiffness and damping."""
        p = self.params
        return replace(spring, k_rot=self.plan.pivot_k, c_rot=p.pivot_c, k_twist=p.twist_k,
                       c_twist=p.twist_c)

    def tick(self, sim, ctrl, phase: str, dt: float) -> None:
        """Turn the hand for the next 10 ms (``phase``: the position's, scenes.human_teacher)."""
        R_tool = sim.tip_rotation()
        if self.R_tool_last is not None:
            turned = np.arccos(np.clip((np.trace(R_tool @ self.R_tool_last.T) - 1) / 2, -1, 1))
            self.turning = bool(turned > TURNING_RAD_S * dt)
        self.R_tool_last = R_tool
        if phase == "approach":
            self.R_hand = straighten(self.R_hand, np.deg2rad(self.plan.recover_deg_s) * dt)
        elif phase in LET_GO:
            self.R_hand = follow_orientation(self.R_hand, R_tool, dt)
        else:  # pressing or resting: yield toward upright, turn back a tip-over
            lag = tilt_from_upright(self.R_hand) - tilt_from_upright(R_tool)
            if lag > 0:
                self.R_hand = straighten(self.R_hand, lag * min(1.0, dt / self.plan.yield_tau_s))
            else:
                self.R_hand = _turn_back(self.R_hand, R_tool, dt / self.plan.correct_tau_s)
        p = self.params
        std = np.deg2rad([p.wander_deg, p.wander_deg, p.twist_wander_deg])
        self.wander += (-dt / WANDER_TAU * self.wander
                        + std * np.sqrt(2 * dt / WANDER_TAU) * self.rng.normal(size=3))
        w = self.wander if phase not in LET_GO else np.zeros(3)
        angle = float(np.linalg.norm(w))
        R = self.R_hand if angle < 1e-12 else rotation_about(w / angle, angle) @ self.R_hand
        ctrl.set_orientation_anchor(R)

    def meta(self) -> dict:
        """The keys :func:`scenes.teacher.rerun_anchor_path` reads to re-run the grip (``hold``,
        the spring's rotational gains) and the start's tilt, beside the plan (``grip``)."""
        p, plan = self.params, self.plan
        return {"hold": "loose", "start_tilt_deg": plan.tilt_deg,
                "start_tilt_axis": list(plan.tilt_axis),
                "start_quat_tool": mat_to_quat_wxyz(self.R_start).tolist(),
                "spring_k_rot": plan.pivot_k, "spring_c_rot": p.pivot_c,
                "spring_k_twist": p.twist_k, "spring_c_twist": p.twist_c, "grip": asdict(plan)}


def human_peg_demonstration(world: World, rng: np.random.Generator, noise_deg: float = 6.0,
                            side: int | None = None, style: str = "direct", start=None,
                            name: str = "", spring: SpringParams = SpringParams(),
                            azimuth: float | None = None, params: HumanParams = HumanParams(),
                            failure: str | None = "random", tilt_start_deg: float = 0.0,
                            grip_params: GripParams = GripParams()) -> Demonstration:
    """One demonstration by the human-like teacher holding the tool loosely (module docstring):
    :func:`scenes.human_teacher.human_demonstration`'s arguments, and ``tilt_start_deg`` [deg]
    (the start's largest tilt; 0: upright) and ``grip_params``. The grip draws from its own
    generator, seeded from ``rng``."""
    grip_rng = np.random.default_rng(int(rng.integers(2 ** 63)))
    plan, R_start = draw_grip(grip_rng, world.scene, tilt_start_deg, grip_params)
    grip = LooseGrip(plan, R_start, grip_rng, grip_params)
    return human_demonstration(world, rng, noise_deg, side=side, style=style, start=start,
                               name=name, spring=grip.spring(spring), azimuth=azimuth,
                               params=params, failure=failure, grip=grip)


__all__ = ["GripParams", "GripPlan", "LooseGrip", "draw_grip", "human_peg_demonstration",
           "straighten", "tilt_from_upright"]
