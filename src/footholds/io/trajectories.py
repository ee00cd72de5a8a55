"""``trajectories.npz``: the feasible cells' CoM trajectories and forces beside a patch.json.

:func:`save_cell_trajectories` writes a
:class:`~footholds.selection.trajectories.CellTrajectories` as one compressed ``.npz`` (atomic),
:func:`load_cell_trajectories` reads it back; the keys are the dataclass's fields plus
``format_version`` (docs/file-formats.md, "trajectories.npz").
"""

from __future__ import annotations

import io
import zipfile
from dataclasses import fields
from pathlib import Path

import numpy as np

from ..errors import ProblemError
from ..selection.trajectories import CellTrajectories
from .files import write_bytes_atomic

TRAJECTORIES_FILE = "trajectories.npz"
"""The file's name in a ``footholds patch --out`` folder."""
FORMAT_VERSION = 1
"""Incremented when a key changes meaning; new keys may appear without it."""

_TEXT_KEYS = ("leg", "formulation")


def save_cell_trajectories(path, trajectories: CellTrajectories) -> None:
    """Write ``trajectories`` to ``path`` (a compressed ``.npz``, written to a temporary file and renamed)."""
    arrays = {f.name: np.asarray(getattr(trajectories, f.name)) for f in fields(trajectories)}
    arrays["format_version"] = np.asarray(FORMAT_VERSION)
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    write_bytes_atomic(path, buffer.getvalue())


def load_cell_trajectories(path) -> CellTrajectories:
    """The :class:`CellTrajectories` of ``path``.

    Raises:
        ProblemError: (field ``trajectories``) the file is missing, is not an ``.npz``, lacks a
            key or holds arrays of the wrong shape; the message names the file.
    """
    path = Path(path)
    if not path.is_file():
        raise ProblemError("trajectories", f"{str(path)!r} not found")
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = [f.name for f in fields(CellTrajectories) if f.name not in data.files]
            if missing:
                raise ProblemError("trajectories", f"{str(path)!r} lacks {missing}: not a trajectories.npz")
            version = int(data["format_version"]) if "format_version" in data.files else FORMAT_VERSION
            if version > FORMAT_VERSION:
                raise ProblemError(
                    "trajectories",
                    f"{str(path)!r} has format_version {version}; this footholds reads up to {FORMAT_VERSION}",
                )
            values = {
                f.name: str(data[f.name]) if f.name in _TEXT_KEYS else data[f.name] for f in fields(CellTrajectories)
            }
    except (OSError, EOFError, ValueError, zipfile.BadZipFile) as error:
        raise ProblemError("trajectories", f"{str(path)!r} cannot be read as an .npz: {error}") from None
    try:
        return CellTrajectories(**values)
    except ProblemError as error:
        raise ProblemError(error.field, f"{error.reason} (in {str(path)!r})") from None
