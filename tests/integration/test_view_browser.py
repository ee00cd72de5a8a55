"""``footholds view`` in a real browser: headless Chromium (software WebGL) opens the viewer of a
small stairs patch, and the page's own render (viser's ``get_render``) shows the scene.

Skipped only when Chromium is not installed (``apt-get install -y chromium``; .ci/run installs it).
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from footholds.cli import main

pytest.importorskip("viser", reason='the viewer needs viser: pip install "footholds[view]"')
pytest.importorskip("yourdfpy", reason='the viewer needs yourdfpy: pip install "footholds[view]"')
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install -y chromium)")

WIDTH, HEIGHT = 640, 480
CONNECT_TIMEOUT_S = 90.0  # a cold Chromium on a busy machine
RENDER_TIMEOUT_S = 120.0


@pytest.fixture(scope="module")
def viewer(tmp_path_factory):
    from footholds.viz.web.server import start_viewer

    out = tmp_path_factory.mktemp("view") / "patch"
    args = ["patch", "--scenario", "stairs", "--leg", "RF", "--cells", "5", "--resolution", "0.04", "--out", str(out)]
    assert main([*args, "--workers", "1"]) == 0
    session = start_viewer(out, port=0)
    profile = tmp_path_factory.mktemp("chromium")
    browser = subprocess.Popen(
        [CHROMIUM, "--headless", "--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", f"--window-size={WIDTH},{HEIGHT}", f"--user-data-dir={profile}",
         "--no-first-run", "--disable-gpu-sandbox", session.url],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        client = session.wait_for_client(CONNECT_TIMEOUT_S)
        assert client is not None, f"chromium did not connect to {session.url}"
        yield session, client
    finally:
        browser.terminate()
        try:
            browser.wait(timeout=10)
        except subprocess.TimeoutExpired:
            browser.kill()
        session.stop()


SHOTS = os.environ.get("FOOTHOLDS_VIEW_SHOTS")
"""A folder to save each render to as PNG, for a look at what the test saw (unset: none saved)."""


def render(client, name: str) -> np.ndarray:
    image = client.get_render(HEIGHT, WIDTH, transport_format="png", timeout=RENDER_TIMEOUT_S)
    if SHOTS:
        import imageio.v3 as iio  # only to look at the renders

        Path(SHOTS).mkdir(parents=True, exist_ok=True)
        iio.imwrite(Path(SHOTS) / f"{name}.png", image)
    return np.asarray(image)[..., :3].astype(int)


def look_down_at_the_patch(session, client) -> None:
    """The camera above the patch, looking down at it (slightly from behind), the robot hidden:
    its green trunk would pass for cells."""
    session.nodes["/robot"].visible = False
    nominal = session.scene.nominal_w
    client.camera.position = tuple(nominal + [-0.3, 0.0, 1.2])
    client.camera.look_at = tuple(nominal)


def purple(image) -> np.ndarray:
    """Pixels of the cost layer's cheap end (viridis purple-blue): blue well above green."""
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return (b > g + 40) & (r > g)


def green(image) -> np.ndarray:
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return (g > r + 30) & (g > b + 20)


def test_the_scene_holds_the_terrain_the_robot_with_its_meshes_and_the_cells(viewer):
    session, _ = viewer
    names = set(session.nodes)
    assert {"/terrain", "/cells", "/robot", "/nominal"} <= names
    assert any(name.startswith("/robot/visual/") for name in names)  # the URDF's meshes
    assert session.scene.cells_w.shape == (5, 5, 3)


def test_the_page_draws_the_scene_and_the_cells_in_their_layer_colours(viewer):
    session, client = viewer
    first = render(client, "first")
    assert first.shape == (HEIGHT, WIDTH, 3)
    assert first.std() > 10 and len(np.unique(first.reshape(-1, 3), axis=0)) > 100  # not a blank page
    look_down_at_the_patch(session, client)
    session.show_layer("cost")
    cost = render(client, "cost")
    assert purple(cost).sum() > 200  # viridis: the cheap cells
    session.show_layer("safe")
    safe = render(client, "safe")
    assert green(safe).sum() > 200 and purple(safe).sum() < 50  # the dropdown's layer reached the page


def test_selecting_a_cell_draws_its_com_trajectory_and_forces(viewer):
    session, client = viewer
    index = session.folder.patch["selected"]["index"]
    detail = session.select_cell(index)
    assert detail.has_trajectory
    assert {"/cell/com", "/cell/forces", "/cell/com_now"} <= set(session.nodes)
    look_down_at_the_patch(session, client)
    image = render(client, "cell")
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    assert ((r > 200) & (g > 60) & (g < 170) & (b < 80)).sum() > 20  # the orange CoM curve and ball
