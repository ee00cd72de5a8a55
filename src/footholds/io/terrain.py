"""Terrain files: heightmaps as .npy, .npz and PNG, and small JSON/YAML terrain descriptions.

The only terrain module that touches files. Every write goes to a temporary file beside the
target and is renamed over it (``os.replace``), so a reader never sees half a file. Every bad
input is a :class:`~footholds.errors.ProblemError` naming the field.

Formats:

* ``.npy``: the bare (ny, nx) height array [m]; resolution and origin come from the caller.
* ``.npz`` (:func:`save_terrain`): ``heights_m``, ``resolution_m``, ``origin_xy_m``, ``name``
  and ``edge_threshold_m``: a HeightMap exactly; read back with :func:`load_terrain`.
* PNG, 8- or 16-bit grayscale: height = ``height_offset_m + height_scale_m * pixel /
  max_value`` (255 or 65535). Image row 0 is the *top* of the picture, which is the map's
  largest y (a top view with +x to the right and +y up), so image row r is map row ny - 1 - r;
  ``origin_xy_m`` is the centre of the bottom-left pixel.
* Terrain description (``.json``, ``.yaml``, ``.yml``), one of::

      {"scenario": "stairs", "params": {"step_height_m": 0.08, "tread_m": 0.3}}
      {"heightmap": "maps/field.png", "resolution_m": 0.02, "origin_xy_m": [-1.0, -1.0],
       "height_scale_m": 0.5, "height_offset_m": 0.0, "name": "field", "edge_threshold_m": 0.02}

  ``heightmap`` is a ``.npy`` or ``.png`` path, relative to the description file;
  ``height_scale_m`` (required) and ``height_offset_m`` (default 0) are for PNG only;
  ``origin_xy_m`` defaults to [0, 0], ``name`` to the file's stem. YAML is read with
  ``yaml.safe_load`` (YAML 1.1: write ``1.0e-2``, not ``1e-2``, which would be a string).
"""

from __future__ import annotations

import io
import json
from collections.abc import Callable, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import IO, NamedTuple

import numpy as np
import yaml

from ..errors import ProblemError
from ..terrain.heightmap import DEFAULT_EDGE_THRESHOLD_M, HeightMap
from ..terrain.scenarios import Terrain, scenario, scenario_parameters
from ..validation import field_prefix, number
from .files import write_bytes_atomic

PNG_MAX_VALUE = {8: 255, 16: 65535}
SCENARIO_KEYS = ("scenario", "params")
HEIGHTMAP_KEYS = (
    "heightmap",
    "resolution_m",
    "origin_xy_m",
    "height_scale_m",
    "height_offset_m",
    "name",
    "edge_threshold_m",
)


class PngScale(NamedTuple):
    """How PNG pixels map to heights: ``height_m = height_offset_m + height_scale_m * pixel / max``."""

    height_scale_m: float
    height_offset_m: float


# ---- .npy and .npz ------------------------------------------------------------------------


def save_npy(path, heightmap: HeightMap) -> None:
    """Write the bare (ny, nx) height array; resolution and origin are not stored."""
    _check_heightmap(heightmap)
    _write_atomic(path, lambda handle: np.save(handle, heightmap.heights_m, allow_pickle=False))


def load_npy(
    path,
    resolution_m: float,
    origin_xy_m=(0.0, 0.0),
    *,
    name: str | None = None,
    edge_threshold_m: float = DEFAULT_EDGE_THRESHOLD_M,
) -> HeightMap:
    """A HeightMap from a bare .npy height array [m] and the grid metadata given here."""
    heights = _load_array(path, "path")
    with _errors_from(path, "heights_m"):
        return HeightMap(heights, resolution_m, origin_xy_m, name or Path(path).stem, edge_threshold_m)


def save_terrain(path, heightmap: HeightMap) -> None:
    """Write a HeightMap with all its metadata to a ``.npz`` file (see :func:`load_terrain`)."""
    _check_heightmap(heightmap)
    if Path(path).suffix.lower() != ".npz":
        raise ProblemError("path", f"a saved terrain is a .npz file, got {str(path)!r}")
    fields = {
        "heights_m": heightmap.heights_m,
        "resolution_m": heightmap.resolution_m,
        "origin_xy_m": np.array(heightmap.origin_xy_m),
        "name": np.array(heightmap.name),
        "edge_threshold_m": heightmap.edge_threshold_m,
    }
    _write_atomic(path, lambda handle: np.savez_compressed(handle, **fields))


