"""Elevation maps (footholds.io.elevation through load_terrain): GeoTIFF round trips and georeferences,
grid_map bags in grid_map's own index convention, legged_gym height fields; bad inputs are named."""

import json

import numpy as np
import pytest
import tifffile

from footholds import ProblemError
from footholds.io.elevation import (
    GRID_MAP_MSGTYPE,
    from_legged_gym,
    grid_map_typestore,
    load_geotiff,
    load_grid_map,
    save_geotiff,
)
from footholds.io.terrain import load_terrain
from footholds.terrain import HeightMap


def write(path, data):
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def problem(call) -> ProblemError:
    with pytest.raises(ProblemError) as error:
        call()
    return error.value


# ---- GeoTIFF ------------------------------------------------------------------------------

AREA, POINT = 1, 2  # GTRasterTypeGeoKey values


def write_tiff(path, pixels, scale=None, tiepoint=None, raster_type=None, nodata=None):
    """A TIFF written with tifffile alone, its GeoTIFF tags as given (image row 0 first)."""
    tags = []
    if scale is not None:
        tags.append((33550, "d", len(scale), tuple(scale), True))
    if tiepoint is not None:
        tags.append((33922, "d", len(tiepoint), tuple(tiepoint), True))
    if raster_type is not None:
        tags.append((34735, "H", 8, (1, 1, 0, 1, 1025, 0, 1, raster_type), True))
    if nodata is not None:
        tags.append((42113, "s", 0, nodata, True))
    tifffile.imwrite(path, np.asarray(pixels), photometric="minisblack", metadata=None, extratags=tags)
    return path


def sloped_map(unknown=()):
    heights = HeightMap.from_function(lambda x, y: 0.3 * x - 0.1 * y + 0.05 * x * y, (-0.4, 0.6), (1.0, 1.5), 0.05)
    values = np.array(heights.heights_m)
    for cell in unknown:
        values[cell] = np.nan
    return HeightMap(values, heights.resolution_m, (-0.4, 1.0), "field")


def test_geotiff_round_trip_gives_the_same_heights_resolution_and_origin_with_nan_where_unknown(tmp_path):
    original = sloped_map(unknown=[(0, 0), (3, 5)])
    save_geotiff(tmp_path / "field.tif", original)
    for loaded in (load_geotiff(tmp_path / "field.tif"), load_terrain(tmp_path / "field.tif")):
        np.testing.assert_array_equal(loaded.heights_m, original.heights_m)  # NaN where NaN, exact elsewhere
        assert np.isnan(loaded.heights_m[3, 5]) and np.sum(np.isnan(loaded.heights_m)) == 2
        assert loaded.resolution_m == original.resolution_m and loaded.name == "field"
        assert loaded.origin_xy_m == pytest.approx(original.origin_xy_m, abs=1e-12)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["field.tif"]  # written atomically


def test_geotiff_image_row_zero_is_the_largest_y(tmp_path):
    ramp = HeightMap.from_function(lambda x, y: 0.1 * y, (0.0, 0.3), (0.0, 0.5), 0.1)
    save_geotiff(tmp_path / "ramp.tif", ramp)
    pixels = tifffile.imread(tmp_path / "ramp.tif")
    assert pixels[0, 0] == pytest.approx(0.05) and pixels[-1, 0] == 0.0  # top row: y = 0.5
    # A file from elsewhere whose top row is highest reads as a ramp up along +y.
    rows = np.repeat(np.array([[3.0], [2.0], [1.0], [0.0]]), 3, axis=1)
    write_tiff(tmp_path / "other.tif", rows, scale=(0.5, 0.5, 0.0), tiepoint=(0, 0, 0, 0.0, 2.0, 0))
    loaded = load_terrain(tmp_path / "other.tif")
    assert loaded.height(0.25, 1.75) == 3.0 and loaded.height(0.25, 0.25) == 0.0


