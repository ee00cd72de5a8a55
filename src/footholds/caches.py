"""The library's in-process caches, in one registry.

What is built once per structure or trajectory and then reused (Bezier bases, a trajectory's
foothold-free QP terms, sparsity patterns, CasADi assemblers, NLPs, PIQP solvers set up for a
pattern) lives in a :class:`BoundedCache` made with a name. :func:`cache_info` says what each
holds; :func:`clear_caches` empties them all, after which every path is the one a fresh
process takes (a structure met again is "met new": built by NumPy, its assembler made later).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any, NamedTuple


class CacheInfo(NamedTuple):
    """What one cache holds: its entries now and at most."""

    entries: int
    size: int


_REGISTRY: dict[str, BoundedCache] = {}


class BoundedCache(dict):
    """A dict of at most ``size`` entries; storing a new key when full forgets the oldest one
    (insertion order). Registered under ``name`` for :func:`cache_info` and :func:`clear_caches`."""

    def __init__(self, size: int, name: str) -> None:
        super().__init__()
        if name in _REGISTRY:
            raise ValueError(f"a cache named {name!r} exists already")
        self.size = size
        self.name = name
        _REGISTRY[name] = self

    def put(self, key: Hashable, value: Any) -> Any:
        """Store ``value`` under ``key`` and return it."""
        if key not in self and len(self) >= self.size:
            self.pop(next(iter(self)))
        self[key] = value
        return value

    def get_or_make(self, key: Hashable, make: Callable[[], Any]) -> Any:
        """The value under ``key``; when absent, ``make()`` stored under it."""
        value = self.get(key)
        return self.put(key, make()) if value is None else value


def cache_info() -> dict[str, CacheInfo]:
    """Every registered cache by name (e.g. ``"convex.assemblers"``) with what it holds."""
    return {name: CacheInfo(len(cache), cache.size) for name, cache in sorted(_REGISTRY.items())}


def clear_caches(*names: str) -> None:
    """Empty the named caches (all of them when none is named).

    Raises:
        KeyError: A name that is not a registered cache (the message lists them).
    """
    for name in names:
        if name not in _REGISTRY:
            raise KeyError(f"no cache named {name!r}; caches: {sorted(_REGISTRY)}")
    for name in names or tuple(_REGISTRY):
        _REGISTRY[name].clear()
