"""A plan's references: at any time the value and first two derivatives of its Bezier pieces (to
rounding), held with zero rates past the plan's end."""

import numpy as np

from footholds.closed_loop import PlanReference
from footholds.feasibility.model.bezier import Bezier


def _plan() -> PlanReference:
    rng = np.random.default_rng(2)
    com = ((0.0, 0.6, Bezier(rng.normal(size=(9, 3)), 0.6)), (0.6, 1.5, Bezier(rng.normal(size=(7, 3)), 0.9)))
    orientation = ((0.0, 0.8, Bezier(rng.normal(size=(6, 3)), 0.8)), (0.8, 1.5, Bezier(rng.normal(size=(2, 3)), 0.7)))
    return PlanReference(2.0, com, orientation)


def _expected(pieces, local_s: float, order: int) -> np.ndarray:
    start, end, curve = next((p for p in pieces if local_s <= p[1] + 1e-12), pieces[-1])
    return curve.evaluate(np.clip(local_s - start, 0.0, end - start), order)[0]


def test_the_reference_is_the_pieces_value_and_derivatives():
    plan = _plan()
    for t_s in (1.5, 2.0, 2.3, 2.6, 2.6 + 1e-13, 3.1, 3.5):
        local = min(max(t_s - plan.t0_s, 0.0), 1.5)
        reference = plan.at(t_s)
        for pieces, names in (
            (plan.com, ("com_w", "com_vel_w", "com_acc_w")),
            (plan.orientation, ("rpy", "rpy_rate", "rpy_acc")),
        ):
            for order, name in enumerate(names):
                np.testing.assert_allclose(
                    getattr(reference, name), _expected(pieces, local, order), rtol=1e-12, atol=1e-12
                )


def test_past_the_end_the_last_state_is_held_at_rest():
    plan = _plan()
    end, past = plan.at(plan.end_s), plan.at(plan.end_s + 0.5)
    np.testing.assert_array_equal(past.com_w, end.com_w)
    np.testing.assert_array_equal(past.rpy, end.rpy)
    for name in ("com_vel_w", "com_acc_w", "rpy_rate", "rpy_acc"):
        assert not np.any(getattr(past, name))
    assert np.any(end.com_vel_w)
