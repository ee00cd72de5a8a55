"""The problem files in examples/ hold the built-in examples' problems (`footholds example`)."""

from pathlib import Path

import numpy as np

import footholds
from footholds.examples import example_problem

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _numbers(value):
    """Every number of a problem's dict, in order, and its layout with the numbers left out."""
    if isinstance(value, dict):
        parts = [(key, _numbers(item)) for key, item in sorted(value.items())]
        return [n for _, (ns, _) in parts for n in ns], tuple((key, layout) for key, (_, layout) in parts)
    if isinstance(value, list):
        parts = [_numbers(item) for item in value]
        return [n for ns, _ in parts for n in ns], tuple(layout for _, layout in parts)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return [float(value)], "number"
    return [], value


def test_the_crawl_transition_file_is_the_built_in_crawl_example():
    (from_file,) = footholds.load_problems(str(EXAMPLES / "crawl_transition.json"))
    file_numbers, file_layout = _numbers(footholds.problem_to_dict(from_file))
    built_numbers, built_layout = _numbers(footholds.problem_to_dict(example_problem("crawl")))
    assert file_layout == built_layout
    # the stance comes from the robot's inverse kinematics: the last digits differ between CPUs
    np.testing.assert_allclose(file_numbers, built_numbers, rtol=0, atol=1e-9)
