"""What the arm and the pen look like: smooth shells of revolution, as visual-only MuJoCo geoms.

The LWR4+ reads as a chain of orange tubes that swell into rounded knuckles at the pitch joints
(2, 4, 6) and meet at thin grey rings at the roll joints, on its grey base (the drum of
:mod:`scenes.robot`), with a grey flange, the black ATI sensor and a pen below it. Each shell is
a surface of revolution (a radius profile r(z) turned about the link's axis, :func:`lathe`)
built with trimesh and added to the MjSpec as a mesh geom with ``contype = conaffinity = 0`` in group 1 (drawn, never colliding). Every body of the arm,
the sensor and the tool has an explicit inertia (:mod:`scenes.robot`), so these geoms carry no
mass: the compiled model's dynamics are those without them (``tests/test_scenes_physics.py``
checks ``qfrc_bias`` and a replay bit for bit).

Lengths in metres, in each body's frame (z along the link, the joint at the origin).
"""

from __future__ import annotations

import mujoco
import numpy as np
import trimesh

from .robot import (FLANGE_OFFSET, JOINT_AXES, JOINT_OFFSETS, KUKA_GREY, KUKA_ORANGE, N_JOINTS,
                    TIP_OFFSET, TIP_RADIUS, TOOL_MOUNT_LENGTH)

SHELL_GROUP = 1  # drawn by the studio (groups 0-2), like the arm's other visual geoms
RING_GREY = (0.30, 0.30, 0.32, 1.0)
PEN_BARREL = (0.10, 0.30, 0.80, 1.0)
PEN_METAL = (0.80, 0.80, 0.84, 1.0)
SECTIONS = 28  # facets around a shell
#: Shell radius of each link at its joints [m] (the LWR4+ narrows toward the wrist).
LINK_RADII = (0.068, 0.066, 0.062, 0.060, 0.055, 0.052, 0.042)
BASE_HEIGHT_M = 0.1  # [m] the base drum
WAIST = 0.84  # a tube's radius mid-way between two joints, relative to its ends
PEN_RADIUS = 0.0055  # [m] the barrel, just over the colliding 5 mm shaft
PEN_POINT_LENGTH = 0.022  # [m] the cone from the barrel down to the ball
PEN_POINT_RADIUS = 0.0028  # [m] where the cone meets the ball


def lathe(profile_rz, sections: int = SECTIONS) -> trimesh.Trimesh:
    """A closed surface of revolution about z from a profile (n, 2) of (r, z) [m] that starts and
    ends on the axis (r = 0), listed from the bottom up."""
    p = np.asarray(profile_rz, dtype=float)
    assert p.ndim == 2 and p.shape[1] == 2 and p[0, 0] == 0 and p[-1, 0] == 0, p
    mesh = trimesh.creation.revolve(p, sections=sections)
    if mesh.volume < 0:
        mesh.invert()
    return mesh


def _arc(r: float, z_center: float, up: bool, n: int = 6) -> np.ndarray:
    """A rounded cap (n, 2), a quarter ellipse 0.75 r high: from the rim (r, z_center) up (or
    down) to the axis."""
    a = np.linspace(0.0, 0.5 * np.pi, n)
    s = 1.0 if up else -1.0
    return np.column_stack([r * np.cos(a), z_center + s * 0.75 * r * np.sin(a)])


def tube_profile(z0: float, z1: float, r0: float, r1: float, waist: float = WAIST,
                 n: int = 14) -> np.ndarray:
    """(r, z) profile of a tube from z0 (radius r0) to z1 (radius r1) that narrows smoothly to
    ``waist`` × the mean radius half-way, with rounded caps at both ends."""
    s = np.linspace(0.0, 1.0, n)
    base = r0 + (r1 - r0) * s
    r = base * (1.0 - (1.0 - waist) * np.sin(np.pi * s) ** 2)
    side = np.column_stack([r, z0 + (z1 - z0) * s])
    low = _arc(r0, z0, up=False)[::-1]  # axis -> rim
    high = _arc(r1, z1, up=True)  # rim -> axis
    return np.vstack([[[0.0, low[0, 1]]], low[1:], side[1:-1], high[:-1], [[0.0, high[-1, 1]]]])


def knuckle(radius: float, half_width: float, sections: int = SECTIONS) -> trimesh.Trimesh:
    """A rounded drum about z (its axis), ``half_width`` either side of z = 0: a pitch joint's
    housing before it is turned onto the joint axis."""
    fillet = 0.35 * radius
    a = np.linspace(0.0, 0.5 * np.pi, 5)
    top = np.column_stack([radius - fillet + fillet * np.cos(a), half_width - fillet
                           + fillet * np.sin(a)])  # rim -> top face
    bottom = np.column_stack([top[::-1, 0], -top[::-1, 1]])
    prof = np.vstack([[[0.0, -half_width]], bottom, top, [[0.0, half_width]]])
    return lathe(prof, sections)


