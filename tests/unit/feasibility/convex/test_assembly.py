"""The convex QP's numbers from a structure's CasADi assembler are build_convex's NumPy numbers."""

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from conftest import step_problem
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from footholds.feasibility import convex
from footholds.feasibility.convex.assembly import make_assembler
from footholds.feasibility.convex.build import assembly_key
from footholds.feasibility.problem import BoundaryState, Phase
from footholds.feasibility.convex.readback import result_from_convex
from footholds.feasibility.qp.backends import solve_qp
from footholds.feasibility.qp.sparse import Pattern

MODES = [
    dict(angular="tracked"),
    dict(angular="zero"),
    dict(angular="bounded", angular_bound_nm=20.0),
    dict(angular="tracked", max_normal_force_n=None),
    dict(angular="tracked", boundary=("position", "velocity")),
    dict(angular="bounded", angular_bound_nm=5.0, samples_per_phase=4),
]


def numpy_build(problem):
    """``build_convex``'s NumPy path for ``problem``."""
    return convex._numpy_build(problem, convex.trajectory_terms(problem), 0.0)


def assembler_of(problem):
    """The assembler of ``problem``'s structure, made from ``problem``'s NumPy build."""
    build = numpy_build(problem)
    patterns = convex._PATTERNS[convex._structure_key(problem, convex.trajectory_terms(problem))]
    return make_assembler(problem, build.blocks, patterns)


def assert_same_build(numpy_build, assembled):
    a, b = numpy_build.qp, assembled.qp
    for name in ("P", "A_eq", "G"):
        x, y = getattr(a, name), getattr(b, name)
        np.testing.assert_array_equal(x.indices, y.indices)  # the same pattern, entry for entry
        np.testing.assert_array_equal(x.indptr, y.indptr)
        np.testing.assert_allclose(y.data, x.data, rtol=1e-11, atol=1e-12 * np.abs(x.data).max(), err_msg=name)
    for name in ("q", "b_eq", "h", "lb", "ub"):
        x, y = getattr(a, name), getattr(b, name)
        np.testing.assert_array_equal(np.isfinite(x), np.isfinite(y))
        scale = max(1.0, np.abs(x[np.isfinite(x)]).max(initial=0.0))
        np.testing.assert_allclose(y[np.isfinite(y)], x[np.isfinite(x)], rtol=1e-11, atol=1e-12 * scale, err_msg=name)
    assert b.r == pytest.approx(a.r, rel=1e-11)
    np.testing.assert_allclose(assembled.curve.fixed_points, numpy_build.curve.fixed_points, atol=1e-12)
    assert assembled.curve.free_index == numpy_build.curve.free_index
    np.testing.assert_allclose(assembled.orientation.control_points, numpy_build.orientation.control_points, atol=1e-12)
    for x, y in zip(numpy_build.l_dot_ref, assembled.l_dot_ref):
        np.testing.assert_allclose(y, x, rtol=1e-11, atol=1e-9)
    for (xa, xb), (ya, yb) in zip(numpy_build.acceleration, assembled.acceleration):
        np.testing.assert_allclose(ya, xa, rtol=1e-11, atol=1e-11)
        np.testing.assert_allclose(yb, xb, rtol=1e-11, atol=1e-11)
    assert assembled.blocks == numpy_build.blocks
    np.testing.assert_array_equal(assembled.origin_w, numpy_build.origin_w)
    assert assembled.scale_n == numpy_build.scale_n


def varied(problem, landing, turn, tilt, durations):
    """``problem`` with the RF landing moved, a turn asked for, a tilted landing normal and
    other phase durations: every number the assembler takes changes."""
    normal = [np.sin(tilt), 0.3 * np.sin(tilt), np.cos(tilt)]
    phases = []
    for phase, duration in zip(problem.phases, durations):
        contacts = dict(phase.contacts)
        normals = dict(phase.normals)
        if "RF" in contacts and phase is problem.phases[-1]:
            contacts["RF"] = contacts["RF"] + np.asarray(landing)
            normals["RF"] = normal
        phases.append(Phase(duration, contacts, normals))
    final = replace(problem.final, orientation=np.asarray(turn), orientation_rate=0.5 * np.asarray(turn))
    return replace(problem, phases=tuple(phases), final=final)


@pytest.mark.parametrize("fields", MODES, ids=lambda f: "-".join(f"{k}={v}" for k, v in f.items()))
def test_an_assembler_made_from_one_problem_gives_every_problem_of_its_structure_its_numpy_numbers(fields):
    source = step_problem(**fields)
    assembler = assembler_of(source)
    others = [
        source,
        varied(source, (0.1, -0.05, 0.04), (0.05, -0.1, 0.3), 0.25, (0.2, 0.5, 0.35)),
        varied(source, (-0.12, 0.1, -0.03), (0.0, 0.2, -0.4), -0.4, (0.45, 0.3, 0.2)),
    ]
    for problem in others:
        assert_same_build(numpy_build(problem), convex._assembled_build(problem, assembler, 0.0))


