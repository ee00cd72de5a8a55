"""The viser server of ``footholds view``: it draws a folder's scene (:mod:`.scene`, :mod:`.replay`)
and runs its GUI — the cells' layer, a clicked cell's trajectory and forces, the replay's time
slider and play button. viser is imported when a viewer starts (``pip install "footholds[view]"``)."""

from __future__ import annotations

import socket
import threading
import time

import numpy as np

from ...errors import ProblemError
from ...robot import RobotModel
from .folders import PatchFolder, SimulateFolder, folder_robot, folder_terrain, read_folder, solve_trajectories
from .mesh import box_mesh, pick_cell
from .pose import RobotPose
from .replay import REPLAY_FPS, ReplayFrames, replay_frames, replay_terrain
from .scene import CellDetail, PatchScene, build_patch_scene, cell_detail, force_scale_m_per_n
from .urdf import INSTALL, MissingViewerDependency, load_urdf

TERRAIN_RGB = (150, 142, 128)
NOMINAL_RGB = (255, 255, 255)
SELECTED_RGB = (255, 190, 0)
COM_RGB = (255, 110, 0)
FORCE_RGB = (30, 110, 230)
PLAY_SPEEDS = ("0.25", "0.5", "1", "2", "4")


def check_port(host: str, port: int) -> None:
    """Raise a ProblemError (field ``--port`` or ``--host``) unless ``port`` is 0–65535 (0: any free
    port) and, when not 0, free on ``host``: viser itself would quietly take the next free one."""
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ProblemError("--port", f"must be a TCP port 1-65535 (or 0: any free port), got {port!r}")
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        try:
            probe.bind((host, port))
        except socket.gaierror as error:
            raise ProblemError("--host", f"{host!r} is not an address of this machine ({error.strerror})") from None
        except OSError as error:
            raise ProblemError(
                "--port", f"{port} cannot be opened on {host} ({error.strerror}): give another --port"
            ) from None