@pytest.mark.parametrize(
    "raster_type, origin_xy_m",
    [
        (None, (10.25, 18.25)),  # PixelIsArea by default: the tiepoint is the top-left pixel's outer corner
        (AREA, (10.25, 18.25)),
        (POINT, (10.0, 18.5)),  # PixelIsPoint: the tiepoint is the top-left pixel's centre
    ],
)
def test_the_tiepoint_gives_the_centre_of_the_bottom_left_pixel(tmp_path, raster_type, origin_xy_m):
    pixels = np.arange(12.0).reshape(4, 3)  # 4 rows, 3 columns
    path = write_tiff(tmp_path / "dem.tif", pixels, (0.5, 0.5, 0.0), (0, 0, 0, 10.0, 20.0, 0), raster_type)
    loaded = load_terrain(path)
    assert loaded.resolution_m == 0.5 and loaded.origin_xy_m == origin_xy_m
    assert loaded.height(*origin_xy_m) == pixels[-1, 0]  # the bottom-left pixel


def test_a_tiepoint_away_from_raster_zero_moves_the_origin_by_its_raster_offset(tmp_path):
    path = write_tiff(tmp_path / "dem.tif", np.zeros((4, 3)), (0.5, 0.5, 0.0), (2, 1, 0, 10.0, 20.0, 0), AREA)
    # raster (i, j) = (0.5, 3.5), the bottom-left centre, is at (10 + (0.5 - 2) 0.5, 20 - (3.5 - 1) 0.5)
    assert load_terrain(path).origin_xy_m == (9.25, 18.75)


def test_gdal_nodata_and_nan_cells_are_unknown(tmp_path):
    pixels = np.array([[1, -9999, 3], [4, 5, -9999]], dtype=np.int16)
    path = write_tiff(tmp_path / "dem.tif", pixels, (1.0, 1.0, 0.0), (0, 0, 0, 0.0, 2.0, 0), nodata="-9999")
    heights = load_geotiff(path).heights_m
    np.testing.assert_array_equal(heights, [[4.0, 5.0, np.nan], [1.0, np.nan, 3.0]])
    floats = np.array([[0.5, np.nan], [0.25, 0.75]], dtype=np.float32)
    path = write_tiff(tmp_path / "nan.tif", floats, (1.0, 1.0, 0.0), (0, 0, 0, 0.0, 2.0, 0))
    np.testing.assert_array_equal(load_geotiff(path).heights_m, floats[::-1])


def test_a_geotiff_without_georeference_reads_through_a_description(tmp_path):
    pixels = np.array([[0.2, 0.3, 0.4], [0.0, 0.1, 0.2]])
    write_tiff(tmp_path / "plain.tif", pixels)
    write(tmp_path / "plain.json", {"heightmap": "plain.tif", "resolution_m": 0.05, "origin_xy_m": [1.0, 2.0]})
    loaded = load_terrain(tmp_path / "plain.json")
    assert loaded.resolution_m == 0.05 and loaded.origin_xy_m == (1.0, 2.0) and loaded.name == "plain"
    np.testing.assert_array_equal(loaded.heights_m, pixels[::-1])
    assert problem(lambda: load_terrain(tmp_path / "plain.tif")).field == "resolution_m"


def test_the_description_wins_over_the_georeference(tmp_path):
    write_tiff(tmp_path / "dem.tif", np.zeros((3, 3)), (0.5, 0.5, 0.0), (0, 0, 0, 10.0, 20.0, 0))
    write(tmp_path / "both.json", {"heightmap": "dem.tif", "resolution_m": 0.02, "origin_xy_m": [0.0, 0.0]})
    write(tmp_path / "origin.json", {"heightmap": "dem.tif", "origin_xy_m": [1.0, 1.0]})
    assert load_terrain(tmp_path / "both.json").origin_xy_m == (0.0, 0.0)
    assert load_terrain(tmp_path / "both.json").resolution_m == 0.02
    only_origin = load_terrain(tmp_path / "origin.json")
    assert only_origin.origin_xy_m == (1.0, 1.0) and only_origin.resolution_m == 0.5


