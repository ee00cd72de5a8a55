"""Triangles for the viewer: the terrain from the simulator's ground pieces, a box for the cells,
and which cell a click's ray hits."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ...sim.terrain_geometry import GroundBox, GroundHeightField, GroundPlane, terrain_geometry
from ...terrain import HeightMap, Terrain

TERRAIN_RESOLUTION_M = 0.01
"""Node spacing [m] of a terrain drawn as a height field (maps, rough ground); analytic stairs and
gaps are drawn as exact boxes."""
MAX_TERRAIN_NODES = 400_000
"""The height field's resolution is coarsened until it has at most this many nodes."""


class TriangleMesh(NamedTuple):
    """Vertices (V, 3) [m], world frame, and faces (F, 3) (indices into the vertices, counter-clockwise
    seen from outside)."""

    vertices: np.ndarray
    faces: np.ndarray


def terrain_mesh(terrain: Terrain, x_range_m, y_range_m) -> TriangleMesh:
    """The ground over ``x_range_m`` × ``y_range_m`` [m]: the pieces of
    :func:`footholds.sim.terrain_geometry.terrain_geometry` (the simulator's own ground: a plane,
    boxes whose tops are the treads, or a height field) as one mesh. A height map's range is
    clipped to its bounds."""
    x_range, y_range = _clipped(terrain, x_range_m, y_range_m)
    nodes = (x_range[1] - x_range[0]) * (y_range[1] - y_range[0]) / TERRAIN_RESOLUTION_M**2
    resolution_m = TERRAIN_RESOLUTION_M * max(1.0, float(np.sqrt(nodes / MAX_TERRAIN_NODES)))
    meshes = []
    for piece in terrain_geometry(terrain, x_range, y_range, resolution_m=resolution_m):
        if isinstance(piece, GroundPlane):
            meshes.append(_quad(x_range, y_range, piece.height_m))
        elif isinstance(piece, GroundBox):
            meshes.append(box_mesh(piece.center_w, piece.half_size_m))
        elif isinstance(piece, GroundHeightField):
            meshes.append(_height_field(piece))
    return merge(meshes)


def box_mesh(center_w, half_size_m) -> TriangleMesh:
    """An axis-aligned box: 8 vertices, 12 triangles facing out."""
    c, h = np.asarray(center_w, dtype=float), np.asarray(half_size_m, dtype=float)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    faces = np.array(
        [
            [0, 1, 3], [0, 3, 2],  # -x
            [4, 6, 7], [4, 7, 5],  # +x
            [0, 4, 5], [0, 5, 1],  # -y
            [2, 3, 7], [2, 7, 6],  # +y
            [0, 2, 6], [0, 6, 4],  # -z
            [1, 5, 7], [1, 7, 3],  # +z
        ]
    )  # fmt: skip
    return TriangleMesh(c + corners * h, faces)


def merge(meshes) -> TriangleMesh:
    """One mesh of several."""
    vertices, faces, offset = [], [], 0
    for mesh in meshes:
        vertices.append(mesh.vertices)
        faces.append(mesh.faces + offset)
        offset += len(mesh.vertices)
    if not vertices:
        return TriangleMesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=int))
    return TriangleMesh(np.concatenate(vertices), np.concatenate(faces))


def pick_cell(cells_w, half_size_m: float, ray_origin_w, ray_direction_w) -> tuple[int, int] | None:
    """The cell whose top square (centre ``cells_w[i, j]``, half side ``half_size_m`` [m],
    horizontal) the ray hits first, None if it hits none. ``cells_w`` is (rows, columns, 3)."""
    cells = np.asarray(cells_w, dtype=float)
    origin, direction = np.asarray(ray_origin_w, dtype=float), np.asarray(ray_direction_w, dtype=float)
    if abs(direction[2]) < 1e-12:
        return None
    t = (cells[..., 2] - origin[2]) / direction[2]  # where the ray crosses each cell's plane
    hit = origin[:2] + t[..., None] * direction[:2]
    inside = (t > 0.0) & np.all(np.abs(hit - cells[..., :2]) <= half_size_m, axis=-1)
    if not inside.any():
        return None
    i, j = np.unravel_index(int(np.argmin(np.where(inside, t, np.inf))), inside.shape)
    return int(i), int(j)


def _quad(x_range, y_range, z_m: float) -> TriangleMesh:
    (x0, x1), (y0, y1) = x_range, y_range
    vertices = np.array([[x0, y0, z_m], [x1, y0, z_m], [x1, y1, z_m], [x0, y1, z_m]])
    return TriangleMesh(vertices, np.array([[0, 1, 2], [0, 2, 3]]))


def _height_field(field: GroundHeightField) -> TriangleMesh:
    """Two triangles per grid cell, nodes at the field's heights (as MuJoCo interpolates it)."""
    x, y = np.meshgrid(field.x_m, field.y_m)
    vertices = np.column_stack([x.ravel(), y.ravel(), np.asarray(field.heights_m).ravel()])
    ny, nx = field.heights_m.shape
    k = np.arange(ny * nx).reshape(ny, nx)[:-1, :-1].ravel()
    faces = np.concatenate([np.column_stack([k, k + 1, k + nx + 1]), np.column_stack([k, k + nx + 1, k + nx])])
    return TriangleMesh(vertices, faces)


def _clipped(terrain: Terrain, x_range_m, y_range_m) -> tuple[tuple[float, float], tuple[float, float]]:
    x_range = (float(x_range_m[0]), float(x_range_m[1]))
    y_range = (float(y_range_m[0]), float(y_range_m[1]))
    if isinstance(terrain, HeightMap):
        (mx0, mx1), (my0, my1) = terrain.bounds
        x_range = (max(x_range[0], mx0), min(x_range[1], mx1))
        y_range = (max(y_range[0], my0), min(y_range[1], my1))
        if x_range[1] <= x_range[0] or y_range[1] <= y_range[0]:  # the region is off the map: the whole map
            x_range, y_range = (mx0, mx1), (my0, my1)
    return x_range, y_range
