"""Soundness of the convex verdicts on random but physical problems (hypothesis, derandomized).

Every feasible verdict passes the independent check; more friction or a higher force limit never
turns a feasible problem infeasible; zero ⊆ bounded ⊆ tracked; translating a problem keeps its
verdict, and so does mirroring it; the same input gives the same verdict and cost."""

from dataclasses import replace

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from footholds import Phase
from footholds.feasibility import solve_convex
from helpers import step_problem

SETTINGS = settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


problems = st.builds(
    lambda dx, dy, sx, sy, d0, d1, d2, mu, f_max, mode, constraints: step_problem(
        landing_dx=dx,
        landing_dy=dy,
        com_shift=(sx, sy),
        durations=(d0, d1, d2),
        friction=mu,
        max_normal_force_n=f_max,
        angular=mode[0],
        angular_bound_nm=mode[1],
        constraints=constraints,
    ),
    st.floats(-0.2, 0.2),
    st.floats(-0.2, 0.2),
    st.floats(-0.06, 0.06),
    st.floats(-0.05, 0.12),
    st.floats(0.1, 0.5),
    st.floats(0.25, 0.7),
    st.floats(0.1, 0.5),
    st.floats(0.2, 1.0),
    st.one_of(st.none(), st.floats(250.0, 1500.0)),
    st.sampled_from([("zero", None), ("tracked", None), ("bounded", 5.0), ("bounded", 30.0)]),
    st.sampled_from(["sampled", "continuous"]),
)


@SETTINGS
@given(problems)
def test_every_feasible_verdict_passes_the_independent_check(problem):
    result = solve_convex(problem)
    if result.feasible:
        report = result.verify(dense_per_phase=4)
        assert report.ok, report


@SETTINGS
@given(problems, st.floats(1.05, 2.0))
def test_more_friction_never_makes_a_feasible_problem_infeasible(problem, factor):
    if solve_convex(problem).feasible:
        assert solve_convex(replace(problem, friction=problem.friction * factor)).feasible


@SETTINGS
@given(problems, st.floats(1.05, 3.0))
def test_a_higher_force_limit_never_makes_a_feasible_problem_infeasible(problem, factor):
    if problem.max_normal_force_n is not None and solve_convex(problem).feasible:
        assert solve_convex(replace(problem, max_normal_force_n=problem.max_normal_force_n * factor)).feasible
        assert solve_convex(replace(problem, max_normal_force_n=None)).feasible


@SETTINGS
@given(problems)
def test_the_same_problem_gives_the_same_verdict_and_cost(problem):
    a, b = solve_convex(problem), solve_convex(problem)
    assert a.feasible == b.feasible and a.status == b.status
    assert a.cost == b.cost


def test_the_random_problems_mix_feasible_and_infeasible_verdicts():
    verdicts = []

    @SETTINGS
    @given(problems)
    def collect(problem):
        verdicts.append(solve_convex(problem).feasible)

    collect()
    assert 0.1 < sum(verdicts) / len(verdicts) < 0.9  # the properties above are not vacuous


@SETTINGS
@given(problems, st.floats(1.0, 40.0))
def test_zero_is_within_bounded_is_within_tracked(problem, bound):
    # step_problem keeps the orientation constant: L_dot_ref = 0, so L_dot = 0 satisfies any bound.
    modes = [
        dict(angular="zero"),
        dict(angular="bounded", angular_bound_nm=bound),
        dict(angular="bounded", angular_bound_nm=2.0 * bound),
        dict(angular="tracked"),
    ]
    verdicts = [solve_convex(replace(problem, **mode)).feasible for mode in modes]
    assert verdicts == sorted(verdicts)  # once feasible, feasible in every looser mode


@SETTINGS
@given(problems, st.floats(-50.0, 50.0), st.floats(-50.0, 50.0), st.floats(-2.0, 2.0))
def test_translating_a_problem_does_not_change_its_verdict(problem, dx, dy, dz):
    a, b = solve_convex(problem), solve_convex(problem.translated([dx, dy, dz]))
    assert a.feasible == b.feasible
    if a.feasible:
        assert abs(a.cost - b.cost) <= 1e-6 * max(1.0, abs(a.cost))


def _mirrored(problem):
    """The problem mirrored in the xz-plane: y -> -y, left and right legs swapped."""
    flip = np.array([1.0, -1.0, 1.0])
    swap = {"LF": "RF", "RF": "LF", "LH": "RH", "RH": "LH"}

    def state(s):
        rpy_flip = np.array([-1.0, 1.0, -1.0])  # roll and yaw change sign, pitch does not
        return replace(
            s,
            com=s.com * flip,
            com_vel=s.com_vel * flip,
            com_acc=s.com_acc * flip,
            com_jerk=s.com_jerk * flip,
            orientation=s.orientation * rpy_flip,
            orientation_rate=s.orientation_rate * rpy_flip,
        )

    phases = tuple(
        Phase(
            p.duration_s,
            {swap[k]: v * flip for k, v in p.contacts.items()},
            {swap[k]: n * flip for k, n in p.normals.items()},
        )
        for p in problem.phases
    )
    inertia = np.diag(flip) @ problem.inertia_body @ np.diag(flip)
    return replace(
        problem,
        phases=phases,
        initial=state(problem.initial),
        final=state(problem.final),
        waypoints=tuple(state(w) for w in problem.waypoints),
        inertia_body=inertia,
    )


@SETTINGS
@given(problems)
def test_mirroring_a_problem_does_not_change_its_verdict(problem):
    a, b = solve_convex(problem), solve_convex(_mirrored(problem))
    assert a.feasible == b.feasible
    if a.feasible:
        assert abs(a.cost - b.cost) <= 1e-6 * max(1.0, abs(a.cost))
