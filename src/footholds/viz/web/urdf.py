"""The robot's URDF with its visual meshes, for viser's :class:`viser.extras.ViserUrdf`.

The URDF is the one the robot model was read from (``RobotModel.urdf_path``: for the robots of
example-robot-data, :func:`footholds.robot.catalog.robot_files`). Its meshes are named
``package://<package>/<path>``; like the robot model's own reader (pinocchio's package
directories), a ``package://`` name resolves against the URDF's folder and each folder above it.
"""

from __future__ import annotations

from pathlib import Path

from ...errors import FootholdsError, ProblemError
from ...robot import RobotModel

INSTALL = 'pip install "footholds[view]"'


class MissingViewerDependency(FootholdsError):
    """viser (or the URDF reader it uses, yourdfpy) is not installed; the message says what to install."""


def resolve_mesh(urdf_path, filename: str) -> str:
    """The file a mesh name of the URDF at ``urdf_path`` stands for: ``package://a/b`` is ``a/b``
    under the URDF's folder or the first folder above it that holds it; a relative name is
    relative to the URDF's folder; ``file://`` and absolute names as they are."""
    folder = Path(urdf_path).resolve().parent
    if filename.startswith("file://"):
        return filename[len("file://") :]
    if filename.startswith("package://"):
        relative = filename[len("package://") :]
        for parent in (folder, *folder.parents):
            if (parent / relative).exists():
                return str(parent / relative)
        return str(folder / relative)
    return filename if Path(filename).is_absolute() else str(folder / filename)


def load_urdf(robot: RobotModel):
    """The robot's URDF as a ``yourdfpy.URDF`` with its visual meshes loaded.

    Raises:
        MissingViewerDependency: yourdfpy is not installed.
        ProblemError: the robot was not read from a URDF, or the URDF cannot be read.
    """
    if robot.urdf_path is None:
        raise ProblemError("robot", f"robot {robot.name!r} has no URDF to draw; load it with footholds.robot.load")
    try:
        import yourdfpy  # heavy (trimesh, lxml): only the viewer needs it
    except ImportError as error:
        raise MissingViewerDependency(f"footholds view needs viser and yourdfpy: {INSTALL}") from error
    path = robot.urdf_path
    try:
        return yourdfpy.URDF.load(
            path, filename_handler=lambda fname: resolve_mesh(path, fname), build_scene_graph=True, load_meshes=True
        )
    except (OSError, ValueError) as error:
        raise ProblemError("robot", f"cannot read the URDF {path!r} with its meshes: {error}") from None
