"""The teacher's hand: a translation gizmo whose position is the anchor of the virtual spring, the
tool itself as a second handle, and the handlers of their intents (ANCHOR, TOOL_DRAG, TOOL_CLICK,
GUIDE, NUDGE, HAND_REFUSED, DISCONNECT).

**Handles that do what they show.** The gizmo sits at the anchor turned half a turn about x
(:data:`GIZMO_WXYZ`): its blue z arrow points down, the way a push goes, and every arrow and plane
lies below or beside the tip, never over the arm. Turned the usual way its z arrow ran up through
the pen, the sensor and the wrist; those meshes are draggable and nearer to the camera, so a grab
on the arrowhead took the wrist's camera-facing drag plane instead of the arrow and moved the hand
18-24° off vertical toward the camera (measured with a real mouse in headless Chromium; hovering
there lit nothing, because only clickable meshes get an outline). The tool (pen, sensor, wrist)
can be grabbed and dragged: the anchor follows the pointer on a plane facing the camera through
the grab point, offset so the grab starts with the spring at rest; hovering the tool outlines it
(it is clickable: a click lets go, the anchor jumps to the tip and the spring goes slack).

**Guiding modes** (:mod:`app.studio.guiding`): every anchor the hand asks for (gizmo, nudge, tool
drag) is projected onto what the mode allows, and the gizmo shows only those handles. A tool drag
in a constrained mode meets the allowed set where the pointer's ray from the camera passes
closest to it, so the pen follows the pointer along the line or on the plane.

**Rotation rings** (issue 14): with the guiding mode's rotation on (the Teach tab's Hand rotation,
"with rotation", the default on a rotational scene such as ``peg-in-hole``) the gizmo shows its
rotation rings (``disable_rotations`` is a prop of the existing handle in viser 1.1: it is
reassigned, the gizmo is not re-created), and its orientation is the spring's orientation
anchor: the tool asked for is :func:`app.studio.orientation.tool_rotation_from_gizmo` of the
gizmo's ``wxyz`` (the gizmo at rest, its z arrow down, asks for the tool pointing down). The hand
then holds the tool loosely (:data:`scenes.teaching.SOFT_HOLD`), so the fixture can turn it. The
rings of viser's (drei's) gizmo show only about an axis whose two crossing axes are active, so
with rotation on every handle shows and the guiding set is kept by the projection alone.
"Translation only" (the default on the paper's scenes) hides the rings and holds the tool
pointing down, firmly, as before.

The gizmo lives in the shared scene, so every tab sees it. One tab drives at a time: the first
whose drag starts owns the hand until its drag ends or it disconnects; drags from other tabs are
ignored (and the gizmo snaps back for them). Callbacks only submit intents.
"""

from __future__ import annotations

import threading
from dataclasses import replace
from typing import TYPE_CHECKING, Callable

import numpy as np
import viser

from scenes.frames import R_TOOL_DOWN

from .guiding import Guiding
from .intents import GuideChoice, HandMove, Intent, Kind, Nudge, ToolDrag, quat4, vec3
from .orientation import GIZMO_WXYZ, gizmo_wxyz_from_tool, tool_rotation_from_gizmo
from .state import Panel

if TYPE_CHECKING:
    from .studio import Studio

HAND_GIZMO_SCALE = 0.12  # [m]
#: The hand's label, in the gizmo's (turned) frame: beside the tip, clear of arrows and pen.
LABEL_LOCAL_M = (0.045, -0.02, -0.02)


