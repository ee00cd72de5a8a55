"""`footholds experiment`: bad options exit 2 and write nothing; a run writes its summary, report
and figure with the selectors paired by seed."""

import json

import pytest

from footholds.cli import main


@pytest.mark.parametrize(
    "argv, message",
    [
        (["experiment", "--selectors", "vfa,bogus"], "--selectors"),
        (["experiment", "--selectors", "vfa,vfa"], "--selectors"),
        (["experiment", "--selectors", ","], "--selectors"),
        (["experiment", "--trials", "0"], "--trials"),
        (["experiment", "--seed", "-1"], "--seed"),
        (["experiment", "--workers", "0"], "--workers"),
        (["experiment", "--angular", "bounded"], "--angular-bound"),
        (["experiment", "--velocity", "30"], "--velocity"),
    ],
)
def test_experiment_rejects_bad_options_with_exit_2_and_writes_nothing(argv, message, tmp_path, capsys):
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err and not out.exists()


def test_an_output_path_that_is_a_file_is_refused(tmp_path, capsys):
    path = tmp_path / "file"
    path.write_text("x")
    assert main(["experiment", "--out", str(path)]) == 2
    assert "--out" in capsys.readouterr().err and path.read_text() == "x"


@pytest.mark.slow
def test_an_experiment_pairs_its_selectors_by_seed_and_writes_its_report(tmp_path, capsys):  # about 40 s
    out = tmp_path / "out"
    argv = ["experiment", "--gait", "trot", "--velocity", "0.2", "--selectors", "vfa,vfa+convex", "--trials", "1"]
    argv += ["--workers", "2"]  # the two selectors' trials at once, back in order
    assert main([*argv, "--seed", "3", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"] == "tilted_stones" and list(summary["selectors"]) == ["vfa", "vfa+convex"]
    assert summary["angular"] == "bounded" and summary["angular_bound_nm"] > 0.0  # the trot's own 3-degree bound
    setups = [summary["per_trial"][name][0]["setup"] for name in ("vfa", "vfa+convex")]
    assert setups[0] == setups[1] and setups[0]["seed"] == 3  # paired: the same draw
    (comparison,) = summary["comparisons"]
    assert comparison["a"] == "vfa" and 0.0 < comparison["p_value"] <= 1.0
    assert "| vfa |" in (out / "report.md").read_text() and (out / "success.png").stat().st_size > 0
