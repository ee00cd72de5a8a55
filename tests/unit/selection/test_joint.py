"""Footholds of legs that swing together, solved and verified together."""

from dataclasses import replace

import numpy as np
import pytest

from footholds import ProblemError
from footholds.gait import trot
from footholds.planning import plan_setup
from footholds.robot import hyq
from footholds.selection import evaluate_foothold_patch
from footholds.selection.dynamic import affected_subhorizons, solve_and_verify, with_foothold
from footholds.selection.joint import select_jointly
from footholds.terrain import scenario

PAIR = ("LF", "RH")  # the diagonal that lifts off first


def _patches(max_normal_force_n=1500.0, terrain=None, start_x_m=0.0, cells=5):
    robot, gait, terrain = hyq(), trot(), terrain or scenario("flat")
    setup = plan_setup(
        robot,
        gait,
        terrain,
        velocity_w=(0.3, 0.0),
        max_normal_force_n=max_normal_force_n,
        start_base_xy=(start_x_m, 0.0),
    )
    options = {"setup": setup, "cells": cells, "resolution_m": 0.03, "search": "nearest_first"}
    return setup, {leg: evaluate_foothold_patch(robot, gait, terrain, leg, **options) for leg in PAIR}


def _moved_together(setup, footholds_w, patches):
    """The pair's problem over every sub-horizon either foothold affects, solved and re-checked."""
    moved = setup.problem
    for leg, patch in patches.items():
        index = tuple(np.argwhere(np.all(patch.cells_w == footholds_w[leg], axis=-1))[0])
        moved = with_foothold(moved, leg, patch.nominal_w, footholds_w[leg], patch.normals_w[index])
    spans = [affected_subhorizons(setup.problem, leg, p.nominal_w) for leg, p in patches.items()]
    local = moved.subhorizon_slice(min(s.start for s in spans), max(s.stop for s in spans))
    return solve_and_verify(local)[1]


def test_a_trot_pair_on_its_nominal_footholds_needs_no_new_solve():
    setup, patches = _patches()
    joint = select_jointly(setup.problem, patches)
    assert joint.verified and (joint.tried, joint.rejected) == (1, 0) and set(joint.footholds_w) == set(PAIR)
    for leg, patch in patches.items():
        np.testing.assert_array_equal(joint.footholds_w[leg], patch.nominal_w)  # flat: nothing to avoid
    assert len(joint.solved_subhorizons) == 0 and joint.verification is None
    assert _moved_together(setup, joint.footholds_w, patches).ok  # what the shortcut stands for


def test_a_pair_both_off_their_nominals_is_solved_where_both_stand_on_their_new_cells():
    setup, patches = _patches(terrain=scenario("stairs"), start_x_m=1.24, cells=7)  # near the landing's edge
    assert all(not np.array_equal(p.selected_w, p.nominal_w) for p in patches.values())
    joint = select_jointly(setup.problem, patches)
    assert joint.verified and joint.verification.ok and len(joint.solved_subhorizons) > 0
    for leg, patch in patches.items():
        np.testing.assert_array_equal(joint.footholds_w[leg], patch.selected_w)
    assert _moved_together(setup, joint.footholds_w, patches).ok


def test_a_single_leg_keeps_its_patchs_own_verdict():
    setup, patches = _patches()
    joint = select_jointly(setup.problem, {"LF": patches["LF"]})
    assert joint.verified and joint.tried == 0
    np.testing.assert_array_equal(joint.footholds_w["LF"], patches["LF"].selected_w)


def test_a_pair_that_fails_together_gives_way_to_the_next_candidates():
    # 600 N per foot carries HyQ (851 N) on two feet but not on one. Both legs are made to choose
    # the cell next to their nominal, LF's made a wall (a horizontal normal): it cannot carry its
    # share, so the pair fails and the next combination passes.
    setup, patches = _patches(max_normal_force_n=600.0)
    for leg in PAIR:
        patch, beside = patches[leg], (3, 2)  # one cell (3 cm) ahead of the nominal (2, 2)
        normals = np.array(patch.normals_w)
        if leg == "LF":
            normals[beside] = [1.0, 0.0, 0.0]
        patches[leg] = replace(patch, selected=beside, normals_w=normals)
    wall = patches["LF"].cells_w[3, 2]
    joint = select_jointly(setup.problem, patches)
    assert joint.verified and joint.rejected >= 1 and joint.tried == joint.rejected + 1
    assert joint.solved_subhorizons == joint.subhorizons  # an alternative is solved over them all
    assert not np.array_equal(joint.footholds_w["LF"], wall)
    assert _moved_together(setup, joint.footholds_w, patches).ok
    given_up = select_jointly(setup.problem, patches, max_combinations=1)
    assert not given_up.verified and (given_up.tried, given_up.rejected) == (1, 1)
    np.testing.assert_array_equal(given_up.footholds_w["LF"], wall)  # each leg's own choice


def test_bad_arguments_are_named():
    setup, patches = _patches()
    with pytest.raises(ProblemError) as error:
        select_jointly(setup.problem, {})
    assert error.value.field == "patches"
    with pytest.raises(ProblemError) as error:
        select_jointly(setup.problem, {"RF": patches["LF"]})
    assert error.value.field == "patches.RF"
    with pytest.raises(ProblemError) as error:
        select_jointly(setup.problem, patches, max_combinations=0)
    assert error.value.field == "max_combinations"


def test_a_leg_with_no_feasible_cell_keeps_the_geometric_checks_choice_not_its_nominal():
    # LF's nominal cell (2, 2) is made unsafe and no cell feasible: the step stands, unverified,
    # on the safe cell nearest the nominal, where the geometric checks alone would put it.
    setup, patches = _patches()
    patch = patches["LF"]
    masks = {name: np.array(mask) for name, mask in patch.geometry.masks.items()}
    masks["roughness"][2, 2] = False
    safe = np.logical_and.reduce(list(masks.values()))
    patches["LF"] = replace(patch, selected=None, geometry=replace(patch.geometry, masks=masks, safe=safe))
    expected = patches["LF"].geometric_w
    assert not np.array_equal(expected, patch.nominal_w)
    assert np.linalg.norm(expected[:2] - patch.nominal_w[:2]) == pytest.approx(0.03)  # one cell away
    joint = select_jointly(setup.problem, patches)
    assert not joint.verified
    np.testing.assert_array_equal(joint.footholds_w["LF"], expected)
    masks["roughness"][:] = False
    nothing_safe = replace(patch.geometry, masks=masks, safe=np.zeros_like(safe))
    np.testing.assert_array_equal(replace(patch, geometry=nothing_safe).geometric_w, patch.nominal_w)
