"""What the hand's intents do (loop thread): move the spring's anchor as the guiding mode allows,
hold the tool's orientation, follow the tool when something else put the arm somewhere. The
handles themselves (the gizmo, the tool) are :mod:`app.studio.hand`.

**Guiding modes** (:mod:`app.studio.guiding`): every anchor the hand asks for (gizmo, nudge, tool
drag) is projected onto what the mode allows, and the gizmo shows only those handles. A tool drag
in a constrained mode meets the allowed set where the pointer's ray from the camera passes
closest to it, so the pen follows the pointer along the line or on the plane.

**Rotation rings** (issues 14, 25): with the guiding mode's rotation on (the Teach tab's Hand
rotation, "with rotation", the default on a rotational scene such as ``peg-in-hole``) the hand's
rings (:attr:`app.studio.hand.Hand.rings`, a gizmo of its own around the arrows) show, and
their orientation is the spring's orientation anchor: the tool asked for is
:func:`app.studio.orientation.tool_rotation_from_gizmo` of the rings' ``wxyz`` (at rest they ask
for the tool pointing down). The Teach tab's Tilt fields ask for a roll and a pitch the same way
(TILT). The hand then holds the tool loosely (:data:`scenes.teaching.SOFT_HOLD`), so the fixture
can turn it, and in contact it **yields toward upright** as the human-like teacher's does
(:func:`yield_to_upright`, :mod:`scenes.human_peg_teacher`): when the tool stands more upright than
the hand holds it (a chamfer righting it), the anchor straightens with it and the rings show it;
a tip away from upright it does not follow. The arrows' gizmo is never turned. "Translation
only" (the default on the paper's scenes) hides the rings and holds the tool pointing down,
firmly, as before.

Intents: ANCHOR, TOOL_DRAG, TOOL_CLICK, GUIDE, NUDGE, TILT, HAND_REFUSED, DISCONNECT (the Teach
tab's Guiding, Hand rotation, Nudge and Tilt submit GUIDE, NUDGE and TILT).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from learner.errors import ComplyError
from scenes.frames import R_TOOL_DOWN, tool_rotation_from_rpy
from scenes.human_peg_teacher import straighten, tilt_from_upright

from .guiding import Guiding
from .intents import GuideChoice, HandMove, Intent, Kind, Nudge, Tilt, ToolDrag, vec3
from .orientation import GIZMO_WXYZ, gizmo_wxyz_from_tool, tool_rotation_from_gizmo
from .port import StudioPort
from .state import Panel


#: [deg] the largest roll or pitch the Teach tab's Tilt takes
MAX_TYPED_TILT_DEG = 30.0
#: [s] how fast the studio's hand straightens with a tool that rights itself
YIELD_TAU_S = 0.1


# ---- handlers (run in the loop thread) ------------------------------------------------------
def _hand_is_free(studio: StudioPort) -> bool:
    """The hand moves the spring unless a replay or a re-run of a recorded path drives the arm."""
    return studio.state.replay is None and studio.state.rerun is None


def _current_anchor(studio: StudioPort) -> np.ndarray:
    a = studio.world.anchor()
    return a if a is not None else studio.world.tool_position()


def set_anchor(studio: StudioPort, wanted, gizmo_shows=None) -> np.ndarray:
    """The anchor to ``wanted`` (3,) [m] projected by the guiding mode; the gizmo is moved there
    unless it already shows it (``gizmo_shows``: where the gizmo is, from a drag). A hand that
    moves puts the replay-start gizmo away (one gizmo at a time)."""
    s = studio.state
    anchor = s.guiding.project(np.asarray(wanted, dtype=float))
    studio.world.set_anchor(anchor)
    if gizmo_shows is None or not np.allclose(anchor, gizmo_shows, atol=1e-6):
        studio.hand.move_to(anchor)
    else:
        studio.hand.rings_to(anchor)  # the arrows' gizmo is there already; its rings follow
    s.place_start(False)
    return anchor


def follow_tool(studio: StudioPort) -> None:
    """The anchor at the tip (the arm was put somewhere without the hand: a reset, a new world,
    the end of a replay), the gizmo there, and the guiding set through it."""
    s = studio.state
    tip = studio.world.tool_position()
    studio.world.set_anchor(tip)
    studio.hand.move_to(tip)
    s.guiding = replace(s.guiding, origin_m=vec3(tip))
    hold_orientation(studio, follow=True)


def hold_orientation(studio: StudioPort, follow: bool) -> None:
    """The hand's grip and orientation anchor for the guiding mode's rotation: with rotation,
    the loose grip, the anchor at the tool's orientation now (``follow``) or where it is, the
    gizmo turned to show it; translation only, the firm grip, the tool pointing down, the gizmo
    at rest (its rings hidden either way as the mode says)."""
    s, w = studio.state, studio.world
    rotation = s.guiding.rotation
    w.set_grip(loose=rotation)
    if rotation:
        R = w.tool_rotation() if follow else w.orientation_anchor()
        w.set_orientation_anchor(R)
        studio.hand.turn_to(gizmo_wxyz_from_tool(R))
    else:
        w.set_orientation_anchor(R_TOOL_DOWN)
        studio.hand.turn_to(GIZMO_WXYZ)
    studio.hand.show_rotations(rotation)
    studio.hand.show_axes(s.guiding.active_axes)  # the rings are a gizmo of their own


def set_rotation(studio: StudioPort, on: bool) -> None:
    """Guiding with rotation (``on``) or translation only; the hand takes the tool as it is."""
    s = studio.state
    if s.guiding.rotation != bool(on):
        s.guiding = replace(s.guiding, rotation=bool(on))
        s.dirty.add(Panel.TEACH)
    hold_orientation(studio, follow=True)


def on_anchor(studio: StudioPort, intent: Intent) -> None:
    if not _hand_is_free(studio):
        return
    p: HandMove = intent.payload
    set_anchor(studio, p.position_m, p.position_m if p.from_gizmo else None)
    if p.gizmo_wxyz is not None and studio.state.guiding.rotation:
        studio.world.set_orientation_anchor(tool_rotation_from_gizmo(p.gizmo_wxyz))
        if not p.from_gizmo:
            studio.hand.turn_to(p.gizmo_wxyz)
        studio.state.dirty.add(Panel.TEACH)  # the Tilt fields show the turn


def on_tool_drag(studio: StudioPort, intent: Intent) -> None:
    """The tool dragged directly: the anchor is the pointer plus the grab's offset (free), or
    where the pointer's ray meets the allowed set, shifted by that offset (a constrained mode)."""
    if not _hand_is_free(studio):
        return
    s = studio.state
    p: ToolDrag = intent.payload
    if p.phase == "start":
        s.tool_grab_offset_m = studio.world.tool_position() - np.array(p.grab_m)
    offset = s.tool_grab_offset_m
    wanted = np.array(p.pointer_m) + offset
    if p.camera_m is not None:  # the grabbed point runs on the allowed set shifted by -offset
        g = s.guiding
        shifted = replace(g, origin_m=vec3(np.array(g.origin_m) - offset))
        wanted = shifted.on_ray(p.camera_m, p.pointer_m, _current_anchor(studio) - offset) \
            + offset
    set_anchor(studio, wanted)


