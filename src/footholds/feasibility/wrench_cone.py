"""Contact wrench cones in halfspace form, and their pull-back onto the CoM's free point.

The wrenches that the feet of a phase can exert with forces inside their (unbounded) friction
pyramids form the contact wrench cone (CWC) ``{sum_g lambda_g v_g : lambda >= 0}``, where the
v_g are the 6D wrenches [e; (p - o) x e] of the pyramid edges e. C-CROC's trick is to write it
as halfspaces ``H w <= 0``: with the wrench affine in the free control point x,
``w_k(x) = E_k x - b_k``, the forces of that phase drop out of the problem and every constraint
node becomes a few rows ``(H E_k) x <= H b_k`` on x alone. In 3D these pile up into a small
polytope whose facets (a handful of rows) carry all of them.

Math only (NumPy / SciPy's Qhull and HiGHS); :mod:`.candidates` uses it for the phases a
candidate foothold does not touch.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError


def cone_facets(generators: np.ndarray) -> np.ndarray:
    """H (n_facets, d) with ``H w <= 0`` exactly on the cone of the rows of ``generators`` (m, d).

    The facets of a pointed cone are the facets through the origin of the convex hull of the
    origin and its (normalized) generators; rows of H are unit normals. Raises ValueError when
    the cone is not full-dimensional (e.g. feet on one line) or not pointed.
    """
    rays = np.asarray(generators, dtype=float)
    rays = rays / np.linalg.norm(rays, axis=1, keepdims=True)
    try:
        hull = ConvexHull(np.vstack([np.zeros(rays.shape[1]), rays]))
    except QhullError as error:
        raise ValueError(f"the cone is not full-dimensional: {error}".splitlines()[0]) from None
    if 0 not in hull.vertices:
        raise ValueError("the cone is not pointed (it contains a line)")
    at_origin = np.any(hull.simplices == 0, axis=1)  # the facets through the apex
    return np.unique(np.round(hull.equations[at_origin, :-1], 12), axis=0)


def irredundant_rows(a: np.ndarray, b: np.ndarray, box: float = 1e3) -> np.ndarray | None:
    """Indices of rows of ``a x <= b`` (x in 3D, or any small dimension) that are facets of
    their polytope within ``|x_i| <= box``; every other row is implied there.

    None when the polytope has no interior (empty, or flat): there is nothing to reduce.
    """
    norms = np.linalg.norm(a, axis=1)
    n = a.shape[1]
    # The Chebyshev centre: a point deepest inside, as Qhull needs one strictly inside.
    lp = linprog(np.r_[np.zeros(n), -1.0], A_ub=np.c_[a, norms], b_ub=b,
                 bounds=[(-box, box)] * n + [(None, box)], method="highs")
    if lp.status != 0 or -lp.fun <= 1e-9:
        return None
    walls = np.vstack([np.eye(n), -np.eye(n)])
    halfspaces = np.c_[np.vstack([a, walls]), -np.concatenate([b, np.full(2 * n, box)])]
    try:
        intersection = HalfspaceIntersection(halfspaces, lp.x[:n])
    except QhullError:
        return None
    facets = {int(i) for facet in intersection.dual_facets for i in facet}
    return np.array(sorted(i for i in facets if i < len(a)), dtype=int)
