"""Elevation maps from robots and simulators: GeoTIFF, grid_map messages in ROS 2 bags, legged_gym.

Each reader returns a :class:`~footholds.terrain.HeightMap` (cell ``[i, j]`` centred at
``origin_xy_m + resolution_m * (j, i)``: rows along +y, columns along +x), NaN where a cell is
unknown. :func:`footholds.io.terrain.load_terrain` dispatches to them by suffix, and terrain
descriptions name them as their ``heightmap``. Every bad input is a
:class:`~footholds.errors.ProblemError` naming the field (a file's tag or message field).

Formats and the conventions they are read with:

* GeoTIFF (``.tif``, ``.tiff``; :func:`load_geotiff`, :func:`save_geotiff`), one band of any
  integer or float type, heights in metres as stored (no scale). As in a PNG, image row 0 is the
  map's largest y (north up). The georeference, when the file has one, gives the resolution and
  origin: ModelPixelScaleTag (33550) ``(ScaleX, ScaleY, ScaleZ)``, square and positive, and one
  ModelTiepointTag (33922) ``(I, J, K, X, Y, Z)``, the raster point ``(I, J)`` at model
  ``(X, Y)``, so raster ``(i, j)`` is at ``(X + (i - I) ScaleX, Y - (j - J) ScaleY)``. Under the
  default RasterPixelIsArea (GTRasterTypeGeoKey 1025 = 1 in GeoKeyDirectoryTag 34735) raster
  ``(0, 0)`` is the outer corner of the top-left pixel, whose centre is ``(0.5, 0.5)``; under
  RasterPixelIsPoint (= 2) it is that pixel's centre (OGC GeoTIFF 1.1, 19-008r4; GDAL RFC 33).
  A GDAL_NODATA tag (42113) value, and NaN, mark unknown cells.
* grid_map (``grid_map_msgs/msg/GridMap``, :func:`load_grid_map`) in a ROS 2 bag: a folder with
  ``metadata.yaml`` and its ``.db3`` or ``.mcap`` files, or one ``.mcap`` (or ``.db3``) file.
  grid_map's convention (grid_map_core's GridMapMath.cpp, grid_map_ros's GridMapRosConverter
  and GridMapMsgHelpers): the buffer's row index runs along -x and its column index along -y;
  unwrapped index ``(0, 0)``, i.e. buffer index ``(outer_start_index, inner_start_index)`` of
  the circular buffer, is the cell at the map's +x, +y corner, centred at ``pose.position +
  (length / 2) - resolution / 2``; each layer is a Float32MultiArray stored column-major (its
  first dimension labelled ``column_index``; ``row_index`` first means row-major, read too).
  So a HeightMap is the unwrapped buffer with both axes reversed and transposed. The map's size
  is ``round(length / resolution)`` cells per axis, and its orientation must be the identity
  (grid_map itself ignores it). The layer ``elevation`` (``layer=``) gives the heights, NaN
  where unknown, and unknown too where any of ``basic_layers`` is NaN (grid_map's validity);
  the layer ``friction``, when present, becomes the ``friction_layer``. A NaN friction where the
  elevation is known is an error (a coefficient the planner would use must be measured, not
  invented); where the elevation is unknown, which the planner never steps on, the layer takes
  the nearest known coefficient so that it stays finite.
* legged_gym / Isaac Gym height fields (:func:`from_legged_gym`): ``height_field_raw``, an
  integer array (int16) indexed ``[x, y]``, so row = x (legged_gym's terrain.py fills
  ``height_field_raw[start_x:end_x, start_y:end_y]`` and samples ``height_samples[px, py]``);
  height = ``vertical_scale * raw`` [m], cell size ``horizontal_scale`` [m]. Its HeightMap is
  the transpose. ``origin_xy_m`` is the world position of ``height_field_raw[0, 0]``: legged_gym
  puts it at ``(-border_size, -border_size)``.
"""

from __future__ import annotations

import functools
import io
import math
import os
from collections import deque
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..errors import ProblemError
from ..terrain.heightmap import DEFAULT_EDGE_THRESHOLD_M, HeightMap, scipy_ndimage
from ..validation import number
from .files import errors_in_file, write_bytes_atomic

