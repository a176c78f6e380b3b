"""The teacher's hand: a translation gizmo whose position is the anchor of the virtual spring.

The tool itself can be dragged too (:meth:`Hand.attach_tool`): the anchor then follows the
pointer on a camera-aligned plane through the grab point, offset so that the grab starts with the
spring at rest. The gizmo lives in the shared scene, so every tab sees it. One tab drives at a time: the first
whose drag starts owns the hand until its drag ends or it disconnects; drags from other tabs are
ignored (and the gizmo snaps back for them). Callbacks only record intent: each accepted update
puts ``("anchor", position=...)`` on the studio's queue.
"""

from __future__ import annotations

import threading

import numpy as np
import viser

HAND_GIZMO_SCALE = 0.15  # [m]


class Hand:
    def __init__(self, server: viser.ViserServer, position: np.ndarray, put):
        self._put = put
        self._lock = threading.Lock()
        self.driver: int | None = None  # client id of the driving tab
        self.gizmo = server.scene.add_transform_controls(
            "/hand", scale=HAND_GIZMO_SCALE, disable_rotations=True, depth_test=False,
            position=np.asarray(position, dtype=float), opacity=0.9)
        self.gizmo.on_update(self._on_update)

    def _on_update(self, event) -> None:
        cid = event.client_id if event.client is not None else None
        phase = getattr(event, "phase", "update")
        with self._lock:
            if phase == "start" and self.driver is None:
                self.driver = cid
            if cid is not None and self.driver is not None and cid != self.driver:
                self._put("hand_refused", client=event.client)
                return
            if phase == "end" and cid == self.driver:
                self.driver = None
        self._put("anchor", position=np.array(self.gizmo.position, dtype=float),
                  phase=phase)

    def attach_tool(self, nodes) -> None:
        """Let the user drag these mesh handles (the tool's) as well as the gizmo."""
        for node in nodes:
            node.on_drag("left")(self._on_tool_drag)

    def _on_tool_drag(self, event) -> None:
        cid = event.client_id
        with self._lock:
            if event.phase == "start" and self.driver is None:
                self.driver = cid
            if self.driver is not None and cid != self.driver:
                self._put("hand_refused", client=event.client)
                return
            if event.phase == "end":
                self.driver = None
        self._put("tool_drag", phase=event.phase,
                  grab=np.array(event.start_position, dtype=float),
                  pointer=np.array(event.end_position, dtype=float))

    def release(self, client_id: int) -> None:
        """A driving tab went away: the hand is free again."""
        with self._lock:
            if self.driver == client_id:
                self.driver = None

    def move_to(self, position: np.ndarray) -> None:
        """Move the gizmo from Python (does not fire the callback)."""
        self.gizmo.position = np.asarray(position, dtype=float)