@pytest.mark.parametrize(
    "tags, field",
    [
        ({"scale": (0.5, 0.25, 0.0), "tiepoint": (0, 0, 0, 0.0, 0.0, 0)}, "ModelPixelScaleTag"),
        ({"scale": (0.5, -0.5, 0.0), "tiepoint": (0, 0, 0, 0.0, 0.0, 0)}, "ModelPixelScaleTag"),
        ({"scale": (0.5, 0.5, 0.0)}, "ModelTiepointTag"),
        ({"scale": (0.5, 0.5, 0.0), "tiepoint": (0, 0, 0, 0.0, 0.0, 0) * 2}, "ModelTiepointTag"),
        ({"scale": (0.5, 0.5, 0.0), "tiepoint": (0, 0, 0, 0.0, 0.0, 0), "raster_type": 7}, "GeoKeyDirectoryTag"),
        ({"nodata": "none", "scale": (0.5, 0.5, 0.0), "tiepoint": (0, 0, 0, 0.0, 0.0, 0)}, "GDAL_NODATA"),
        ({}, "resolution_m"),
    ],
)
def test_a_bad_georeference_is_rejected_naming_its_tag(tmp_path, tags, field):
    path = write_tiff(tmp_path / "dem.tif", np.zeros((3, 3)), **tags)
    assert problem(lambda: load_terrain(path)).field == field


def test_unreadable_geotiffs_and_bad_saves_name_their_field(tmp_path):
    (tmp_path / "text.tif").write_text("not a tiff")
    tifffile.imwrite(tmp_path / "rgb.tif", np.zeros((3, 3, 3), dtype=np.uint8), photometric="rgb")
    write(tmp_path / "text.json", {"heightmap": "text.tif", "resolution_m": 0.1})
    write(tmp_path / "missing.json", {"heightmap": "missing.tif", "resolution_m": 0.1})
    write(tmp_path / "keys.json", {"heightmap": "rgb.tif", "height_scale_m": 1.0})
    cases = [
        (lambda: load_terrain(tmp_path / "text.tif"), "path"),
        (lambda: load_terrain(tmp_path / "rgb.tif"), "path"),
        (lambda: load_terrain(tmp_path / "missing.tif"), "path"),
        (lambda: load_terrain(tmp_path / "text.json"), "heightmap"),
        (lambda: load_terrain(tmp_path / "missing.json"), "heightmap"),
        (lambda: load_terrain(tmp_path / "keys.json"), "height_scale_m"),
        (lambda: save_geotiff(tmp_path / "map.png", sloped_map()), "path"),
        (lambda: save_geotiff(tmp_path / "no" / "map.tif", sloped_map()), "path"),
        (lambda: save_geotiff(tmp_path / "map.tif", np.zeros((3, 3))), "heightmap"),
    ]
    for call, field in cases:
        assert problem(call).field == field


# ---- grid_map in ROS 2 bags ---------------------------------------------------------------

RESOLUTION_M, CENTRE_XY_M, SIZE = 0.1, (1.0, -0.5), (5, 3)  # SIZE: cells along x, along y


def surface(x, y):
    """Asymmetric in x and in y: a mirrored or transposed read would not match it."""
    return 0.2 + 0.3 * x + 0.1 * y**2 + 0.05 * x * y


def roughness(x, y):
    return 0.4 + 0.1 * x + 0.05 * y


def grid_map_positions(start=(0, 0)):
    """World (x, y) of every buffer cell [row, column], from grid_map_core's getPositionFromIndex:
    unwrapped index = (buffer index - start index) mod size, position = map position +
    (length / 2 - resolution / 2) - resolution * unwrapped index, both axes."""
    rows, columns = np.indices(SIZE)
    unwrapped = ((rows - start[0]) % SIZE[0], (columns - start[1]) % SIZE[1])
    corner = [c + 0.5 * n * RESOLUTION_M - 0.5 * RESOLUTION_M for c, n in zip(CENTRE_XY_M, SIZE)]
    return corner[0] - RESOLUTION_M * unwrapped[0], corner[1] - RESOLUTION_M * unwrapped[1]


