"""Per-sample CasADi functions compiled to machine code, or left to CasADi's virtual machine."""

import shutil

import numpy as np
import pytest

from footholds import clear_caches
from footholds.feasibility.model.symbolic import orientation_functions
from footholds.feasibility.nonlinear.compiled import compiled


def _random_args(function, rng):
    return [rng.normal(size=function.sparsity_in(i).shape) for i in range(function.n_in())]


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler on this machine")
def test_compiled_functions_give_the_virtual_machines_numbers_and_are_kept_for_the_next_process(tmp_path, monkeypatch):
    monkeypatch.setenv("FOOTHOLDS_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("FOOTHOLDS_COMPILE", raising=False)
    monkeypatch.delenv("CC", raising=False)
    functions = orientation_functions()
    loaded = compiled("test_orientation_cached", functions)
    assert [f.class_name() for f in loaded] == ["External"] * len(functions)
    assert [p.suffix for p in tmp_path.iterdir()] == [".so"]  # one library, no scratch left behind
    rng = np.random.default_rng(3)
    for vm, machine in zip(functions, loaded):
        for _ in range(3):
            args = _random_args(vm, rng)
            for a, b in zip(vm.call(args), machine.call(args)):
                assert np.array_equal(a.full(), b.full())
    # A second load (another process) finds the library and compiles nothing.
    library = next(tmp_path.iterdir())
    stamp = library.stat().st_mtime_ns
    clear_caches("nonlinear.compiled_functions")
    again = compiled("test_orientation_cached", functions)
    assert [f.class_name() for f in again] == ["External"] * len(functions)
    assert library.stat().st_mtime_ns == stamp


@pytest.mark.parametrize("setting", ["disabled", "no compiler", "failing compiler"])
def test_without_a_working_compiler_the_functions_stay_in_casadis_virtual_machine(setting, tmp_path, monkeypatch):
    monkeypatch.setenv("FOOTHOLDS_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("FOOTHOLDS_COMPILE", raising=False)
    if setting == "disabled":
        monkeypatch.setenv("FOOTHOLDS_COMPILE", "0")
    elif setting == "no compiler":
        monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    else:
        if shutil.which("false") is None:
            pytest.skip("no `false` command")
        monkeypatch.setenv("CC", "false")  # exits 1: the compilation fails
    functions = orientation_functions()
    assert compiled(f"test_orientation_{setting.replace(' ', '_')}", functions) == functions
    assert list(tmp_path.iterdir()) == []  # nothing half-written is left