class Hand:
    def __init__(self, server: viser.ViserServer, position: np.ndarray,
                 submit: Callable[[Intent], None]):
        self._submit = submit
        self._lock = threading.Lock()
        self.driver: int | None = None  # client id of the driving tab
        self.gizmo = server.scene.add_transform_controls(
            "/hand", scale=HAND_GIZMO_SCALE, disable_rotations=True, depth_test=False,
            position=np.asarray(position, dtype=float), wxyz=GIZMO_WXYZ, opacity=0.9)
        self.gizmo.on_update(self._on_update)
        self.label = server.scene.add_label("/hand/label", "hand", position=LABEL_LOCAL_M)

    def _on_update(self, event) -> None:
        cid = event.client_id if event.client is not None else None
        phase = getattr(event, "phase", "update")
        with self._lock:
            if phase == "start" and self.driver is None:
                self.driver = cid
            if cid is not None and self.driver is not None and cid != self.driver:
                self._submit(Intent(Kind.HAND_REFUSED, client=event.client))
                return
            if phase == "end" and cid == self.driver:
                self.driver = None
        self._submit(Intent(Kind.ANCHOR, HandMove(vec3(self.gizmo.position), from_gizmo=True,
                                                  gizmo_wxyz=quat4(self.gizmo.wxyz))))

    def attach_tool(self, nodes) -> None:
        """Let the user drag these mesh handles (the tool's) as well as the gizmo; a click on
        them lets go (and makes them outline when hovered)."""
        for node in nodes:
            node.on_drag("left")(self._on_tool_drag)
            node.on_click(self._on_tool_click)

    def _on_tool_drag(self, event) -> None:
        cid = event.client_id
        with self._lock:
            if event.phase == "start" and self.driver is None:
                self.driver = cid
            if self.driver is not None and cid != self.driver:
                self._submit(Intent(Kind.HAND_REFUSED, client=event.client))
                return
            if event.phase == "end":
                self.driver = None
        camera = None
        if event.client is not None:
            camera = vec3(event.client.camera.position)  # the pointer ray starts there
        self._submit(Intent(Kind.TOOL_DRAG, ToolDrag(event.phase, vec3(event.start_position),
                                                     vec3(event.end_position), camera),
                            event.client))

    def _on_tool_click(self, event) -> None:
        self._submit(Intent(Kind.TOOL_CLICK, client=event.client))

    def release(self, client_id: int) -> None:
        """A driving tab went away: the hand is free again."""
        with self._lock:
            if self.driver == client_id:
                self.driver = None

    def move_to(self, position: np.ndarray) -> None:
        """Move the gizmo from Python (does not fire the callback)."""
        self.gizmo.position = np.asarray(position, dtype=float)

    def turn_to(self, wxyz) -> None:
        """Turn the gizmo from Python (does not fire the callback)."""
        if not np.allclose(self.gizmo.wxyz, wxyz, atol=1e-9):
            self.gizmo.wxyz = tuple(float(v) for v in wxyz)

    def show_rotations(self, on: bool) -> None:
        """The rotation rings shown (``on``) or hidden; a prop of the existing gizmo."""
        if self.gizmo.disable_rotations == on:
            self.gizmo.disable_rotations = not on

    def show_axes(self, active_axes: tuple[bool, bool, bool]) -> None:
        """Only these handles (world x, y, z; the turned frame keeps each axis on its line)."""
        if tuple(self.gizmo.active_axes) != tuple(active_axes):
            self.gizmo.active_axes = tuple(active_axes)

    def show(self, visible: bool) -> None:
        if self.gizmo.visible != visible:
            self.gizmo.visible = visible


# ---- handlers (run in the loop thread) ------------------------------------------------------
def _hand_is_free(studio: Studio) -> bool:
    """The hand moves the spring unless a replay or a re-run of a recorded path drives the arm."""
    return studio.state.replay is None and studio.state.rerun is None


def _current_anchor(studio: Studio) -> np.ndarray:
    a = studio.world.anchor()
    return a if a is not None else studio.world.tool_position()


