"""The JSON problem and result formats (the public contract) and safe file writing.

A problem file holds one JSON object or a list of them; see docs/file-formats.md for every
field. Each object becomes a :class:`~footholds.feasibility.problem.TransitionProblem`. Errors are
:class:`~footholds.errors.ProblemError` naming the field path, e.g. ``[2].phases[0].duration``.

A problem may name its robot (``"robot": "go2"``, one of :data:`footholds.robot.ROBOTS`); its mass
and inertia then default to that robot's URDF. A problem that names none is the reader's
``robot`` (HyQ unless told otherwise).
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path

from ..errors import ProblemError, RobotModelError
from ..feasibility.problem import BoundaryState, Phase, TransitionProblem
from ..robot import DEFAULT_ROBOT, ROBOTS, RobotModel, load
from ..validation import choice, field_prefix

PROBLEM_KEYS = {
    "name",
    "robot",
    "mass",
    "inertia",
    "friction",
    "max_normal_force",
    "phases",
    "initial",
    "final",
    "boundary",
    "angular",
    "angular_bound",
    "constraints",
    "samples_per_phase",
    "waypoints",
    "subhorizon_phases",
}
REQUIRED_KEYS = ("friction", "phases", "initial", "final")
PHASE_KEYS = {"duration", "contacts", "normals", "frictions"}
STATE_KEYS = {"com", "com_vel", "com_acc", "com_jerk", "orientation", "orientation_rate"}
RobotArgument = str | RobotModel | None
"""The robot of problems that name none: a name of ROBOTS, a model, or None (HyQ)."""


def _check_keys(data, allowed: set[str], required=(), what: str = "") -> None:
    if not isinstance(data, Mapping):
        raise ProblemError("", f"{what or 'value'} must be a JSON object, got {type(data).__name__}")
    for key in data:
        if key not in allowed:
            raise ProblemError(str(key), f"unknown field; allowed fields are {sorted(allowed)}")
    for key in required:
        if key not in data:
            raise ProblemError(key, "is required")


def _state_from_dict(data) -> BoundaryState:
    _check_keys(data, STATE_KEYS, ("com",), "a boundary state")
    return BoundaryState(**{key: data[key] for key in data})


def _phase_from_dict(data) -> Phase:
    _check_keys(data, PHASE_KEYS, ("duration", "contacts"), "a phase")
    for key in ("contacts", "normals"):
        if key in data and not isinstance(data[key], Mapping):
            raise ProblemError(key, 'must map foot names to [x, y, z], e.g. {"LF": [0.37, 0.32, 0.0]}')
    if "frictions" in data and not isinstance(data["frictions"], Mapping):
        raise ProblemError("frictions", 'must map foot names to friction coefficients, e.g. {"LF": 0.3}')
    return Phase(data["duration"], data["contacts"], data.get("normals", {}), data.get("frictions", {}))


def _robot_mass_inertia(data: Mapping, robot: RobotArgument):
    """The robot's name, mass and inertia: the explicit overrides, else the robot's model.

    The robot is the one the problem names, else ``robot``; a name must be one of ROBOTS or the
    name of the ``robot`` model given. A model is loaded only for a missing mass or inertia.
    """
    if isinstance(robot, RobotModel):
        default, known = robot.name, tuple(dict.fromkeys((*ROBOTS, robot.name)))
    else:
        default = choice(DEFAULT_ROBOT if robot is None else robot, "robot", tuple(ROBOTS))
        known = tuple(ROBOTS)
    name = data.get("robot", default)
    if not isinstance(name, str) or name not in known:
        allowed = ", ".join(f'"{robot}"' for robot in known)
        raise ProblemError(
            "robot",
            f"must be one of {allowed}, got {name!r}; a robot read from a URDF names its problems: read them with "
            "that robot (footholds check --urdf PATH, or load_problems(..., robot=model))",
        )
    mass, inertia = data.get("mass"), data.get("inertia")
    if mass is None or inertia is None:
        model = robot if isinstance(robot, RobotModel) and name == robot.name else _model(name)
        mass = model.mass_kg if mass is None else mass
        inertia = model.inertia_body if inertia is None else inertia
    return name, mass, inertia


def _model(name: str) -> RobotModel:
    try:
        return load(name)
    except RobotModelError as error:
        raise ProblemError("robot", str(error)) from None


def problem_from_dict(data, robot: RobotArgument = None) -> TransitionProblem:
    """Validate a JSON-like mapping and build the problem it describes.

    ``robot``: the robot of a problem that names none (a name of ROBOTS or a RobotModel; default
    HyQ). A problem naming a model's own name uses that model.
    """
    _check_keys(data, PROBLEM_KEYS, REQUIRED_KEYS, "a problem")
    phases = data["phases"]
    if not isinstance(phases, list) or not phases:
        raise ProblemError("phases", "must be a non-empty list of phases")
    parsed = []
    for i, phase in enumerate(phases):
        with field_prefix(f"phases[{i}]"):
            parsed.append(_phase_from_dict(phase))
    states = {}
    for end in ("initial", "final"):
        with field_prefix(end):
            states[end] = _state_from_dict(data[end])
    waypoints = data.get("waypoints", [])
    if not isinstance(waypoints, list):
        raise ProblemError("waypoints", "must be a list of states, one per junction between sub-horizons")
    parsed_waypoints = []
    for i, state in enumerate(waypoints):
        with field_prefix(f"waypoints[{i}]"):
            parsed_waypoints.append(_state_from_dict(state))
    robot, mass, inertia = _robot_mass_inertia(data, robot)
    optional = {
        "max_normal_force_n": data.get("max_normal_force"),
        "angular_bound_nm": data.get("angular_bound"),
        "name": data.get("name"),
        "waypoints": tuple(parsed_waypoints),
        "subhorizon_phases": data.get("subhorizon_phases"),
    }
    for key, attr in (
        ("boundary", "boundary"),
        ("angular", "angular"),
        ("constraints", "constraints"),
        ("samples_per_phase", "samples_per_phase"),
    ):
        if key in data:
            optional[attr] = data[key]
    return TransitionProblem(
        phases=tuple(parsed),
        initial=states["initial"],
        final=states["final"],
        mass_kg=mass,
        inertia_body=inertia,
        friction=data["friction"],
        robot=robot,
        **optional,
    )


def problem_to_dict(problem: TransitionProblem) -> dict:
    """The JSON form of a problem (mass and inertia written explicitly)."""

    def state(s: BoundaryState) -> dict:
        return {key: getattr(s, key).tolist() for key in sorted(STATE_KEYS)}

    def phase(p) -> dict:
        out = {
            "duration": p.duration_s,
            "contacts": {leg: v.tolist() for leg, v in p.contacts.items()},
            "normals": {leg: v.tolist() for leg, v in p.normals.items()},
        }
        if p.frictions:  # written only where a contact has its own
            out["frictions"] = dict(p.frictions)
        return out

    out = {
        "robot": problem.robot,
        "mass": problem.mass_kg,
        "inertia": problem.inertia_body.tolist(),
        "friction": problem.friction,
        "max_normal_force": problem.max_normal_force_n,
        "phases": [phase(p) for p in problem.phases],
        "initial": state(problem.initial),
        "final": state(problem.final),
        "boundary": list(problem.boundary),
        "angular": problem.angular,
        "constraints": problem.constraints,
        "samples_per_phase": problem.samples_per_phase,
    }
    if problem.angular_bound_nm is not None:
        out["angular_bound"] = problem.angular_bound_nm
    if problem.name is not None:
        out["name"] = problem.name
    if problem.n_subhorizons > 1:
        out["waypoints"] = [state(w) for w in problem.waypoints]
        out["subhorizon_phases"] = list(problem.subhorizon_phases)
    return out


def read_json(path) -> object:
    """Parse a JSON file; any failure is a ProblemError naming the file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ProblemError(str(path), "file not found") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ProblemError(str(path), f"cannot read the file: {error}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        raise ProblemError(
            str(path), f"not valid JSON: {error.msg} at line {error.lineno} column {error.colno}"
        ) from None
    except RecursionError:
        raise ProblemError(str(path), "JSON nested too deeply") from None


def load_problems(source, robot: RobotArgument = None) -> list[TransitionProblem]:
    """Problems from a file path, a mapping, a TransitionProblem or a list of those.

    Always returns a list (one entry for a single object). Field paths in errors start with
    ``[i]`` when the source is a list. ``robot``: as for :func:`problem_from_dict`.
    """
    if isinstance(source, (str, os.PathLike)):
        source = read_json(source)
    return problems_from_data(source, robot)


def problems_from_data(data, robot: RobotArgument = None) -> list[TransitionProblem]:
    """Problems from parsed JSON (an object or a list of objects) or TransitionProblems;
    ``robot``: as for :func:`problem_from_dict`."""
    single = not isinstance(data, list)
    items = [data] if single else data
    if not items:
        raise ProblemError("", "the list of problems is empty")
    problems = []
    for i, item in enumerate(items):
        if isinstance(item, TransitionProblem):
            problems.append(item)
            continue
        if not isinstance(item, Mapping):
            where = "" if single else f"[{i}]"
            raise ProblemError(where, f"a problem must be a JSON object, got {type(item).__name__}")
        with field_prefix("" if single else f"[{i}]"):
            problems.append(problem_from_dict(item, robot))
    return problems