GEOTIFF_SUFFIXES = (".tif", ".tiff")
BAG_FILE_SUFFIXES = (".mcap", ".db3")
"""Single ROS 2 storage files; a bag folder (with ``metadata.yaml``) is read as well."""

TAG_MODEL_PIXEL_SCALE = 33550
TAG_MODEL_TIEPOINT = 33922
TAG_MODEL_TRANSFORMATION = 34264
TAG_GEO_KEY_DIRECTORY = 34735
TAG_GDAL_NODATA = 42113
GT_RASTER_TYPE_GEO_KEY = 1025
RASTER_PIXEL_IS_AREA, RASTER_PIXEL_IS_POINT = 1, 2

GRID_MAP_MSGTYPE = "grid_map_msgs/msg/GridMap"
GRID_MAP_INFO_MSGTYPE = "grid_map_msgs/msg/GridMapInfo"
# The ROS 2 definitions (grid_map_msgs/msg/GridMap.msg and GridMapInfo.msg of grid_map's ROS 2
# branches, e.g. humble and rolling): rosbags needs them to decode the messages.
GRID_MAP_MSG = """\
std_msgs/Header header
GridMapInfo info
string[] layers
string[] basic_layers
std_msgs/Float32MultiArray[] data
uint16 outer_start_index
uint16 inner_start_index
"""
GRID_MAP_INFO_MSG = """\
float64 resolution
float64 length_x
float64 length_y
geometry_msgs/Pose pose
"""
ELEVATION_LAYER = "elevation"
FRICTION_LAYER = "friction"
ROS_INSTALL = "pip install 'footholds[ros]'"

LEGGED_GYM_NPZ_KEYS = ("height_field_raw", "horizontal_scale", "vertical_scale", "origin_xy_m", "name")
"""What a legged_gym ``.npz`` may hold; the first three are required."""


class Georeference(NamedTuple):
    """Where a grid's cells are: the cell size and the centre of cell [0, 0] (bottom-left) [m]."""

    resolution_m: float
    origin_xy_m: tuple[float, float]


# ---- GeoTIFF ------------------------------------------------------------------------------


def load_geotiff(
    path,
    resolution_m: float | None = None,
    origin_xy_m=None,
    *,
    name: str | None = None,
    edge_threshold_m: float = DEFAULT_EDGE_THRESHOLD_M,
) -> HeightMap:
    """A HeightMap from a one-band GeoTIFF (conventions in the module docstring).

    ``resolution_m`` [m] and ``origin_xy_m`` (the centre of the bottom-left pixel) [m], when
    given, win over the file's georeference, each on its own; without a georeference
    ``resolution_m`` is required and ``origin_xy_m`` defaults to (0, 0).
    """
    path = Path(path)
    if not os.path.isfile(path):  # os.path: False, not an OSError, for names the system cannot use
        raise ProblemError("path", f"file not found: {str(path)!r}")
    heights, tags = _read_tiff(path)
    if resolution_m is None or origin_xy_m is None:
        with errors_in_file(path):
            georeference = _georeference(tags, heights.shape)
        if georeference is None:
            if resolution_m is None:
                raise ProblemError(
                    "resolution_m",
                    f"is required: {str(path)!r} has no georeference (GeoTIFF ModelPixelScaleTag and "
                    "ModelTiepointTag); give resolution_m and origin_xy_m in a terrain description",
                )
            georeference = Georeference(resolution_m, (0.0, 0.0))
        resolution_m = georeference.resolution_m if resolution_m is None else resolution_m
        origin_xy_m = georeference.origin_xy_m if origin_xy_m is None else origin_xy_m
    return _heightmap(path, heights, resolution_m, origin_xy_m, name or path.stem, edge_threshold_m)


