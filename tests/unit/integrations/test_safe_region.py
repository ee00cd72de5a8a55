"""The slot's safe box: the largest all-safe box around a cell, checked against brute force."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from footholds import ProblemError
from footholds.integrations import SafeBox, largest_safe_box


def brute_force_area(safe, cell) -> int:
    n, (r, c) = safe.shape[0], cell
    return max(
        (r1 - r0 + 1) * (c1 - c0 + 1)
        for r0, r1, c0, c1 in itertools.product(range(r + 1), range(r, n), range(c + 1), range(c, n))
        if safe[r0 : r1 + 1, c0 : c1 + 1].all()
    )


@pytest.mark.parametrize("seed", range(5))
def test_the_box_is_all_safe_contains_the_cell_and_is_the_largest(seed):
    rng = np.random.default_rng(seed)
    safe = rng.random((7, 7)) < 0.75
    for cell in zip(*np.nonzero(safe)):
        box = largest_safe_box(safe, cell)
        assert box.safe and box.contains(*cell)
        assert safe[box.row_min : box.row_max + 1, box.col_min : box.col_max + 1].all()
        assert box.cells == brute_force_area(safe, cell)


def test_an_unsafe_cell_gets_its_own_box_marked_unsafe():
    safe = np.ones((5, 5), dtype=bool)
    safe[2, 2] = False
    box = largest_safe_box(safe, (2, 2))
    assert (box.row_min, box.col_min, box.row_max, box.col_max, box.safe) == (2, 2, 2, 2, False)
    assert box.x1 == box.y2 == 12 and hasattr(box.x1, "item")


def test_a_box_outside_its_grid_is_refused():
    with pytest.raises(ProblemError) as error:
        SafeBox(0, 0, 7, 3, 7)
    assert error.value.field == "box"
