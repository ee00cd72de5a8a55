"""``footholds view``: its help, and the bad inputs it refuses with exit code 2 and a message."""

from __future__ import annotations

import argparse
import socket
import threading

import pytest

from footholds.cli import EXIT_OK, EXIT_USAGE, main


def test_view_is_a_subcommand_with_its_help(capsys):
    with pytest.raises(SystemExit) as done:
        main(["view", "--help"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    assert "DIR" in out and "--port" in out and "trajectories.npz" in out and "ssh -L" in out


@pytest.mark.parametrize(
    ("make", "expected"),
    [
        (lambda tmp: tmp / "missing", "does not exist"),
        (lambda tmp: tmp, "neither a patch folder"),
    ],
)
def test_a_folder_that_is_missing_or_neither_kind_exits_2_naming_it(tmp_path, capsys, make, expected):
    code = main(["view", str(make(tmp_path))])
    err = capsys.readouterr().err
    assert code == EXIT_USAGE and expected in err and "Traceback" not in err


def test_a_bad_or_busy_port_exits_2_naming_the_port(tmp_path, capsys):
    (tmp_path / "log.npz").write_bytes(b"")  # the port is checked before the folder is read
    code = main(["view", str(tmp_path), "--port", "70000"])
    err = capsys.readouterr().err
    assert code == EXIT_USAGE and "--port" in err and "70000" in err
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        code = main(["view", str(tmp_path), "--port", str(port)])
    err = capsys.readouterr().err
    assert code == EXIT_USAGE and f"{port} cannot be opened" in err and "Traceback" not in err


def test_an_empty_log_exits_2_naming_the_file(tmp_path, capsys):
    (tmp_path / "log.npz").write_bytes(b"")
    assert main(["view", str(tmp_path), "--port", "0"]) == EXIT_USAGE
    assert "log.npz" in capsys.readouterr().err


def test_a_port_that_is_not_a_number_is_a_usage_error(tmp_path):
    with pytest.raises(SystemExit) as done:
        main(["view", str(tmp_path), "--port", "eighty"])
    assert done.value.code == EXIT_USAGE


def test_the_viewer_serves_a_simulate_folder_until_stopped(tmp_path, capsys, robot):
    pytest.importorskip("viser")
    pytest.importorskip("yourdfpy")
    import numpy as np

    from footholds.cli.view import run_view

    t = np.arange(0.0, 0.2, 0.002)
    feet = np.array([robot.legs[leg].foot_in_base_standing for leg in ("LF", "RF", "LH", "RH")])
    base = np.array([0.0, 0.0, robot.standing_base_height_m])
    np.savez(
        tmp_path / "log.npz",
        t_s=t,
        com=np.tile(base + robot.com_in_base, (len(t), 1)),
        rpy=np.zeros((len(t), 3)),
        feet_w=np.tile(feet + base, (len(t), 1, 1)),
    )
    stop = threading.Event()
    stop.set()  # serve, print the address, stop at once
    args = argparse.Namespace(folder=str(tmp_path), port=0, host="127.0.0.1")
    assert run_view(args, stop) == EXIT_OK
    assert "footholds view: replay of" in capsys.readouterr().out
