"""C-CROC's own library (hpp-bezier-com-traj) against our convex evaluator (footholds.bench.ccroc).

The conventions are checked against the library itself (its cone, its curve), then the verdicts
on landing candidates of a crawl step. Tests that need the library skip when it is absent."""

import numpy as np
import pytest

from footholds import BoundaryState, ProblemError
from footholds.bench import ccroc
from footholds.feasibility.model.dynamics import contact_frame
from footholds.feasibility.model.references import com_curve
from footholds.gait import crawl
from helpers import step_problem, two_step_horizon

needs_ccroc = pytest.mark.skipif(not ccroc.available(), reason=f"hpp-bezier-com-traj is absent: {ccroc.INSTALL}")


MU = 0.6


DEGREE_4 = ("position", "velocity")


DEGREE_6 = ("position", "velocity", "acceleration")


# RF landing offsets [m] from the nominal: the foot lands on the left of the body or far behind
# it, where no zero-L_dot CoM curve of this step exists.
FAR_OFFSETS = [(-0.1, 0.6), (-0.3, 0.55), (-0.6, 0.3), (-0.6, 0.6)]


SIDES_OF_FACES = (-1.3, -1.03, -0.97, -0.5, 0.0, 0.5, 0.97, 1.03, 1.3)


EQUAL_PHASES = {"period_s": 3.6, "duty_factor": 11 / 12}  # a crawl step of three 0.3 s phases


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def test_ccroc_friction_coefficient_is_sqrt2_times_ours():
    assert ccroc.ccroc_friction(MU) == pytest.approx(np.sqrt(2.0) * MU)


@pytest.mark.parametrize("normal", [(0, 0, 1), (0.3, 0, 0.95), (0, -0.3, 0.95), (0.95, 0.2, 0.24)])
def test_pyramids_coincide_on_flat_ground_and_axis_slopes(normal):
    assert ccroc.same_pyramid(unit(normal))


def test_pyramids_differ_for_a_slope_along_a_diagonal():
    assert not ccroc.same_pyramid(unit((0.2, 0.3, 0.93)))


def test_comparable_problem_is_stated_in_ccroc_terms():
    problem = step_problem(boundary=DEGREE_6, angular="bounded", angular_bound_nm=5.0, constraints="sampled")
    comparable = ccroc.comparable_problem(problem, constraints="continuous")
    assert (comparable.angular, comparable.angular_bound_nm, comparable.max_normal_force_n) == ("zero", None, None)
    assert comparable.constraints == "continuous"
    assert comparable.phases == problem.phases and comparable.boundary == DEGREE_6
    assert ccroc.comparable_problem(comparable) == comparable


@pytest.mark.parametrize("boundary", [("position",), ("position", "velocity", "acceleration", "jerk")])
def test_boundaries_ccroc_cannot_fix_are_refused(boundary):
    with pytest.raises(ValueError, match="degree 4"):
        ccroc.comparable_problem(step_problem(boundary=boundary))


def test_horizons_of_several_curves_and_turned_pyramids_are_refused():
    with pytest.raises(ProblemError, match="subproblems"):
        ccroc.comparable_problem(two_step_horizon(boundary=DEGREE_4))
    problem = step_problem(boundary=DEGREE_4)
    tilted = problem.phases[0].__class__(0.3, dict(problem.phases[0].contacts), {"LF": unit((0.2, 0.3, 0.93))})
    with pytest.raises(ProblemError, match="turned about the normal"):
        ccroc.comparable_problem(problem.replace(phases=(tilted, *problem.phases[1:])))


def test_sampled_mode_needs_one_time_step_for_our_samples():
    with pytest.raises(ProblemError, match="equally long"):
        ccroc.comparable_problem(step_problem(boundary=DEGREE_4, constraints="sampled"))
    equal = step_problem(boundary=DEGREE_4, constraints="sampled", durations=(0.3, 0.3, 0.3), samples_per_phase=7)
    assert ccroc.ccroc_time_step(ccroc.comparable_problem(equal)) == pytest.approx(0.05)


def wrench_cone_accepts(cone, point, force) -> bool:
    H, h = cone
    w = -np.concatenate([force, np.cross(point, force)])  # C-CROC's gravito-inertial wrench
    return bool(np.all(H @ w <= h + 1e-9))


@needs_ccroc
@pytest.mark.parametrize("normal", [(0, 0, 1), (0.3, 0, 0.95), (0, -0.3, 0.95), (0.2, 0.3, 0.93)])
def test_ccroc_cone_is_the_pyramid_on_its_own_tangent_axes(normal):
    # A force at contact A alone is in the cone of A, B, C iff it is in A's pyramid: B and C are
    # on flat ground, not collinear with A, and could only cancel each other's horizontal moment
    # about A with zero forces. So the cone's membership test is A's friction pyramid, sampled
    # on both sides of its faces: n + mu (a T1 + b T2) with max(|a|, |b|) <= 1.
    n = unit(normal)
    points = np.array([[0.3, 0.2, 0.0], [-0.3, -0.2, 0.0], [0.3, -0.2, 0.0]])
    cone = ccroc.ccroc_wrench_cone(points, [n, [0, 0, 1], [0, 0, 1]], MU)
    t1, t2 = ccroc.ccroc_tangents(n)
    for a in SIDES_OF_FACES:
        for b in SIDES_OF_FACES:
            force = 100.0 * (n + MU * (a * t1 + b * t2))
            inside = max(abs(a), abs(b)) <= 1.0
            assert wrench_cone_accepts(cone, points[0], force) == inside, (a, b)


@needs_ccroc
@pytest.mark.parametrize("normal", [(0, 0, 1), (0.3, 0, 0.95)])
def test_ccroc_cone_with_converted_friction_is_our_pyramid(normal):
    # On flat ground this is C-CROC's |f_x|, |f_y| <= (mu_c / sqrt 2) f_z with mu_c = sqrt 2 mu.
    n = unit(normal)
    points = np.array([[0.3, 0.2, 0.0], [-0.3, -0.2, 0.0], [0.3, -0.2, 0.0]])
    cone = ccroc.ccroc_wrench_cone(points, [n, [0, 0, 1], [0, 0, 1]], MU)
    t1, t2, _ = contact_frame(n)
    rng = np.random.default_rng(1)
    for a, b in rng.uniform(-1.2, 1.2, size=(300, 2)):
        if abs(max(abs(a), abs(b)) - 1.0) < 1e-6:
            continue
        force = 100.0 * (n + MU * (a * t1 + b * t2))
        assert wrench_cone_accepts(cone, points[0], force) == (max(abs(a), abs(b)) <= 1.0), (a, b)


@needs_ccroc
@pytest.mark.parametrize("boundary", [DEGREE_4, DEGREE_6])
def test_ccroc_curve_is_our_curve_family_with_the_middle_point_free(robot, boundary):
    problem = ccroc.landing_problem(ccroc.nominal_landing_w(robot), robot=robot, boundary=boundary)
    built = ccroc.to_ccroc(problem)
    np.testing.assert_array_equal(built.data.c0_, problem.initial.com)
    np.testing.assert_array_equal(built.data.dc0_, problem.initial.com_vel)
    np.testing.assert_array_equal(built.data.c1_, problem.final.com)
    np.testing.assert_array_equal(built.data.dc1_, np.zeros(3))
    np.testing.assert_allclose(built.phase_durations_s, [p.duration_s for p in problem.phases])
    assert built.time_step_s == -1.0 and built.failed_phase is None
    result = ccroc.solve_ccroc(built)
    assert result.feasible and result.curve_source == "ccroc"
    assert result.com.degree == 2 * len(boundary)
    expected = com_curve(built.problem).curve(result.free_point)
    np.testing.assert_allclose(result.com.control_points, expected.control_points, atol=1e-12)
    np.testing.assert_allclose(result.com.duration_s, problem.duration_s)


@needs_ccroc
def test_ccroc_reaches_a_nonzero_end_velocity(robot):
    from footholds.examples import crawl_transition

    problem = crawl_transition(
        robot=robot, angular="zero", boundary=DEGREE_6, max_normal_force_n=None, constraints="continuous"
    )
    assert np.any(problem.final.com_vel != 0.0)
    result = ccroc.solve_ccroc(problem)
    assert result.feasible
    np.testing.assert_allclose(result.com_position(problem.duration_s, 1)[0], problem.final.com_vel, atol=1e-12)
    assert result.verify(dense_per_phase=10).ok


