"""`footholds patch`: bad options exit 2 and write nothing."""

import json
import os

import pytest

from footholds.cli import main


def test_patch_rejects_an_even_cell_count_with_exit_2(tmp_path, capsys):
    code = main(["patch", "--cells", "8", "--out", str(tmp_path / "p")])
    assert code == 2
    assert "cells" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity"), reason="CPU affinity is a Linux call")
def test_patch_defaults_to_the_cores_this_process_may_run_on(tmp_path):
    allowed = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(allowed)})
    try:
        code = main(["patch", "--scenario", "flat", "--cells", "5", "--no-certificates", "--out", str(tmp_path / "p")])
    finally:
        os.sched_setaffinity(0, allowed)
    assert code == 0
    assert json.loads((tmp_path / "p" / "patch.json").read_text())["settings"]["workers"] == 1
