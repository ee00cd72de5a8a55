"""The PNG figures: drawn off screen, at their size, leaving the process's matplotlib alone."""

import struct

import matplotlib
import numpy as np
import pytest

from footholds.viz.patch import plot_patch


def png_size(path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


@pytest.fixture
def svg_backend():
    """The process on another backend than Agg (as a notebook or an application would be)."""
    before = matplotlib.get_backend()
    matplotlib.use("svg", force=True)
    yield
    matplotlib.use(before, force=True)


def test_a_patch_figure_is_drawn_at_its_size_and_leaves_the_backend_as_it_was(tmp_path, svg_backend):
    x, y = np.meshgrid(np.linspace(0.9, 1.1, 5), np.linspace(-0.4, -0.2, 5), indexing="ij")
    cells = np.stack([x, y, np.zeros_like(x)], axis=-1)
    safe = x < 1.05
    feasible = safe & (y < -0.25)
    cost = np.where(feasible, x + y, np.nan)
    path = tmp_path / "patch.png"
    plot_patch(path, cells, safe, safe, feasible, cost, cells[2, 2], cells[1, 1], title="a patch")
    assert png_size(path) == (1100, 484)  # 10 x 4.4 in at 110 dpi
    assert matplotlib.get_backend() == "svg"
