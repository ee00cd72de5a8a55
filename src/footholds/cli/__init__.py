"""The ``footholds`` command line: ``check``, ``plan``, ``patch``, ``sweep``, ``bench``, ``simulate``,
``reproduce``, ``experiment``, ``explain``, ``view`` and ``example``, one module per group of subcommands.

Exit codes: 0 done (an infeasible verdict is a valid answer), 2 bad input (the message names
the field and what is allowed), 1 an internal error; ``sweep --strict`` exits 3 when items of
the sweep failed. Output files are written atomically.
"""

from __future__ import annotations

import argparse
import os
import sys

from .. import __version__
from ..errors import FootholdsError, ProblemError, SolverNotFound
from .bench import add_bench, run_bench
from .common import EXIT_INTERNAL, EXIT_OK, EXIT_USAGE, SCENARIO_NAMES
from .experiment import add_experiment, run_experiment_command
from .explain import add_explain, run_explain
from .patch import add_patch, run_patch
from .problems import add_check, add_example, add_plan, run_check, run_example, run_plan
from .simulate import add_reproduce, add_simulate, run_reproduce, run_simulate
from .sweep import add_sweep, run_sweep
from .view import add_view, run_view

__all__ = ["EXIT_INTERNAL", "EXIT_OK", "EXIT_USAGE", "SCENARIO_NAMES", "main"]

_COMMANDS = {
    "check": (add_check, run_check),
    "plan": (add_plan, run_plan),
    "patch": (add_patch, run_patch),
    "sweep": (add_sweep, run_sweep),
    "bench": (add_bench, run_bench),
    "simulate": (add_simulate, run_simulate),
    "reproduce": (add_reproduce, run_reproduce),
    "experiment": (add_experiment, run_experiment_command),
    "explain": (add_explain, run_explain),
    "view": (add_view, run_view),
    "example": (add_example, run_example),
}
"""Each subcommand: the function adding its parser, the one running it."""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="footholds",
        description="Dynamic foothold evaluation for quadruped robots (Clemente et al., ICRA 2022).",
    )
    parser.add_argument("--version", action="version", version=f"footholds {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add, _ in _COMMANDS.values():
        add(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return _COMMANDS[args.command][1](args)
    except (ProblemError, SolverNotFound) as error:
        print(f"footholds: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except FootholdsError as error:
        print(f"footholds: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("footholds: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of our output went away (e.g. `| head`): not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except Exception as error:
        print(f"footholds: internal error (please report it): {type(error).__name__}: {error}", file=sys.stderr)
        return EXIT_INTERNAL