def grid_map_message(layers, start=(0, 0), basic_layers=(), row_major=False, orientation=(0.0, 0.0, 0.0, 1.0)):
    """A GridMap message whose layers are given as buffer matrices (cells along x, along y)."""
    pytest.importorskip("rosbags")  # the "ros" extra
    types = grid_map_typestore().types
    dim, array = types["std_msgs/msg/MultiArrayDimension"], types["std_msgs/msg/Float32MultiArray"]
    data = []
    for buffer in layers.values():
        rows, columns = buffer.shape
        if row_major:
            dims = [dim("row_index", rows, rows * columns), dim("column_index", columns, columns)]
        else:  # grid_map's own: Eigen's column-major
            dims = [dim("column_index", columns, rows * columns), dim("row_index", rows, rows)]
        flat = buffer.ravel(order="C" if row_major else "F").astype(np.float32)
        data.append(array(types["std_msgs/msg/MultiArrayLayout"](dims, 0), flat))
    pose = types["geometry_msgs/msg/Pose"](
        types["geometry_msgs/msg/Point"](*CENTRE_XY_M, 0.0), types["geometry_msgs/msg/Quaternion"](*orientation)
    )
    return types[GRID_MAP_MSGTYPE](
        types["std_msgs/msg/Header"](types["builtin_interfaces/msg/Time"](0, 0), "map"),
        types["grid_map_msgs/msg/GridMapInfo"](RESOLUTION_M, SIZE[0] * RESOLUTION_M, SIZE[1] * RESOLUTION_M, pose),
        list(layers),
        list(basic_layers),
        data,
        *start,
    )


def write_bag(path, topics, storage="sqlite3"):
    """A ROS 2 bag with ``topics``: {name: [GridMap messages]} or {name: "std_msgs/msg/String"}."""
    rosbag2 = pytest.importorskip("rosbags.rosbag2")  # the "ros" extra
    store = grid_map_typestore()
    plugin = rosbag2.StoragePlugin.MCAP if storage == "mcap" else rosbag2.StoragePlugin.SQLITE3
    with rosbag2.Writer(path, version=9, storage_plugin=plugin) as writer:
        for topic, messages in topics.items():
            if isinstance(messages, str):
                connection = writer.add_connection(topic, messages, typestore=store)
                writer.write(connection, 1, store.serialize_cdr(store.types[messages]("hello"), messages))
                continue
            connection = writer.add_connection(topic, GRID_MAP_MSGTYPE, typestore=store)
            for stamp, message in enumerate(messages):
                writer.write(connection, stamp + 1, store.serialize_cdr(message, GRID_MAP_MSGTYPE))
    return path


@pytest.mark.parametrize(
    "storage, start, row_major, read",
    [
        ("sqlite3", (0, 0), False, lambda bag: bag),
        ("sqlite3", (2, 1), False, lambda bag: bag),  # the circular buffer wrapped on both axes
        ("mcap", (3, 2), False, lambda bag: bag),
        ("mcap", (1, 2), False, lambda bag: bag / "bag.mcap"),  # the MCAP file alone
        ("sqlite3", (4, 0), True, lambda bag: bag / "bag.db3"),
    ],
)
def test_a_grid_map_bag_reads_back_the_elevation_and_friction_at_known_world_points(
    tmp_path, storage, start, row_major, read
):
    x, y = grid_map_positions(start)
    message = grid_map_message({"elevation": surface(x, y), "friction": roughness(x, y)}, start, row_major=row_major)
    bag = write_bag(tmp_path / "bag", {"/elevation_map": [message]}, storage)
    loaded = load_terrain(read(bag))
    assert loaded.shape == (SIZE[1], SIZE[0]) and loaded.resolution_m == RESOLUTION_M  # (ny, nx)
    np.testing.assert_allclose(loaded.height(x, y), surface(x, y), atol=1e-6)  # float32 storage
    np.testing.assert_allclose(loaded.friction(x, y), roughness(x, y), atol=1e-6)
    assert loaded.origin_xy_m == pytest.approx((0.8, -0.6))  # the -x, -y corner cell's centre
    corner = np.unravel_index(np.argmin(np.abs(x - x.max()) + np.abs(y - y.max())), SIZE)
    assert tuple(corner) == start  # grid_map: unwrapped index (0, 0) is the +x, +y corner