def save_geotiff(path, heightmap: HeightMap) -> None:
    """Write the heights as a float64 GeoTIFF with its georeference; NaN (GDAL_NODATA "nan")
    where unknown. :func:`load_geotiff` gives the heights back exactly, and the resolution and
    origin to rounding (the tiepoint is the top-left pixel's outer corner, PixelIsArea)."""
    import tifffile  # imported for GeoTIFF files only: the other formats need no TIFF codec

    if not isinstance(heightmap, HeightMap):
        raise ProblemError(
            "heightmap", f"must be a HeightMap (footholds.terrain.HeightMap), got {type(heightmap).__name__}"
        )
    if Path(path).suffix.lower() not in GEOTIFF_SUFFIXES:
        raise ProblemError("path", f"a GeoTIFF is a .tif or .tiff file, got {str(path)!r}")
    r, x0, y_max = heightmap.resolution_m, heightmap.origin_xy_m[0], heightmap.bounds[1][1]
    geo_keys = (1, 1, 0, 1, GT_RASTER_TYPE_GEO_KEY, 0, 1, RASTER_PIXEL_IS_AREA)  # header, then one key
    extratags = [
        (TAG_MODEL_PIXEL_SCALE, "d", 3, (r, r, 0.0), True),
        (TAG_MODEL_TIEPOINT, "d", 6, (0.0, 0.0, 0.0, x0 - 0.5 * r, y_max + 0.5 * r, 0.0), True),
        (TAG_GEO_KEY_DIRECTORY, "H", len(geo_keys), geo_keys, True),
        (TAG_GDAL_NODATA, "s", 0, "nan", True),
    ]
    buffer = io.BytesIO()
    pixels = np.ascontiguousarray(heightmap.heights_m[::-1], dtype=np.float64)  # row 0 = largest y
    tifffile.imwrite(buffer, pixels, photometric="minisblack", metadata=None, extratags=extratags)
    _write_bytes(path, buffer.getvalue())


def _read_tiff(path: Path) -> tuple[np.ndarray, dict[int, object]]:
    """Heights [m] in map order (row 0 = smallest y), NaN where unknown, and the tag values."""
    import tifffile  # imported for GeoTIFF files only: the other formats need no TIFF codec

    try:
        with tifffile.TiffFile(path) as tiff:
            page = tiff.pages[0]
            tags = {tag.code: tag.value for tag in page.tags.values()}
            pixels = page.asarray()
    except (tifffile.TiffFileError, OSError, ValueError, IndexError) as error:
        raise ProblemError("path", f"{str(path)!r} is not a readable TIFF image: {error}") from None
    if pixels.ndim != 2:
        raise ProblemError(
            "path", f"{str(path)!r} must hold one band (a 2-D image), got an array of shape {pixels.shape}"
        )
    if pixels.dtype.kind not in "iuf":
        raise ProblemError("path", f"{str(path)!r} must hold integer or float heights [m], got dtype {pixels.dtype}")
    heights = pixels.astype(float)
    nodata = tags.get(TAG_GDAL_NODATA)
    if nodata is not None:
        with errors_in_file(path):
            heights[heights == _number_text(nodata, "GDAL_NODATA")] = np.nan
    return heights[::-1], tags


def _georeference(tags: Mapping[int, object], shape: tuple[int, int]) -> Georeference | None:
    """The bottom-left pixel's centre and the pixel size from the GeoTIFF tags; None without."""
    scale, tiepoint = tags.get(TAG_MODEL_PIXEL_SCALE), tags.get(TAG_MODEL_TIEPOINT)
    if scale is None and tiepoint is None:
        if TAG_MODEL_TRANSFORMATION in tags:
            raise ProblemError(
                "ModelTransformationTag", "is not read: give resolution_m and origin_xy_m in a description"
            )
        return None
    scale = _numbers(scale, "ModelPixelScaleTag", 3)
    tiepoint = _numbers(tiepoint, "ModelTiepointTag", 6)
    scale_x, scale_y = scale[:2]
    if not (scale_x > 0.0 and scale_y > 0.0):
        raise ProblemError("ModelPixelScaleTag", f"must be > 0 along x and y (north up), got {scale}")
    if not math.isclose(scale_x, scale_y, rel_tol=1e-9):
        raise ProblemError(
            "ModelPixelScaleTag",
            f"pixels must be square (a HeightMap has one resolution_m), got ScaleX = {scale_x:g}, ScaleY = {scale_y:g}",
        )
    if len(tiepoint) != 6:
        raise ProblemError("ModelTiepointTag", f"must be one tiepoint, 6 numbers, got {len(tiepoint)} (control points)")
    i, j, _, x, y, _ = tiepoint
    centre = 0.5 if _raster_type(tags.get(TAG_GEO_KEY_DIRECTORY)) == RASTER_PIXEL_IS_AREA else 0.0
    origin = (x + (centre - i) * scale_x, y - (shape[0] - 1 + centre - j) * scale_x)  # raster (0, rows - 1)
    return Georeference(scale_x, origin)


