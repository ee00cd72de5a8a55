"""Problem factories shared by the tests (HyQ-like numbers, no URDF needed unless stated)."""

import numpy as np
import pytest

from footholds.feasibility.problem import BoundaryState, Phase, TransitionProblem

HYQ_MASS_KG = 86.774
HYQ_INERTIA = np.array([[4.085, 0.006, -0.370], [0.006, 11.390, -0.068], [-0.370, -0.068, 12.605]])
FEET_W = {
    "LF": np.array([0.37, 0.32, 0.0]),
    "RF": np.array([0.37, -0.32, 0.0]),
    "LH": np.array([-0.37, 0.32, 0.0]),
    "RH": np.array([-0.37, -0.32, 0.0]),
}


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


@pytest.fixture
def family():
    return problem_family()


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
        phases=(Phase(0.3, FEET_W), Phase(0.4, three_rf), Phase(0.3, after_rf),
                Phase(0.3, after_rf), Phase(0.4, three_lh), Phase(0.3, after_lh)),
        initial=BoundaryState(com=start, com_vel=velocity),
        waypoints=(BoundaryState(com=middle, com_vel=velocity),),
        final=BoundaryState(com=end, com_vel=velocity),
        subhorizon_phases=(3, 3),
        **base,
    )