def test_unknown_elevation_and_invalid_basic_layers_are_nan_and_their_friction_is_filled(tmp_path):
    x, y = grid_map_positions()
    elevation, variance, friction = surface(x, y), np.full(SIZE, 0.01), roughness(x, y)
    elevation[0, 0] = friction[0, 0] = np.nan  # the +x, +y corner: unknown, no coefficient either
    variance[4, 2] = np.nan  # the -x, -y corner: a basic layer makes it invalid
    message = grid_map_message(
        {"elevation": elevation, "variance": variance, "friction": friction}, basic_layers=["elevation", "variance"]
    )
    loaded = load_grid_map(write_bag(tmp_path / "bag", {"/map": [message]}))
    assert np.isnan(loaded.heights_m[-1, -1]) and np.isnan(loaded.heights_m[0, 0])
    assert np.sum(np.isnan(loaded.heights_m)) == 2
    filled = loaded.friction(x[0, 0], y[0, 0])  # a neighbour's coefficient: the layer stays finite
    assert filled in (pytest.approx(friction[1, 0]), pytest.approx(friction[0, 1]))
    friction[2, 1] = np.nan  # now at a cell of known elevation
    message = grid_map_message({"elevation": surface(x, y), "friction": friction})
    bag = write_bag(tmp_path / "bad", {"/map": [message]})
    assert problem(lambda: load_grid_map(bag)).field == "friction"


def test_the_topic_defaults_to_the_first_grid_map_and_the_message_to_the_last(tmp_path):
    x, y = grid_map_positions()
    flat = [grid_map_message({"elevation": np.full(SIZE, h)}) for h in (0.1, 0.2, 0.3)]
    other = grid_map_message({"elevation": surface(x, y)})
    bag = write_bag(tmp_path / "bag", {"/chatter": "std_msgs/msg/String", "/local_map": flat, "/global_map": [other]})
    assert load_terrain(bag).height(1.0, -0.5) == pytest.approx(0.3)
    assert load_grid_map(bag, message_index=0).height(1.0, -0.5) == pytest.approx(0.1)
    assert load_grid_map(bag, message_index=-2).height(1.0, -0.5) == pytest.approx(0.2)
    np.testing.assert_allclose(load_grid_map(bag, "/global_map").height(x, y), surface(x, y), atol=1e-6)
    write(tmp_path / "bag.yaml", {"heightmap": "bag", "topic": "/local_map", "message_index": 1, "name": "lab"})
    described = load_terrain(tmp_path / "bag.yaml")
    assert described.height(1.0, -0.5) == pytest.approx(0.2) and described.name == "lab"


def test_bad_topics_messages_and_layers_are_named(tmp_path):
    x, y = grid_map_positions()
    good = {"elevation": surface(x, y)}
    bag = write_bag(tmp_path / "bag", {"/chatter": "std_msgs/msg/String", "/map": [grid_map_message(good)]})
    strings = write_bag(tmp_path / "strings", {"/chatter": "std_msgs/msg/String"})
    turned = write_bag(tmp_path / "turned", {"/map": [grid_map_message(good, orientation=(0, 0, 0.38, 0.92))]})
    (tmp_path / "not_a_bag").mkdir()
    (tmp_path / "broken.mcap").write_bytes(b"not an mcap file")
    write(tmp_path / "geometry.json", {"heightmap": "bag", "resolution_m": 0.1})
    cases = [
        (lambda: load_grid_map(bag, "/missing"), "topic"),
        (lambda: load_grid_map(bag, "/chatter"), "topic"),
        (lambda: load_grid_map(strings), "topic"),
        (lambda: load_grid_map(bag, message_index=1), "message_index"),
        (lambda: load_grid_map(bag, message_index=-2), "message_index"),
        (lambda: load_grid_map(bag, message_index=0.5), "message_index"),
        (lambda: load_grid_map(bag, layer="elevation_inpainted"), "layer"),
        (lambda: load_grid_map(turned), "info.pose.orientation"),
        (lambda: load_terrain(tmp_path / "not_a_bag"), "path"),
        (lambda: load_terrain(tmp_path / "broken.mcap"), "path"),
        (lambda: load_terrain(tmp_path / "missing.mcap"), "path"),
        (lambda: load_terrain(tmp_path / "geometry.json"), "resolution_m"),
    ]
    for call, field in cases:
        assert problem(call).field == field


