"""``footholds explain``: one cell's story from a ``footholds patch`` folder."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..errors import ProblemError
from ..io.patch import missing_patch_keys
from ..io.problems import read_json
from ..selection.pipeline import cell_reasons
from .common import EXIT_OK


def add_explain(sub) -> None:
    parser = sub.add_parser(
        "explain",
        help="tell one cell's story from a footholds patch folder: where it is, each check's verdict and why",
        description="Read DIR/patch.json (written by footholds patch) and print cell I J: its position and "
        "distance from the nominal foothold, its terrain normal and friction, each geometric criterion, the "
        "dynamic verdict and cost, the reasons it is not a foothold, and whether it was selected.",
    )
    parser.add_argument("folder", metavar="DIR", help="a footholds patch output folder (holding patch.json)")
    parser.add_argument(
        "--cell",
        nargs=2,
        type=int,
        required=True,
        metavar=("I", "J"),
        help="the cell's indices: row I along x, column J along y (as in patch.json)",
    )


def run_explain(args: argparse.Namespace) -> int:
    path = Path(args.folder) / "patch.json"
    if not Path(args.folder).is_dir():
        raise ProblemError("DIR", f"{args.folder!r} is not a folder (give a footholds patch --out folder)")
    if not path.is_file():
        raise ProblemError("DIR", f"{str(path)!r} not found: give a folder written by footholds patch")
    patch = read_json(path)
    if missing := missing_patch_keys(patch):
        raise ProblemError(str(path), f"is not a patch.json: it lacks {missing}")
    print("\n".join(cell_story(patch, tuple(args.cell), str(path))))
    return EXIT_OK


def cell_story(patch: dict, cell: tuple[int, int], source: str = "patch.json") -> list[str]:
    """The lines ``footholds explain`` prints for ``cell`` (row, column) of ``patch`` (the
    patch.json contract)."""
    cells = np.asarray(patch["cells"], dtype=float)
    rows, columns = cells.shape[:2]
    i, j = cell
    if not (0 <= i < rows and 0 <= j < columns):
        raise ProblemError("--cell", f"({i}, {j}) is outside the patch: I in 0..{rows - 1}, J in 0..{columns - 1}")
    at = cells[i, j]
    nominal = np.asarray(patch["nominal"], dtype=float)
    lines = [
        f"{patch['leg']} cell ({i}, {j}) of {source}: at ({at[0]:.3f}, {at[1]:.3f}, {at[2]:.3f}) m, "
        f"{100 * np.linalg.norm(at[:2] - nominal[:2]):.1f} cm from the nominal foothold",
    ]
    if patch.get("normals") is not None:
        n = patch["normals"][i][j]
        lines.append(f"  terrain normal ({n[0]:.3f}, {n[1]:.3f}, {n[2]:.3f})")
    frictions = patch.get("frictions")
    if frictions is not None and frictions[i][j] is not None:
        lines.append(f"  friction pyramid coefficient {frictions[i][j]:.3f} (the terrain's layer)")
    verdicts = [f"{name} {'ok' if mask[i][j] else 'FAILS'}" for name, mask in patch["masks"].items()]
    lines.append(f"  geometric: {', '.join(verdicts)}: {'safe' if patch['safe'][i][j] else 'unsafe'}")
    if not patch["evaluated"][i][j]:
        lines.append("  dynamic: not checked")
    elif patch["feasible"][i][j]:
        lines.append(f"  dynamic: feasible, cost {patch['cost'][i][j]:.4g}")
    else:
        lines.append("  dynamic: infeasible")
    if "reasons" in patch:
        reasons = patch["reasons"][i][j]
    else:  # an older patch.json: from its masks and verdicts
        failed = [name for name, mask in patch["masks"].items() if not mask[i][j]]
        reasons = cell_reasons(failed, bool(patch["evaluated"][i][j] and not patch["feasible"][i][j]))
    lines.append("  reasons: none" if not reasons else "  reasons:")
    lines += [f"    - {reason}" for reason in reasons]
    lines += certificate_lines(patch, cell)
    selected = patch["selected"]
    if selected is None:
        lines.append("  selected: no cell of the patch was selected")
    elif tuple(selected["index"]) == (i, j):
        lines.append(f"  selected: this cell{' (verified)' if selected.get('verified') else ''}")
    else:
        lines.append(f"  selected: cell {tuple(selected['index'])}, not this one")
    return lines


CERTIFICATE_LINES = 6
"""How many of a certificate's constraints ``footholds explain`` lists (the heaviest)."""


def certificate_lines(patch: dict, cell: tuple[int, int]) -> list[str]:
    """The cell's infeasibility certificate from patch.json's ``infeasibility`` (absent in files
    written with --no-certificates or before it existed): its heaviest constraints."""
    entry = next((e for e in patch.get("infeasibility") or () if tuple(e["index"]) == cell), None)
    if entry is None:
        return []
    if not entry["certificate"]:
        return [f"  sub-horizon {entry['subhorizon']}: {entry['status']}, no certificate"]
    named = entry["certificate"]
    lines = [f"  certificate of sub-horizon {entry['subhorizon']} (Farkas, re-checked): {len(named)} constraints"]
    for c in named[:CERTIFICATE_LINES]:
        when = "" if c["time_s"] is None else f" at {c['time_s']:.2f} s"
        lines.append(
            f"    {100 * c['weight']:5.1f}%  phase {c['phase'] + 1}, node {c['node']}{when}: {c['family']}"
            + ("" if c["leg"] is None else f" of {c['leg']}")
        )
    if len(named) > CERTIFICATE_LINES:
        lines.append(f"    ... and {len(named) - CERTIFICATE_LINES} more in patch.json")
    return lines
