"""The teacher's hand in the scene: a translation gizmo whose position is the anchor of the
virtual spring, and the wrist above the tool as a second handle. Their callbacks only submit
intents (ANCHOR, TOOL_DRAG, TOOL_CLICK, HAND_REFUSED); what those do is :mod:`app.studio.
hand_moves`.

**Handles that do what they show, in the world's colours.** The gizmo sits at the anchor in the
world's axes (:data:`app.studio.orientation.ARROWS_WXYZ`): red along +x, green along +y, blue along
+z, as the nudges and the readouts name them (issue 25; turned half a turn about x, as it was
for issue 9, its green arrow pointed along -y and the "+y" nudge moved against it). Its blue arrow
runs up along the pen, drawn over it (``depth_test=False``), and ends below the force sensor
(:data:`HAND_GIZMO_SCALE`): the pen itself is not a handle, so a grab anywhere on that arrow takes
the arrow. (Issue 9 measured why it must not be one: the pen, the sensor and the wrist are nearer
the camera than an arrow inside them, viser gives the pointer to the nearest handle, and a grab
on the arrowhead took the wrist's camera-facing drag instead, 18-24° off vertical.) The force
sensor and the wrist above it (:data:`app.studio.studio.TOOL_BODIES`) can be grabbed and dragged:
the anchor follows the pointer on a plane facing the camera through the grab point, offset so the
grab starts with the spring at rest; hovering them outlines them (they are clickable: a click
lets go, the anchor jumps to the tip and the spring goes slack).

**Rings apart from the arrows** (issue 25 item 6). With rotation the hand's turn is a second gizmo
at the anchor, :attr:`Hand.rings`: rotation arcs only (no arrows, no planes), larger than the
arrows' gizmo (:data:`RINGS_SCALE`: the arcs run out beyond the arrows' tips, so a grab on the
middle of one cannot take an arrow or a plane) and drawn thick (:data:`RINGS_LINE_WIDTH`); at that
radius a pixel of drag turns the tool less (a gentler gain: the turn is the angle swept about
the centre). The arrows' gizmo is never turned: its arrows keep the world's axes
however the tool is tilted; the rings (resting half a turn about x, so that they lie below and
beside the tip: :data:`app.studio.orientation.GIZMO_WXYZ`) show the tilt.

The gizmo lives in the shared scene, so every tab sees it. One tab drives at a time: the first
whose drag starts owns the hand until its drag ends or it disconnects; drags from other tabs are
ignored (and the gizmo snaps back for them). :attr:`Hand.driver` is the one field the hand keeps
itself: viser's callback threads write it, under the hand's lock, before any intent exists.
"""

from __future__ import annotations

import threading
from typing import Callable

import numpy as np
import viser

from .intents import HandMove, Intent, Kind, ToolDrag, quat4, vec3
from .orientation import ARROWS_WXYZ, GIZMO_WXYZ

#: [m] the arrows' length: the blue one, up along the pen, ends 3.5 cm below the force sensor
#: (the pen is 13.5 cm long), so that no handle lies in front of it from the default view
HAND_GIZMO_SCALE = 0.10
#: [m] the rings' gizmo: drei's rotation arcs (its ``AxisRotator``) are quarter circles of 0.65
#: times the scale, so these run at 0.12 m, beyond the 0.10 m arrows' tips (where one grabs them,
#: clear of either arrow); drei raycasts a line 4 × as wide as drawn
RINGS_SCALE = 0.19
RINGS_LINE_WIDTH = 7.0  # [px] (the default is 2.5)
#: The hand's label, in the gizmo's frame: beside the tip, below it, clear of arrows and pen.
LABEL_LOCAL_M = (0.045, -0.02, -0.02)


class Hand:
    def __init__(self, server: viser.ViserServer, position: np.ndarray,
                 submit: Callable[[Intent], None]):
        self._submit = submit
        self._lock = threading.Lock()
        self.driver: int | None = None  # client id of the driving tab
        self.rings_shown = False
        self.gizmo = server.scene.add_transform_controls(
            "/hand", scale=HAND_GIZMO_SCALE, disable_rotations=True, depth_test=False,
            position=np.asarray(position, dtype=float), wxyz=ARROWS_WXYZ, opacity=0.9)
        self.gizmo.on_update(self._on_update)
        self.rings = server.scene.add_transform_controls(
            "/hand_rings", scale=RINGS_SCALE, line_width=RINGS_LINE_WIDTH, disable_axes=True,
            disable_sliders=True, depth_test=False, position=np.asarray(position, dtype=float),
            wxyz=GIZMO_WXYZ, opacity=0.9, visible=False)
        self.rings.on_update(self._on_update)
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
        # a turn of the rings: the anchor stays where the arrows are (viser's events name their
        # gizmo; a scripted event without one is the arrows')
        if getattr(event, "target", None) is self.rings:
            self._submit(Intent(Kind.ANCHOR, HandMove(vec3(self.gizmo.position),
                                                      from_gizmo=True,
                                                      gizmo_wxyz=quat4(self.rings.wxyz))))
            return
        self._submit(Intent(Kind.ANCHOR, HandMove(vec3(self.gizmo.position), from_gizmo=True)))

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
        """Move the gizmo (and its rings) from Python (does not fire the callback)."""
        p = np.asarray(position, dtype=float)
        self.gizmo.position = p
        self.rings_to(p)

    def rings_to(self, position: np.ndarray) -> None:
        """The rings to where the anchor is (the arrows' gizmo dragged there by a tab)."""
        p = np.asarray(position, dtype=float)
        if not np.allclose(self.rings.position, p, atol=1e-9):
            self.rings.position = p

    def turn_to(self, wxyz) -> None:
        """Turn the rings from Python to show the hand's tilt (does not fire the callback)."""
        if not np.allclose(self.rings.wxyz, wxyz, atol=1e-9):
            self.rings.wxyz = tuple(float(v) for v in wxyz)

    def show_rotations(self, on: bool) -> None:
        """The rotation rings shown (``on``) or hidden; with them the arrows' plane squares are
        hidden (they lay over the tool's tip, where one looks to see its tilt)."""
        self.rings_shown = bool(on)
        if self.gizmo.disable_sliders != self.rings_shown:
            self.gizmo.disable_sliders = self.rings_shown
        visible = self.rings_shown and self.gizmo.visible
        if self.rings.visible != visible:
            self.rings.visible = visible

    def show_axes(self, active_axes: tuple[bool, bool, bool]) -> None:
        """Only these handles (world x, y, z; the turned frame keeps each axis on its line)."""
        if tuple(self.gizmo.active_axes) != tuple(active_axes):
            self.gizmo.active_axes = tuple(active_axes)

    def show(self, visible: bool) -> None:
        if self.gizmo.visible != visible:
            self.gizmo.visible = visible
        self.show_rotations(self.rings_shown)
