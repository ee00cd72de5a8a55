"""The closed loop's state estimate: noise that keeps a unit quaternion and has the asked spread."""

import numpy as np
import pytest

from footholds.closed_loop.simulate import noisy_state


def test_state_noise_keeps_a_unit_quaternion_and_has_the_asked_spread():
    rng = np.random.default_rng(0)
    q, v = np.r_[0.0, 0.0, 0.6, 0.0, 0.0, 0.0, 1.0, np.zeros(12)], np.zeros(18)
    draws = [noisy_state(q, v, (0.002, 0.005, 0.01, 0.02), rng) for _ in range(2000)]
    np.testing.assert_allclose([np.linalg.norm(a[3:7]) for a, _ in draws], 1.0, atol=1e-12)
    assert np.std([a[0] for a, _ in draws]) == pytest.approx(0.002, rel=0.1)
    assert np.std([b[4] for _, b in draws]) == pytest.approx(0.02, rel=0.1)
    assert np.std([2 * a[3] for a, _ in draws]) == pytest.approx(0.005, rel=0.1)  # roll ~ 2 q_x
