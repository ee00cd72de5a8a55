"""What the test modules share (importable as ``from helpers import ...``; fixtures live in conftest.py).

* HyQ-like transition problems with no URDF: :func:`stance_problem`, :func:`step_problem`,
  :func:`problem_family`, :func:`two_step_horizon`, and the numbers they use;
* problem dicts and JSON files: mutations (:func:`set_field`, :func:`delete_field`), copies,
  strict reading;
* the convex path: :func:`assert_same_build` (two builds of one problem, number for number),
  a binding force limit;
* the candidate path: its landing offsets and the check that it answers as the straightforward
  path (:func:`agree`), the screen (:func:`screened`);
* the controller's test states, the simulator's random configurations, heightmap sample points.

Heavy dependencies (pinocchio) are imported by the helpers that need them, at their first use.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from footholds import BoundaryState, Phase, TransitionProblem
from footholds.control import BaseReference
from footholds.feasibility import solve_convex
from footholds.feasibility.candidates import CandidateEvaluator
from footholds.feasibility.model.dynamics import rotation_zyx
from footholds.robot import LEG_NAMES, from_parameters, hyq
from footholds.selection import with_foothold

SRC_DIR = Path(__file__).resolve().parents[1] / "src"
"""The package's source folder (for subprocesses that must import it without the venv's path)."""

# --------------------------------------------------------------------------- HyQ-like problems

HYQ_MASS_KG = 86.774
HYQ_INERTIA = np.array([[4.085, 0.006, -0.370], [0.006, 11.390, -0.068], [-0.370, -0.068, 12.605]])
FEET_W = {
    "LF": np.array([0.37, 0.32, 0.0]),
    "RF": np.array([0.37, -0.32, 0.0]),
    "LH": np.array([-0.37, 0.32, 0.0]),
    "RH": np.array([-0.37, -0.32, 0.0]),
}
SIGN_X = {"LF": 1, "RF": 1, "LH": -1, "RH": -1}
"""Per leg, the sign of its hip's x in the base frame (front +, hind -)."""
SIGN_Y = {"LF": 1, "RF": -1, "LH": 1, "RH": -1}
"""Per leg, the sign of its hip's y in the base frame (left +, right -)."""
PLANNING_ROBOT = from_parameters(name="hyq", com_in_base=(0.04, 0.015, -0.045))
"""HyQ's numbers without its URDF; named "hyq" so planned problems round-trip through footholds.io."""


def stance_problem(com_xy=(0.0, 0.0), height_m=0.55, duration_s=0.6, feet=None, **fields) -> TransitionProblem:
    """The robot standing still on four feet, CoM at rest at com_xy."""
    com = np.array([com_xy[0], com_xy[1], height_m])
    base = dict(mass_kg=HYQ_MASS_KG, inertia_body=HYQ_INERTIA, friction=0.6)
    base.update(fields)
    return TransitionProblem(
        phases=(Phase(duration_s, feet or FEET_W),),
        initial=BoundaryState(com=com),
        final=BoundaryState(com=com),
        **base,
    )


def step_problem(landing_dx=0.0, landing_dy=0.0, com_shift=(0.0, 0.06), durations=(0.3, 0.4, 0.3), **fields):
    """4-stance -> 3-stance (RF swings) -> 4-stance, CoM moving 8 cm forward."""
    three = {k: v for k, v in FEET_W.items() if k != "RF"}
    landed = dict(FEET_W, RF=FEET_W["RF"] + [0.15 + landing_dx, landing_dy, 0.0])
    start = np.array([com_shift[0], com_shift[1], 0.55])
    base = dict(mass_kg=HYQ_MASS_KG, inertia_body=HYQ_INERTIA, friction=0.6, max_normal_force_n=1500.0)
    base.update(fields)
    return TransitionProblem(
        phases=(Phase(durations[0], FEET_W), Phase(durations[1], three), Phase(durations[2], landed)),
        initial=BoundaryState(com=start, com_vel=[0.08, 0, 0]),
        final=BoundaryState(com=start + [0.08, -com_shift[1], 0.0], com_vel=[0.08, 0, 0]),
        **base,
    )