def _load_npz(path: Path) -> HeightMap:
    path = _existing(path, "path")
    try:
        with np.load(path, allow_pickle=False) as data:
            stored = {key: data[key] for key in data.files}
    except (OSError, ValueError) as error:
        raise ProblemError("path", f"{str(path)!r} is not a readable .npz terrain: {error}") from None
    expected = {"heights_m", "resolution_m", "origin_xy_m", "name", "edge_threshold_m"}
    if missing := sorted(expected - set(stored)):
        raise ProblemError(missing[0], f"is missing from {str(path)!r} (a terrain .npz holds {sorted(expected)})")
    with _errors_from(path):
        return HeightMap(
            stored["heights_m"],
            float(stored["resolution_m"]),
            stored["origin_xy_m"].tolist(),
            str(stored["name"]),
            float(stored["edge_threshold_m"]),
        )


# ---- PNG ----------------------------------------------------------------------------------


def load_png(
    path,
    resolution_m: float,
    height_scale_m: float,
    origin_xy_m=(0.0, 0.0),
    height_offset_m: float = 0.0,
    *,
    name: str | None = None,
    edge_threshold_m: float = DEFAULT_EDGE_THRESHOLD_M,
) -> HeightMap:
    """A HeightMap from an 8- or 16-bit grayscale PNG (conventions in the module docstring)."""
    heights = _png_heights(path, "path", height_scale_m, height_offset_m)
    with _errors_from(path, "heights_m"):
        return HeightMap(heights, resolution_m, origin_xy_m, name or Path(path).stem, edge_threshold_m)


def save_png(path, heightmap: HeightMap, bits: int = 16) -> PngScale:
    """Write the heights as a grayscale PNG spanning the full pixel range; returns the scale.

    ``height_offset_m`` is the lowest height, ``height_scale_m`` the height range (1 m on a
    flat map), so ``load_png(path, resolution_m, origin_xy_m=..., **scale._asdict())`` gives every height
    back to within ``height_scale_m / (2 * (2**bits - 1))``.
    """
    from PIL import Image  # Pillow (via matplotlib): imported for PNG files only

    _check_heightmap(heightmap)
    if bits not in PNG_MAX_VALUE:
        raise ProblemError("bits", f"must be 8 or 16, got {bits!r}")
    heights, max_value = heightmap.heights_m, PNG_MAX_VALUE[bits]
    low, span = float(heights.min()), float(heights.max() - heights.min())
    scale = PngScale(span if span > 0.0 else 1.0, low)
    pixels = np.rint((heights[::-1] - low) / scale.height_scale_m * max_value)
    image = Image.fromarray(pixels.astype(np.uint8 if bits == 8 else np.uint16))
    _write_atomic(path, lambda handle: image.save(handle, format="PNG"))
    return scale


def _png_heights(path, field: str, height_scale_m, height_offset_m) -> np.ndarray:
    """Heights [m] in map order (row 0 = smallest y) of the PNG at ``path`` (its field: ``field``)."""
    scale = number(height_scale_m, "height_scale_m", low=0.0, low_open=True, high=1.0e4)
    offset = number(height_offset_m, "height_offset_m", low=-1.0e4, high=1.0e4)
    pixels, max_value = _read_png(path, field)
    return offset + scale * pixels[::-1] / max_value


def _read_png(path, field: str) -> tuple[np.ndarray, int]:
    from PIL import Image, UnidentifiedImageError  # Pillow (via matplotlib): imported for PNG files only

    path = _existing(path, field)
    try:
        with Image.open(path) as image:
            mode, pixels = image.mode, np.array(image)
    except (UnidentifiedImageError, OSError, ValueError) as error:
        raise ProblemError(field, f"{str(path)!r} is not a readable PNG image: {error}") from None
    if mode == "L":
        return pixels.astype(float), PNG_MAX_VALUE[8]
    if mode.startswith("I;16") or (mode == "I" and pixels.min() >= 0 and pixels.max() <= PNG_MAX_VALUE[16]):
        return pixels.astype(float), PNG_MAX_VALUE[16]
    raise ProblemError(field, f"{str(path)!r} must be an 8- or 16-bit grayscale PNG, got image mode {mode!r}")


# ---- terrain descriptions -----------------------------------------------------------------