@needs_ccroc
@pytest.mark.parametrize("boundary", [DEGREE_4, DEGREE_6])
def test_landing_verdicts_agree_with_ours_and_ccroc_curves_pass_our_check(robot, boundary):
    near = ccroc.landing_patch_problems(cells=5, resolution_m=0.04, robot=robot, boundary=boundary)
    nominal = ccroc.nominal_landing_w(robot)
    far = [ccroc.landing_problem(nominal + [dx, dy, 0.0], robot=robot, boundary=boundary) for dx, dy in FAR_OFFSETS]
    comparison = ccroc.compare(near + far)
    assert comparison.agreement >= 0.95, comparison.disagreements
    # C-CROC's constraints imply ours (its wrench control points hull our elevated ones, plus
    # its margin and acceleration cap): where the verdicts differ, only C-CROC says no.
    assert not any(comparison.ccroc[i].feasible for i in comparison.disagreements)
    assert comparison.ccroc[len(near) // 2].feasible  # the nominal landing
    assert not any(r.feasible for r in comparison.ccroc[len(near) :] + comparison.ours[len(near) :])
    for result in comparison.ccroc:
        if result.feasible:
            report = result.verify(dense_per_phase=10)
            assert report.ok and report.dense_ok, report


@needs_ccroc
@pytest.mark.parametrize("boundary", [DEGREE_4, DEGREE_6])
def test_sampled_ccroc_is_our_sampled_formulation_without_its_extras(robot, boundary):
    # Equal phases: C-CROC's samples are ours. Without its acceleration cap and cone margin
    # the two formulations are the same constraints, so the verdicts agree on both sides of
    # the feasibility boundary (reached here by moving the landing to the left).
    nominal = ccroc.nominal_landing_w(robot)
    problems = [
        ccroc.landing_problem(
            nominal + [dx, dy, 0.0], robot=robot, boundary=boundary, constraints="sampled", gait=crawl(**EQUAL_PHASES)
        )
        for dx in (-0.4, 0.0)
        for dy in np.arange(0.0, 0.65, 0.1)
    ]
    comparison = ccroc.compare(problems, max_acceleration_mps2=None, cone_margin=0.0)
    verdicts = [r.feasible for r in comparison.ccroc]
    assert any(verdicts) and not all(verdicts)
    assert comparison.agreement == 1.0, comparison.disagreements
    assert comparison.ccroc[0].time_step_s == pytest.approx(0.3 / (problems[0].samples_per_phase - 1))
    for result in comparison.ccroc:
        if result.feasible:
            assert result.verify(dense_per_phase=10).ok


@needs_ccroc
@pytest.mark.parametrize("constraints", ["continuous", "sampled"])
def test_acceleration_cap_is_an_option(robot, constraints):
    # The CoM moves 5 cm sideways from rest to rest in 0.9 s: |c''| reaches >= 4 d / T^2 = 0.25.
    problem = ccroc.landing_problem(
        ccroc.nominal_landing_w(robot), robot=robot, constraints=constraints, gait=crawl(**EQUAL_PHASES)
    )
    problem = problem.replace(initial=BoundaryState(com=problem.initial.com))
    assert ccroc.solve_ccroc(problem).feasible
    assert not ccroc.solve_ccroc(problem, max_acceleration_mps2=0.01).feasible
    assert ccroc.solve_ccroc(problem, max_acceleration_mps2=None).feasible


@needs_ccroc
def test_shared_cones_and_the_lp_solver_do_not_change_the_verdicts(robot):
    nominal = ccroc.nominal_landing_w(robot)
    problems = [ccroc.landing_problem(nominal + [0.0, dy, 0.0], robot=robot) for dy in (0.0, 0.3, 0.6)]
    cache = {}
    shared = [ccroc.solve_ccroc(p, cwc_cache=cache).feasible for p in problems]
    assert len(cache) == 1 + 1 + 3  # the two phases before landing are the same for all
    assert shared == [ccroc.solve_ccroc(p).feasible for p in problems]
    assert shared == [ccroc.solve_ccroc(p, solver="glpk").feasible for p in problems]
