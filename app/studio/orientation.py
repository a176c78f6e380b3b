"""The gizmos' orientation and the tool's: one place for the frame of the studio's handles.

The hand's arrows are drawn in the world's own axes (:data:`ARROWS_WXYZ`, w, x, y, z, the
identity): the red arrow points along +x, the green along +y, the blue along +z, as the nudges,
the readouts and viser's small axes in the corner name them (issue 25: turned half a turn about
x, the green arrow pointed along -y and the "+y" nudge moved against it). A gizmo with rotation
rings (the hand's rings, the replay start) rests at :data:`GIZMO_WXYZ`, half a turn about x, its
local z down: drei draws each ring as the quarter arc between its two other local axes, so in the
world's axes the rings ran above the wrist, off the top of the peg's default view (the 6-D
browser test aimed at a ring's middle at pixel row −132 after issues 24 and 25 met); turned, they
lie below and beside the tip. (The start gizmo's green arrow therefore points along −y; it is
placed by dragging, not by the nudges.) The tool pointing straight down is
:data:`scenes.frames.R_TOOL_DOWN` (flange z down, flange y along y), so a gizmo at ``R_gizmo`` asks
for the tool at ``R_gizmo @ GIZMO_TO_TOOL`` and a tool at ``R_tool`` is shown by the gizmo at
``R_tool @ GIZMO_TO_TOOLᵀ``: the gizmo at rest asks for the tool pointing down, and a turn of the
rings by some rotation about a world axis turns the tool by the same rotation about the tip.

A start's tilt is roll, pitch, yaw [deg] about the world x, y, z axes (applied in that order)
from pointing straight down, as ``comply replay --start-rpy`` takes it
(:func:`scenes.frames.tool_rotation_from_rpy`). Pure numpy (and SciPy for the angles).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from scenes.frames import R_TOOL_DOWN, mat_to_quat_wxyz, quat_wxyz_to_mat

#: The world's axes (w, x, y, z): the hand's red, green and blue arrows along +x, +y, +z.
ARROWS_WXYZ = (1.0, 0.0, 0.0, 0.0)
#: A ringed gizmo at rest (w, x, y, z): half a turn about x, its rings below and beside the tip.
GIZMO_WXYZ = (0.0, 1.0, 0.0, 0.0)
#: The tool's frame in the gizmo's at rest (R_gizmo0ᵀ R_TOOL_DOWN: the tool pointing down).
GIZMO_TO_TOOL = quat_wxyz_to_mat(GIZMO_WXYZ).T @ R_TOOL_DOWN


def _unit_wxyz(wxyz) -> np.ndarray:
    q = np.asarray(wxyz, dtype=float).reshape(4)
    n = float(np.linalg.norm(q))
    if not np.isfinite(q).all() or n < 1e-9:
        raise ValueError(f"gizmo orientation: expected a quaternion w, x, y, z, got {list(q)}")
    return q / n


def tool_rotation_from_gizmo(wxyz) -> np.ndarray:
    """The tool orientation R_world_tool (3, 3) a gizmo at ``wxyz`` (4,) asks for."""
    return quat_wxyz_to_mat(_unit_wxyz(wxyz)) @ GIZMO_TO_TOOL


def gizmo_wxyz_from_tool(R_world_tool) -> tuple[float, float, float, float]:
    """The gizmo's ``wxyz`` (4,) that shows the tool at ``R_world_tool`` (3, 3)."""
    q = mat_to_quat_wxyz(np.asarray(R_world_tool, dtype=float) @ GIZMO_TO_TOOL.T)
    if q[0] < 0:
        q = -q
    w, x, y, z = (float(v) for v in q)
    return (w, x, y, z)


def rpy_deg_from_tool(R_world_tool) -> tuple[float, float, float]:
    """Roll, pitch, yaw [deg] about the world x, y, z axes from pointing straight down (the
    inverse of :func:`scenes.frames.tool_rotation_from_rpy`; roll and pitch within ±90°)."""
    R_tilt = np.asarray(R_world_tool, dtype=float) @ R_TOOL_DOWN.T
    r, p, y = Rotation.from_matrix(R_tilt).as_euler("xyz", degrees=True)  # Rz Ry Rx
    return (float(r) + 0.0, float(p) + 0.0, float(y) + 0.0)


def rpy_deg_from_gizmo(wxyz) -> tuple[float, float, float]:
    """The start tilt (roll, pitch, yaw [deg]) a gizmo at ``wxyz`` (4,) shows."""
    return rpy_deg_from_tool(tool_rotation_from_gizmo(wxyz))


def tilt_deg(R_world_tool) -> float:
    """The angle [deg] between the tool's axis and straight down."""
    return float(np.degrees(np.arccos(np.clip(-np.asarray(R_world_tool)[2, 2], -1.0, 1.0))))


__all__ = ["ARROWS_WXYZ", "GIZMO_WXYZ", "GIZMO_TO_TOOL", "tool_rotation_from_gizmo",
           "gizmo_wxyz_from_tool", "rpy_deg_from_tool", "rpy_deg_from_gizmo", "tilt_deg"]