def set_anchor(studio: Studio, wanted, gizmo_shows=None) -> np.ndarray:
    """The anchor to ``wanted`` (3,) [m] projected by the guiding mode; the gizmo is moved there
    unless it already shows it (``gizmo_shows``: where the gizmo is, from a drag). A hand that
    moves puts the replay-start gizmo away (one gizmo at a time)."""
    s = studio.state
    anchor = s.guiding.project(np.asarray(wanted, dtype=float))
    studio.world.set_anchor(anchor)
    if gizmo_shows is None or not np.allclose(anchor, gizmo_shows, atol=1e-6):
        studio.hand.move_to(anchor)
    if s.placing_start:
        s.placing_start = False
        s.dirty |= {Panel.REPLAY, Panel.TEACH}
    return anchor


def follow_tool(studio: Studio) -> None:
    """The anchor at the tip (the arm was put somewhere without the hand: a reset, a new world,
    the end of a replay), the gizmo there, and the guiding set through it."""
    s = studio.state
    tip = studio.world.tool_position()
    studio.world.set_anchor(tip)
    studio.hand.move_to(tip)
    s.guiding = replace(s.guiding, origin_m=vec3(tip))
    hold_orientation(studio, follow=True)


def hold_orientation(studio: Studio, follow: bool) -> None:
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
    studio.hand.show_axes((True, True, True) if rotation else s.guiding.active_axes)


def set_rotation(studio: Studio, on: bool) -> None:
    """Guiding with rotation (``on``) or translation only; the hand takes the tool as it is."""
    s = studio.state
    if s.guiding.rotation != bool(on):
        s.guiding = replace(s.guiding, rotation=bool(on))
        s.dirty.add(Panel.TEACH)
    hold_orientation(studio, follow=True)


def on_anchor(studio: Studio, intent: Intent) -> None:
    if not _hand_is_free(studio):
        return
    p: HandMove = intent.payload
    set_anchor(studio, p.position_m, p.position_m if p.from_gizmo else None)
    if p.gizmo_wxyz is not None and studio.state.guiding.rotation:
        studio.world.set_orientation_anchor(tool_rotation_from_gizmo(p.gizmo_wxyz))
        if not p.from_gizmo:
            studio.hand.turn_to(p.gizmo_wxyz)


def on_tool_drag(studio: Studio, intent: Intent) -> None:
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


def on_tool_click(studio: Studio, intent: Intent) -> None:
    """A click on the tool lets go: the anchor jumps to the tip (projected onto the guiding
    set), the spring goes slack (with rotation, its orientation anchor jumps to the tool's)."""
    if _hand_is_free(studio):
        set_anchor(studio, studio.world.tool_position())
        if studio.state.guiding.rotation:
            hold_orientation(studio, follow=True)


def on_guide(studio: Studio, intent: Intent) -> None:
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


def on_nudge(studio: Studio, intent: Intent) -> None:
    """One step of the hand along a world axis, if the guiding mode allows it."""
    from learner.errors import ComplyError

    if not _hand_is_free(studio):
        return
    p: Nudge = intent.payload
    step = np.zeros(3)
    step[p.axis] = np.sign(p.sign) * abs(p.step_m)
    if not studio.state.guiding.allows(step):
        raise ComplyError(f"guiding mode '{studio.state.guiding.mode}' holds the hand on "
                          f"{'xyz'[p.axis]}: choose 'free' (Teach tab, Guiding) to move along it")
    set_anchor(studio, _current_anchor(studio) + step)


def on_hand_refused(studio: Studio, intent: Intent) -> None:
    studio.hand.move_to(_current_anchor(studio))
    studio.notify("Hand busy", "Another tab is driving the spring; wait until it lets go.",
                  client=intent.client)


def on_disconnect(studio: Studio, intent: Intent) -> None:
    studio.hand.release(intent.client.client_id)


HANDLERS = {Kind.ANCHOR: on_anchor, Kind.TOOL_DRAG: on_tool_drag, Kind.TOOL_CLICK: on_tool_click,
            Kind.GUIDE: on_guide, Kind.NUDGE: on_nudge, Kind.HAND_REFUSED: on_hand_refused,
            Kind.DISCONNECT: on_disconnect}