def load_terrain(path) -> Terrain:
    """A terrain from a JSON/YAML description (module docstring) or a ``.npz`` saved terrain."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".npz":
        return _load_npz(path)
    if suffix not in (".json", ".yaml", ".yml"):
        raise ProblemError(
            "path",
            f"a terrain file is .json, .yaml, .yml or .npz, got {str(path)!r} "
            "(bare .npy and .png maps need load_npy / load_png with the grid metadata)",
        )
    data = _parse(path, suffix)
    if not isinstance(data, Mapping):
        raise ProblemError(
            "", f"{str(path)!r} must hold a mapping with a 'scenario' or a 'heightmap' key, got {type(data).__name__}"
        )
    if "scenario" in data and "heightmap" in data:
        raise ProblemError("heightmap", "give either 'scenario' or 'heightmap', not both")
    if "scenario" in data:
        return _scenario_from(data)
    if "heightmap" in data:
        return _heightmap_from(data, path)
    raise ProblemError(
        "scenario", f"{str(path)!r} needs a 'scenario' (a built-in terrain) or a 'heightmap' (a .npy or .png file) key"
    )


def _scenario_from(data: Mapping) -> Terrain:
    _check_keys(data, SCENARIO_KEYS)
    name, params = data["scenario"], data.get("params", {})
    allowed = scenario_parameters(name)  # ProblemError "scenario" for an unknown name
    if not isinstance(params, Mapping):
        raise ProblemError("params", f"must be a mapping of parameter names to values, got {type(params).__name__}")
    for key in params:
        if key not in allowed:
            raise ProblemError(f"params.{key}", f"unknown parameter for {name!r}; allowed: {list(allowed)}")
    with field_prefix("params"):
        return scenario(name, **params)


def _heightmap_from(data: Mapping, path: Path) -> HeightMap:
    _check_keys(data, HEIGHTMAP_KEYS)
    reference = data["heightmap"]
    if not isinstance(reference, str) or not reference:
        raise ProblemError("heightmap", f"must be a path to a .npy or .png file, got {reference!r}")
    target = path.parent / reference
    kind = target.suffix.lower()
    if kind not in (".npy", ".png"):
        raise ProblemError("heightmap", f"must be a .npy or .png file, got {reference!r}")
    if "resolution_m" not in data:
        raise ProblemError("resolution_m", "is required: the cell size [m] of the heightmap")
    if kind == ".png":
        if "height_scale_m" not in data:
            raise ProblemError(
                "height_scale_m",
                "is required for a PNG heightmap: the height [m] of the brightest pixel above height_offset_m",
            )
        heights = _png_heights(target, "heightmap", data["height_scale_m"], data.get("height_offset_m", 0.0))
    else:
        for key in ("height_scale_m", "height_offset_m"):
            if key in data:
                raise ProblemError(key, "is for PNG heightmaps only (a .npy holds heights in metres)")
        heights = _load_array(target, "heightmap")
    with _errors_from(target, "heights_m", renamed_to="heightmap"):
        return HeightMap(
            heights,
            data["resolution_m"],
            data.get("origin_xy_m", (0.0, 0.0)),
            data.get("name", path.stem),
            data.get("edge_threshold_m", DEFAULT_EDGE_THRESHOLD_M),
        )


def _parse(path: Path, suffix: str):
    path = _existing(path, "path")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise ProblemError("path", f"cannot read {str(path)!r}: {error}") from None
    if suffix == ".json":
        try:
            return json.loads(text)
        except json.JSONDecodeError as error:
            raise ProblemError(
                "path", f"{str(path)!r} is not valid JSON: {error.msg} at line {error.lineno} column {error.colno}"
            ) from None

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise ProblemError("path", f"{str(path)!r} is not valid YAML: {error}") from None


# ---- helpers ------------------------------------------------------------------------------


def _check_keys(data: Mapping, allowed: tuple[str, ...]) -> None:
    for key in data:
        if key not in allowed:
            raise ProblemError(str(key), f"unknown key; allowed here: {list(allowed)}")


def _check_heightmap(heightmap) -> None:
    if not isinstance(heightmap, HeightMap):
        raise ProblemError(
            "heightmap",
            f"must be a HeightMap (footholds.terrain.HeightMap), got "
            f"{type(heightmap).__name__}; rasterize other terrains with HeightMap.from_terrain",
        )


def _existing(path, field: str) -> Path:
    path = Path(path)
    if not path.is_file():
        raise ProblemError(field, f"file not found: {str(path)!r}")
    return path


def _load_array(path, field: str) -> np.ndarray:
    path = _existing(path, field)
    try:
        return np.load(path, allow_pickle=False)
    except (OSError, ValueError) as error:
        raise ProblemError(field, f"{str(path)!r} is not a readable .npy array: {error}") from None


@contextmanager
def _errors_from(path, file_field: str | None = None, renamed_to: str | None = None):
    """Name the file in ProblemErrors about its content: those of ``file_field`` (every field if
    None), which are reported as ``renamed_to`` (the key in a description) if given."""
    try:
        yield
    except ProblemError as error:
        if file_field is not None and error.field != file_field:
            raise
        raise ProblemError(renamed_to or error.field, f"{error.reason} (in {str(path)!r})") from None


def _write_atomic(path, write: Callable[[IO[bytes]], None]) -> None:
    """Run ``write`` on a temporary file beside ``path``, then rename it over ``path``."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise ProblemError("path", f"cannot write {str(path)!r}: the folder {str(directory)!r} does not exist")
    if path.is_dir():
        raise ProblemError("path", f"cannot write {str(path)!r}: it is a folder, give a file name")
    buffer = io.BytesIO()
    write(buffer)  # encode fully first: a failure leaves no temporary file behind
    write_bytes_atomic(path, buffer.getvalue())
