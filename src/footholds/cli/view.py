"""``footholds view``: a patch or simulate folder in the browser (docs/viewer.md)."""

from __future__ import annotations

import argparse
import sys
import threading

from ..viz.web.server import start_viewer
from .common import EXIT_OK


def add_view(sub) -> None:
    parser = sub.add_parser(
        "view",
        help="show a patch folder (terrain, robot, cells; click a cell for its CoM trajectory and forces) or "
        "replay a simulate folder in the browser",
        description="Serve a 3D viewer (viser) of DIR on http://HOST:PORT until Ctrl-C. A footholds patch folder: "
        "the terrain, the robot at touch-down, the cells coloured by a mask, safe, feasible or the cost (a "
        "dropdown); clicking a cell shows its CoM trajectory and contact forces (from DIR/trajectories.npz, or solved at "
        "start from patch.json's settings when the folder has none). A "
        "footholds simulate folder: the robot's base and joints replayed from DIR/log.npz over the terrain, with a "
        'time slider and a play button. Needs pip install "footholds[view]". On a remote machine, forward the '
        "port: ssh -L PORT:localhost:PORT HOST.",
    )
    parser.add_argument("folder", metavar="DIR", help="a footholds patch --out or footholds simulate --out folder")
    parser.add_argument(
        "--port", type=int, default=8080, metavar="P", help="TCP port to serve on (default 8080; 0: any free port)"
    )
    parser.add_argument(
        "--host",
        default="127.0.0.1",
        metavar="HOST",
        help="address to listen on (default 127.0.0.1, this machine only; 0.0.0.0: every interface)",
    )


def run_view(args: argparse.Namespace, stop: threading.Event | None = None) -> int:
    """Serve the viewer until Ctrl-C (or until ``stop`` is set: for tests)."""
    session = start_viewer(args.folder, host=args.host, port=args.port)
    what = "patch" if session.scene is not None else "replay"
    print(f"footholds view: {what} of {args.folder} on {session.url} (Ctrl-C to stop)", flush=True)
    try:
        (stop or threading.Event()).wait()
    except KeyboardInterrupt:  # the way to end a viewer: not an error
        print("footholds view: stopped", file=sys.stderr)
    finally:
        session.stop()
    return EXIT_OK
