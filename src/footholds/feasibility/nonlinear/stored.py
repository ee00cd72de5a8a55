"""Built NLPs kept on disk, so that a new process loads a structure's NLP instead of building it.

Building a structure's NLP (:func:`.nlp.build_structure`) takes 1-2 s, nearly all of it CasADi's
symbolic derivatives; loading its serialized functions takes a fifth of that. After a structure is
built, :func:`store` writes its IPOPT functions (CasADi's serialization, one string for the four so
that they share their common subexpressions), its layout, bounds and options, compressed, into
one file of the cache directory (:func:`.compiled.cache_directory`, shared with the compiled
per-sample functions). :func:`load` reads it back in a later process.

A file is found by a key that holds everything the NLP is made from: the structure's key (which
feet in which phase, durations, samples, boundary orders, angular mode, force limit or not, the
options), CasADi's version, the kind of per-sample functions (compiled or CasADi's own) and a
fingerprint of footholds' own source, so any change to the code builds anew. A file that cannot
be read, or whose functions cannot be loaded (a compiled library since removed), is ignored and
the NLP is built again. Files appear whole or not at all (written aside, then renamed), and at
most :data:`MAX_STORED` are kept (the least recently used are removed).

Environment:
  ``FOOTHOLDS_STORE_NLPS=0``: never read or write stored NLPs (every process builds its own).
  ``FOOTHOLDS_CACHE_DIR``: where the files are kept (see :mod:`.compiled`).
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import pickle
import tempfile
import zlib
from collections.abc import Iterator
from pathlib import Path

import casadi as ca

from .compiled import cache_directory
from .lifted import local_functions

MAX_STORED = 32
"""At most this many stored NLPs are kept (each ~0.3-2 MB compressed)."""

FUNCTIONS = ("grad_f", "jac_g", "hess_lag")
"""IPOPT's derivative functions among a structure's options, stored with its oracle."""

_SUSPENDED = []


@contextlib.contextmanager
def suspended() -> Iterator[None]:
    """Within the block, no stored NLP is read or written (every structure met is built)."""
    _SUSPENDED.append(True)
    try:
        yield
    finally:
        _SUSPENDED.pop()


def enabled() -> bool:
    """Whether stored NLPs are read and written (``FOOTHOLDS_STORE_NLPS``, :func:`suspended`)."""
    return not _SUSPENDED and os.environ.get("FOOTHOLDS_STORE_NLPS", "1") != "0"


def load(key: tuple) -> dict | None:
    """The fields of the structure stored under ``key`` (layout, lbx, ubx, lbg, ubg, oracle and
    ipopt, as :class:`.nlp.Structure` takes them), or None: none stored, storing disabled, or a
    file that cannot be used."""
    if not enabled():
        return None
    try:
        path = _path(key)
        payload = pickle.loads(zlib.decompress(path.read_bytes()))
        functions = ca.StringDeserializer(payload.pop("functions"))
        oracle = functions.unpack()
        ipopt = dict(payload.pop("ipopt"), **{name: functions.unpack() for name in FUNCTIONS})
    except Exception:  # absent, unreadable or unloadable: the NLP is built instead
        return None
    with contextlib.suppress(OSError):  # a read-only cache is still read
        os.utime(path)  # recently used: kept when older files are removed
    return dict(payload, oracle=oracle, ipopt=ipopt)


def store(key: tuple, structure) -> None:
    """Write ``structure``'s NLP under ``key``. Nothing when storing is disabled, and nothing
    raised when it fails (an unwritable directory, a function CasADi cannot serialize): the next
    process builds the NLP again."""
    if not enabled():
        return
    scratch = None
    try:
        functions = ca.StringSerializer()
        functions.pack(structure.oracle)
        for name in FUNCTIONS:
            functions.pack(structure.ipopt[name])
        payload = {
            "functions": functions.encode(),
            "ipopt": {name: value for name, value in structure.ipopt.items() if name not in FUNCTIONS},
            "layout": structure.layout,
            "lbx": structure.lbx,
            "ubx": structure.ubx,
            "lbg": structure.lbg,
            "ubg": structure.ubg,
        }
        path = _path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, prefix=".nlp-", delete=False) as file:
            scratch = file.name
            file.write(zlib.compress(pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL), 1))
        os.replace(scratch, path)
        scratch = None
        _prune(path.parent)
    except Exception:  # storing is only a shortcut for later processes
        if scratch is not None:
            with contextlib.suppress(OSError):
                os.unlink(scratch)


def stored_paths() -> list[Path]:
    """The stored NLPs' files, least recently used first."""
    with contextlib.suppress(OSError, RuntimeError):
        files = [(p.stat().st_mtime, p) for p in cache_directory().glob("nlp-*.bin")]
        return [p for _, p in sorted(files)]
    return []


def _path(key: tuple) -> Path:
    kinds = [f.class_name() for f in local_functions()]
    text = repr((key, ca.__version__, kinds, _source_fingerprint()))
    return cache_directory() / f"nlp-{hashlib.sha256(text.encode()).hexdigest()[:20]}.bin"


def _prune(directory: Path) -> None:
    files = stored_paths()
    for path in files[: max(0, len(files) - MAX_STORED)]:
        with contextlib.suppress(OSError):
            path.unlink()


@functools.cache
def _source_fingerprint() -> str:
    """A hash of every source file of the footholds package (their paths and contents)."""
    root = Path(__file__).resolve().parents[2]
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()
