"""Safe file writing: every write goes to a temporary file beside the target and is renamed over
it (``os.replace``), so a reader never sees half a file. And the errors about a file's content,
naming the file."""

from __future__ import annotations

import json
import math
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

from ..errors import ProblemError


@contextmanager
def errors_in_file(path, file_field: str | None = None, renamed_to: str | None = None):
    """Name the file in ProblemErrors about its content: those of ``file_field`` (every field if
    None), which are reported as ``renamed_to`` (the key in a description) if given."""
    try:
        yield
    except ProblemError as error:
        if file_field is not None and error.field != file_field:
            raise
        raise ProblemError(renamed_to or error.field, f"{error.reason} (in {str(path)!r})") from None


def json_safe(value):
    """Replace non-finite floats by None so the output is strict JSON."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def json_text(data) -> str:
    """``data`` as strict JSON text (non-finite floats as null, :func:`json_safe`): objects and
    lists of objects or lists a line per item, indented by two spaces a level, for the first
    :data:`INDENTED_LEVELS` levels; deeper values, and lists of numbers, strings, booleans and
    nulls, on one line. (Written by the json module's C encoder, the one-line values take a small
    part of the time ``json.dumps(indent=2)`` takes, which encodes in Python item by item: a few
    MB of results in a fraction of a second.)"""
    return _encoded(data, 0)


INDENTED_LEVELS = 3
"""How many levels of nesting :func:`json_text` writes a line per item (e.g. a result list, a
result, its samples: then one line a sample)."""

_SCALARS = (str, int, float, bool, type(None))


def _encoded(value, level: int) -> str:
    if level < INDENTED_LEVELS and isinstance(value, dict) and value:
        inner = "\n" + "  " * (level + 1)
        items = (f"{_key(key)}: {_encoded(item, level + 1)}" for key, item in value.items())
        return "{" + inner + ("," + inner).join(items) + "\n" + "  " * level + "}"
    if level < INDENTED_LEVELS and isinstance(value, (list, tuple)) and not all(isinstance(v, _SCALARS) for v in value):
        inner = "\n" + "  " * (level + 1)
        return "[" + inner + ("," + inner).join(_encoded(item, level + 1) for item in value) + "\n" + "  " * level + "]"
    try:
        return json.dumps(value, allow_nan=False)
    except ValueError:  # a non-finite float in it: written as null
        return json.dumps(json_safe(value), allow_nan=False)


def _key(key) -> str:
    """An object key as the json module writes it: strings quoted, numbers, booleans and None
    as their JSON text in quotes; any other key a TypeError."""
    if isinstance(key, str):
        return json.dumps(key)
    if key is None or isinstance(key, (bool, int, float)):
        return json.dumps(json.dumps(key))
    raise TypeError(f"keys must be str, int, float, bool or None, not {type(key).__name__}")


def write_json_atomic(path, data) -> None:
    """Write JSON (:func:`json_text`) to a temporary file beside ``path`` and rename: never a
    half-written file."""
    write_bytes_atomic(path, (json_text(data) + "\n").encode("utf-8"))


def write_bytes_atomic(path, data: bytes) -> None:
    """Write ``data`` to a temporary file beside ``path``, then rename it over ``path``.

    A reader never sees half a file and a failure leaves no file behind; the file gets the
    mode of the file it replaces, or what the umask gives a new one.
    """
    path = Path(path)
    directory = check_writable(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.chmod(tmp, _file_mode(path))
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def check_writable(path) -> Path:
    """The folder ``path`` will be written in; a ProblemError if it cannot be."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise ProblemError(str(path), f"cannot write: the folder {str(directory)!r} does not exist")
    if path.is_dir():
        raise ProblemError(str(path), "cannot write: it is a folder, give a file name")
    if not os.access(directory, os.W_OK):
        raise ProblemError(str(path), f"cannot write: no permission in {str(directory)!r}")
    return directory


def _file_mode(path: Path) -> int:
    """The mode of the file being replaced, else what the umask gives a new file."""
    if path.exists():
        return path.stat().st_mode & 0o777
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask
