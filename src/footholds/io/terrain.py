"""Terrain files: heightmaps as .npy, .npz and PNG, and small JSON/YAML terrain descriptions;
GeoTIFF, grid_map bags and legged_gym height fields are read by :mod:`.elevation`, dispatched here.

The only terrain module that touches files. Every write goes to a temporary file beside the
target and is renamed over it (``os.replace``), so a reader never sees half a file. Every bad
input is a :class:`~footholds.errors.ProblemError` naming the field.

Formats:

* ``.npy``: the bare (ny, nx) height array [m]; resolution and origin come from the caller.
* ``.npz`` (:func:`save_terrain`): ``heights_m``, ``resolution_m``, ``origin_xy_m``, ``name``
  and ``edge_threshold_m``: a HeightMap exactly; read back with :func:`load_terrain`. A ``.npz``
  holding ``height_field_raw``, ``horizontal_scale`` and ``vertical_scale`` (and optionally
  ``origin_xy_m``, ``name``) is a legged_gym height field (:mod:`.elevation`).
* GeoTIFF (``.tif``, ``.tiff``), read directly when it has a georeference; grid_map messages in a
  ROS 2 bag (a folder, or a ``.mcap`` or ``.db3`` file): see :mod:`.elevation`.
* PNG, 8- or 16-bit grayscale: height = ``height_offset_m + height_scale_m * pixel /
  max_value`` (255 or 65535). Image row 0 is the *top* of the picture, which is the map's
  largest y (a top view with +x to the right and +y up), so image row r is map row ny - 1 - r;
  ``origin_xy_m`` is the centre of the bottom-left pixel.
* Terrain description (``.json``, ``.yaml``, ``.yml``), one of::

      {"scenario": "stairs", "params": {"step_height_m": 0.08, "tread_m": 0.3}}
      {"heightmap": "maps/field.png", "resolution_m": 0.02, "origin_xy_m": [-1.0, -1.0],
       "height_scale_m": 0.5, "height_offset_m": 0.0, "name": "field", "edge_threshold_m": 0.02}

  ``heightmap`` is a path relative to the description file: a ``.npy`` or ``.png``, a GeoTIFF,
  or a ROS 2 bag (folder, ``.mcap``, ``.db3``); ``height_scale_m`` (required) and
  ``height_offset_m`` (default 0) are for PNG only; ``origin_xy_m`` defaults to [0, 0], ``name``
  to the file's stem. Per kind of heightmap (:data:`DESCRIPTION_KEYS`):

  - GeoTIFF: ``resolution_m`` and ``origin_xy_m`` are optional when the file has a georeference,
    and win over it when given;
  - ROS 2 bag: ``topic`` (default: the first grid_map topic), ``message_index`` (default -1, the
    last), ``layer`` (default ``"elevation"``); the geometry comes from the message;
  - ``.npy`` with ``"layout": "legged_gym"``: an int16 ``height_field_raw`` indexed [x, y] with
    ``horizontal_scale`` [m] and ``vertical_scale`` [m per unit] (both required) instead of
    ``resolution_m``; ``origin_xy_m`` is the position of ``height_field_raw[0, 0]``. The default
    ``"layout": "heights"`` is the (ny, nx) array of heights [m].

  YAML is read with ``yaml.safe_load`` (YAML 1.1: write ``1.0e-2``, not ``1e-2``, which would be
  a string).
"""

from __future__ import annotations

import io
import json
import os
from collections.abc import Callable, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import IO, NamedTuple

import numpy as np
import yaml

from ..errors import ProblemError
from ..terrain.heightmap import DEFAULT_EDGE_THRESHOLD_M, HeightMap
from ..terrain.scenarios import Terrain, scenario, scenario_parameters
from ..validation import choice, field_prefix, number
from . import elevation
from .files import errors_in_file, write_bytes_atomic

