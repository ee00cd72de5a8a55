"""Randomized closed-loop trials: reproducible setups within their ranges."""

from footholds.closed_loop.trials import draw


def test_randomized_trials_draw_reproducible_setups_within_their_ranges():
    setups = [draw(seed, 44.0) for seed in range(50)]
    assert draw(7, 44.0) == setups[7]  # seeded
    assert all(
        0.5 <= s.friction <= 1.0
        and 0.06 <= s.step_height_m <= 0.10
        and 0.24 <= s.tread_m <= 0.36
        and abs(s.push_force_n) <= 50.0
        and 1.0 <= s.push_time_s <= 42.0
        for s in setups
    )
    assert len({round(s.friction, 6) for s in setups}) == 50
