"""A map with a hole of unknown cells (NaN) where the foot should land: the cells over it are
unsafe for the reason "unknown", and the patch chooses a known, safe, feasible cell."""

import json

import numpy as np
import pytest

from footholds.cli import main
from footholds.io.elevation import save_geotiff
from footholds.io.terrain import save_terrain
from footholds.terrain import HeightMap

RESOLUTION_M = 0.02
X_M, Y_M = np.meshgrid(np.arange(-1.0, 3.0 + 1e-9, RESOLUTION_M), np.arange(-1.0, 1.0 + 1e-9, RESOLUTION_M))


def patch_of(folder, name: str, heights: np.ndarray, suffix: str = ".npz") -> dict:
    """``footholds patch --terrain`` (RF) on the map of ``heights`` saved as ``name`` + ``suffix``
    (``.npz`` or a georeferenced GeoTIFF, ``.tif``)."""
    path = folder / f"{name}{suffix}"
    heightmap = HeightMap(heights, RESOLUTION_M, (X_M[0, 0], Y_M[0, 0]), name)
    (save_terrain if suffix == ".npz" else save_geotiff)(path, heightmap)
    assert main(["patch", "--terrain", str(path), "--leg", "RF", "--out", str(folder / name)]) == 0
    return json.loads((folder / name / "patch.json").read_text())


@pytest.fixture(scope="module")
def nominal_on_flat_ground(tmp_path_factory) -> np.ndarray:
    return np.array(patch_of(tmp_path_factory.mktemp("flat"), "flat", np.zeros(X_M.shape))["nominal"])


def hole_and_block(nominal: np.ndarray) -> np.ndarray:
    """Flat ground with a 10 cm square hole of unknown cells around ``nominal`` and a 10 cm block
    beside it."""
    heights = np.zeros(X_M.shape)
    heights[(np.abs(X_M - nominal[0]) <= 0.05) & (np.abs(Y_M - nominal[1]) <= 0.05)] = np.nan
    heights[(np.abs(X_M - (nominal[0] + 0.11)) <= 0.04) & (np.abs(Y_M - nominal[1]) <= 0.10)] = 0.10
    return heights


def test_a_hole_of_unknown_cells_at_the_nominal_foothold_is_avoided(tmp_path, nominal_on_flat_ground):
    nominal = nominal_on_flat_ground
    patch = patch_of(tmp_path, "hole", hole_and_block(nominal))
    cells = np.array(patch["cells"])
    over_hole = (np.abs(cells[..., 0] - nominal[0]) <= 0.05) & (np.abs(cells[..., 1] - nominal[1]) <= 0.05)
    known, safe = np.array(patch["masks"]["known"]), np.array(patch["safe"])
    assert over_hole.any() and not known[over_hole].any() and not safe[over_hole].any()
    assert all("unknown" in patch["reasons"][i][j] for i, j in np.argwhere(over_hole))
    assert np.isfinite(cells).all()  # heights from the nearest known cells: no NaN in the output
    i, j = patch["selected"]["index"]
    assert known[i, j] and safe[i, j] and patch["feasible"][i][j] and patch["selected"]["verified"]
    assert patch["reasons"][i][j] == [] and not over_hole[i, j]
    assert abs(patch["selected"]["position"][2]) < 1e-9  # on the known ground, not on the block


def test_the_map_as_a_geotiff_gives_the_same_selection_as_the_npz(tmp_path, nominal_on_flat_ground):
    heights = hole_and_block(nominal_on_flat_ground)
    folders = [tmp_path / "npz", tmp_path / "tif"]
    for folder in folders:
        folder.mkdir()
    npz, tif = (patch_of(folder, "hole", heights, f".{folder.name}") for folder in folders)
    assert npz["selected"]["index"] == tif["selected"]["index"]
    np.testing.assert_allclose(npz["selected"]["position"], tif["selected"]["position"], atol=1e-9)
    assert npz["masks"] == tif["masks"] and npz["reasons"] == tif["reasons"]


def test_simulate_walks_a_map_with_unknown_cells_on_their_nearest_known_heights(tmp_path, capsys):
    heights = np.zeros(X_M.shape)
    heights[(np.abs(X_M - 0.6) <= 0.1) & (np.abs(Y_M) <= 0.5)] = np.nan  # a band the front feet walk into
    path = tmp_path / "band.npz"
    save_terrain(path, HeightMap(heights, RESOLUTION_M, (X_M[0, 0], Y_M[0, 0]), "band"))
    out = tmp_path / "run"
    assert main(["simulate", "--terrain", str(path), "--gait", "trot", "--duration", "1.5", "--out", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["settings"]["terrain_file"] == str(path) and metrics["settings"]["scenario"] is None
    assert metrics["success"] and metrics["settings"]["start_x_m"] == 0.0
    assert "band.npz: success" in capsys.readouterr().out
    argv = ["simulate", "--terrain", str(path), "--trials", "2", "--randomize", "--out", str(tmp_path / "t")]
    assert main(argv) == 2 and "--terrain" in capsys.readouterr().err and not (tmp_path / "t").exists()
