"""`footholds bench`: bad options are refused before anything runs."""

import pytest

from footholds.cli import main


@pytest.mark.parametrize(
    "argv, message",
    [
        (["bench", "--json", "/nonexistent/x.json"], "does not exist"),
        (["bench", "--workers", "0"], "--workers"),
    ],
)
def test_bench_rejects_bad_options_before_running(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().err
