"""`footholds patch`: bad options exit 2 and write nothing."""

from footholds.cli import main


def test_patch_rejects_an_even_cell_count_with_exit_2(tmp_path, capsys):
    code = main(["patch", "--cells", "8", "--out", str(tmp_path / "p")])
    assert code == 2
    assert "cells" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()
