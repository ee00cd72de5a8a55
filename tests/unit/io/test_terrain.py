"""Terrain files: .npy/.npz/PNG heightmaps and JSON/YAML terrain descriptions round-trip, bad ones are named."""

import json
import os

import numpy as np
import pytest
from PIL import Image

from footholds import ProblemError
from footholds.io.terrain import load_npy, load_png, load_terrain, save_npy, save_png, save_terrain
from footholds.terrain import HeightMap, StairsTerrain, scenario

ROUGH = scenario("rough", amplitude_m=0.04, seed=3, x_range_m=(-0.5, 1.5), y_range_m=(-0.4, 0.6))


def write(path, text):
    path.write_text(text, encoding="utf-8")
    return path


def only_files(folder):
    return sorted(p.name for p in folder.iterdir())


# ---- round trips --------------------------------------------------------------------------


def test_npy_round_trip_with_the_metadata_given_by_the_caller(tmp_path):
    save_npy(tmp_path / "rough.npy", ROUGH)
    loaded = load_npy(tmp_path / "rough.npy", ROUGH.resolution_m, ROUGH.origin_xy_m)
    assert loaded == ROUGH  # the name defaults to the file's stem
    assert only_files(tmp_path) == ["rough.npy"]  # no temporary file left behind


def test_npz_keeps_every_field_of_the_heightmap(tmp_path):
    original = HeightMap(ROUGH.heights_m, 0.02, (0.25, -1.5), "field", edge_threshold_m=0.05)
    save_terrain(tmp_path / "field.npz", original)
    assert load_terrain(tmp_path / "field.npz") == original


@pytest.mark.parametrize("bits", [8, 16])
def test_png_round_trip_is_exact_to_the_quantization(tmp_path, bits):
    scale = save_png(tmp_path / "rough.png", ROUGH, bits=bits)
    assert scale.height_offset_m == ROUGH.heights_m.min()
    assert scale.height_scale_m == pytest.approx(np.ptp(ROUGH.heights_m))
    loaded = load_png(tmp_path / "rough.png", ROUGH.resolution_m, origin_xy_m=ROUGH.origin_xy_m, **scale._asdict())
    step_m = scale.height_scale_m / (2**bits - 1)
    assert loaded.shape == ROUGH.shape and loaded.origin_xy_m == ROUGH.origin_xy_m
    assert np.max(np.abs(loaded.heights_m - ROUGH.heights_m)) <= 0.5 * step_m * (1 + 1e-9)
    if bits == 16:
        assert np.max(np.abs(loaded.heights_m - ROUGH.heights_m)) < 1e-6


def test_png_row_zero_is_the_top_of_the_picture_and_the_largest_y(tmp_path):
    heights = np.zeros((4, 5))
    heights[-1, 0] = 0.2  # largest y, smallest x: top-left of a top view
    save_png(tmp_path / "marker.png", HeightMap(heights, 0.1))
    pixels = np.array(Image.open(tmp_path / "marker.png"))
    assert pixels[0, 0] == 65535 and pixels.sum() == 65535


def test_png_pixels_map_to_offset_plus_scale_times_the_fraction_of_full_brightness(tmp_path):
    pixels = np.array([[255, 0, 51], [0, 102, 0]], dtype=np.uint8)
    Image.fromarray(pixels).save(tmp_path / "gray8.png")
    m = load_png(tmp_path / "gray8.png", 0.05, height_scale_m=0.5, origin_xy_m=(1.0, 2.0), height_offset_m=-0.1)
    np.testing.assert_allclose(m.heights_m, -0.1 + 0.5 * pixels[::-1] / 255.0)
    assert m.height(1.0, 2.05) == pytest.approx(0.4)  # top-left pixel: the cell at x0, y0 + resolution


def test_saving_over_a_file_replaces_it_and_a_failed_save_leaves_it_untouched(tmp_path):
    target = tmp_path / "map.png"
    save_png(target, scenario("rough", seed=1))
    save_png(target, ROUGH)
    before = target.read_bytes()
    with pytest.raises(ProblemError) as error:
        save_png(target, ROUGH, bits=12)
    assert error.value.field == "bits"
    assert target.read_bytes() == before and only_files(tmp_path) == ["map.png"]


