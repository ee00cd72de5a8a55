"""``footholds bench``: the speed figures of the evaluator, measured in one process, side by side.

Every section runs on the same machine in the same run, on the same problems:

  * convex patch: a 15 x 15 patch (2 cm) of RF landing candidates of the built-in crawl
    transition in the default mode (L_dot tracked, force bound, sampled, degree 8), by the fast
    candidate path (cell by cell on one core: what settled its cells, and the time per cell with
    every cell through the wrench-space QP; and as ``evaluate_patch`` does it, screened, with
    ``workers`` processes allowed, and whether both agree) and by the straightforward path;
  * C-CROC (hpp-bezier-com-traj, when installed) on the same candidates restated in its terms
    (L_dot = 0, no force bound, degree 6, continuous, at rest at the end), next to our fast path
    on exactly those problems, with the agreement of the verdicts; ``footholds.check`` on them as
    a list, one problem per call, and as a list made all different (every core, and one);
  * the paper's stack: the convex QP modelled in CVXPY and solved by ECOS (Clarabel where ECOS
    is absent), rebuilt per solve, and the nonlinear formulation with its NLP rebuilt per solve;
  * our nonlinear path per warm-started candidate and per crawl cycle on the stairs, and the
    convex path on crawl cycles of its own (problems met new, as a planner meets them);
  * the geometric checks of the stairs patch, 15 x 15 and 31 x 31 cells, and planning the
    horizon they are posed on (the reference footholds), apart;
  * one planning step (reference footholds, geometric checks, convex patch with the selected
    foothold re-checked, nonlinear refinement over the affected sub-horizons);
  * how the time grows with the number of candidates and with the horizon length;
  * the peak memory (resident set) of a stairs patch sweep, in a fresh process.

Times are wall-clock medians [ms]; this machine's figures are noisy (2 cores shared). Before the
sections, the modules the library loads at their first need (:data:`LAZY_MODULES`) are imported,
so that no section's figure holds a one-time import (scipy.spatial alone takes ~0.7 s). The
problems are HyQ's (the paper's, and the targets'), or another robot's: its crawl, stairs, patch
and f_max (:func:`footholds.robot.robot_defaults`); the calibration is always HyQ's.
"""

from __future__ import annotations

import importlib
import os
import platform
from collections.abc import Callable

from .. import __version__
from ..io.robots import RobotSource
from ..processes import available_cores
from ..robot import DEFAULT_ROBOT
from .report import format_report, targets
from .sections import (
    advisor,
    calibration,
    closed_loop,
    convex_patch,
    geometry,
    memory,
    nonlinear,
    planning_step,
    scaling,
    stairs_patch,
    versus_ccroc,
    versus_paper_stack,
)

__all__ = ["format_report", "machine", "run", "targets"]


LAZY_MODULES = ("scipy.spatial", "scipy.optimize", "scipy.ndimage", "casadi")
"""Imported before the sections: the library loads them at their first need (the wrench-space
QP's cones, the re-check's NNLS and LP, height-map filters, the nonlinear formulation)."""


def machine() -> dict:
    """The platform, Python, CPU count, the cores this process may run on, CPU model and whether
    it has AVX-512 (PIQP and NumPy load a different build per CPU, with different speed and
    numerics)."""
    model, flags = "", ""
    try:
        with open("/proc/cpuinfo") as cpuinfo:
            for line in cpuinfo:
                if line.startswith("model name") and not model:
                    model = line.split(":", 1)[1].strip()
                elif line.startswith("flags") and not flags:
                    flags = line.split(":", 1)[1]
    except OSError:  # not Linux
        pass
    return {
        "platform": platform.platform(),
        "python": platform.python_version(),
        "cpus": os.cpu_count(),
        "available_cores": available_cores(),
        "cpu": model or platform.processor(),
        "avx512": "avx512f" in flags.split(),
    }


def run(
    quick: bool = False,
    workers: int | None = None,
    progress: Callable[[str], None] | None = None,
    robot: RobotSource | str = DEFAULT_ROBOT,
) -> dict:
    """Every section on ``robot``'s problems (a RobotSource or a name; default HyQ); ``quick``
    uses smaller patches and fewer repeats (about a minute)."""

    workers = workers or min(2, available_cores())
    say = progress or (lambda _: None)
    source = robot if isinstance(robot, RobotSource) else RobotSource(robot)
    robot = source.load()
    cells = 9 if quick else 15
    report = {
        "footholds": __version__,
        "machine": machine(),
        "quick": quick,
        "robot": robot.name,
    }
    sections = [
        ("convex_patch", lambda: convex_patch(robot, cells, workers, 10 if quick else 30)),
        ("ccroc", lambda: versus_ccroc(robot, cells, workers, 1 if quick else 3)),
        ("paper_stack", lambda: versus_paper_stack(robot, 3 if quick else 8)),
        ("nonlinear", lambda: nonlinear(robot, 3 if quick else 8)),
        ("geometry", lambda: geometry(robot, 3 if quick else 10)),
        ("planning_step", lambda: planning_step(robot, workers, 3 if quick else 8)),
        ("advisor", lambda: advisor(robot, 3 if quick else 8)),
        ("stairs_patch", lambda: stairs_patch(robot, workers, nonlinear=not quick)),
        ("scaling", lambda: scaling(robot, quick)),
        ("memory", lambda: memory(workers, source)),
        ("closed_loop", lambda: closed_loop(robot, 2.0 if quick else 4.0)),
    ]
    for module in LAZY_MODULES:
        importlib.import_module(module)
    say("calibration")
    before = calibration()
    for name, section in sections:
        say(name)
        report[name] = section()
    report["calibration"] = {"before": before, "after": calibration()}
    report["targets"] = targets(report)
    return report
