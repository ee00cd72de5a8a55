"""The nonlinear formulation's functions for IPOPT, through its lifted angular terms.

Every sample's angular terms y_s = (R^T L_dot, L_dot) depend on the NLP's variables x only
through v_s = (Theta, Theta_dot, Theta_ddot) at the sample, which is linear in x and the
parameters p with constant matrices (the orientation Bezier's basis at the sample):

    v = D x + D_p p.

:mod:`.nlp` writes the NLP with y as symbols, in which its constraints g are linear
(with coefficients in p) and its cost is sum_s |R^T L_dot_s|^2 plus terms without y. The
functions IPOPT calls are then

    f, g                = lifted f, g at y(v)
    grad f              = df/dx + D^T [(dy_s/dv_s)^T df/dy_s]_s
    jac g               = dg/dx + dg/dy blockdiag(dy_s/dv_s) D
    hess (lam_f f + lam_g . g) = rest + D^T blockdiag(d2 psi_s/dv2) D

with "rest" the Hessian at fixed y (linear in the multipliers with constant coefficients: the
CoM terms are bilinear or quadratic) and psi_s the part of the Lagrangian sample s's
orientation enters. The per-sample functions (:func:`.symbolic.orientation_functions`) are
evaluated over all samples by one mapped call, compiled to machine code where the machine
allows (:mod:`.compiled`), and assembled by constant sparse matrices. These are the same
matrices as CasADi's derivatives of the whole NLP (tests check them); they cost a fraction of
the operations and build several times faster, because CasADi never differentiates the whole
expression graph of the orientation.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse as sp

from ..model import symbolic
from .compiled import compiled


def local_functions() -> tuple[ca.Function, ca.Function, ca.Function, ca.Function]:
    """(terms, vjp, jacobian, hessian) of one sample (:func:`.symbolic.orientation_functions`),
    compiled where possible."""
    return compiled("footholds_orientation", symbolic.orientation_functions())


def substitute_terms(v: ca.SX, y: ca.SX, inertia: ca.SX, *expressions: ca.SX) -> list[ca.SX]:
    """``expressions`` with the lifted symbols y replaced by the angular terms they stand for."""
    terms = symbolic.orientation_functions()[0]
    values = ca.vertcat(*(terms(v[9 * s : 9 * s + 9], inertia) for s in range(v.shape[0] // 9)))
    return ca.substitute(list(expressions), [y], [values])


def wrench_matrix(p, n_rows: int, n_cols: int, rows, cols, params):
    """The sparse matrix W(p) (SX or MX, as ``p``) of entries p[params[k]] at (rows[k], cols[k])."""
    sparsity, position = _sparsity_of((n_rows, n_cols), (np.asarray(rows), np.asarray(cols)))
    order = np.empty(sparsity.nnz(), dtype=int)
    order[position(rows, cols)] = params  # the entries in the sparsity's (column-major) order
    return type(p)(sparsity, p[order.tolist()])


def nlp_functions(
    x: ca.SX,
    p: ca.SX,
    v: ca.SX,
    y: ca.SX,
    inertia: ca.SX,
    cost: ca.SX,
    g: ca.SX,
    curved: list[int],
    wrench: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> dict[str, ca.Function]:
    """IPOPT's functions of an NLP written with lifted angular terms (see the module).

    Args:
        x, p: The variables and parameters.
        v: Every sample's (Theta, Theta_dot, Theta_ddot), stacked (9 per sample), linear in x, p.
        y: The symbols standing for every sample's (R^T L_dot, L_dot), stacked (6 per sample).
        inertia: The body inertia (3 x 3) in terms of p.
        cost: The objective in x, p and y.
        g: The constraints in x, p and y but for the linear part -W(p) x, W given by ``wrench``
            (rows, columns, parameters: its entries, see :func:`wrench_matrix`).
        curved: The variables the Lagrangian is not linear in, y held fixed.

    Returns:
        "oracle" (x, p) -> (f, g), and nlpsol's "grad_f", "jac_g" and "hess_lag".
    """
    terms, vjp, jacobian, hessian = local_functions()
    n_x, n = x.shape[0], v.shape[0] // 9
    d = sp.csr_matrix(ca.DM(ca.evalf(ca.jacobian(v, x))).sparse())  # evalf fails unless v is linear
    d_p = ca.DM(ca.evalf(ca.jacobian(v, p)))
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.shape[0])
    constraint_part = ca.dot(lam_g, g)
    dg_dy = ca.jacobian(g, y)
    if ca.depends_on(dg_dy, ca.vertcat(x, y)):
        raise ValueError("the constraints must be linear in the lifted angular terms, with coefficients in p")
    df_dy = ca.gradient(cost, y)
    body = np.tile(np.r_[np.ones(3), np.zeros(3)], n)  # the R^T L_dot entries of y
    d2f_dy2 = ca.jacobian(df_dy, y)
    if ca.depends_on(ca.vertcat(df_dy, d2f_dy2.nz[:]), ca.vertcat(x, p)) or not np.array_equal(
        np.array(ca.evalf(d2f_dy2)), np.diag(2.0 * body)
    ):
        raise ValueError("the cost's angular part must be sum_s |R^T L_dot_s|^2, apart from terms without them")
    dg_dx = ca.jacobian(g, x)
    rest = ca.SX(n_x, n_x)  # the Hessian at fixed y, from g's Jacobian: its rows' curvature in x
    rest[curved, curved] = ca.hessian(lam_f * cost, x[curved])[0] + ca.jacobian(dg_dx[:, curved].T @ lam_g, x[curved])

    mx_x, mx_p = ca.MX.sym("x", n_x), ca.MX.sym("p", p.shape[0])
    mx_lam_f, mx_lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g.shape[0])
    mx_v = ca.reshape(_dm(d) @ mx_x + d_p @ mx_p, 9, n)  # column s: v_s
    mx_inertia = ca.Function("inertia", [p], [inertia])(mx_p)
    mx_y = ca.vec(terms.map(n)(mx_v, mx_inertia))
    mx_w = wrench_matrix(mx_p, g.shape[0], n_x, *wrench)  # -W(p) x: g's part linear in x
    # The oracle with the compiled terms: nlpsol derives no function from it (its derivatives are
    # the three below, and the solver is made with no_nlp_grad). f and g are separate calls, so
    # that IPOPT's evaluations of f alone or g alone compute only what they need.
    f_val = ca.Function("lifted_f", [x, p, y], [cost])(mx_x, mx_p, mx_y)
    g_val = ca.Function("lifted_g", [x, p, y], [g])(mx_x, mx_p, mx_y) - mx_w @ mx_x
    oracle = ca.Function("footholds_nlp", [mx_x, mx_p], [f_val, g_val], ["x", "p"], ["f", "g"])

    f_val, df_dx, df_dy = ca.Function("lifted_grad_f", [x, p, y], [cost, ca.gradient(cost, x), df_dy])(mx_x, mx_p, mx_y)
    through_y = ca.vec(vjp.map(n)(mx_v, mx_inertia, ca.reshape(df_dy, 6, n)))
    grad_f = ca.Function(
        "footholds_grad_f", [mx_x, mx_p], [f_val, df_dx + _dm(d.T) @ through_y], ["x", "p"], ["f", "grad_f_x"]
    )

    g_val, mx_dg_dx = ca.Function("lifted_jac_g", [x, p, y], [g, dg_dx])(mx_x, mx_p, mx_y)
    local = jacobian.sparsity_out(0)
    dy_dx_sparsity, dy_dx_map = _chain_map(d, np.array(local.get_triplet()), 6, n)
    dy_dx = ca.MX(dy_dx_sparsity, _dm(dy_dx_map) @ jacobian.map(n)(mx_v, mx_inertia).nz[:])
    jac = mx_dg_dx + ca.Function("lifted_dg_dy", [p], [dg_dy])(mx_p) @ dy_dx - mx_w
    jac_g = ca.Function("footholds_jac_g", [mx_x, mx_p], [g_val - mx_w @ mx_x, jac], ["x", "p"], ["g", "jac_g_x"])

    weights = ca.reshape(
        ca.Function("lifted_weights", [p, lam_g], [ca.gradient(constraint_part, y)])(mx_p, mx_lam_g), 6, n
    )
    blocks = hessian.map(n)(mx_v, mx_inertia, mx_lam_f, weights[3:6, :], weights[0:3, :])
    sparsity, blocks_map, rest_map = _hessian_maps(
        d, np.array(hessian.sparsity_out(0).get_triplet()), n, ca.triu(rest), ca.vertcat(lam_f, lam_g)
    )
    nonzeros = _dm(blocks_map) @ blocks.nz[:] + _dm(rest_map) @ ca.vertcat(mx_lam_f, mx_lam_g)
    hess_lag = ca.Function(
        "footholds_hess_lag",
        [mx_x, mx_p, mx_lam_f, mx_lam_g],
        [ca.MX(sparsity, nonzeros)],
        ["x", "p", "lam_f", "lam_g"],
        ["triu_hess_gamma_x_x"],
    )
    return {"oracle": oracle, "grad_f": grad_f, "jac_g": jac_g, "hess_lag": hess_lag}


def _dm(matrix) -> ca.DM:
    """A SciPy sparse matrix as a sparse CasADi DM (the constructor from SciPy is slow)."""
    matrix = sp.csc_matrix(matrix)
    matrix.sort_indices()
    return ca.DM(ca.Sparsity(*matrix.shape, matrix.indptr.tolist(), matrix.indices.tolist()), matrix.data)


def _sample_blocks(d: sp.csr_matrix, n: int):
    """Per sample s: the columns of x that v_s depends on and D's rows of v_s on them (dense)."""
    for s in range(n):
        block = d[9 * s : 9 * s + 9]
        columns = np.unique(block.indices)
        yield s, columns, block[:, columns].toarray()