# ---- terrain descriptions -----------------------------------------------------------------


def test_json_and_yaml_scenario_files_give_the_named_scenario(tmp_path):
    params = {"step_height_m": 0.1, "tread_m": 0.25, "start_x_m": 1.0}
    write(tmp_path / "stairs.json", json.dumps({"scenario": "stairs", "params": params}))
    write(
        tmp_path / "stairs.yaml", "scenario: stairs\nparams:\n  step_height_m: 0.1\n  tread_m: 0.25\n  start_x_m: 1.0\n"
    )
    assert load_terrain(tmp_path / "stairs.json") == StairsTerrain(**params)
    assert load_terrain(tmp_path / "stairs.yaml") == StairsTerrain(**params)
    write(
        tmp_path / "rough.yml",
        "scenario: rough\nparams: {seed: 3, amplitude_m: 0.04, x_range_m: [-0.5, 1.5], y_range_m: [-0.4, 0.6]}\n",
    )
    assert load_terrain(tmp_path / "rough.yml") == ROUGH
    write(tmp_path / "flat.json", '{"scenario": "flat"}')
    assert load_terrain(tmp_path / "flat.json") == scenario("flat")


def test_heightmap_files_are_found_relative_to_the_description(tmp_path):
    (tmp_path / "maps").mkdir()
    save_npy(tmp_path / "maps" / "rough.npy", ROUGH)
    scale = save_png(tmp_path / "maps" / "rough.png", ROUGH)
    write(
        tmp_path / "npy.json",
        json.dumps(
            {
                "heightmap": "maps/rough.npy",
                "resolution_m": 0.02,
                "origin_xy_m": list(ROUGH.origin_xy_m),
                "name": "rough",
            }
        ),
    )
    write(
        tmp_path / "png.yaml",
        "heightmap: maps/rough.png\nresolution_m: 0.02\norigin_xy_m: [-0.5, -0.4]\n"
        f"height_scale_m: {scale.height_scale_m!r}\n"
        f"height_offset_m: {scale.height_offset_m!r}\n",
    )
    elsewhere = tmp_path.parent
    cwd = os.getcwd()
    try:
        os.chdir(elsewhere)  # relative to the file, not to the working folder
        assert load_terrain(tmp_path / "npy.json") == ROUGH
        from_png = load_terrain(tmp_path / "png.yaml")
    finally:
        os.chdir(cwd)
    assert from_png.name == "png" and from_png.origin_xy_m == ROUGH.origin_xy_m
    np.testing.assert_allclose(from_png.heights_m, ROUGH.heights_m, atol=scale.height_scale_m / 65535)


# ---- malformed files ----------------------------------------------------------------------


@pytest.fixture
def maps(tmp_path):
    np.save(tmp_path / "good.npy", np.zeros((3, 4)))
    np.save(tmp_path / "line.npy", np.zeros(5))
    np.save(tmp_path / "holes.npy", np.array([[0.0, np.inf], [0.0, 0.0]]))  # NaN (unknown) is allowed, inf not
    Image.fromarray(np.zeros((3, 3, 3), dtype=np.uint8)).save(tmp_path / "color.png")
    Image.fromarray(np.zeros((3, 3), dtype=np.uint8)).save(tmp_path / "gray.png")
    write(tmp_path / "broken.npy", "not numpy")
    return tmp_path


GOOD_NPY = {"heightmap": "good.npy", "resolution_m": 0.02}