def _raster_type(directory) -> int:
    """GTRasterTypeGeoKey from the GeoKeyDirectoryTag: PixelIsArea (the default) or PixelIsPoint."""
    if directory is None:
        return RASTER_PIXEL_IS_AREA
    keys = tuple(int(v) for v in np.atleast_1d(directory))
    if len(keys) < 4 or len(keys) < 4 + 4 * keys[3]:
        raise ProblemError("GeoKeyDirectoryTag", f"is truncated: {len(keys)} values")
    for k in range(keys[3]):
        key_id, location, _, value = keys[4 + 4 * k : 8 + 4 * k]
        if key_id == GT_RASTER_TYPE_GEO_KEY and location == 0:
            if value not in (RASTER_PIXEL_IS_AREA, RASTER_PIXEL_IS_POINT):
                raise ProblemError(
                    "GeoKeyDirectoryTag", f"GTRasterTypeGeoKey must be 1 (PixelIsArea) or 2 (PixelIsPoint), got {value}"
                )
            return value
    return RASTER_PIXEL_IS_AREA


def _numbers(values, tag: str, count: int) -> tuple[float, ...]:
    """A tag's values as finite floats, at least ``count`` of them."""
    if values is None:
        raise ProblemError(tag, "is missing: a georeference needs both ModelPixelScaleTag and ModelTiepointTag")
    try:
        numbers = tuple(float(v) for v in np.atleast_1d(values))
    except (TypeError, ValueError):
        numbers = ()
    if len(numbers) < count or not all(map(math.isfinite, numbers)):
        raise ProblemError(tag, f"must hold {count} finite numbers, got {values!r}")
    return numbers


def _number_text(text, tag: str) -> float:
    try:
        return float(str(text).strip("\x00 "))
    except ValueError:
        raise ProblemError(tag, f"must be a number or 'nan', got {text!r}") from None


# ---- grid_map in ROS 2 bags ---------------------------------------------------------------


