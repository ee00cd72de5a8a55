"""The convex QP's build (paper Sec. IV-A): its curve, its sparsity patterns shared per structure,
and when a structure's assembler is made and used (met once: NumPy; met twice: the assembler)."""

from dataclasses import replace

import numpy as np
import pytest

from footholds import BoundaryState, cache_info, clear_caches
from footholds.feasibility import solve_convex
from footholds.feasibility.convex.build import assembly_key, build_convex
from footholds.feasibility.convex.terms import TRAJECTORY_TERMS, trajectory_key
from helpers import assert_same_build, step_problem


def test_position_velocity_boundary_gives_a_degree_four_curve_with_more_freedom():
    problem = step_problem(angular="zero", com_shift=(0.0, 0.0))
    low = replace(problem, boundary=("position", "velocity"))
    assert build_convex(low).curve.degree == 4
    result = solve_convex(low)
    assert result.com[0].control_points.shape == (5, 3)
    assert result.feasible and result.verify().ok


def _qp_arrays(problem):
    qp = build_convex(problem).qp
    return [m.toarray() for m in (qp.P, qp.A_eq, qp.G)] + [qp.q, qp.b_eq, qp.h, qp.lb, qp.ub, np.array([qp.r])]


def test_a_build_from_a_shared_sparsity_pattern_equals_a_build_from_its_own():
    # Every mode and force-bound setting, and problems that share a structure but not their
    # numbers (a foothold on y = 0 puts zeros where others have values): a pattern computed
    # for one problem must assemble every other problem of its structure exactly.
    problems = []
    for angular, bound in (("zero", None), ("tracked", None), ("bounded", 30.0)):
        for constraints in ("sampled", "continuous"):
            for f_max in (None, 600.0):
                fields = dict(
                    angular=angular, angular_bound_nm=bound, constraints=constraints, max_normal_force_n=f_max
                )
                problems += [
                    step_problem(landing_dx=dx, landing_dy=dy, **fields) for dx, dy in ((0.0, 0.32), (0.1, -0.05))
                ]
    problems.append(step_problem(samples_per_phase=2, constraints="continuous", angular="tracked"))
    fresh = []
    for problem in problems:
        clear_caches("convex.patterns")
        fresh.append(_qp_arrays(problem))
    shared = [_qp_arrays(problem) for problem in problems]  # patterns now computed once per structure
    assert cache_info()["convex.patterns"].entries < len(problems)
    for own, other in zip(fresh, shared):
        for a, b in zip(own, other):
            np.testing.assert_array_equal(a, b)


@pytest.fixture
def fresh_caches():
    clear_caches("convex.assemblers", "convex.trajectory_terms")
    yield
    clear_caches("convex.assemblers")


def test_a_structure_met_new_twice_gets_its_assembler_and_cached_terms_keep_the_numpy_path(fresh_caches):
    first, second, third = (step_problem(landing_dx=0.01 * i, com_shift=(0.005 * i, 0.06)) for i in range(3))
    assert assembly_key(first) == assembly_key(second) == assembly_key(third)  # one structure
    assert build_convex(first).method == "numpy"  # met once: NumPy, no symbolic set-up yet,
    assert cache_info()["convex.assemblers"].entries == 1  # but the structure is remembered
    assert build_convex(second).method == "numpy"  # met twice: NumPy, and the assembler is made
    terms_before = cache_info()["convex.trajectory_terms"].entries
    build = build_convex(third)
    assert build.method == "assembled"
    assert cache_info()["convex.trajectory_terms"].entries == terms_before  # assembled: no NumPy terms were computed
    assert_same_build(build_convex(third, method="numpy"), build)
    # a problem whose foothold-free terms are cached (a patch's candidates) stays on NumPy
    moved = first.with_foothold("RF", first.phases[-1].contacts["RF"], first.phases[-1].contacts["RF"] + [0.02, 0, 0])
    assert TRAJECTORY_TERMS.get(trajectory_key(moved)) is not None
    assert build_convex(moved).method == "numpy"
    assert cache_info()["convex.assemblers"].entries == 1


def test_continuous_constraints_get_an_assembler_of_their_own(fresh_caches):
    problem = step_problem(constraints="continuous")
    assert assembly_key(problem) != assembly_key(replace(problem, constraints="sampled"))  # another structure
    methods = [
        build_convex(replace(problem, initial=BoundaryState(com=problem.initial.com + [0.001 * i, 0, 0]))).method
        for i in range(3)
    ]
    assert methods == ["numpy", "numpy", "assembled"]  # as sampled constraints: made when met twice
    assert cache_info()["convex.assemblers"].entries == 1


@pytest.mark.parametrize("constraints", ["sampled", "continuous"])
def test_a_problem_with_l_dot_zero_never_computes_the_tracking_terms(constraints):
    zero = step_problem(angular="zero", constraints=constraints, com_shift=(0.013, 0.021))  # a trajectory met new
    terms = TRAJECTORY_TERMS.get(trajectory_key(zero))
    assert terms is None
    build_convex(zero)
    terms = TRAJECTORY_TERMS[trajectory_key(zero)]
    assert "tracking" not in vars(terms)  # the cached_property was never read
    tracked = replace(zero, angular="tracked")  # the same trajectory: the same terms
    build_convex(tracked)
    assert "tracking" in vars(terms)


def test_a_build_replaced_keeps_what_its_first_reads_made():
    build = build_convex(step_problem())
    qp = build.qp
    copy = build.replace(build_time_s=0.0)
    assert copy.qp is qp and copy.build_time_s == 0.0 and build.build_time_s > 0.0
    assert copy.blocks is build.blocks
    with pytest.raises(TypeError, match="no field 'cost'"):
        build.replace(cost=1.0)