def problem_family(count=24, seed=0, **fields):
    """Seeded variations of the step problem: landing, CoM sway and timing."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        out.append(
            step_problem(
                landing_dx=rng.uniform(-0.15, 0.15),
                landing_dy=rng.uniform(-0.15, 0.15),
                com_shift=(rng.uniform(-0.05, 0.05), rng.uniform(-0.04, 0.1)),
                durations=tuple(rng.uniform([0.15, 0.3, 0.15], [0.4, 0.6, 0.4])),
                **fields,
            )
        )
    return out


def two_step_horizon(**fields) -> TransitionProblem:
    """Two sub-horizons chained at a way-point: RF steps, then LH steps (a crawl's pair)."""
    three_rf = {k: v for k, v in FEET_W.items() if k != "RF"}
    after_rf = dict(FEET_W, RF=FEET_W["RF"] + [0.15, 0.0, 0.0])
    three_lh = {k: v for k, v in after_rf.items() if k != "LH"}
    after_lh = dict(after_rf, LH=FEET_W["LH"] + [0.15, 0.0, 0.0])
    velocity = np.array([0.08, 0.0, 0.0])
    start = np.array([-0.02, 0.07, 0.55])
    middle = np.array([0.06, 0.0, 0.55])
    end = np.array([0.14, -0.07, 0.55])
    base = dict(mass_kg=HYQ_MASS_KG, inertia_body=HYQ_INERTIA, friction=0.6, max_normal_force_n=1500.0)
    base.update(fields)
    return TransitionProblem(
        phases=(
            Phase(0.3, FEET_W),
            Phase(0.4, three_rf),
            Phase(0.3, after_rf),
            Phase(0.3, after_rf),
            Phase(0.4, three_lh),
            Phase(0.3, after_lh),
        ),
        initial=BoundaryState(com=start, com_vel=velocity),
        waypoints=(BoundaryState(com=middle, com_vel=velocity),),
        final=BoundaryState(com=end, com_vel=velocity),
        subhorizon_phases=(3, 3),
        **base,
    )


# --------------------------------------------------------------------------- problem dicts and JSON files


def set_field(path, value):
    """A mutation of a problem dict: set the value at the key path (e.g. ["phases", 0, "duration"])."""

    def mutate(d):
        node = d
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return mutate


def delete_field(path):
    """A mutation of a problem dict: delete the value at the key path."""

    def mutate(d):
        node = d
        for key in path[:-1]:
            node = node[key]
        del node[path[-1]]

    return mutate


def fresh(data: dict) -> dict:
    """A deep copy of a problem dict, free to mutate."""
    return copy.deepcopy(data)


def infeasible(data: dict) -> dict:
    """A copy of the problem dict that cannot carry HyQ (10 N per foot at most), named "too weak"."""
    weak = fresh(data)
    weak["max_normal_force"] = 10.0  # cannot carry ~87 kg on four feet
    weak["name"] = "too weak"
    return weak


def through_json(data):
    return json.loads(json.dumps(data))


def strict_loads(text: str):
    """json.loads that refuses NaN/Infinity (what a strict JSON reader does)."""

    def refuse(token):
        raise ValueError(f"non-standard JSON constant {token}")

    return json.loads(text, parse_constant=refuse)


def read_strict(path: Path):
    """The JSON file at ``path``, read as a strict JSON reader does (:func:`strict_loads`)."""
    return strict_loads(path.read_text())


def write_json(path: Path, data) -> Path:
    """Write ``data`` (a JSON value, or text as it is) to ``path``; returns ``path``."""
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


def mode_fields(angular: str, constraints: str) -> dict:
    """The problem fields of an angular and a constraint mode (a 20 N m bound for "bounded")."""
    fields = {"angular": angular, "constraints": constraints}
    if angular == "bounded":
        fields["angular_bound_nm"] = 20.0
    return fields


# --------------------------------------------------------------------------- the convex path


def assert_same_build(numpy_build, assembled):
    """Two builds of one problem (by NumPy and by the structure's assembler) hold the same QP,
    pattern for pattern and number for number to rounding, and the same read-back data."""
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
    for build in (numpy_build, assembled):  # the terms in x, read without the matrices, are the QP's
        terms, qp = build.x_terms, build.qp
        np.testing.assert_array_equal(terms.a_eq_x, qp.A_eq[:, :3].toarray())
        np.testing.assert_array_equal(terms.p_x, qp.P[:3, :3].toarray())
        assert terms.shapes == (qp.A_eq.shape, qp.G.shape, qp.P.nnz)
        for name in ("q", "b_eq", "lb", "ub"):
            np.testing.assert_array_equal(getattr(terms, name), getattr(qp, name))


def largest_normal_force(result) -> float:
    return max(float(f[2]) for s in result.samples for f in s.forces.values())  # flat ground: n = +z


def binding_force_limit_problem():
    """step_problem with the normal-force limit at 97% of the largest force it needs without it:
    (the problem, that largest force [N])."""
    largest = largest_normal_force(solve_convex(step_problem(max_normal_force_n=None)))
    return step_problem(max_normal_force_n=0.97 * largest), largest


# --------------------------------------------------------------------------- the candidate path

OFFSETS = [(0.0, 0.0), (0.04, -0.06), (-0.1, 0.1), (0.0, 0.35), (-0.4, 0.3), (0.0, 0.6), (-0.6, 0.0), (0.8, 0.6)]
"""Landing offsets [m] of a candidate from the nominal: near ones (feasible) and far ones
(infeasible in some modes)."""

SCREEN_CELLS = [(dx, dy) for dx in np.linspace(-0.3, 0.3, 5) for dy in np.linspace(-0.3, 0.45, 6)] + [
    (0.0, 0.8),
    (-0.7, 0.0),
]
"""Offsets [m] of the cells a screen is tried on: a 5 x 6 patch and two far cells."""


def agree(problem, leg, nominal, offsets=OFFSETS):
    """Check that the candidate path gives every offset cell the verdict and cost of the
    straightforward path (a new problem per cell, ``solve_convex``); returns the verdicts."""
    evaluator = CandidateEvaluator(problem, leg, nominal)
    verdicts = []
    for offset in offsets:
        cell = nominal + [offset[0], offset[1], 0.0]
        fast = evaluator.evaluate(cell)
        slow = solve_convex(with_foothold(problem, leg, nominal, cell))
        assert fast.feasible == slow.feasible, (problem.angular, problem.constraints, offset)
        if slow.feasible:
            assert fast.cost == pytest.approx(slow.cost, rel=1e-6, abs=1e-6)
            assert fast.failed_subhorizon is None
        else:
            assert np.isnan(fast.cost)
            assert fast.failed_subhorizon == (slow.failed_subhorizon or 0)
        verdicts.append(fast.feasible)
    return verdicts


def wrench_space_form(evaluator, index=0):
    """The wrench-space solver of the evaluator's sub-horizon ``index`` (set up by this call), or None."""
    return evaluator.subhorizons[index].wrench_space


def screen_and_check(problem, nominal, offsets=SCREEN_CELLS, normals=None):
    """Screen the cells, then check every cell against its own problem; returns the evaluator
    and how many sub-horizon answers the screen settled."""
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    cells = np.array([nominal + [dx, dy, 0.0] for dx, dy in offsets])
    evaluator.screen(cells, normals)
    settled = 0
    for index, cell in enumerate(cells):
        normal = None if normals is None else normals[index]
        settled += len(evaluator.subhorizons) - evaluator.pending(cell, normal)
        fast = evaluator.evaluate(cell, normal)
        slow = solve_convex(with_foothold(problem, "RF", nominal, cell, normal))
        assert fast.feasible == slow.feasible, (index, cell)
        if slow.feasible:
            assert fast.cost == pytest.approx(slow.cost, rel=1e-6, abs=1e-6)
    return evaluator, settled


def moved_horizon(offset):
    """two_step_horizon with RF's foothold moved by ``offset`` [m]: (horizon, nominal)."""
    horizon = two_step_horizon()
    original = horizon.phases[2].contacts["RF"]
    nominal = original + np.asarray(offset, dtype=float)
    return with_foothold(horizon, "RF", original, nominal), nominal


# --------------------------------------------------------------------------- the controller

ALL_STANCE = dict.fromkeys(LEG_NAMES, True)


def standing(wbc):
    """(q, v, state) of the robot at rest in its standing configuration."""
    q = wbc.rigid_body.standing_configuration()
    v = np.zeros(wbc.rigid_body.model.nv)
    return q, v, wbc.rigid_body.evaluate(q, v)


def hold(state, **changes):
    """The reference that asks for the current CoM and a level base, with changes."""
    return BaseReference(**{"com_w": state.com_w, **changes})


def quat_xyzw(rotation):
    import pinocchio as pin  # heavy: only the controller's tests need it

    return pin.Quaternion(rotation).coeffs()  # pinocchio's coeffs are (x, y, z, w)


def joint_q_indices(model, names):
    """Where the named joints sit in pinocchio's configuration vector q."""
    return [model.joints[model.getJointId(n)].idx_q for n in names]


def tilted_state(wbc, base_vel_b=(0.2, -0.1, 0.05), base_omega_b=(0.1, 0.2, -0.3)):
    """(q, v, state) with the base turned, raised and moving, the legs standing and moving."""
    rb = wbc.rigid_body
    rotation = rotation_zyx([0.05, -0.08, 0.3])
    joints = np.concatenate([hyq().legs[leg].standing_joints_rad for leg in LEG_NAMES])
    q = rb.configuration((0.3, 0.1, 0.62), quat_xyzw(rotation), joints)
    v = rb.velocity(base_vel_b, base_omega_b, np.linspace(-0.5, 0.5, 12))
    return q, v, rb.evaluate(q, v)


# --------------------------------------------------------------------------- the simulator and terrains


def random_configuration(robot, rng):
    """Base pose anywhere, any orientation short of gimbal lock, joints anywhere within limits."""
    joints = np.concatenate(
        [rng.uniform(robot.legs[leg].joint_lower_rad, robot.legs[leg].joint_upper_rad) for leg in LEG_NAMES]
    )
    rpy = rng.uniform([-np.pi, -1.4, -np.pi], [np.pi, 1.4, np.pi])
    return rng.uniform(-2.0, 2.0, 3), rpy, joints


def random_points(heightmap, count=200, seed=1):
    """``count`` seeded (x, y) points [m] uniformly over the heightmap's extent."""
    (x_lo, x_hi), (y_lo, y_hi) = heightmap.bounds
    rng = np.random.default_rng(seed)
    return rng.uniform(x_lo, x_hi, count), rng.uniform(y_lo, y_hi, count)