@settings(max_examples=30, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    landing=st.tuples(*[st.floats(-0.2, 0.2)] * 3),
    turn=st.tuples(*[st.floats(-0.5, 0.5)] * 3),
    tilt=st.floats(-0.5, 0.5),
    durations=st.tuples(*[st.floats(0.1, 0.8)] * 3),
    mass=st.floats(40.0, 120.0),
    friction=st.floats(0.2, 1.2),
)
def test_random_problems_get_the_numpy_numbers(landing, turn, tilt, durations, mass, friction):
    problem = replace(varied(step_problem(angular="bounded", angular_bound_nm=15.0), landing, turn, tilt, durations),
                      mass_kg=mass, friction=friction)
    assert_same_build(numpy_build(problem), convex._assembled_build(problem, _BOUNDED, 0.0))


_BOUNDED = assembler_of(step_problem(angular="bounded", angular_bound_nm=15.0))


def test_feet_of_other_names_in_the_same_counts_share_the_assembler():
    source = step_problem()
    swapped = []
    for phase in source.phases:  # mirror left and right: the same counts, other feet
        names = {leg: {"L": "R", "R": "L"}[leg[0]] + leg[1] for leg in phase.legs}
        swapped.append(Phase(phase.duration_s, {names[leg]: p * [1, -1, 1] for leg, p in phase.contacts.items()}))
    mirrored = replace(source, phases=tuple(swapped))
    assert assembly_key(mirrored) == assembly_key(source)
    assembled = convex._assembled_build(mirrored, assembler_of(source), 0.0)
    assert [block.legs for block in assembled.blocks] == [phase.legs for phase in mirrored.phases]
    assert_same_build(numpy_build(mirrored), assembled)


def test_assembled_qps_have_the_numpy_qps_solutions_and_their_results_verify():
    problems = [varied(step_problem(), (0.02 * i, -0.01 * i, 0.0), (0.0, 0.05 * i, 0.1), 0.1 * i, (0.3, 0.4, 0.3))
                for i in range(4)]
    assembler = assembler_of(problems[0])
    for problem in problems:
        reference = numpy_build(problem)
        assembled = convex._assembled_build(problem, assembler, 0.0)
        a, b = solve_qp(reference.qp), solve_qp(assembled.qp)
        assert a.status == b.status == "optimal"
        np.testing.assert_allclose(b.z[:3], a.z[:3], atol=1e-7)  # the CoM (forces need not be unique)
        result = result_from_convex(assembled, b)
        assert result.cost == pytest.approx(result_from_convex(reference, a).cost, rel=1e-8)
        assert result.verify().ok


@pytest.fixture
def fresh_caches():
    convex.clear_assemblers()
    convex._TERMS_CACHE.clear()
    yield
    convex.clear_assemblers()


def test_a_structure_met_new_twice_gets_its_assembler_and_cached_terms_keep_the_numpy_path(fresh_caches):
    first, second, third = (step_problem(landing_dx=0.01 * i, com_shift=(0.005 * i, 0.06)) for i in range(3))
    key = assembly_key(first)
    convex.build_convex(first)
    assert convex._ASSEMBLERS[key] is False  # met once: NumPy, no symbolic set-up yet
    convex.build_convex(second)
    assert convex._ASSEMBLERS[key]  # met twice: the assembler is made
    terms_before = len(convex._TERMS_CACHE)
    build = convex.build_convex(third)
    assert len(convex._TERMS_CACHE) == terms_before  # assembled: no NumPy terms were computed
    assert_same_build(numpy_build(third), build)
    # a problem whose foothold-free terms are cached (a patch's candidates) stays on NumPy
    moved = first.with_foothold("RF", first.phases[-1].contacts["RF"], first.phases[-1].contacts["RF"] + [0.02, 0, 0])
    assert convex._TERMS_CACHE.get(convex._trajectory_key(moved)) is not None
    convex.build_convex(moved)
    assert len(convex._ASSEMBLERS) == 1


def test_continuous_constraints_have_no_assembler(fresh_caches):
    problem = step_problem(constraints="continuous")
    assert assembly_key(problem) is None
    for _ in range(3):
        convex.build_convex(replace(problem, initial=BoundaryState(com=problem.initial.com + [0.001, 0, 0])))
    assert len(convex._ASSEMBLERS) == 0


def test_a_symbolic_matrix_with_entries_outside_the_pattern_is_refused():
    from footholds.feasibility.convex.assembly import _nonzeros

    x = ca.SX.sym("x", 2)
    diagonal = Pattern.of(np.array([0, 1]), np.array([0, 1]), (2, 2))
    np.testing.assert_array_equal(np.array(ca.DM(ca.substitute(_nonzeros(ca.diag(x), diagonal), x, ca.DM([3, 4])))).ravel(),
                                  [3, 4])
    with pytest.raises(ValueError, match="outside"):
        _nonzeros(ca.vertcat(ca.horzcat(x[0], x[1]), ca.horzcat(0, x[1])), diagonal)

