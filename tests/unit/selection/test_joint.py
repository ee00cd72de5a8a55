"""Footholds of legs that swing together, solved and verified together."""

from dataclasses import replace

import numpy as np
import pytest

from footholds import ProblemError
from footholds.gait import trot
from footholds.planning import plan_setup
from footholds.robot import hyq
from footholds.selection import evaluate_foothold_patch
from footholds.selection.joint import select_jointly
from footholds.terrain import scenario

PAIR = ("LF", "RH")  # the diagonal that lifts off first


def _patches(max_normal_force_n=1500.0):
    robot, gait, flat = hyq(), trot(), scenario("flat")
    setup = plan_setup(robot, gait, flat, velocity_w=(0.3, 0.0), max_normal_force_n=max_normal_force_n)
    options = {"setup": setup, "cells": 5, "resolution_m": 0.03, "search": "nearest_first"}
    return setup, {leg: evaluate_foothold_patch(robot, gait, flat, leg, **options) for leg in PAIR}


def test_a_trot_pair_chosen_leg_by_leg_is_verified_together():
    setup, patches = _patches()
    joint = select_jointly(setup.problem, patches)
    assert joint.verified and joint.verification.ok and (joint.tried, joint.rejected) == (1, 0)
    for leg, patch in patches.items():
        np.testing.assert_array_equal(joint.footholds_w[leg], patch.selected_w)
    assert set(joint.footholds_w) == set(PAIR)


def test_a_single_leg_keeps_its_patchs_own_verdict():
    setup, patches = _patches()
    joint = select_jointly(setup.problem, {"LF": patches["LF"]})
    assert joint.verified and joint.tried == 0
    np.testing.assert_array_equal(joint.footholds_w["LF"], patches["LF"].selected_w)


def test_a_pair_that_fails_together_gives_way_to_the_next_candidates():
    # 600 N per foot carries HyQ (851 N) on two feet but not on one. LF's chosen cell is made a
    # wall (a horizontal normal): it cannot carry its share, so its pair fails and the next passes.
    setup, patches = _patches(max_normal_force_n=600.0)
    lf = patches["LF"]
    normals = np.array(lf.normals_w)
    normals[lf.selected] = [1.0, 0.0, 0.0]
    patches["LF"] = replace(lf, normals_w=normals)
    joint = select_jointly(setup.problem, patches)
    assert joint.verified and joint.rejected >= 1 and joint.tried == joint.rejected + 1
    assert not np.array_equal(joint.footholds_w["LF"], lf.selected_w)
    lf_index = tuple(np.argwhere(np.all(lf.cells_w == joint.footholds_w["LF"], axis=-1))[0])
    assert lf.geometry.safe[lf_index]
    given_up = select_jointly(setup.problem, patches, max_combinations=1)
    assert not given_up.verified and (given_up.tried, given_up.rejected) == (1, 1)
    np.testing.assert_array_equal(given_up.footholds_w["LF"], lf.selected_w)  # each leg's own choice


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