def ring(radius: float, half_height: float) -> trimesh.Trimesh:
    """A thin band about z at z = 0 (the grey line between two roll-joint segments)."""
    return lathe([(0.0, -half_height), (radius, -half_height), (radius, half_height),
                  (0.0, half_height)])


def _turn_onto(mesh: trimesh.Trimesh, axis) -> trimesh.Trimesh:
    """``mesh`` (built about z) turned so that its z axis lies along ``axis`` (3,)."""
    axis = np.asarray(axis, dtype=float)
    if abs(axis[2]) > 0.99:
        return mesh
    T = trimesh.geometry.align_vectors([0.0, 0.0, 1.0], axis)
    out = mesh.copy()
    out.apply_transform(T)
    return out


def link_shells(index: int) -> list[tuple[str, trimesh.Trimesh, tuple]]:
    """(part name, mesh in the body frame, rgba) of link ``index`` (0-based, body ``link{i+1}``):
    a pitch joint's knuckle at the body's origin, a roll joint's ring there, and the tube up to
    the next joint (link 6 has none: joints 6 and 7 coincide; link 7 ends in the grey flange)."""
    length = JOINT_OFFSETS[index + 1][2] if index + 1 < N_JOINTS else FLANGE_OFFSET
    r = LINK_RADII[index]
    parts: list[tuple[str, trimesh.Trimesh, tuple]] = []
    if JOINT_AXES[index][2] == 0:  # a pitch joint: the knuckle across its axis
        parts.append(("knuckle", _turn_onto(knuckle(1.02 * r, 0.95 * r), JOINT_AXES[index]),
                      KUKA_ORANGE))
    elif index > 0:  # a roll joint: the grey ring where the link turns
        parts.append(("ring", ring(1.01 * r, 0.004), RING_GREY))
    if index == N_JOINTS - 1:
        parts.append(("flange", lathe(tube_profile(0.0, length, r, 0.85 * r, waist=0.97)),
                      KUKA_GREY))
    elif length > 0:
        z0 = BASE_HEIGHT_M - 0.01 if index == 0 else 0.0
        r_end = LINK_RADII[index + 1]
        parts.append(("tube", lathe(tube_profile(z0, length, r, r_end)), KUKA_ORANGE))
    return parts


def pen_shells() -> list[tuple[str, trimesh.Trimesh, tuple]]:
    """The pen below the sensor, in the tool body's frame (z down the pen, the ball at
    TIP_OFFSET): a blue barrel, a metal cone down to the ball, a clip and a cap."""
    z_point = TIP_OFFSET - TIP_RADIUS * 0.6 - PEN_POINT_LENGTH  # barrel ends, cone starts
    barrel = lathe([(0.0, TOOL_MOUNT_LENGTH), (0.8 * PEN_RADIUS, TOOL_MOUNT_LENGTH),
                    (PEN_RADIUS, TOOL_MOUNT_LENGTH + 0.004), (PEN_RADIUS, z_point),
                    (0.0, z_point)])
    z_ball = TIP_OFFSET - TIP_RADIUS * 0.6  # the cone meets the ball here
    cone = lathe([(0.0, z_point), (PEN_RADIUS * 0.95, z_point), (PEN_POINT_RADIUS, z_ball),
                  (0.0, z_ball)])
    clip = trimesh.creation.box(extents=(0.0025, 0.0015, 0.045))
    clip.apply_translation((0.0, PEN_RADIUS + 0.0008, TOOL_MOUNT_LENGTH + 0.03))
    return [("pen_barrel", barrel, PEN_BARREL), ("pen_point", cone, PEN_METAL),
            ("pen_clip", clip, PEN_METAL)]


def _add(spec: mujoco.MjSpec, body, name: str, mesh: trimesh.Trimesh, rgba) -> None:
    spec.add_mesh(name=name, uservert=np.asarray(mesh.vertices, dtype=float).ravel().tolist(),
                  userface=np.asarray(mesh.faces, dtype=int).ravel().tolist())
    body.add_geom(name=f"{name}_geom", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=name,
                  rgba=list(rgba), contype=0, conaffinity=0, group=SHELL_GROUP, density=0.0)


def add_visual_shells(spec: mujoco.MjSpec, tool: str = "pen") -> None:
    """Add the shells of :func:`link_shells` (and, for the pen, :func:`pen_shells`) to a spec
    holding the robot of :func:`scenes.robot.add_robot` (visual only: module docstring); the peg
    is drawn by its own geoms."""
    for i in range(N_JOINTS):
        for part, mesh, rgba in link_shells(i):
            _add(spec, spec.body(f"link{i + 1}"), f"shell_link{i + 1}_{part}", mesh, rgba)
    if tool != "pen":
        return
    for part, mesh, rgba in pen_shells():
        _add(spec, spec.body("tool"), f"shell_{part}", mesh, rgba)


__all__ = ["add_visual_shells", "lathe", "link_shells", "pen_shells", "SHELL_GROUP"]
