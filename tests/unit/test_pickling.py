"""The package's values pickle (their read-only mappings included) and cross process pools."""

import pickle
from concurrent.futures import ProcessPoolExecutor
from types import MappingProxyType

import numpy as np
import pytest

from footholds import check, problem_to_dict
from footholds.gait import crawl
from helpers import step_problem


def test_a_read_only_mapping_loads_as_a_read_only_copy():
    view = MappingProxyType({"RF": np.array([1.0, 2.0, 3.0])})
    back = pickle.loads(pickle.dumps(view))
    assert isinstance(back, MappingProxyType) and list(back) == ["RF"]
    np.testing.assert_array_equal(back["RF"], view["RF"])
    with pytest.raises(TypeError):
        back["LF"] = np.zeros(3)  # still read-only


def test_problems_results_and_gaits_pickle_to_equal_values(crawl_problem):
    result = check(crawl_problem)
    assert result.feasible
    assert problem_to_dict(pickle.loads(pickle.dumps(crawl_problem))) == problem_to_dict(crawl_problem)
    back = pickle.loads(pickle.dumps(result))
    assert back.to_dict() == result.to_dict()
    assert back.verify(crawl_problem).ok  # the loaded trajectory and forces satisfy the problem
    gait = crawl()
    assert pickle.loads(pickle.dumps(gait)) == gait


def test_a_process_pool_checks_problems_and_returns_whole_results(crawl_problem):
    with ProcessPoolExecutor(max_workers=1) as pool:
        result = pool.submit(check, crawl_problem).result()
    assert result.feasible and result.verify(crawl_problem).ok
    assert result.cost == pytest.approx(check(crawl_problem).cost, rel=1e-9)


def test_a_robot_pickles_with_its_legs(robot):
    back = pickle.loads(pickle.dumps(robot))
    assert back.mass_kg == robot.mass_kg and list(back.legs) == list(robot.legs)
    for leg in robot.legs:
        np.testing.assert_array_equal(back.legs[leg].joint_axes_in_base, robot.legs[leg].joint_axes_in_base)


def test_a_result_s_samples_load_as_equal_read_only_samples_in_both_formulations():
    problem = step_problem(constraints="sampled")
    for result in (check(problem), check(problem, "nonlinear")):
        assert result.feasible
        back = pickle.loads(pickle.dumps(result))
        assert back.to_dict() == result.to_dict()
        assert [s.t_s for s in back.samples] == [s.t_s for s in result.samples]
        assert [list(s.forces) for s in back.samples] == [list(s.forces) for s in result.samples]
        for sample in back.samples:
            assert isinstance(sample.forces, MappingProxyType) and isinstance(sample.phase, int)
            arrays = [sample.l_dot, sample.l_dot_ref, *sample.forces.values(), *(sample.orientation or ())]
            assert not any(a.flags.writeable for a in arrays)
        assert (back.samples[0].orientation is None) == (result.formulation == "convex")
        assert back.verify(problem).ok
