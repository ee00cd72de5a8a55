"""Robots named in files and on the command line: one of :data:`footholds.robot.ROBOTS` by name,
or a URDF file with its foot frames.

A :class:`RobotSource` is the small, picklable description a sweep item or a problem file carries;
:meth:`RobotSource.load` builds the :class:`~footholds.robot.RobotModel` (once per process).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ..errors import ProblemError
from ..legs import LEGS
from ..robot import DEFAULT_ROBOT, ROBOTS, RobotModel, from_urdf, load
from ..validation import choice

FootFrames = tuple[tuple[str, str], ...] | tuple[str, ...]
"""Foot frames as a source keeps them: ((leg, frame), ...) in LEGS order, or four frame names
(put on the legs by position, see :func:`footholds.robot.from_urdf`)."""


@dataclass(frozen=True)
class RobotSource:
    """Where a robot model comes from: a name of :data:`~footholds.robot.ROBOTS`, or a URDF.

    Attributes:
        name: One of ROBOTS; None with ``urdf``.
        urdf: A quadruped's URDF file instead of a name.
        foot_frames: With ``urdf``: the foot frame of each leg (a mapping LF/RF/LH/RH -> frame,
            or four frame names); None: the four body frames whose name ends in "foot".
    """

    name: str | None = DEFAULT_ROBOT
    urdf: Path | None = None
    foot_frames: FootFrames | None = None

    def __post_init__(self):
        if self.urdf is None:
            choice(self.name, "robot", tuple(ROBOTS))
            if self.foot_frames is not None:
                raise ProblemError("foot_frames", "applies to a URDF robot only")
            return
        if self.name is not None:
            raise ProblemError("robot", "give a robot name or a URDF, not both")
        object.__setattr__(self, "urdf", Path(self.urdf))
        object.__setattr__(self, "foot_frames", _foot_frames(self.foot_frames))

    @property
    def label(self) -> str:
        """The robot's name, or the URDF file's stem."""
        return self.name if self.urdf is None else self.urdf.stem

    @property
    def is_default(self) -> bool:
        """The paper's robot (HyQ), the one used wherever none is named."""
        return self.urdf is None and self.name == DEFAULT_ROBOT

    def load(self) -> RobotModel:
        """The robot model (built once per process and source).

        Raises:
            RobotModelError: the URDF cannot be read as a quadruped, or a dependency is missing.
        """
        if self.urdf is None:
            return load(self.name)
        return _urdf_model(str(self.urdf.resolve()), self.foot_frames)

    def for_problems(self) -> str | RobotModel:
        """The ``robot`` of :func:`~footholds.io.load_problems`: a name (its model is loaded only
        for a problem without mass or inertia), or the URDF's model."""
        return self.name if self.urdf is None else self.load()

    def to_dict(self) -> dict:
        """The source as JSON: ``{"robot": name}``, or ``{"robot": null, "urdf": path, "foot_frames": ...}``."""
        if self.urdf is None:
            return {"robot": self.name}
        return {"robot": None, "urdf": str(self.urdf), "foot_frames": _as_argument(self.foot_frames)}

    @classmethod
    def from_dict(cls, data: Mapping) -> RobotSource:
        """The inverse of :meth:`to_dict`."""
        if data.get("urdf") is None:
            return cls(data.get("robot", DEFAULT_ROBOT))
        return cls(None, data["urdf"], data.get("foot_frames"))


def parse_foot_frames(text: str) -> FootFrames:
    """``LF=a,RF=b,LH=c,RH=d`` (each leg once), or ``a,b,c,d`` (four frames put on the legs by
    position), as :attr:`RobotSource.foot_frames`.

    Raises:
        ProblemError: (field "foot_frames") any other form.
    """
    entries = [entry.strip() for entry in text.split(",")]
    if len(entries) != len(LEGS) or not all(entries):
        raise ProblemError(
            "foot_frames", f"must be four comma-separated entries, LF=frame,RF=frame,LH=frame,RH=frame, got {text!r}"
        )
    if not any("=" in entry for entry in entries):
        return tuple(entries)
    pairs = [tuple(part.strip() for part in entry.split("=", 1)) for entry in entries]
    if not all(len(pair) == 2 and all(pair) for pair in pairs):
        raise ProblemError("foot_frames", f"write every entry as LEG=frame (or none of them), got {text!r}")
    return _foot_frames(dict(pairs))


def _foot_frames(frames) -> FootFrames | None:
    """Foot frames in the form a source keeps (hashable, legs in LEGS order)."""
    if frames is None:
        return None
    if isinstance(frames, Mapping):
        unknown = sorted(set(frames) - set(LEGS))
        missing = [leg for leg in LEGS if leg not in frames]
        if unknown or missing:
            problem = f"unknown legs {unknown}" if unknown else f"no frame for {missing}"
            raise ProblemError("foot_frames", f"must give a frame for each of {list(LEGS)}: {problem}")
        pairs = tuple((leg, str(frames[leg])) for leg in LEGS)
        if len({frame for _, frame in pairs}) != len(LEGS):
            raise ProblemError("foot_frames", f"must name four different frames, got {dict(pairs)}")
        return pairs
    if isinstance(frames, str) or len(frames) != len(LEGS):
        raise ProblemError("foot_frames", f"must map each of {list(LEGS)} to a frame, or list four frames")
    if all(isinstance(f, (tuple, list)) and len(f) == 2 for f in frames):
        return _foot_frames(dict(frames))
    return tuple(str(frame) for frame in frames)


def _as_argument(frames: FootFrames | None) -> dict | list | None:
    """Foot frames as from_urdf and JSON take them: a dict per leg, a list of four, or None."""
    if frames is None:
        return None
    return dict(frames) if isinstance(frames[0], tuple) else list(frames)


@functools.lru_cache(maxsize=8)
def _urdf_model(path: str, foot_frames: FootFrames | None) -> RobotModel:
    return from_urdf(path, foot_frames=_as_argument(foot_frames))