PNG_MAX_VALUE = {8: 255, 16: 65535}
SCENARIO_KEYS = ("scenario", "params")
DESCRIPTION_KEYS = {
    "npy": ("resolution_m", "origin_xy_m", "layout"),
    "png": ("resolution_m", "origin_xy_m", "height_scale_m", "height_offset_m"),
    "legged_gym": ("layout", "horizontal_scale", "vertical_scale", "origin_xy_m"),
    "geotiff": ("resolution_m", "origin_xy_m"),
    "grid_map": ("topic", "message_index", "layer"),
}
"""The keys of a heightmap description, per kind of heightmap, besides ``heightmap``, ``name``
and ``edge_threshold_m``."""
HEIGHTMAP_KEYS = ("heightmap", "name", "edge_threshold_m") + tuple(dict.fromkeys(sum(DESCRIPTION_KEYS.values(), ())))
LAYOUTS = ("heights", "legged_gym")
"""A description's ``layout`` of a .npy: heights [m] (ny, nx), or a legged_gym height field."""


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
    with errors_in_file(path, "heights_m"):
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
    if "height_field_raw" in stored:
        return elevation.legged_gym_from_npz(stored, path)
    expected = {"heights_m", "resolution_m", "origin_xy_m", "name", "edge_threshold_m"}
    if missing := sorted(expected - set(stored)):
        raise ProblemError(missing[0], f"is missing from {str(path)!r} (a terrain .npz holds {sorted(expected)})")
    with errors_in_file(path):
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
    with errors_in_file(path, "heights_m"):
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
    """A terrain from a JSON/YAML description (module docstring), a ``.npz`` (saved terrain or
    legged_gym height field), a georeferenced GeoTIFF, or a ROS 2 bag's last grid_map message
    (a bag folder, ``.mcap`` or ``.db3``; :mod:`.elevation`)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".npz":
        return _load_npz(path)
    if suffix in elevation.GEOTIFF_SUFFIXES:
        return elevation.load_geotiff(path)
    if os.path.isdir(path) or suffix in elevation.BAG_FILE_SUFFIXES:  # os.path: False for unusable names
        return elevation.load_grid_map(path)
    if suffix not in (".json", ".yaml", ".yml"):
        raise ProblemError(
            "path",
            f"a terrain file is .json, .yaml, .yml, .npz, .tif, .tiff, .mcap, .db3 or a ROS 2 bag folder, "
            f"got {str(path)!r} (bare .npy and .png maps need load_npy / load_png with the grid metadata)",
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
        "scenario",
        f"{str(path)!r} needs a 'scenario' (a built-in terrain) or a 'heightmap' (a map file or ROS 2 bag) key",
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
        raise ProblemError("heightmap", f"must be a path to a heightmap file or bag folder, got {reference!r}")
    target = path.parent / reference
    kind = _kind(target, data)
    for key in data:
        if key not in ("heightmap", "name", "edge_threshold_m", *DESCRIPTION_KEYS[kind]):
            raise ProblemError(
                key,
                f"is not a key of a {kind} heightmap; its keys besides heightmap, name and edge_threshold_m: "
                f"{list(DESCRIPTION_KEYS[kind])}",
            )
    common = {
        "name": data.get("name", path.stem),
        "edge_threshold_m": data.get("edge_threshold_m", DEFAULT_EDGE_THRESHOLD_M),
    }
    with _file_field_is("heightmap"):
        return _DESCRIBED[kind](target, data, common)


def _described_npy(target: Path, data: Mapping, common: dict) -> HeightMap:
    resolution_m = _required(data, "resolution_m")
    heights = _load_array(target, "heightmap")
    with errors_in_file(target, "heights_m", renamed_to="heightmap"):
        return HeightMap(heights, resolution_m, data.get("origin_xy_m", (0.0, 0.0)), **common)


def _described_png(target: Path, data: Mapping, common: dict) -> HeightMap:
    resolution_m, height_scale_m = _required(data, "resolution_m"), _required(data, "height_scale_m")
    heights = _png_heights(target, "heightmap", height_scale_m, data.get("height_offset_m", 0.0))
    with errors_in_file(target, "heights_m", renamed_to="heightmap"):
        return HeightMap(heights, resolution_m, data.get("origin_xy_m", (0.0, 0.0)), **common)


def _described_legged_gym(target: Path, data: Mapping, common: dict) -> HeightMap:
    horizontal_scale, vertical_scale = _required(data, "horizontal_scale"), _required(data, "vertical_scale")
    raw = _load_array(target, "heightmap")
    with errors_in_file(target, "height_field_raw", renamed_to="heightmap"):
        return elevation.from_legged_gym(
            raw, horizontal_scale, vertical_scale, data.get("origin_xy_m", (0.0, 0.0)), **common
        )


def _described_geotiff(target: Path, data: Mapping, common: dict) -> HeightMap:
    return elevation.load_geotiff(target, data.get("resolution_m"), data.get("origin_xy_m"), **common)


def _described_grid_map(target: Path, data: Mapping, common: dict) -> HeightMap:
    return elevation.load_grid_map(
        target, data.get("topic"), data.get("message_index", -1), data.get("layer", elevation.ELEVATION_LAYER), **common
    )


_DESCRIBED = {
    "npy": _described_npy,
    "png": _described_png,
    "legged_gym": _described_legged_gym,
    "geotiff": _described_geotiff,
    "grid_map": _described_grid_map,
}
"""Per kind of heightmap (:data:`DESCRIPTION_KEYS`), its reader from a description."""

_REQUIRED = {
    "resolution_m": "is required: the cell size [m] of the heightmap",
    "height_scale_m": "is required for a PNG heightmap: the height [m] of the brightest pixel above height_offset_m",
    "horizontal_scale": "is required for a legged_gym height field: the cell size [m] (terrain.horizontal_scale)",
    "vertical_scale": "is required for a legged_gym height field: metres per unit of height_field_raw "
    "(terrain.vertical_scale)",
}


def _required(data: Mapping, key: str):
    if key not in data:
        raise ProblemError(key, _REQUIRED[key])
    return data[key]


def _kind(target: Path, data: Mapping) -> str:
    """Which reader a description's ``heightmap`` needs: a key of :data:`DESCRIPTION_KEYS`."""
    suffix = target.suffix.lower()
    if not suffix and not os.path.exists(target):  # os.path: False for unusable names
        raise ProblemError("heightmap", f"file or bag folder not found: {str(target)!r}")
    if suffix in elevation.GEOTIFF_SUFFIXES:
        return "geotiff"
    if os.path.isdir(target) or suffix in elevation.BAG_FILE_SUFFIXES:
        return "grid_map"
    if suffix == ".png":
        return "png"
    if suffix == ".npy":
        return "legged_gym" if choice(data.get("layout", "heights"), "layout", LAYOUTS) == "legged_gym" else "npy"
    raise ProblemError(
        "heightmap",
        f"must be a .npy, .png, .tif or .tiff file, or a ROS 2 bag (a folder, .mcap or .db3), got {str(target.name)!r}",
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
def _field_renamed(old: str, new: str):
    """Report ProblemErrors of the field ``old`` as errors of ``new``."""
    try:
        yield
    except ProblemError as error:
        if error.field != old:
            raise
        raise ProblemError(new, error.reason) from None


@contextmanager
def _file_field_is(field: str):
    """Report a reader's errors about its file (``path``) and its heights (``heights_m``) as
    errors of the description's key ``field`` (their reasons name the file)."""
    with _field_renamed("path", field), _field_renamed("heights_m", field):
        yield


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
