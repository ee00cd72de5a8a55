"""Cell colours by layer, terrain triangles, ray picking and quaternions of the browser viewer
(footholds.viz.web), without a browser or viser."""

from __future__ import annotations

import numpy as np
import pytest

from footholds.errors import ProblemError
from footholds.feasibility.model.dynamics import rotation_zyx
from footholds.terrain import scenario
from footholds.viz.web.colors import (
    COST_STOPS_RGB,
    FAIL_RGB,
    INFEASIBLE_RGB,
    PASS_RGB,
    UNCHECKED_RGB,
    cell_colors,
    cell_layers,
)
from footholds.viz.web.mesh import pick_cell, terrain_mesh
from footholds.viz.web.pose import quat_wxyz_from_rpy


def small_patch() -> dict:
    """A 2 x 3 patch.json: one cell fails roughness, one is safe but infeasible, one unchecked."""
    roughness = [[True, True, False], [True, True, True]]
    return {
        "masks": {"roughness": roughness, "kinematics": [[True] * 3, [True] * 3]},
        "safe": roughness,
        "evaluated": [[True, True, False], [True, True, False]],
        "feasible": [[True, True, False], [True, False, False]],
        "cost": [[1.0, 3.0, None], [2.0, None, None]],
    }


def test_mask_and_safe_layers_are_green_where_the_cell_passes_and_red_where_it_fails():
    patch = small_patch()
    for layer in ("safe", "roughness"):
        colors = cell_colors(patch, layer)
        assert colors.shape == (2, 3, 3) and colors.dtype == np.uint8
        assert tuple(colors[0, 2]) == FAIL_RGB and tuple(colors[0, 0]) == PASS_RGB
    assert np.all(cell_colors(patch, "kinematics") == PASS_RGB)


def test_the_feasible_layer_greys_the_cells_not_checked():
    colors = cell_colors(small_patch(), "feasible")
    assert tuple(colors[1, 1]) == FAIL_RGB and tuple(colors[0, 0]) == PASS_RGB
    assert tuple(colors[0, 2]) == UNCHECKED_RGB and tuple(colors[1, 2]) == UNCHECKED_RGB


def test_the_cost_layer_runs_from_the_cheapest_to_the_dearest_and_blacks_out_infeasible_cells():
    colors = cell_colors(small_patch(), "cost")
    assert tuple(colors[0, 0]) == tuple(COST_STOPS_RGB[0].astype(int))  # cost 1: the cheapest
    assert tuple(colors[0, 1]) == tuple(COST_STOPS_RGB[-1].astype(int))  # cost 3: the dearest
    assert tuple(colors[1, 0]) == tuple(COST_STOPS_RGB[2].astype(int))  # cost 2: half way
    assert tuple(colors[1, 1]) == INFEASIBLE_RGB and tuple(colors[0, 2]) == UNCHECKED_RGB


def test_layers_are_the_dynamic_ones_then_every_mask_and_nothing_else():
    patch = small_patch()
    assert cell_layers(patch) == ("safe", "feasible", "cost", "roughness", "kinematics")
    with pytest.raises(ProblemError, match="layer"):
        cell_colors(patch, "friction")


def test_a_ray_picks_the_cell_it_hits_first_and_misses_outside_the_patch():
    i, j = np.meshgrid(np.arange(3), np.arange(4), indexing="ij")
    cells = np.stack([0.1 * i, 0.1 * j, np.zeros_like(i, dtype=float)], axis=-1)
    assert pick_cell(cells, 0.04, (0.2, 0.1, 1.0), (0.0, 0.0, -1.0)) == (2, 1)
    slant = np.array([0.1, 0.3, -1.0])  # from above and behind, onto cell (1, 3)
    assert pick_cell(cells, 0.04, np.array([0.1, 0.3, 0.0]) - slant, slant) == (1, 3)
    assert pick_cell(cells, 0.04, (5.0, 5.0, 1.0), (0.0, 0.0, -1.0)) is None
    assert pick_cell(cells, 0.04, (0.2, 0.1, 1.0), (0.0, 0.0, 1.0)) is None  # looking up


def test_the_stairs_mesh_has_its_treads_at_the_terrain_heights():
    stairs = scenario("stairs")
    mesh = terrain_mesh(stairs, (0.0, 3.0), (-0.5, 0.5))
    assert mesh.faces.max() < len(mesh.vertices) and mesh.faces.shape[1] == 3
    tops = mesh.vertices[mesh.vertices[:, 2] > stairs.height(0.0, 0.0) - 0.1]
    levels = np.unique(np.round(tops[:, 2], 9))
    np.testing.assert_allclose(levels, np.unique(np.round(stairs.height(np.linspace(0.0, 3.0, 301), 0.0), 9)))


def test_a_height_map_is_drawn_on_its_nodes_clipped_to_its_bounds():
    rough = scenario("rough")
    (x0, _), (y0, _) = rough.bounds
    mesh = terrain_mesh(rough, (x0 - 5.0, x0 + 0.5), (y0, y0 + 0.4))
    assert mesh.vertices[:, 0].min() >= x0 - 1e-9
    np.testing.assert_allclose(mesh.vertices[:, 2], rough.height(mesh.vertices[:, 0], mesh.vertices[:, 1]), atol=1e-9)


@pytest.mark.parametrize("rpy", [(0.0, 0.0, 0.0), (0.3, -0.2, 1.1), (-1.0, 0.5, -2.5)])
def test_the_quaternion_of_zyx_angles_rotates_as_rotation_zyx(rpy):
    w, x, y, z = quat_wxyz_from_rpy(rpy)
    R = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    np.testing.assert_allclose(R, rotation_zyx(np.array(rpy)), atol=1e-12)
