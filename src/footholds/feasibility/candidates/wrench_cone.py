"""Contact wrench cones and polytopes in halfspace form.

The wrenches that the feet of a phase can exert with forces inside their friction pyramids
form the contact wrench cone (CWC) ``{sum_g lambda_g v_g : lambda >= 0}``, where the v_g are the
6D wrenches [e; (p - o) x e] of the pyramid edges e; with a normal-force bound per foot, a
polytope. C-CROC's trick is to write the set as halfspaces ``H w <= h``: a node's wrench is
affine in the CoM's free point (and L_dot), so the forces that produce it drop out of the
problem (:mod:`.wrench_space`).

Math only (NumPy / SciPy's Qhull).
"""

from __future__ import annotations

import numpy as np


def cone_facets(generators: np.ndarray) -> np.ndarray:
    """H (n_facets, d) with ``H w <= 0`` exactly on the cone of the rows of ``generators`` (m, d).

    Rows of H are unit normals. The cone is cut by a hyperplane a.w = 1 with a.g > 0 for every
    generator g (a: the mean direction of the generators), and its facets are those of the
    (d-1)-dimensional polytope the cut makes, by Qhull: about half the time of the hull of the
    generators and the origin in d dimensions, which is used where no such a is found. Raises
    ValueError when the cone is not full-dimensional (e.g. feet on one line) or not pointed.
    """
    rays = _unit_rows(generators)
    cut = _cut_hull(rays)
    if cut is None:
        return cone_facets_through_origin(rays)
    return _cut_facets(*cut)


def cone_triangulation(generators: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(H, simplices): the facets of :func:`cone_facets` and a triangulation of the cone into
    simplicial cones, each spanned by d of the generators (rows of ``simplices``, (n, d),
    indices into ``generators``); their union is the cone. None where the cone has no cut
    hyperplane (the facets are then :func:`cone_facets_through_origin`'s, without simplices).

    The triangulation pulls the cut polytope's vertices to one of them: the cones over that
    vertex and each facet simplex (Qhull's triangulated facets) whose hyperplane does not hold
    it, but the flat ones. Raises ValueError as :func:`cone_facets`.
    """
    rays = _unit_rows(generators)
    cut = _cut_hull(rays)
    if cut is None:
        return None
    hull = cut[0]
    apex = int(hull.vertices[0])
    # The facets whose hyperplane holds the apex (those with it as a vertex, and the other pieces
    # of a triangulated facet through it) make no cone with it.
    distance = hull.equations[:, :-1] @ hull.points[apex] + hull.equations[:, -1]
    facing = distance < -1e-9
    simplices = np.column_stack([np.full(int(facing.sum()), apex), hull.simplices[facing]])
    # Qhull's triangulation of a facet with more vertices than its dimension can hold flat
    # simplices; they cover nothing the others do not.
    volumes = np.abs(np.linalg.det(rays[simplices]))
    return _cut_facets(*cut), simplices[volumes > 1e-9 * volumes.max(initial=0.0)]


def _unit_rows(generators: np.ndarray) -> np.ndarray:
    rays = np.asarray(generators, dtype=float)
    return rays / np.linalg.norm(rays, axis=1, keepdims=True)


def _cut_hull(rays: np.ndarray):
    """Qhull's hull of the unit ``rays`` cut by a.w = 1 (a: their mean direction), with a and the
    cut's basis; None where some ray is (nearly) orthogonal to a."""
    direction = rays.sum(axis=0)
    direction /= max(np.linalg.norm(direction), 1e-300)
    heights = rays @ direction
    if np.min(heights) <= 1e-6:
        return None
    basis = np.linalg.svd(np.eye(rays.shape[1]) - np.outer(direction, direction))[0][:, :-1]  # the cut's directions
    return _hull((rays / heights[:, None]) @ basis), direction, basis


def _cut_facets(hull, direction: np.ndarray, basis: np.ndarray) -> np.ndarray:
    # A facet n.y + c <= 0 of the cut, y = B' w / (a.w), is (B n + c a).w <= 0 on the cone.
    normals = hull.equations[:, :-1] @ basis.T + np.outer(hull.equations[:, -1], direction)
    return _unique_rows(normals / np.linalg.norm(normals, axis=1, keepdims=True))


def cone_facets_through_origin(rays: np.ndarray) -> np.ndarray:
    """The facets through the origin of the hull of the origin and the (unit) rays."""
    hull = _hull(np.vstack([np.zeros(rays.shape[1]), rays]))
    if 0 not in hull.vertices:
        raise ValueError("the cone is not pointed (it contains a line)")
    at_origin = np.any(hull.simplices == 0, axis=1)  # the facets through the apex
    return _unique_rows(hull.equations[at_origin, :-1])


def _hull(points: np.ndarray):
    """Qhull's convex hull of ``points``; a ValueError where they span less than their space."""
    from scipy.spatial import ConvexHull, QhullError  # scipy.spatial, a heavy import: loaded at the first cone

    try:
        return ConvexHull(points)
    except QhullError as error:
        raise ValueError(f"the cone is not full-dimensional: {error}".splitlines()[0]) from None


def _unique_rows(normals: np.ndarray) -> np.ndarray:
    """Qhull triangulates: a facet comes back once per simplex of it."""
    return np.unique(np.round(normals, 12), axis=0)


def wrench_polytope(generators: np.ndarray, n_legs: int, f_max: float | None) -> tuple[np.ndarray, np.ndarray]:
    """(H, h) with ``H w <= h`` exactly on the wrenches feet can exert with bounded forces.

    ``generators`` (4 n_legs, 6): each foot's pyramid-edge wrenches (unit normal force), foot
    by foot, as :func:`~footholds.feasibility.model.dynamics.wrench_generators` gives them. The set is
    ``{sum_g lambda_g v_g : lambda >= 0, sum over each foot's edges <= f_max}`` (f.n <= f_max
    per foot); with ``f_max`` None it is the cone, and h = 0. Rows of H are unit normals.

    With a bound it is the Minkowski sum of the feet's truncated pyramids, found as a slice: the
    cone of (f_max v_g, e_i) and (0, e_i) over each foot i (the second is the foot's unused
    share) holds the polytope at t = (1, ..., 1), so its facets H_w w + H_t t <= 0 give
    ``H_w w <= -sum H_t``. Raises ValueError where the set is not full-dimensional.
    """
    rays = np.asarray(generators, dtype=float)
    if f_max is None:
        facets = cone_facets(rays)
        return facets, np.zeros(len(facets))
    share = np.repeat(np.eye(n_legs), 4, axis=0)
    lifted = np.vstack([np.c_[f_max * rays, share], np.c_[np.zeros((n_legs, rays.shape[1])), np.eye(n_legs)]])
    facets = cone_facets(lifted)
    h_w, h = facets[:, : rays.shape[1]], -facets[:, rays.shape[1] :].sum(axis=1)
    norms = np.linalg.norm(h_w, axis=1)
    keep = norms > 1e-9  # the rest only say that a foot's share is not negative
    return h_w[keep] / norms[keep, None], h[keep] / norms[keep]
