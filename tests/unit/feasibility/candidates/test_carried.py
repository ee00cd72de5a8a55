"""Whether a cell's feet carry forces found for another foothold (:mod:`footholds.feasibility.candidates.carried`):
the minimum-norm correction, then the projection QPs."""

import numpy as np

from footholds.feasibility.candidates import CandidateEvaluator
from helpers import SCREEN_CELLS, screen_and_check, two_step_horizon


def test_carried_with_wrenches_to_carry():
    from footholds.feasibility.candidates.carried import carried

    horizon = two_step_horizon()
    sub = CandidateEvaluator(horizon, "RF", horizon.phases[2].contacts["RF"]).subhorizons[1]
    _, phases = sub.relaxation
    phase = next(phase for phase in phases if phase.forces.shape[1] == 3)
    offsets = np.array([[0.0, 0.0, 0.0], [0.05, 0.05, 0.0]])
    rows = np.repeat(sub.contact_rows_on(None)[0][None], 2, axis=0)
    own = phase.forces.reshape(len(phase.forces), -1) @ phase.contact_matrix.T
    np.testing.assert_array_equal(
        carried(phase, offsets, rows, np.repeat(own[None], 2, axis=0)), carried(phase, offsets, rows)
    )
    pulled = np.repeat(own[None], 2, axis=0)
    pulled[:, :, 2] = -own[:, 2]  # the feet pulling the body down: no forces in the cones do it
    assert not carried(phase, offsets, rows, pulled).any()


def test_the_projection_settles_the_cells_the_minimum_norm_correction_misses(monkeypatch):
    from footholds.feasibility.candidates import carried, wrench_space

    monkeypatch.setattr(wrench_space, "MAX_ENTRIES", 1000)
    problem = two_step_horizon()
    nominal = problem.phases[2].contacts["RF"]
    cells = np.array([nominal + [dx, dy, 0.0] for dx, dy in SCREEN_CELLS])

    def settled_with(forces):
        monkeypatch.setattr(carried.Projection, "forces", forces)
        evaluator = CandidateEvaluator(problem, "RF", nominal)
        evaluator.screen(cells)
        return sum(len(sub.settled) for sub in evaluator.subhorizons)

    calls = []
    real = carried.Projection.forces
    with_projection = settled_with(lambda *args: calls.append(1) or real(*args))
    assert calls and with_projection > settled_with(lambda *args: None)
    screen_and_check(problem, nominal)  # and what it settles is what the QPs answer


def test_carried_holds_at_the_nominal_foothold_and_not_where_the_foot_cannot_bear_its_share():
    from footholds.feasibility.candidates.carried import carried

    horizon = two_step_horizon()  # sub-horizon 1: RF with two other feet, so it bears weight
    sub = CandidateEvaluator(horizon, "RF", horizon.phases[2].contacts["RF"]).subhorizons[1]
    _, phases = sub.relaxation
    rows = np.repeat(sub.contact_rows_on(None)[0][None], 3, axis=0)
    offsets = np.array([[0.0, 0.0, 0.0], [0.0, 1.5, 0.0], [-2.0, -2.0, 0.0]])
    three_feet = [phase for phase in phases if phase.forces.shape[1] == 3]
    assert three_feet
    for phase in three_feet:
        np.testing.assert_array_equal(carried(phase, offsets, rows), [True, False, False])