class ViewerSession:
    """A running viewer: its viser server, the scene nodes it drew (:attr:`nodes`, by name) and its
    GUI. Build one with :func:`start_viewer`; :meth:`stop` ends it."""

    def __init__(self, server, robot: RobotModel, folder: PatchFolder | SimulateFolder):
        self.server, self.robot, self.folder = server, robot, folder
        self.nodes: dict[str, object] = {}
        self.scene: PatchScene | None = None
        self.frames: ReplayFrames | None = None
        self.detail: CellDetail | None = None
        self._urdf = None
        self._gui: dict[str, object] = {}
        self._stop = threading.Event()
        self._player: threading.Thread | None = None
        self._lock = threading.RLock()  # clicks and slider moves arrive on viser's threads

    @property
    def port(self) -> int:
        return int(self.server.get_port())

    @property
    def url(self) -> str:
        host = self.server.get_host()
        return f"http://{'localhost' if host in ('0.0.0.0', '127.0.0.1', '::') else host}:{self.port}"

    def wait_for_client(self, timeout_s: float):
        """The first connected browser's ``viser.ClientHandle``, waiting up to ``timeout_s`` [s];
        None if none connected."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            clients = self.server.get_clients()
            if clients:
                return next(iter(clients.values()))
            time.sleep(0.05)
        return None

    def stop(self) -> None:
        self._stop.set()
        if self._player is not None:
            self._player.join(timeout=2.0)
        self.server.stop()

    # The robot -------------------------------------------------------------------------------

    def _add_robot(self, pose: RobotPose) -> None:
        from viser.extras import ViserUrdf  # heavy: viser, loaded when the viewer starts

        self.nodes["/robot"] = self.server.scene.add_frame("/robot", show_axes=False)
        self._urdf = ViserUrdf(self.server, load_urdf(self.robot), root_node_name="/robot")
        for mesh in getattr(self._urdf, "_meshes", ()):  # viser keeps the URDF's mesh handles there
            self.nodes[mesh.name] = mesh
        self.show_pose(pose)

    def show_pose(self, pose: RobotPose) -> None:
        """Put the robot at ``pose``."""
        frame = self.nodes["/robot"]
        frame.position, frame.wxyz = np.asarray(pose.base_pos_w), np.asarray(pose.base_wxyz)
        names = self._urdf.get_actuated_joint_names()
        self._urdf.update_cfg(np.array([pose.joints_rad.get(name, 0.0) for name in names]))

    # A patch folder --------------------------------------------------------------------------

    def _draw_patch(self, scene: PatchScene) -> None:
        self.scene, add = scene, self.server.scene
        if scene.terrain is not None:
            self.nodes["/terrain"] = add.add_mesh_simple(
                "/terrain", scene.terrain.vertices, scene.terrain.faces, color=TERRAIN_RGB, flat_shading=True
            )
        rows, columns = scene.cells_w.shape[:2]
        tile = box_mesh(np.zeros(3), (scene.cell_half_size_m, scene.cell_half_size_m, 0.003))
        layer = "cost" if np.asarray(self.folder.patch["feasible"]).any() else "safe"
        cells = add.add_batched_meshes_simple(
            "/cells",
            tile.vertices,
            tile.faces,
            np.tile([1.0, 0.0, 0.0, 0.0], (rows * columns, 1)),
            scene.cells_w.reshape(-1, 3),
            batched_colors=scene.colors[layer].reshape(-1, 3),
            lod="off",
            cast_shadow=False,
        )
        cells.on_click(self._on_cell_click)
        self.nodes["/cells"] = cells
        radius = 0.6 * scene.cell_half_size_m
        self.nodes["/nominal"] = add.add_icosphere(
            "/nominal", radius, NOMINAL_RGB, position=scene.nominal_w + [0, 0, 0.01]
        )
        if scene.selected_w is not None:
            self.nodes["/selected"] = add.add_icosphere(
                "/selected", radius, SELECTED_RGB, position=scene.selected_w + [0, 0, 0.02]
            )
        self._add_robot(scene.pose)
        patch, gui, settings = self.folder.patch, self.server.gui, self.folder.settings
        ground = settings.get("scenario") or settings.get("terrain_file")
        gui.add_markdown(
            f"**{patch['leg']} foothold patch** — {self.robot.name}, {ground}, "
            f"{int(np.sum(patch['safe']))} safe, {int(np.sum(np.asarray(patch['feasible']) & np.asarray(patch['safe'])))} "
            f"safe and feasible of {rows * columns}; white ball: nominal, gold: selected"
        )
        dropdown = gui.add_dropdown("colour cells by", scene.layers, initial_value=layer)
        dropdown.on_update(lambda _: self.show_layer(dropdown.value))
        self._gui["layer"] = dropdown
        self._gui["legend"] = gui.add_markdown(_legend(layer))
        self._gui["cell"] = gui.add_markdown("Click a cell to see its CoM trajectory and forces.")
        slider = gui.add_slider("force sample", 0, 1, 1, 0, disabled=True)
        slider.on_update(lambda _: self._show_forces(int(slider.value)))
        self._gui["sample"] = slider
        shown = gui.add_checkbox("show robot", True)
        shown.on_update(lambda _: setattr(self.nodes["/robot"], "visible", shown.value))
        gui.add_markdown("\n\n".join((f"Robot: {scene.pose_note}.", *scene.notes)))

    def show_layer(self, layer: str) -> None:
        """Colour the cells by ``layer`` (one of the scene's layers)."""
        if layer not in self.scene.colors:
            raise ProblemError("layer", f"must be one of {list(self.scene.layers)}, got {layer!r}")
        self.nodes["/cells"].batched_colors = self.scene.colors[layer].reshape(-1, 3)
        self._gui["legend"].content = _legend(layer)

    def select_cell(self, index) -> CellDetail:
        """Show cell ``index`` (i, j) as a click does: its story, and with a trajectory its CoM curve,
        its forces at the first sample and the robot on it."""
        with self._lock:
            detail = cell_detail(self.folder, self.robot, index)
            self.detail = detail
            self._gui["cell"].content = detail.text
            for name in ("/cell/com", "/cell/forces", "/cell/com_now"):
                if name in self.nodes:
                    self.nodes.pop(name).remove()
            slider = self._gui["sample"]
            if not detail.has_trajectory:
                slider.disabled = True
                return detail
            points = detail.com_w
            self.nodes["/cell/com"] = self.server.scene.add_line_segments(
                "/cell/com", np.stack([points[:-1], points[1:]], axis=1), COM_RGB, thickness=0.008
            )
            slider.max = len(detail.force_t_s) - 1
            slider.disabled = False
            self.show_pose(detail.pose)
            self._show_forces(0)
            slider.value = 0
            return detail

    def _show_forces(self, sample: int) -> None:
        """The clicked cell's forces (arrows from the stance feet) and CoM (a ball) at force sample ``sample``."""
        with self._lock:
            detail = self.detail
            if detail is None or not detail.has_trajectory:
                return
            sample = int(np.clip(sample, 0, len(detail.force_t_s) - 1))
            arrows = detail.force_arrows(sample, force_scale_m_per_n(self.robot))
            scene = self.server.scene
            if len(arrows):  # adding a node of the same name replaces it
                self.nodes["/cell/forces"] = scene.add_arrows(
                    "/cell/forces", arrows, FORCE_RGB, shaft_radius=0.008, head_radius=0.02, head_length=0.04
                )
            t_s = detail.force_t_s[sample]
            com = np.array([np.interp(t_s, detail.com_t_s, detail.com_w[:, k]) for k in range(3)])
            self.nodes["/cell/com_now"] = scene.add_icosphere("/cell/com_now", 0.025, COM_RGB, position=com)

    def _on_cell_click(self, event) -> None:
        scene = self.scene
        rows, columns = scene.cells_w.shape[:2]
        if event.instance_index is not None and 0 <= event.instance_index < rows * columns:
            index = divmod(int(event.instance_index), columns)
        else:
            index = pick_cell(scene.cells_w, scene.cell_half_size_m, event.ray_origin, event.ray_direction)
        if index is not None:
            self.select_cell(index)

    # A simulate folder -----------------------------------------------------------------------

    def _draw_replay(self, frames: ReplayFrames, terrain_mesh, notes: tuple[str, ...]) -> None:
        self.frames, add, gui = frames, self.server.scene, self.server.gui
        if terrain_mesh is not None:
            self.nodes["/terrain"] = add.add_mesh_simple(
                "/terrain", terrain_mesh.vertices, terrain_mesh.faces, color=TERRAIN_RGB, flat_shading=True
            )
        com = np.asarray(self.folder.log["com"], dtype=float)[:: max(1, len(self.folder.log["com"]) // 2000)]
        self.nodes["/com_path"] = add.add_line_segments(
            "/com_path", np.stack([com[:-1], com[1:]], axis=1), COM_RGB, thickness=0.005
        )
        self._add_robot(frames.pose(0, self.robot))
        source = "logged" if frames.logged else "rebuilt from the CoM, base angles and feet (an older log)"
        gui.add_markdown(
            f"**Replay** of {self.folder.path} — {self.robot.name}, {len(frames)} frames at {REPLAY_FPS:.0f} "
            f"per simulated second, {frames.t_s[0]:.2f} to {frames.t_s[-1]:.2f} s (gait time; negative: standing "
            f"and leading in); base and joints {source}. Orange line: the CoM's path."
        )
        for note in notes:
            gui.add_markdown(note)
        step = 1.0 / REPLAY_FPS
        slider = gui.add_slider("time [s]", float(frames.t_s[0]), float(frames.t_s[-1]), step, float(frames.t_s[0]))
        slider.on_update(lambda _: self.show_frame(frames.frame_at(float(slider.value))))
        playing = gui.add_checkbox("play", False)
        speed = gui.add_dropdown("speed", PLAY_SPEEDS, initial_value="1")
        self._gui.update(time=slider, play=playing, speed=speed)
        self._player = threading.Thread(target=self._play, name="footholds-view-replay", daemon=True)
        self._player.start()

    def show_frame(self, frame: int) -> None:
        """Put the robot at replay frame ``frame``."""
        self.show_pose(self.frames.pose(int(np.clip(frame, 0, len(self.frames) - 1)), self.robot))

    def _play(self) -> None:
        """Advance the time slider in real time × the chosen speed while ``play`` is ticked."""
        step = 1.0 / REPLAY_FPS
        last = time.monotonic()
        while not self._stop.wait(step):
            now = time.monotonic()
            if self._gui["play"].value:
                slider = self._gui["time"]
                t = float(slider.value) + (now - last) * float(self._gui["speed"].value)
                slider.value = float(self.frames.t_s[0]) if t > slider.max else t  # loops
            last = now


def start_viewer(folder, host: str = "127.0.0.1", port: int = 8080) -> ViewerSession:
    """Read ``folder`` (a patch or simulate folder), start a viser server on ``host``:``port`` (0: any
    free port) and draw it. The server runs in its own threads until :meth:`ViewerSession.stop`.

    Raises:
        ProblemError: a folder that is neither kind, a malformed file, a port that is busy or out of range.
        MissingViewerDependency: viser or yourdfpy is not installed.
    """
    check_port(host, port)
    content = read_folder(folder)
    robot = folder_robot(content.settings)
    terrain, terrain_note = folder_terrain(content.settings, robot)
    try:
        import viser  # heavy: the web server and its client, only for the viewer
    except ImportError as error:
        raise MissingViewerDependency(f"footholds view needs viser: {INSTALL}") from error
    notes = (terrain_note,) if terrain_note else ()
    if isinstance(content, PatchFolder) and terrain is not None:  # without trajectories.npz: solved here
        content = solve_trajectories(content, robot, terrain)
    if isinstance(content, PatchFolder):
        scene = build_patch_scene(content, robot, terrain, notes)  # seen from the leg's side, the patch in front
        side = -1.0 if content.patch["leg"][0] == "R" else 1.0
        target = 0.4 * scene.pose.base_pos_w + 0.6 * scene.nominal_w
        eye = np.array([-1.1, 1.0 * side, 0.9])
    else:
        frames = replay_frames(content.log, robot)
        target, eye = frames.base_pos_w[0], np.array([-1.5, -2.0, 1.2])
    server = viser.ViserServer(host=host, port=port, verbose=False)
    session = ViewerSession(server, robot, content)
    try:
        server.scene.set_up_direction("+z")
        # No environment map: its image would be fetched by the page (offline: never) and wash the
        # cells' colours out; the default lights alone draw the same on every machine.
        server.scene.configure_environment_map(None)
        server.initial_camera.look_at = tuple(target)
        server.initial_camera.position = tuple(target + eye * robot.leg_length_m / 0.7)  # HyQ's legs: 0.7 m
        if isinstance(content, PatchFolder):
            session._draw_patch(scene)
        else:
            mesh = None if terrain is None else replay_terrain(terrain, content.log, robot)
            session._draw_replay(frames, mesh, notes)
    except BaseException:
        session.stop()
        raise
    return session


def _legend(layer: str) -> str:
    if layer == "cost":
        return "Cost of the feasible cells: purple cheapest → yellow dearest; black infeasible, grey not checked."
    if layer == "feasible":
        return "Dynamically feasible: green yes, red no, grey not checked."
    return f"{layer}: green passes, red fails."
