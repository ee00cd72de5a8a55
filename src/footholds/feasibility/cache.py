"""A bounded in-process cache: a dict that forgets its oldest entry when full."""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any


class BoundedCache(dict):
    """A dict of at most ``size`` entries; storing a new key when full forgets the oldest one
    (insertion order). For what is built once per structure or trajectory and reused."""

    def __init__(self, size: int) -> None:
        super().__init__()
        self.size = size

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