def _sparsity_of(shape: tuple[int, int], *entries: tuple[np.ndarray, np.ndarray]):
    """The CasADi sparsity holding every (rows, cols) of ``entries``, and a function giving the
    nonzero index (CSC order) of entries (rows, cols)."""
    n_rows = shape[0]
    keys = np.unique(np.concatenate([np.asarray(c) * n_rows + np.asarray(r) for r, c in entries]))
    sparsity = ca.Sparsity.triplet(*shape, (keys % n_rows).tolist(), (keys // n_rows).tolist())
    return sparsity, lambda rows, cols: np.searchsorted(keys, np.asarray(cols) * n_rows + np.asarray(rows))


def _chain_map(d: sp.csr_matrix, local: np.ndarray, rows_per_sample: int, n: int) -> tuple[ca.Sparsity, sp.csc_matrix]:
    """The sparsity of blockdiag(J_s) D, J_s of pattern ``local`` (rows, cols), and the
    constant matrix taking every sample's J_s nonzeros (in order) to its nonzeros."""
    local_rows, local_cols = local
    rows, cols, sources, values = [], [], [], []
    for s, columns, dense in _sample_blocks(d, n):
        picked = dense[local_cols]  # row e: D's row of v_s entry k for J_s[a, k]
        entry, c = np.nonzero(picked)
        rows.append(rows_per_sample * s + local_rows[entry]), cols.append(columns[c])
        sources.append(len(local_rows) * s + entry), values.append(picked[entry, c])
    rows, cols, sources, values = (np.concatenate(a) for a in (rows, cols, sources, values))
    sparsity, position = _sparsity_of((rows_per_sample * n, d.shape[1]), (rows, cols))
    return sparsity, sp.csc_matrix(
        (values, (position(rows, cols), sources)), shape=(sparsity.nnz(), len(local_rows) * n)
    )


def _hessian_maps(d: sp.csr_matrix, local: np.ndarray, n: int, rest: ca.SX, multipliers: ca.SX):
    """The upper triangle's sparsity of rest + D^T blockdiag(H_s) D, with H_s of pattern
    ``local``, and the constant matrices taking the H_s nonzeros and the multipliers to its
    nonzeros (``rest`` must be linear in ``multipliers`` and depend on nothing else)."""
    n_x = d.shape[1]
    local_rows, local_cols = local
    rows, cols, sources, values = [], [], [], []
    for s, columns, dense in _sample_blocks(d, n):
        products = dense[local_rows][:, :, None] * dense[local_cols][:, None, :]  # (entry, i, j)
        entry, i, j = np.nonzero(products * (columns[:, None] <= columns[None, :]))  # the upper triangle
        rows.append(columns[i]), cols.append(columns[j]), sources.append(len(local_rows) * s + entry)
        values.append(products[entry, i, j])
    rows, cols, sources, values = (np.concatenate(a) for a in (rows, cols, sources, values))
    rest_rows, rest_cols = (np.array(a, dtype=int) for a in rest.sparsity().get_triplet())
    sparsity, position = _sparsity_of((n_x, n_x), (rows, cols), (rest_rows, rest_cols))
    blocks_map = sp.csc_matrix((values, (position(rows, cols), sources)), shape=(sparsity.nnz(), len(local_rows) * n))
    coefficients = _linear_coefficients(rest.nz[:], multipliers).tocoo()
    rest_map = sp.csc_matrix(
        (coefficients.data, (position(rest_rows, rest_cols)[coefficients.row], coefficients.col)),
        shape=(sparsity.nnz(), multipliers.shape[0]),
    )
    return sparsity, blocks_map, rest_map


def _linear_coefficients(expression: ca.SX, symbols: ca.SX) -> sp.csc_matrix:
    """The constant matrix A with ``expression`` = A ``symbols``, for an expression linear in
    the symbols and in nothing else (its function fails to build otherwise).

    Evaluated, not differentiated: the symbols are coloured so that no two of one colour share
    an entry of the expression, and the expression is evaluated once per colour at the sum of
    that colour's unit vectors (a few dozen evaluations for a few hundred symbols).
    """
    pattern = sp.csc_matrix(ca.DM(ca.jacobian_sparsity(expression, symbols), 1).sparse())
    n = pattern.shape[1]
    colour, row_colours = np.zeros(n, dtype=int), [set() for _ in range(pattern.shape[0])]
    for column in range(n):  # greedy: the lowest colour none of its entries has yet
        rows = pattern.indices[pattern.indptr[column] : pattern.indptr[column + 1]]
        taken = set().union(*(row_colours[r] for r in rows))
        colour[column] = next(c for c in range(n + 1) if c not in taken)
        for r in rows:
            row_colours[r].add(colour[column])
    n_colours = int(colour.max()) + 1 if n else 0
    seeds = np.zeros((n, n_colours))
    seeds[np.arange(n), colour] = 1.0
    values = np.array(ca.Function("linear", [symbols], [expression]).map(n_colours)(seeds)).reshape(-1, n_colours)
    rows, columns = pattern.nonzero()
    return sp.csc_matrix((values[rows, colour[columns]], (rows, columns)), shape=pattern.shape)