def on_tool_click(studio: StudioPort, intent: Intent) -> None:
    """A click on the tool lets go: the anchor jumps to the tip (projected onto the guiding
    set), the spring goes slack (with rotation, its orientation anchor jumps to the tool's)."""
    if _hand_is_free(studio):
        set_anchor(studio, studio.world.tool_position())
        if studio.state.guiding.rotation:
            hold_orientation(studio, follow=True)


def on_guide(studio: StudioPort, intent: Intent) -> None:
    """A guiding mode, through where the anchor is now; the gizmo shows only its handles (all
    of them, with its rings, when the mode lets the hand turn the tool). Turning rotation on or
    off takes the tool's orientation as it is (on) or brings it back down (off)."""
    p: GuideChoice = intent.payload
    s = studio.state
    turned = bool(p.rotation) != s.guiding.rotation
    s.guiding = Guiding(p.mode, vec3(_current_anchor(studio)),  # ValueError: a bug (a dropdown)
                        bool(p.rotation))
    hold_orientation(studio, follow=turned)
    s.dirty.add(Panel.TEACH)


def on_nudge(studio: StudioPort, intent: Intent) -> None:
    """One step of the hand along a world axis, if the guiding mode allows it."""
    if not _hand_is_free(studio):
        return
    p: Nudge = intent.payload
    step = np.zeros(3)
    step[p.axis] = np.sign(p.sign) * abs(p.step_m)
    if not studio.state.guiding.allows(step):
        raise ComplyError(f"guiding mode '{studio.state.guiding.mode}' holds the hand on "
                          f"{'xyz'[p.axis]}: choose 'free' (Teach tab, Guiding) to move along it")
    set_anchor(studio, _current_anchor(studio) + step)


