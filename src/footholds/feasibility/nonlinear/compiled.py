"""Small CasADi functions compiled to machine code, once per machine.

The nonlinear formulation evaluates a few per-sample functions (an orientation's angular
terms and their exact derivatives, :func:`.symbolic.orientation_functions`) over every
sample, every IPOPT iteration. CasADi evaluates them in its virtual machine; compiled by the
machine's C compiler they run about three times faster, with the same numbers (no fast-math,
no contraction into fused multiply-adds).

:func:`compiled` generates their C code with CasADi's code generator, compiles it once into a
shared library kept in a cache directory (keyed by the code, the compiler and CasADi's
version), and loads it with ``casadi.external``. Where that is not possible (no compiler, an
unwritable cache, a library that does not give the virtual machine's numbers) it returns the
functions as they are: the same results, only slower.

Environment:
  ``FOOTHOLDS_COMPILE=0``: never compile (the virtual machine always).
  ``FOOTHOLDS_CACHE_DIR``: where the libraries are kept (default ``$XDG_CACHE_HOME/footholds``,
  else ``~/.cache/footholds``).
  ``CC``: the C compiler (default ``cc``).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

from ...caches import BoundedCache

FLAGS = ("-O1", "-fPIC", "-shared", "-ffp-contract=off")
"""The compiler's flags: -O1 was the fastest of -O1/-O2/-O3 on the orientation Hessian, and
floating-point operations stay as written (the virtual machine's numbers, bit for bit here)."""

COMPILE_TIMEOUT_S = 120.0


def cache_directory() -> Path:
    """Where compiled libraries are kept (see the module's environment variables)."""
    if os.environ.get("FOOTHOLDS_CACHE_DIR"):
        return Path(os.environ["FOOTHOLDS_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "footholds"


def compiled(name: str, functions: tuple[ca.Function, ...]) -> tuple[ca.Function, ...]:
    """``functions`` compiled into one shared library named after ``name``, or themselves
    where that is not possible. Compiled or not, they give the same numbers."""
    if os.environ.get("FOOTHOLDS_COMPILE", "1") == "0":
        return functions
    compiler = shutil.which(os.environ.get("CC") or "cc")
    if compiler is None:
        return functions
    return _LOADED.get_or_make((name, functions, compiler), lambda: _load(name, functions, compiler))


_LOADED = BoundedCache(8, "nonlinear.compiled_functions")
"""The functions loaded from their library, per (name, functions, compiler): a process compiles
or loads each set once (clearing it makes the next call look for the library again)."""


def _load(name: str, functions: tuple[ca.Function, ...], compiler: str) -> tuple[ca.Function, ...]:
    generator = ca.CodeGenerator(f"{name}.c")
    for function in functions:
        generator.add(function)
    source = generator.dump()
    key = hashlib.sha256("\0".join([source, compiler, *FLAGS, ca.__version__]).encode()).hexdigest()[:16]
    try:
        library = cache_directory() / f"{name}-{key}.so"  # Path.home() raises RuntimeError without a home
        if not library.exists():
            _compile(source, compiler, library)
        loaded = tuple(ca.external(f.name(), str(library)) for f in functions)
    except (OSError, subprocess.SubprocessError, RuntimeError):
        return functions
    return loaded if all(_same_numbers(a, b) for a, b in zip(functions, loaded)) else functions


def _compile(source: str, compiler: str, library: Path) -> None:
    """``source`` compiled into ``library``; the file appears whole or not at all, so that
    processes compiling at the same time do not see each other's half-written libraries."""
    library.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=library.parent) as scratch:
        c_file, out = Path(scratch) / "source.c", Path(scratch) / "library.so"
        c_file.write_text(source)
        subprocess.run(
            [compiler, *FLAGS, str(c_file), "-o", str(out)], check=True, capture_output=True, timeout=COMPILE_TIMEOUT_S
        )
        os.replace(out, library)


def _same_numbers(vm: ca.Function, loaded: ca.Function) -> bool:
    """The loaded function gives the virtual machine's numbers on a random input."""
    rng = np.random.default_rng(0)
    args = [rng.normal(size=vm.sparsity_in(i).shape) for i in range(vm.n_in())]
    return all(np.array_equal(np.array(a), np.array(b)) for a, b in zip(vm.call(args), loaded.call(args)))
