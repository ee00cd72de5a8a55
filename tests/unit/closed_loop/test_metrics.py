"""The closed loop's figures computed from a log."""

import numpy as np

from footholds.closed_loop.metrics import foot_slip


def test_foot_slip_is_the_distance_a_foot_slid_over_each_of_its_stances():
    t = np.arange(10)
    feet = np.zeros((10, 2, 3))
    feet[:, 0, 0] = 0.01 * t  # foot 0 slides 1 cm a sample
    contact = np.zeros((10, 2), dtype=bool)
    contact[0:4, 0] = contact[6:10, 0] = True  # two stances of foot 0: samples 0-3 and 6-9
    contact[2:8, 1] = True  # one of foot 1, which does not move
    slip = foot_slip(feet, contact)
    assert slip["stances"] == 3
    np.testing.assert_allclose([slip["max"], slip["mean"]], [0.03, 0.02])
    assert foot_slip(feet, np.zeros((10, 2), dtype=bool)) == {"mean": 0.0, "max": 0.0, "stances": 0}