def on_tilt(studio: StudioPort, intent: Intent) -> None:
    """The typed tilt (roll, pitch [deg] about the world x and y axes from pointing down): the
    spring's orientation anchor and the rings, with rotation on (else a one-line error)."""
    if not _hand_is_free(studio):
        return
    if not studio.state.guiding.rotation:
        raise ComplyError("Tilt turns the tool only with Hand rotation 'with rotation' (Teach tab)")
    p: Tilt = intent.payload
    rpy = np.array([p.roll_deg, p.pitch_deg, 0.0])
    if not (np.isfinite(rpy).all() and (np.abs(rpy) <= MAX_TYPED_TILT_DEG).all()):
        raise ComplyError(f"Tilt: expected roll and pitch within ±{MAX_TYPED_TILT_DEG:g}°, got "
                          f"{p.roll_deg:g}, {p.pitch_deg:g}")
    R = tool_rotation_from_rpy(rpy)
    studio.world.set_orientation_anchor(R)
    studio.hand.turn_to(gizmo_wxyz_from_tool(R))
    studio.state.dirty.add(Panel.TEACH)


def yield_to_upright(studio: StudioPort, dt: float) -> None:
    """With rotation, in contact (the wrist's force says so) and unless the hand is being
    dragged: when the tool stands more upright than the hand holds it, the orientation anchor
    straightens toward upright by the share ``dt`` / :data:`YIELD_TAU_S` of the difference, about
    its own tilt axis, and the rings show it (the human-like teacher's rule,
    :class:`scenes.human_peg_teacher.LooseGrip`)."""
    w = studio.world
    if not (studio.state.guiding.rotation and studio.state.force_contact) \
            or studio.hand.driver is not None or not _hand_is_free(studio):
        return  # in free air the tool follows the hand, not the other way
    R_hand = w.orientation_anchor()
    lag = tilt_from_upright(R_hand) - tilt_from_upright(w.tool_rotation())
    if lag > 1e-4:
        R = straighten(R_hand, lag * min(1.0, dt / YIELD_TAU_S))
        w.set_orientation_anchor(R)
        studio.hand.turn_to(gizmo_wxyz_from_tool(R))
        if lag > np.deg2rad(0.25):  # the Tilt fields follow (their step is 0.5°)
            studio.state.dirty.add(Panel.TEACH)


def on_hand_refused(studio: StudioPort, intent: Intent) -> None:
    studio.hand.move_to(_current_anchor(studio))
    studio.notify("Hand busy", "Another tab is driving the spring; wait until it lets go.",
                  client=intent.client)


def on_disconnect(studio: StudioPort, intent: Intent) -> None:
    studio.hand.release(intent.client.client_id)


HANDLERS = {Kind.ANCHOR: on_anchor, Kind.TOOL_DRAG: on_tool_drag, Kind.TOOL_CLICK: on_tool_click,
            Kind.GUIDE: on_guide, Kind.NUDGE: on_nudge, Kind.TILT: on_tilt,
            Kind.HAND_REFUSED: on_hand_refused,
            Kind.DISCONNECT: on_disconnect}
