"""The selector experiment's statistics and report: McNemar's exact test, failure causes, the table."""

import math

import pytest

from footholds import ProblemError
from footholds.experiments.selectors import failure_cause, mcnemar_exact, report_markdown, selector_tables


def test_mcnemar_counts_the_discordant_seeds_and_gives_the_exact_two_sided_p_value():
    a = [True] * 8 + [False, False]
    b = [False] * 6 + [True] * 4
    result = mcnemar_exact(a, b)
    assert (result["a_only"], result["b_only"]) == (6, 2)
    # 8 discordant pairs split 6:2 under a fair coin: P(X <= 2) + P(X >= 6), X ~ Bin(8, 1/2).
    expected = 2 * sum(math.comb(8, k) for k in range(3)) / 2**8
    assert result["p_value"] == pytest.approx(expected)
    assert mcnemar_exact(a, a)["p_value"] == 1.0  # no discordant pair
    assert mcnemar_exact([True] * 10, [False] * 10)["p_value"] == pytest.approx(2 / 2**10)
    with pytest.raises(ProblemError, match="trials"):
        mcnemar_exact([True], [True, False])


def test_a_failure_is_a_fall_or_not_arriving_with_when_where_and_what_came_before():
    trial = {"success": False, "fell": True, "duration_s": 4.8, "distance_m": 0.75, "leg_contact_s": 0.0}
    assert failure_cause({**trial, "success": True}) is None
    assert failure_cause({**trial, "foot_slip_m": {"max": 0.01}}) == "fell after 4.8 s, 0.75 m in"
    slid = failure_cause({**trial, "foot_slip_m": {"max": 0.035}, "leg_contact_s": 0.5})
    assert slid == "fell after 4.8 s, 0.75 m in (a foot slid 3.5 cm; a leg touched the ground for 0.50 s)"
    standing = {**trial, "fell": False, "foot_slip_m": {"max": 0.0}}
    assert failure_cause(standing).startswith("did not arrive")
    assert failure_cause({**trial, "left_map": True, "foot_slip_m": {"max": 0.0}}).startswith("fell off the map")


def test_the_report_lists_every_selector_comparison_and_failure():
    summary = {
        "robot": "hyq",
        "gait": "crawl",
        "scenario": "tilted_stones",
        "seed": 100,
        "trials": 2,
        "duration_s": 40.0,
        "selectors": {
            name: {
                "trials": 2,
                "successes": ok,
                "success_rate": ok / 2,
                "falls": 2 - ok,
                "slips": 0,
                "leg_contact_s": 0.0,
                "unverified_steps": 1,
                "failed_seeds": [101] if ok == 1 else [],
                "failures": {"101": "fell"} if ok == 1 else {},
                **moved,
            }
            for name, ok, moved in (("vfa", 1, {}), ("vfa+convex", 2, {"moved_steps": 3, "planning_steps": 40}))
        },
        "comparisons": [{"a": "vfa", "b": "vfa+convex", "a_only": 0, "b_only": 1, "p_value": 1.0}],
    }
    text = report_markdown(summary)
    assert "| vfa | 1/2 | 50 % |" in text and "| vfa+convex | 2/2 | 100 % |" in text
    assert "| 1 | 3 of 40 | — |" in text and "| 1 | — | 101 |" in text  # moved steps, where recorded
    assert "| vfa | vfa+convex | 0 | 1 | 1 |" in text
    assert "- vfa, seed 101: fell" in text
    tables = selector_tables(summary, "experiment_success.png")  # what footholds reproduce includes
    assert "![success rate per selector](experiment_success.png)" in tables and all(line in text for line in tables[3:])
