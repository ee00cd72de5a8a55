"""The convex QP's numbers from a structure's CasADi assembler are build_convex's NumPy numbers, with
sampled and continuous constraints."""

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from footholds import Phase, clear_caches
from footholds.feasibility.convex.assembly import pattern_nonzeros
from footholds.feasibility.convex.build import assembly_key, build_convex
from footholds.feasibility.convex.readback import result_from_convex
from footholds.feasibility.qp.backends import solve_qp
from footholds.feasibility.qp.sparse import Pattern
from helpers import assert_same_build, step_problem

MODES = [
    dict(angular="tracked"),
    dict(angular="zero"),
    dict(angular="bounded", angular_bound_nm=20.0),
    dict(angular="tracked", max_normal_force_n=None),
    dict(angular="tracked", boundary=("position", "velocity")),
    dict(angular="bounded", angular_bound_nm=5.0, samples_per_phase=4),
    # continuous constraints: the nodes are the wrench curve's control points
    dict(angular="zero", constraints="continuous", max_normal_force_n=None),  # C-CROC's terms
    dict(angular="tracked", constraints="continuous"),
    dict(angular="bounded", angular_bound_nm=20.0, constraints="continuous"),
    dict(angular="tracked", constraints="continuous", boundary=("position", "velocity")),
    dict(angular="bounded", angular_bound_nm=5.0, constraints="continuous", samples_per_phase=4),
]


def numpy_build(problem):
    """``build_convex``'s NumPy path for ``problem``."""
    return build_convex(problem, method="numpy")


def assembler_of(problem):
    """The "assembled" build by the assembler of ``problem``'s structure, made from ``problem``
    (an assembler of the structure met before is dropped first)."""
    clear_caches("convex.assemblers")
    build_convex(problem, method="assembled")  # makes the structure's assembler from problem

    def assembled(other):
        build = build_convex(other, method="assembled")
        assert build.method == "assembled"
        return build

    return assembled


def varied(problem, landing, turn, tilt, durations):
    """``problem`` with the RF landing moved, a turn asked for, a tilted landing normal with
    its own friction and other phase durations: every number the assembler takes changes."""
    normal = [np.sin(tilt), 0.3 * np.sin(tilt), np.cos(tilt)]
    phases = []
    for phase, duration in zip(problem.phases, durations):
        contacts = dict(phase.contacts)
        normals, frictions = dict(phase.normals), {}
        if "RF" in contacts and phase is problem.phases[-1]:
            contacts["RF"] = contacts["RF"] + np.asarray(landing)
            normals["RF"] = normal
            frictions["RF"] = 0.3 + abs(tilt)
        phases.append(Phase(duration, contacts, normals, frictions))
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
        assert_same_build(numpy_build(problem), assembler(problem))


@settings(max_examples=30, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    landing=st.tuples(*[st.floats(-0.2, 0.2)] * 3),
    turn=st.tuples(*[st.floats(-0.5, 0.5)] * 3),
    tilt=st.floats(-0.5, 0.5),
    durations=st.tuples(*[st.floats(0.1, 0.8)] * 3),
    mass=st.floats(40.0, 120.0),
    friction=st.floats(0.2, 1.2),
)
@pytest.mark.parametrize("constraints", ["sampled", "continuous"])
def test_random_problems_get_the_numpy_numbers(constraints, landing, turn, tilt, durations, mass, friction):
    source = BOUNDED[constraints]
    problem = replace(varied(source, landing, turn, tilt, durations), mass_kg=mass, friction=friction)
    build_convex(source, method="assembled")  # the structure's assembler: from the source, unless made before
    assert_same_build(numpy_build(problem), build_convex(problem, method="assembled"))


BOUNDED = {c: step_problem(angular="bounded", angular_bound_nm=15.0, constraints=c) for c in ("sampled", "continuous")}


def test_feet_of_other_names_in_the_same_counts_share_the_assembler():
    source = step_problem()
    swapped = []
    for phase in source.phases:  # mirror left and right: the same counts, other feet
        names = {leg: {"L": "R", "R": "L"}[leg[0]] + leg[1] for leg in phase.legs}
        swapped.append(Phase(phase.duration_s, {names[leg]: p * [1, -1, 1] for leg, p in phase.contacts.items()}))
    mirrored = replace(source, phases=tuple(swapped))
    assert assembly_key(mirrored) == assembly_key(source)
    assembled = assembler_of(source)(mirrored)
    assert [block.legs for block in assembled.blocks] == [phase.legs for phase in mirrored.phases]
    assert_same_build(numpy_build(mirrored), assembled)


@pytest.mark.parametrize("constraints", ["sampled", "continuous"])
def test_assembled_qps_have_the_numpy_qps_solutions_and_their_results_verify(constraints):
    problems = [
        varied(
            step_problem(constraints=constraints),
            (0.02 * i, -0.01 * i, 0.0),
            (0.0, 0.05 * i, 0.1),
            0.1 * i,
            (0.3, 0.4, 0.3),
        )
        for i in range(4)
    ]
    assembler = assembler_of(problems[0])
    for problem in problems:
        reference = numpy_build(problem)
        assembled = assembler(problem)
        a, b = solve_qp(reference.qp), solve_qp(assembled.qp)
        assert a.status == b.status == "optimal"
        np.testing.assert_allclose(b.z[:3], a.z[:3], atol=1e-7)  # the CoM (forces need not be unique)
        result = result_from_convex(assembled, b)
        # Two solves of QPs equal to rounding: their optima agree to the solver's tolerance (PIQP's
        # path, and so its last digits, depends on its SIMD build; 1e-8 failed on AVX-512).
        assert result.cost == pytest.approx(result_from_convex(reference, a).cost, rel=1e-6)
        assert result.verify().ok


def test_a_symbolic_matrix_with_entries_outside_the_pattern_is_refused():
    x = ca.SX.sym("x", 2)
    diagonal = Pattern.of(np.array([0, 1]), np.array([0, 1]), (2, 2))
    np.testing.assert_array_equal(
        np.array(ca.DM(ca.substitute(pattern_nonzeros(ca.diag(x), diagonal), x, ca.DM([3, 4])))).ravel(), [3, 4]
    )
    with pytest.raises(ValueError, match="outside"):
        pattern_nonzeros(ca.vertcat(ca.horzcat(x[0], x[1]), ca.horzcat(0, x[1])), diagonal)
