"""Pickling of the package's read-only mappings, so that its frozen values cross processes.

Problems, results, gaits and robots hold their per-leg values in :class:`types.MappingProxyType`
(read-only views), which the standard library cannot pickle. Importing :mod:`footholds` registers
a reducer for them (:mod:`copyreg`): a view pickles as its items and loads as a read-only view
of a new dict holding them (the package never shares the dict behind a view, so nothing is lost).
So ``pickle.dumps(result)`` and the ``multiprocessing`` and ``concurrent.futures`` process pools
work on the package's values. A view pickled elsewhere in the same process is written the same
way instead of raising ``TypeError``.
"""

from __future__ import annotations

import copyreg
from types import MappingProxyType


def read_only(items: dict) -> MappingProxyType:
    """A read-only view of ``items`` (what a pickled view loads as)."""
    return MappingProxyType(items)


def _reduce(view: MappingProxyType):
    return read_only, (dict(view),)


copyreg.pickle(MappingProxyType, _reduce)
