"""A patch folder's scene as data: the terrain, the cells and their colours per layer, the robot at
touch-down, and what clicking a cell shows (its CoM trajectory and contact forces).

Where the robot stands: with trajectories.npz, at the leg's touch-down (``touch_down_time_s``),
on the planned reference — the CoM of the selected cell's solved trajectory at that time (the
nominal cell's if none is selected), the base at the planned ZYX angles (zero roll, the way-points'
pitch, the commanded heading), the three other feet on their planned footholds and the leg on
the selected cell, the joints from the legs' inverse kinematics. Clicking a cell with a trajectory
moves the robot to that cell's own CoM at touch-down, its leg on the cell. Without
trajectories.npz (an older folder), the planned pose is not in the folder: the robot stands in its
standing posture at ``settings.start_base_xy``, where the planning started, not at touch-down.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ...feasibility.model.dynamics import GRAVITY_MPS2
from ...legs import LEGS
from ...robot import RobotModel
from ...terrain import Terrain
from .colors import cell_colors, cell_layers
from .folders import PatchFolder
from .mesh import TriangleMesh, terrain_mesh
from .pose import RobotPose, pose_on_feet, standing_pose

CELL_FILL = 0.85
"""A cell's square covers this fraction of the cell's side: the gaps show the grid."""
CELL_THICKNESS_M = 0.006
"""Height [m] of the cell tiles above the ground (so that they are not hidden in it)."""


@dataclass(frozen=True, eq=False)
class PatchScene:
    """What the viewer draws for a patch folder.

    Attributes:
        terrain: The ground's triangles, None without a terrain.
        cells_w: (rows, columns, 3) cell centres on the ground [m].
        cell_half_size_m: Half the side of a cell's tile [m].
        colors: Per layer (:func:`~footholds.viz.web.colors.cell_layers`), (rows, columns, 3) uint8.
        nominal_w, selected_w: The nominal and the selected foothold [m] (None: none selected).
        pose: The robot at touch-down (see the module docstring).
        pose_note: How ``pose`` was obtained, for the viewer's panel.
        notes: What the folder lacks (trajectories, terrain), for the viewer's panel.
    """

    terrain: TriangleMesh | None
    cells_w: np.ndarray
    cell_half_size_m: float
    colors: Mapping[str, np.ndarray]
    nominal_w: np.ndarray
    selected_w: np.ndarray | None
    pose: RobotPose
    pose_note: str
    notes: tuple[str, ...]

    @property
    def layers(self) -> tuple[str, ...]:
        return tuple(self.colors)


@dataclass(frozen=True, eq=False)
class CellDetail:
    """What a click on cell ``index`` shows.

    Attributes:
        index: (i, j), row along x, column along y.
        text: Markdown lines: where the cell is, each check's verdict, its cost, its reasons.
        com_t_s, com_w: Its CoM trajectory [s], [m] ((T,), (T, 3)); None without one.
        force_t_s: The force sample times [s] (S,); None without a trajectory.
        forces_w, contacts_w: (S, 4, 3) forces [N] and contact points [m], NaN in swing.
        pose: The robot at touch-down on this cell, None without a trajectory.
    """

    index: tuple[int, int]
    text: str
    com_t_s: np.ndarray | None = None
    com_w: np.ndarray | None = None
    force_t_s: np.ndarray | None = None
    forces_w: np.ndarray | None = None
    contacts_w: np.ndarray | None = None
    pose: RobotPose | None = None

    @property
    def has_trajectory(self) -> bool:
        return self.com_w is not None

    def force_arrows(self, sample: int, scale_m_per_n: float) -> np.ndarray:
        """(k, 2, 3) arrows (start, end) [m] of the k stance feet's forces at force sample ``sample``:
        from the contact point along the force, ``scale_m_per_n`` [m/N] long per newton."""
        if self.forces_w is None:
            return np.zeros((0, 2, 3))
        forces, points = self.forces_w[sample], self.contacts_w[sample]
        stance = np.all(np.isfinite(forces), axis=-1)
        return np.stack([points[stance], points[stance] + scale_m_per_n * forces[stance]], axis=1)


def build_patch_scene(folder: PatchFolder, robot: RobotModel, terrain: Terrain | None, notes=()) -> PatchScene:
    """The scene of a patch folder (see the module docstring for the robot's pose)."""
    patch = folder.patch
    cells = np.asarray(patch["cells"], dtype=float)
    resolution = float(patch["settings"].get("resolution_m") or _spacing(cells))
    nominal = np.asarray(patch["nominal"], dtype=float)
    selected = None if patch["selected"] is None else np.asarray(patch["selected"]["position"], dtype=float)
    lifted = cells + [0.0, 0.0, CELL_THICKNESS_M]
    mesh = None if terrain is None else terrain_mesh(terrain, *_region(robot, nominal, folder))
    pose, pose_note = _touch_down_pose(folder, robot, terrain)
    notes = tuple(notes) + ((folder.note,) if folder.note else ())
    colors = {layer: cell_colors(patch, layer) for layer in cell_layers(patch)}
    return PatchScene(mesh, lifted, 0.5 * CELL_FILL * resolution, colors, nominal, selected, pose, pose_note, notes)


def cell_detail(folder: PatchFolder, robot: RobotModel, index) -> CellDetail:
    """What clicking cell ``index`` (i, j) shows: its story (as ``footholds explain``, shortened)
    and, where trajectories.npz has one, its CoM trajectory, forces and the robot on it."""
    patch, (i, j) = folder.patch, (int(index[0]), int(index[1]))
    at = np.asarray(patch["cells"][i][j], dtype=float)
    verdicts = ", ".join(f"{name} {'ok' if mask[i][j] else '**fails**'}" for name, mask in patch["masks"].items())
    if not patch["evaluated"][i][j]:
        dynamic = "not checked"
    elif patch["feasible"][i][j]:
        dynamic = f"feasible, cost {patch['cost'][i][j]:.4g}"
    else:
        dynamic = "**infeasible**"
    reasons = patch.get("reasons")
    lines = [
        f"**{patch['leg']} cell ({i}, {j})** at ({at[0]:.3f}, {at[1]:.3f}, {at[2]:.3f}) m, "
        f"{100 * np.linalg.norm(at[:2] - np.asarray(patch['nominal'])[:2]):.1f} cm from the nominal foothold",
        f"- geometric: {verdicts}: {'safe' if patch['safe'][i][j] else 'unsafe'}",
        f"- dynamic: {dynamic}",
    ]
    if reasons is not None:
        lines.append(f"- reasons: {'' if reasons[i][j] else 'none'}")
        lines += [f"  - {reason}" for reason in reasons[i][j]]
    trajectories = folder.trajectories
    row = None if trajectories is None else trajectories.find((i, j))
    if row is None:
        if trajectories is None:
            lines.append(f"- no trajectory: {folder.note}")
        elif patch["feasible"][i][j]:
            lines.append("- no trajectory: the full solve did not reproduce this cell's feasible verdict")
        else:
            lines.append("- no trajectory: only feasible cells have one")
        return CellDetail((i, j), "\n".join(lines))
    t = trajectories
    forces = t.forces_w[row]
    peak = np.nanmax(forces[..., 2]) if np.isfinite(forces).any() else float("nan")
    lines.append(
        f"- CoM trajectory {t.com_t_s[0]:.2f}–{t.com_t_s[-1]:.2f} s (orange line), forces at {len(t.force_t_s)} "
        f"samples (arrows; peak normal force {peak:.0f} N); slide *force sample* to move along it"
    )
    pose = pose_on_feet(robot, t.com_at(row, float(patch["touch_down_time_s"])), t.pose_rpy, _feet_on(t, (i, j), at))
    return CellDetail((i, j), "\n".join(lines), t.com_t_s, t.com_w[row], t.force_t_s, forces, t.contacts_w[row], pose)


def force_scale_m_per_n(robot: RobotModel) -> float:
    """Arrow length per newton [m/N]: the robot's weight on one foot draws as about a third of its leg."""
    return robot.leg_length_m / 3.0 / (robot.mass_kg * GRAVITY_MPS2 / len(LEGS))


def _feet_on(trajectories, index, cell_w: np.ndarray) -> np.ndarray:
    """The planned contact points at touch-down, the patch's leg on the cell ``cell_w``."""
    feet = np.array(trajectories.pose_feet_w, dtype=float)
    feet[LEGS.index(trajectories.leg)] = cell_w
    return feet


def _touch_down_pose(folder: PatchFolder, robot: RobotModel, terrain: Terrain | None) -> tuple[RobotPose, str]:
    patch, t = folder.patch, folder.trajectories
    if t is not None and len(t.indices):
        chosen = patch["selected"]["index"] if patch["selected"] is not None else None
        row = None if chosen is None else t.find(chosen)
        if row is None:  # no selection with a trajectory: the cell nearest the nominal foothold
            cells = np.asarray(patch["cells"], dtype=float)[t.indices[:, 0], t.indices[:, 1]]
            row = int(np.argmin(np.linalg.norm(cells[:, :2] - np.asarray(patch["nominal"])[:2], axis=1)))
        index = tuple(int(v) for v in t.indices[row])
        cell = np.asarray(patch["cells"][index[0]][index[1]], dtype=float)
        pose = pose_on_feet(
            robot, t.com_at(row, float(patch["touch_down_time_s"])), t.pose_rpy, _feet_on(t, index, cell)
        )
        return pose, f"at touch-down (t = {patch['touch_down_time_s']:.2f} s) on cell {index}: the planned reference"
    xy = patch["settings"].get("start_base_xy") or patch["nominal"][:2]
    ground = 0.0 if terrain is None else float(terrain.height(xy[0], xy[1]))
    note = "standing at the start of the plan (settings.start_base_xy): this folder has no trajectories.npz"
    return standing_pose(robot, xy, ground), note


def _region(robot: RobotModel, nominal_w: np.ndarray, folder: PatchFolder):
    """The ground drawn: about two body lengths around the patch and the robot."""
    start = np.asarray(folder.patch["settings"].get("start_base_xy") or nominal_w[:2], dtype=float)
    reach = 1.2 * robot.leg_length_m + 0.5
    x = (min(start[0], nominal_w[0]) - reach, max(start[0], nominal_w[0]) + reach)
    y = (min(start[1], nominal_w[1]) - reach, max(start[1], nominal_w[1]) + reach)
    return x, y


def _spacing(cells: np.ndarray) -> float:
    """The cells' spacing [m] when the settings do not say (a one-cell patch: 2 cm)."""
    if cells.shape[0] > 1:
        return float(np.linalg.norm(cells[1, 0, :2] - cells[0, 0, :2]))
    return 0.02