@functools.cache
def grid_map_typestore():
    """A rosbags typestore (ROS 2 Humble's standard messages) with grid_map's two messages added:
    to decode GridMap messages, or to write them (``typestore.types[GRID_MAP_MSGTYPE]``)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # rosbags: the "ros" extra

    store = get_typestore(Stores.ROS2_HUMBLE)
    types = get_types_from_msg(GRID_MAP_INFO_MSG, GRID_MAP_INFO_MSGTYPE)
    types.update(get_types_from_msg(GRID_MAP_MSG, GRID_MAP_MSGTYPE))
    store.register(types)
    return store


def load_grid_map(
    path,
    topic: str | None = None,
    message_index: int = -1,
    layer: str = ELEVATION_LAYER,
    *,
    name: str | None = None,
    edge_threshold_m: float = DEFAULT_EDGE_THRESHOLD_M,
) -> HeightMap:
    """A HeightMap from one grid_map message of a ROS 2 bag (conventions in the module docstring).

    Args:
        path: A bag folder (``metadata.yaml`` with ``.db3`` or ``.mcap`` files), or one
            ``.mcap`` or ``.db3`` file.
        topic: The topic to read; default: the bag's first topic of type
            ``grid_map_msgs/msg/GridMap``.
        message_index: Which of the topic's messages, in the bag's order; negative counts from
            the end (default -1: the last).
        layer: The layer of heights [m] (default ``"elevation"``).
        name: The map's name (default: the bag's stem).
        edge_threshold_m: As for :class:`~footholds.terrain.HeightMap`.
    """
    try:
        from rosbags.rosbag2 import Reader, ReaderError  # rosbags (the "ros" extra): for bags only
        from rosbags.serde import SerdeError
    except ImportError:
        raise ProblemError("path", f"reading a ROS 2 bag needs rosbags: {ROS_INSTALL}") from None
    path = Path(path)
    if not os.path.exists(path):  # os.path: False, not an OSError, for names the system cannot use
        raise ProblemError("path", f"file not found: {str(path)!r}")
    if os.path.isdir(path) and not os.path.isfile(path / "metadata.yaml"):
        raise ProblemError("path", f"{str(path)!r} is a folder without metadata.yaml: not a ROS 2 bag")
    if topic is not None and (not isinstance(topic, str) or not topic):
        raise ProblemError("topic", f"must be a topic name (a non-empty string), got {topic!r}")
    if not isinstance(layer, str) or not layer:
        raise ProblemError("layer", f"must be a layer name (a non-empty string), got {layer!r}")
    index = int(number(message_index, "message_index", integer=True))
    store = grid_map_typestore()
    try:
        with Reader(path) as reader:
            connection = _grid_map_connection(reader.connections, topic, path)
            raw = _pick(reader.messages(connections=[connection]), index, connection.topic, path)
        message = store.deserialize_cdr(raw, GRID_MAP_MSGTYPE)
    except ProblemError:
        raise
    except (ReaderError, SerdeError, OSError, ValueError) as error:
        raise ProblemError("path", f"{str(path)!r} is not a readable ROS 2 bag or MCAP file: {error}") from None
    with errors_in_file(path):
        heights, friction, grid = _grid_map_layers(message, layer)
    renamed = {"heights_m": layer, "friction_layer": FRICTION_LAYER}
    return _heightmap(path, heights, *grid, name or path.stem, edge_threshold_m, friction, renamed)


def _grid_map_connection(connections, topic: str | None, path: Path):
    grid_maps = [c for c in connections if c.msgtype == GRID_MAP_MSGTYPE]
    if topic is None:
        if not grid_maps:
            found = sorted({f"{c.topic} ({c.msgtype})" for c in connections})
            raise ProblemError("topic", f"{str(path)!r} has no topic of type {GRID_MAP_MSGTYPE}; its topics: {found}")
        return grid_maps[0]
    for connection in connections:
        if connection.topic == topic and connection.msgtype == GRID_MAP_MSGTYPE:
            return connection
    others = [c.msgtype for c in connections if c.topic == topic]
    what = f"is of type {others[0]}, not {GRID_MAP_MSGTYPE}" if others else f"is not in {str(path)!r}"
    raise ProblemError("topic", f"{topic!r} {what}; its grid_map topics: {sorted({c.topic for c in grid_maps})}")


def _pick(messages: Iterable, index: int, topic: str, path: Path) -> bytes:
    """The raw bytes of message ``index`` (negative: from the end) of ``messages``."""
    last = deque(maxlen=max(-index, 1))
    count = 0
    for _, _, raw in messages:
        if count == index:
            return raw
        last.append(raw)
        count += 1
    if index < 0 and count >= -index:
        return last[0]
    raise ProblemError(
        "message_index",
        f"{str(path)!r} has {count} message{'' if count == 1 else 's'} on {topic!r}: give an index in "
        f"[{-count}, {count - 1}] (negative counts from the end), got {index}",
    )


def _grid_map_layers(message, layer: str) -> tuple[np.ndarray, np.ndarray | None, Georeference]:
    """Heights and friction (None without the layer) in HeightMap order, and their grid."""
    info = message.info
    resolution = number(info.resolution, "info.resolution", low=0.0, low_open=True, high=1000.0)
    size = tuple(
        round(number(length, f"info.{field}", low=0.0, low_open=True) / resolution)
        for field, length in (("length_x", info.length_x), ("length_y", info.length_y))
    )
    q = info.pose.orientation
    if max(abs(q.x), abs(q.y), abs(q.z)) > 1e-9:
        raise ProblemError(
            "info.pose.orientation",
            f"must be the identity (grid_map maps are aligned with their frame), got "
            f"(x, y, z, w) = ({q.x:g}, {q.y:g}, {q.z:g}, {q.w:g})",
        )
    layers, data = list(message.layers), list(message.data)
    if len(layers) != len(data):
        raise ProblemError("data", f"has {len(data)} arrays for {len(layers)} layers {layers}")
    if layer not in layers:
        raise ProblemError("layer", f"{layer!r} is not a layer of the message; its layers: {layers}")
    start = (message.outer_start_index, message.inner_start_index)
    for field, value, n in zip(("outer_start_index", "inner_start_index"), start, size):
        if value >= n:
            raise ProblemError(field, f"must be below the map's {n} cells along that axis, got {value}")
    missing = [b for b in message.basic_layers if b not in layers]
    if missing:
        raise ProblemError("basic_layers", f"{missing} are not layers of the message; its layers: {layers}")

    def grid(name: str) -> np.ndarray:  # the layer in HeightMap order: rows along +y, columns along +x
        k = layers.index(name)
        buffer = _layer_buffer(data[k], f"data[{k}]", size)
        unwrapped = np.roll(buffer, (-start[0], -start[1]), axis=(0, 1))  # index (0, 0) at the +x, +y corner
        return unwrapped[::-1, ::-1].T

    heights = grid(layer)
    for basic in message.basic_layers:
        heights[np.isnan(grid(basic))] = np.nan  # grid_map: a cell is valid where all basic layers are
    centre_x, centre_y = info.pose.position.x, info.pose.position.y
    cells = Georeference(
        resolution, (centre_x - 0.5 * (size[0] - 1) * resolution, centre_y - 0.5 * (size[1] - 1) * resolution)
    )
    friction = _friction(grid(FRICTION_LAYER), heights, cells) if FRICTION_LAYER in layers else None
    return heights, friction, cells


def _layer_buffer(array, field: str, size: tuple[int, int]) -> np.ndarray:
    """A Float32MultiArray layer as its (cells along x, cells along y) buffer matrix."""
    dims = list(array.layout.dim)
    labels = tuple(d.label for d in dims)
    if labels == ("column_index", "row_index"):
        shape, order = (dims[1].size, dims[0].size), "F"  # Eigen's default column-major
    elif labels == ("row_index", "column_index"):
        shape, order = (dims[0].size, dims[1].size), "C"
    else:
        raise ProblemError(
            f"{field}.layout.dim",
            f"must be two dimensions labelled 'column_index', 'row_index' (column-major, grid_map's) or "
            f"'row_index', 'column_index' (row-major), got {list(labels)}",
        )
    if shape != size:
        raise ProblemError(
            f"{field}.layout.dim",
            f"is {shape[0]} x {shape[1]} cells, but info.length_x, length_y and resolution make {size[0]} x {size[1]}",
        )
    values = np.asarray(array.data, dtype=float)
    offset, count = array.layout.data_offset, shape[0] * shape[1]
    if values.size < offset + count:
        raise ProblemError(
            f"{field}.data",
            f"has {values.size} values, {offset + count} needed (data_offset {offset})",
        )
    return values[offset : offset + count].reshape(shape, order=order)


def _friction(friction: np.ndarray, heights: np.ndarray, grid: Georeference) -> np.ndarray:
    """The friction layer, checked where the elevation is known and filled where it is not."""
    measured = np.isfinite(friction)
    missing = ~np.isnan(heights) & ~measured
    if np.any(missing):
        row, column = np.argwhere(missing)[0]
        x, y = grid.origin_xy_m[0] + grid.resolution_m * column, grid.origin_xy_m[1] + grid.resolution_m * row
        count = int(np.sum(missing))
        raise ProblemError(
            FRICTION_LAYER,
            f"is not finite at {count} cell{'s' if count > 1 else ''} of known elevation, the first at (x, y) = "
            f"({x:g}, {y:g}) m: give those cells a coefficient, or drop the layer",
        )
    if not np.all(measured):  # only cells of unknown elevation: take the nearest coefficient
        nearest = scipy_ndimage().distance_transform_edt(~measured, return_distances=False, return_indices=True)
        friction = friction[tuple(nearest)]
    return friction


# ---- legged_gym height fields -------------------------------------------------------------


def from_legged_gym(
    height_field_raw,
    horizontal_scale: float,
    vertical_scale: float,
    origin_xy_m=(0.0, 0.0),
    *,
    name: str = "legged_gym",
    edge_threshold_m: float = DEFAULT_EDGE_THRESHOLD_M,
) -> HeightMap:
    """A HeightMap from a legged_gym / Isaac Gym height field (module docstring).

    .. math:: h[i, j] = \\text{vertical\\_scale} \\cdot \\text{height\\_field\\_raw}[j, i]

    Args:
        height_field_raw: Integer heights (int16 in legged_gym), indexed ``[x, y]``.
        horizontal_scale: Cell size [m].
        vertical_scale: Metres per unit of ``height_field_raw``.
        origin_xy_m: World (x, y) [m] of ``height_field_raw[0, 0]`` (legged_gym:
            ``(-border_size, -border_size)``).
    """
    raw = np.asarray(height_field_raw)
    if raw.dtype.kind not in "iu" or raw.ndim != 2:
        raise ProblemError(
            "height_field_raw",
            f"must be a 2-D integer array (legged_gym's int16), got {raw.ndim}-D dtype {raw.dtype}",
        )
    horizontal = number(_scalar(horizontal_scale), "horizontal_scale", low=0.0, low_open=True, high=1000.0)
    vertical = number(_scalar(vertical_scale), "vertical_scale", low=0.0, low_open=True, high=1000.0)
    try:
        return HeightMap(vertical * raw.T.astype(float), horizontal, origin_xy_m, name, edge_threshold_m)
    except ProblemError as error:
        if error.field != "heights_m":
            raise
        raise ProblemError("height_field_raw", error.reason) from None


def legged_gym_from_npz(arrays: Mapping[str, np.ndarray], path) -> HeightMap:
    """A HeightMap from the arrays of a legged_gym ``.npz`` (:data:`LEGGED_GYM_NPZ_KEYS`):
    ``height_field_raw``, ``horizontal_scale`` and ``vertical_scale``, and optionally
    ``origin_xy_m`` (default (0, 0)) and ``name`` (default: the file's stem)."""
    with errors_in_file(path):
        for key in arrays:
            if key not in LEGGED_GYM_NPZ_KEYS:
                raise ProblemError(key, f"is not an array of a legged_gym .npz: {list(LEGGED_GYM_NPZ_KEYS)}")
        if missing := [k for k in LEGGED_GYM_NPZ_KEYS[:3] if k not in arrays]:
            raise ProblemError(missing[0], f"is missing: a legged_gym .npz needs {list(LEGGED_GYM_NPZ_KEYS[:3])}")
        origin = arrays["origin_xy_m"].tolist() if "origin_xy_m" in arrays else (0.0, 0.0)
        name = str(arrays["name"]) if "name" in arrays else Path(path).stem
        return from_legged_gym(
            arrays["height_field_raw"], arrays["horizontal_scale"], arrays["vertical_scale"], origin, name=name
        )


# ---- helpers ------------------------------------------------------------------------------


def _scalar(value):
    """A 0-d NumPy array (as a .npz stores a number) as its Python number; anything else as is."""
    return value.item() if isinstance(value, np.ndarray) and value.ndim == 0 else value


def _heightmap(path, heights, resolution_m, origin_xy_m, name, edge_threshold_m, friction=None, renamed=None):
    """The HeightMap, its errors about the file's content naming the file (and renamed fields)."""
    try:
        return HeightMap(heights, resolution_m, origin_xy_m, name, edge_threshold_m, friction)
    except ProblemError as error:
        if error.field not in ("heights_m", "friction_layer"):
            raise
        field = (renamed or {}).get(error.field, error.field)
        raise ProblemError(field, f"{error.reason} (in {str(path)!r})") from None


def _write_bytes(path, data: bytes) -> None:
    """:func:`write_bytes_atomic`, its errors (folder missing, not writable) of the field ``path``."""
    try:
        write_bytes_atomic(path, data)
    except ProblemError as error:
        raise ProblemError("path", f"{str(path)!r}: {error.reason}") from None