# ---- legged_gym height fields -------------------------------------------------------------

HORIZONTAL_SCALE, VERTICAL_SCALE, BORDER = 0.1, 0.005, (-2.5, -1.0)


def legged_gym_field():
    """5 cells along x (rows, legged_gym's [x, y] indexing) by 3 along y, all heights different."""
    rows, columns = np.indices((5, 3))
    return (100 * rows + 7 * columns).astype(np.int16)


def test_a_legged_gym_field_gives_the_right_height_at_a_known_x_y(tmp_path):
    raw = legged_gym_field()
    np.save(tmp_path / "field.npy", raw)
    np.savez(
        tmp_path / "field.npz",
        height_field_raw=raw,
        horizontal_scale=HORIZONTAL_SCALE,
        vertical_scale=VERTICAL_SCALE,
        origin_xy_m=np.array(BORDER),
    )
    description = {"heightmap": "field.npy", "layout": "legged_gym", "origin_xy_m": list(BORDER)}
    write(
        tmp_path / "field.json", description | {"horizontal_scale": HORIZONTAL_SCALE, "vertical_scale": VERTICAL_SCALE}
    )
    maps = [
        from_legged_gym(raw, HORIZONTAL_SCALE, VERTICAL_SCALE, BORDER),
        load_terrain(tmp_path / "field.npz"),
        load_terrain(tmp_path / "field.json"),
    ]
    for loaded in maps:
        assert loaded.shape == (3, 5)  # (ny, nx): the transpose
        # legged_gym samples height_samples[px, py] at px = (x - origin_x) / horizontal_scale
        assert loaded.height(-2.5 + 0.1 * 4, -1.0 + 0.1 * 1) == pytest.approx(VERTICAL_SCALE * raw[4, 1])
        assert loaded.height(-2.5, -1.0 + 0.2) == pytest.approx(VERTICAL_SCALE * 14)
    assert maps[1].name == "field" and maps[2].name == "field"


def test_bad_legged_gym_fields_are_named(tmp_path):
    raw = legged_gym_field()
    np.save(tmp_path / "field.npy", raw)
    np.save(tmp_path / "float.npy", raw.astype(float))
    np.savez(tmp_path / "border.npz", height_field_raw=raw, horizontal_scale=0.1, vertical_scale=0.005, border_size=25)
    np.savez(tmp_path / "scale.npz", height_field_raw=raw, horizontal_scale=0.1)
    good = {"heightmap": "field.npy", "layout": "legged_gym", "horizontal_scale": 0.1, "vertical_scale": 0.005}
    descriptions = [
        (good | {"layout": "isaac"}, "layout"),
        (good | {"heightmap": "float.npy"}, "heightmap"),
        (good | {"resolution_m": 0.1}, "resolution_m"),
        (good | {"vertical_scale": 0}, "vertical_scale"),
        ({k: v for k, v in good.items() if k != "horizontal_scale"}, "horizontal_scale"),
        ({"heightmap": "field.npy", "resolution_m": 0.1, "horizontal_scale": 0.1}, "horizontal_scale"),
    ]
    for k, (description, field) in enumerate(descriptions):
        path = write(tmp_path / f"d{k}.json", description)
        assert problem(lambda path=path: load_terrain(path)).field == field, description
    assert problem(lambda: load_terrain(tmp_path / "border.npz")).field == "border_size"
    assert problem(lambda: load_terrain(tmp_path / "scale.npz")).field == "vertical_scale"
    assert problem(lambda: from_legged_gym(raw[0], 0.1, 0.005)).field == "height_field_raw"
