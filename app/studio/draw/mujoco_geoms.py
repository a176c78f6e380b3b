"""MuJoCo geoms drawn as viser meshes.

One viser frame per MuJoCo body (``/world/body_<id>``) carries that body's geoms as child meshes at
their body-frame pose (``geom_pos``, ``geom_quat``); each frame's pose is then set from
``data.xpos`` / ``data.xquat`` (both MuJoCo's w, x, y, z quaternion order, the same as viser's, so
no conversion). Bodies welded to the world are drawn once and never updated. Primitive geoms are
built with trimesh; mesh geoms come from ``model.mesh_vert`` / ``model.mesh_face``.
"""

from __future__ import annotations

import mujoco
import numpy as np
import trimesh
import viser

#: Geom groups drawn (MuJoCo's viewer shows groups 0-2 by default; 3+ are collision/helpers).
VISIBLE_GROUPS = (0, 1, 2)
#: Whether bodies cast shadows (a shadow pass per frame costs a software renderer dearly).
CAST_SHADOWS = True
#: Size of a plane whose ``geom_size`` is zero ("infinite") [m].
INFINITE_PLANE_HALF_SIZE_M = 1.5
#: Opacity of a body drawn see-through (:meth:`MjDrawing.see_through`).
SEE_THROUGH_OPACITY = 0.22


def geom_trimesh(model: mujoco.MjModel, geom_id: int) -> trimesh.Trimesh | None:
    """The geom as a mesh in its own frame, or None for types we do not draw (hfield, sdf)."""
    gtype = int(model.geom_type[geom_id])
    size = model.geom_size[geom_id]
    G = mujoco.mjtGeom
    if gtype == G.mjGEOM_PLANE:
        hx = size[0] if size[0] > 0 else INFINITE_PLANE_HALF_SIZE_M
        hy = size[1] if size[1] > 0 else INFINITE_PLANE_HALF_SIZE_M
        box = trimesh.creation.box(extents=(2 * hx, 2 * hy, 0.002))
        box.apply_translation((0.0, 0.0, -0.001))
        return box
    if gtype == G.mjGEOM_SPHERE:
        return trimesh.creation.icosphere(subdivisions=2, radius=size[0])
    if gtype == G.mjGEOM_ELLIPSOID:
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        mesh.apply_scale(size[:3])
        return mesh
    if gtype == G.mjGEOM_CAPSULE:
        return trimesh.creation.capsule(height=2 * size[1], radius=size[0], count=(12, 12))
    if gtype == G.mjGEOM_CYLINDER:
        return trimesh.creation.cylinder(radius=size[0], height=2 * size[1], sections=20)
    if gtype == G.mjGEOM_BOX:
        return trimesh.creation.box(extents=2 * size[:3])
    if gtype == G.mjGEOM_MESH:
        mesh_id = int(model.geom_dataid[geom_id])
        v0, nv = model.mesh_vertadr[mesh_id], model.mesh_vertnum[mesh_id]
        f0, nf = model.mesh_faceadr[mesh_id], model.mesh_facenum[mesh_id]
        return trimesh.Trimesh(model.mesh_vert[v0:v0 + nv].copy(),
                               model.mesh_face[f0:f0 + nf].copy(), process=False)
    return None


def _is_static(model: mujoco.MjModel, body_id: int) -> bool:
    """True when the body is welded to the world (never moves) and is not a mocap body."""
    return int(model.body_weldid[body_id]) == 0 and int(model.body_mocapid[body_id]) < 0


class MjDrawing:
    """Draws ``model`` under ``root`` in a viser scene and follows an ``MjData`` with :meth:`update`."""

    def __init__(self, scene: viser.SceneApi, model: mujoco.MjModel, root: str = "/world"):
        self.model = model
        self.root = root
        self._frames: dict[int, viser.FrameHandle] = {}
        self._moving: list[int] = []
        self._nodes: list = []
        self._nodes_by_body: dict[int, list] = {}
        self._opacity: dict[int, float | None] = {}  # id(node) -> the geom's own opacity
        self._see_through: frozenset[int] = frozenset()
        for body_id in range(model.nbody):
            geoms = [g for g in range(model.ngeom)
                     if model.geom_bodyid[g] == body_id
                     and int(model.geom_group[g]) in VISIBLE_GROUPS
                     and model.geom_rgba[g, 3] > 0.01]
            if not geoms:
                continue
            frame = scene.add_frame(f"{root}/body_{body_id}", show_axes=False,
                                    position=model.body_pos[body_id] if body_id == 0 else (0, 0, 0))
            self._frames[body_id] = frame
            if not _is_static(model, body_id):
                self._moving.append(body_id)
            for g in geoms:
                mesh = geom_trimesh(model, g)
                if mesh is None:
                    continue
                rgba = model.geom_rgba[g]
                node = scene.add_mesh_simple(
                    f"{root}/body_{body_id}/geom_{g}",
                    vertices=np.asarray(mesh.vertices, dtype=np.float32),
                    faces=np.asarray(mesh.faces, dtype=np.uint32),
                    color=tuple(int(255 * c) for c in rgba[:3]),
                    opacity=None if rgba[3] >= 0.99 else float(rgba[3]),
                    flat_shading=int(model.geom_type[g]) in (mujoco.mjtGeom.mjGEOM_BOX,
                                                             mujoco.mjtGeom.mjGEOM_PLANE),
                    position=model.geom_pos[g], wxyz=model.geom_quat[g],
                    cast_shadow=CAST_SHADOWS,
                    receive_shadow=int(model.geom_type[g]) == mujoco.mjtGeom.mjGEOM_PLANE)
                self._nodes.append(node)
                self._nodes_by_body.setdefault(body_id, []).append(node)
                self._opacity[id(node)] = None if rgba[3] >= 0.99 else float(rgba[3])

    @property
    def moving_bodies(self) -> list[int]:
        return list(self._moving)

    def nodes_of(self, body_names) -> list:
        """The mesh handles drawn for the named bodies (unknown names are skipped)."""
        out = []
        for name in body_names:
            bid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
            out.extend(self._nodes_by_body.get(bid, []))
        return out

    def see_through(self, body_names, on: bool = True) -> None:
        """Draw the named bodies at :data:`SEE_THROUGH_OPACITY` (an x-ray of the fixture), or
        as they are (``on=False``); nothing is sent when it is already so."""
        ids = frozenset(mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, n)
                        for n in body_names) if on else frozenset()
        if ids == self._see_through:
            return
        for bid in self._see_through | ids:
            for node in self._nodes_by_body.get(bid, []):
                node.opacity = SEE_THROUGH_OPACITY if bid in ids else self._opacity[id(node)]
                node.cast_shadow = bid not in ids
        self._see_through = ids

    @property
    def n_meshes(self) -> int:
        return len(self._nodes)

    def update(self, data: mujoco.MjData, static_too: bool = False) -> None:
        """Set every moving body's frame from ``data.xpos`` / ``data.xquat`` (w, x, y, z)."""
        ids = self._frames.keys() if static_too else self._moving
        for body_id in ids:
            frame = self._frames[body_id]
            frame.position = data.xpos[body_id]
            frame.wxyz = data.xquat[body_id]

    def remove(self) -> None:
        for frame in self._frames.values():
            frame.remove()
        self._frames.clear()
        self._moving.clear()
        self._nodes.clear()
        self._nodes_by_body.clear()
