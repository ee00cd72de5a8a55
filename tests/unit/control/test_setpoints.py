"""The references the controller is handed: built from stacked rows they equal the field-by-field
construction, are read-only, and bad rows fail with the field-by-field errors."""

import numpy as np
import pytest

from footholds.control import BaseReference, SwingTarget
from footholds.errors import ProblemError


def test_a_base_reference_from_rows_is_the_one_from_its_fields():
    rows = np.arange(18.0).reshape(6, 3) / 7.0
    fast, slow = BaseReference.from_rows(rows), BaseReference(*rows)
    for name in ("com_w", "com_vel_w", "com_acc_w", "rpy", "rpy_rate", "rpy_acc"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(slow, name))
        assert not getattr(fast, name).flags.writeable
    rows[0, 0] = 99.0  # the reference holds a copy
    assert fast.com_w[0] == 0.0


@pytest.mark.parametrize("bad", [np.full((6, 3), np.nan), np.full((6, 3), 1e9), np.zeros((5, 3))])
def test_bad_rows_fail_as_the_fields_would(bad):
    with pytest.raises(ProblemError):
        BaseReference.from_rows(bad)


def test_a_swing_target_from_rows_has_an_acceleration_only_with_a_third_row():
    rows = np.array([[0.1, 0.2, 0.3], [0.0, 0.5, -0.1], [1.0, 2.0, 3.0]])
    two, three = SwingTarget.from_rows(rows[:2]), SwingTarget.from_rows(rows)
    assert two.foot_acc_w is None
    np.testing.assert_array_equal(three.foot_acc_w, rows[2])
    np.testing.assert_array_equal(two.foot_pos_w, SwingTarget(rows[0], rows[1]).foot_pos_w)
    assert not three.foot_vel_w.flags.writeable
    with pytest.raises(ProblemError):
        SwingTarget.from_rows([[np.inf, 0.0, 0.0], [0.0, 0.0, 0.0]])
