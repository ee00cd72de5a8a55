"""`footholds explain`: a cell's story from a patch folder; bad input exits 2."""

import json

import pytest

from footholds.cli import main


@pytest.fixture(scope="module")
def stairs_patch(tmp_path_factory):
    out = tmp_path_factory.mktemp("explain") / "patch"
    argv = ["patch", "--scenario", "stairs", "--leg", "RF", "--cells", "7", "--resolution", "0.04", "--angular", "zero"]
    assert main([*argv, "--out", str(out)]) == 0
    return out, json.loads((out / "patch.json").read_text())


def test_a_cell_is_told_with_its_verdicts_reasons_and_whether_it_was_chosen(stairs_patch, capsys):
    out, patch = stairs_patch
    capsys.readouterr()
    i, j = patch["selected"]["index"]
    assert main(["explain", str(out), "--cell", str(i), str(j)]) == 0
    told = capsys.readouterr().out
    assert f"RF cell ({i}, {j})" in told and "reasons: none" in told and "selected: this cell (verified)" in told
    assert "dynamic: feasible, cost" in told and ": safe" in told
    refused = [(a, b) for a, row in enumerate(patch["reasons"]) for b, cell in enumerate(row) if cell]
    a, b = refused[0]
    assert main(["explain", str(out), "--cell", str(a), str(b)]) == 0
    told = capsys.readouterr().out
    assert all(f"    - {reason}" in told for reason in patch["reasons"][a][b]) and "not this one" in told
    if "infeasible" in patch["reasons"][a][b]:
        assert "dynamic: infeasible" in told
        # The certificate's heaviest constraint, as patch.json has it.
        entry = next(e for e in patch["infeasibility"] if e["index"] == [a, b])
        assert f"certificate of sub-horizon {entry['subhorizon']} (Farkas, re-checked)" in told
        assert f"{entry['certificate'][0]['family']}" in told
    else:
        assert "FAILS" in told and ": unsafe" in told


def test_an_older_patch_json_without_reasons_gets_them_from_its_masks(stairs_patch, tmp_path, capsys):
    _, patch = stairs_patch
    folder = tmp_path / "old"
    folder.mkdir()
    newer = ("reasons", "normals", "frictions", "infeasibility")
    old = {key: value for key, value in patch.items() if key not in newer}
    (folder / "patch.json").write_text(json.dumps(old))
    capsys.readouterr()
    for a, row in enumerate(patch["reasons"]):
        for b, cell in enumerate(row):
            assert main(["explain", str(folder), "--cell", str(a), str(b)]) == 0
            told = capsys.readouterr().out
            # The masks and verdicts give the criteria and "infeasible", not what a certificate said.
            plain = cell[: cell.index("infeasible") + 1] if "infeasible" in cell else cell
            assert told.count("    - ") == len(plain) and all(f"    - {reason}\n" in told for reason in plain)
            assert ("reasons: none" in told) == (not plain) and "certificate" not in told


@pytest.mark.parametrize(
    "setup, cell, message",
    [
        (None, ("0", "0"), "not a folder"),
        ("empty", ("0", "0"), "patch.json"),
        ("not a patch", ("0", "0"), "is not a patch.json"),
        ("good", ("7", "0"), "--cell"),
        ("good", ("0", "-1"), "--cell"),
    ],
)
def test_bad_input_exits_2_naming_what_is_wrong(stairs_patch, tmp_path, capsys, setup, cell, message):
    folder = tmp_path / "dir"
    if setup == "good":
        folder = stairs_patch[0]
    elif setup is not None:
        folder.mkdir()
        if setup == "not a patch":
            (folder / "patch.json").write_text(json.dumps({"leg": "RF"}))
    capsys.readouterr()
    assert main(["explain", str(folder), "--cell", *cell]) == 2
    captured = capsys.readouterr()
    assert message in captured.err and captured.out == ""
