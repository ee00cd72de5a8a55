"""Built NLPs kept on disk (:mod:`footholds.feasibility.nonlinear.stored`): a later process loads
a structure's NLP instead of building it, and solves to the same numbers."""

import numpy as np
import pytest

from footholds import NonlinearOptions
from footholds.feasibility.nonlinear import nlp, solve_nonlinear, stored
from helpers import step_problem


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty cache directory, and no NLP of this process kept from other tests."""
    monkeypatch.setenv("FOOTHOLDS_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("FOOTHOLDS_STORE_NLPS", raising=False)
    nlp.clear_structures()
    yield tmp_path
    nlp.clear_structures()


def _sources() -> list[str]:
    return [structure.source for structure in nlp.STRUCTURES.values()]


def _nlp_files(directory) -> list:
    return sorted(p.name for p in directory.iterdir() if p.name.startswith(("nlp-", ".nlp-")))


def test_a_stored_nlp_is_loaded_by_the_next_process_and_solves_to_the_same_numbers(cache):
    problem = step_problem()
    built = solve_nonlinear(problem)
    assert _sources() == ["built"] * len(nlp.STRUCTURES)
    files = _nlp_files(cache)
    assert len(files) == len(nlp.STRUCTURES) and not any(f.startswith(".") for f in files)  # none half-written
    nlp.clear_structures()  # as a new process finds it
    loaded = solve_nonlinear(problem)
    assert _sources() == ["loaded"] * len(nlp.STRUCTURES)
    assert loaded.feasible and loaded.verify().ok
    assert loaded.cost == built.cost and loaded.iterations == built.iterations
    for a, b in zip(loaded.com, built.com):
        np.testing.assert_array_equal(a.control_points, b.control_points)
    with pytest.raises(ValueError, match="loaded"):
        next(iter(nlp.STRUCTURES.values())).whole_nlp()


def test_other_options_are_another_stored_nlp(cache):
    problem = step_problem(max_normal_force_n=None)  # one NLP a solve (no relaxation first)
    solve_nonlinear(problem)
    solve_nonlinear(problem, NonlinearOptions(max_iterations=50))
    assert _sources() == ["built", "built"]
    assert len(_nlp_files(cache)) == 2


def test_an_unreadable_stored_nlp_is_built_again_and_replaced(cache):
    problem = step_problem(max_normal_force_n=None)
    reference = solve_nonlinear(problem)
    (path,) = [cache / name for name in _nlp_files(cache)]
    path.write_bytes(b"not an NLP")
    nlp.clear_structures()
    again = solve_nonlinear(problem)
    assert _sources() == ["built"] and again.cost == reference.cost
    nlp.clear_structures()
    solve_nonlinear(problem)
    assert _sources() == ["loaded"]  # the file was written anew


@pytest.mark.parametrize("how", ["environment", "suspended"])
def test_storing_can_be_turned_off(cache, monkeypatch, how):
    problem = step_problem(max_normal_force_n=None)
    if how == "environment":
        monkeypatch.setenv("FOOTHOLDS_STORE_NLPS", "0")
        solve_nonlinear(problem)
    else:
        with stored.suspended():
            solve_nonlinear(problem)
        assert stored.enabled()
    assert _sources() == ["built"] and _nlp_files(cache) == []


def test_an_unwritable_cache_directory_only_means_building_each_time(tmp_path, monkeypatch):
    blocker = tmp_path / "a file"
    blocker.write_text("")
    monkeypatch.setenv("FOOTHOLDS_CACHE_DIR", str(blocker / "cache"))  # cannot be made
    nlp.clear_structures()
    try:
        result = solve_nonlinear(step_problem(max_normal_force_n=None))
        assert result.feasible and _sources() == ["built"]
    finally:
        nlp.clear_structures()
    assert stored.stored_paths() == []


def test_at_most_max_stored_nlps_are_kept_the_least_recently_used_removed(cache, monkeypatch):
    monkeypatch.setattr(stored, "MAX_STORED", 2)
    problem = step_problem(max_normal_force_n=None)
    for iterations in (40, 50, 60):
        solve_nonlinear(problem, NonlinearOptions(max_iterations=iterations))
    assert len(stored.stored_paths()) == 2
    for iterations, source in ((40, "built"), (60, "loaded"), (50, "built")):
        # 40, the oldest, was removed; built again, it takes the place of 50, now the oldest
        nlp.clear_structures()
        solve_nonlinear(problem, NonlinearOptions(max_iterations=iterations))
        assert _sources() == [source], iterations
    assert len(stored.stored_paths()) == 2


def test_a_stored_nlp_is_loaded_where_its_file_cannot_be_touched(cache, monkeypatch):
    problem = step_problem(max_normal_force_n=None)
    solve_nonlinear(problem)
    nlp.clear_structures()

    def read_only(*args, **kwargs):
        raise PermissionError("a read-only cache")

    monkeypatch.setattr(stored.os, "utime", read_only)
    solve_nonlinear(problem)
    assert _sources() == ["loaded"]


def test_a_structure_that_cannot_be_serialized_is_solved_and_not_stored(cache, monkeypatch):
    class Failing:
        def __init__(self):
            raise RuntimeError("cannot serialize")

    monkeypatch.setattr(stored.ca, "StringSerializer", Failing)
    result = solve_nonlinear(step_problem(max_normal_force_n=None))
    assert result.feasible and _sources() == ["built"] and _nlp_files(cache) == []