@pytest.mark.parametrize(
    "description, field",
    [
        ({"scenario": "stairs", "colour": "red"}, "colour"),
        ({"scenario": "stair"}, "scenario"),
        ({"scenario": "stairs", "params": {"tread": 0.3}}, "params.tread"),
        ({"scenario": "stairs", "params": {"tread_m": -0.3}}, "params.tread_m"),
        ({"scenario": "rough", "params": {"resolution_m": 0}}, "params.resolution_m"),
        ({"scenario": "stairs", "params": [0.3]}, "params"),
        ({"scenario": "stairs", "heightmap": "good.npy"}, "heightmap"),
        ({"name": "nothing"}, "scenario"),
        (GOOD_NPY | {"colour": "red"}, "colour"),
        (GOOD_NPY | {"heightmap": "missing.npy"}, "heightmap"),
        (GOOD_NPY | {"heightmap": "line.npy"}, "heightmap"),
        (GOOD_NPY | {"heightmap": "holes.npy"}, "heightmap"),
        (GOOD_NPY | {"heightmap": "broken.npy"}, "heightmap"),
        (GOOD_NPY | {"heightmap": "good.txt"}, "heightmap"),
        (GOOD_NPY | {"heightmap": 3}, "heightmap"),
        (GOOD_NPY | {"resolution_m": 0}, "resolution_m"),
        (GOOD_NPY | {"resolution_m": -0.02}, "resolution_m"),
        (GOOD_NPY | {"resolution_m": "2cm"}, "resolution_m"),
        ({"heightmap": "good.npy"}, "resolution_m"),
        (GOOD_NPY | {"origin_xy_m": [0.0]}, "origin_xy_m"),
        (GOOD_NPY | {"height_scale_m": 0.5}, "height_scale_m"),
        (GOOD_NPY | {"edge_threshold_m": 0}, "edge_threshold_m"),
        ({"heightmap": "gray.png", "resolution_m": 0.02}, "height_scale_m"),
        ({"heightmap": "gray.png", "resolution_m": 0.02, "height_scale_m": 0}, "height_scale_m"),
        ({"heightmap": "color.png", "resolution_m": 0.02, "height_scale_m": 1.0}, "heightmap"),
    ],
)
def test_each_malformed_description_is_rejected_naming_the_field(maps, description, field):
    write(maps / "terrain.json", json.dumps(description))
    with pytest.raises(ProblemError) as error:
        load_terrain(maps / "terrain.json")
    assert error.value.field == field, error.value


@pytest.mark.parametrize(
    "name, text, field",
    [
        ("bad.json", '{"scenario": "stairs",', "path"),
        ("bad.yaml", "scenario: [stairs\n", "path"),
        ("list.json", '["stairs"]', ""),
        ("empty.yaml", "", ""),
        ("missing.json", None, "path"),
        ("terrain.txt", "scenario: stairs", "path"),
        ("map.npy", None, "path"),
    ],
)
def test_unreadable_terrain_files_are_rejected(tmp_path, name, text, field):
    if text is not None:
        write(tmp_path / name, text)
    with pytest.raises(ProblemError) as error:
        load_terrain(tmp_path / name)
    assert error.value.field == field


def test_direct_loaders_name_the_bad_argument(maps):
    cases = [
        (lambda: load_npy(maps / "missing.npy", 0.02), "path"),
        (lambda: load_npy(maps / "holes.npy", 0.02), "heights_m"),
        (lambda: load_npy(maps / "good.npy", 0.0), "resolution_m"),
        (lambda: load_png(maps / "gray.png", 0.02, height_scale_m=-1.0), "height_scale_m"),
        (lambda: load_png(maps / "color.png", 0.02, height_scale_m=1.0), "path"),
        (lambda: load_png(maps / "broken.npy", 0.02, height_scale_m=1.0), "path"),
        (lambda: save_terrain(maps / "out.npy", ROUGH), "path"),
        (lambda: save_npy(maps / "no" / "folder.npy", ROUGH), "path"),
        (lambda: save_npy(maps / "out.npy", StairsTerrain()), "heightmap"),
        (lambda: load_terrain(maps / "missing.npz"), "path"),
    ]
    for call, field in cases:
        with pytest.raises(ProblemError) as error:
            call()
        assert error.value.field == field, error.value
    with pytest.raises(ProblemError) as error:
        load_npy(maps / "missing.npy", 0.02)
    assert error.value.reason == f"file not found: {str(maps / 'missing.npy')!r}"
