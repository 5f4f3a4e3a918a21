"""The command line: `coop-envs report` (every case study agrees), `coop-envs demo`, and the
commands delegated to the modules (`coop-envs train`, `bench`, ...)."""

import json

import pytest

from coop_envs.case_studies import compute_case_studies
from coop_envs.cli import DELEGATED, main


def test_every_case_study_agrees_with_the_chapter():
    studies = compute_case_studies()
    assert len(studies) == 8
    assert [s.title for s in studies if not s.agrees] == []


def test_report_command_writes_json(tmp_path, capsys):
    path = tmp_path / "report.json"
    assert main(["report", "--json", str(path)]) == 0
    assert "8 of 8 case studies agree with the chapter" in capsys.readouterr().out
    records = json.loads(path.read_text(encoding="utf-8"))
    assert {r["section"] for r in records} >= {"§6.2.4, (6.17)–(6.20)", "§6.3.4, (6.48)–(6.49)"}
    assert all(r["agrees"] for r in records)


def test_demo_command_writes_metrics_and_plots(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path), "--duration", "2.5"]) == 0
    assert "symmetry-type carry by 2 humanoids" in capsys.readouterr().out
    metrics = json.loads((tmp_path / "metrics.json").read_text(encoding="utf-8"))
    assert metrics["controller"] == "symmetry" and not metrics["fell"]
    assert sorted(p.name for p in tmp_path.glob("*.png")) == [
        "internal_wrench_symmetry.png",
        "object_path_symmetry.png",
        "top_view_symmetry.png",
        "zmp_x_symmetry_robot0.png",
        "zmp_x_symmetry_robot1.png",
    ]


def test_help_lists_every_command(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    for command in ("demo", "report", *DELEGATED):
        assert command in out
    assert set(DELEGATED) == {
        "train",
        "evaluate",
        "constant",
        "walk",
        "walk-sweep",
        "carry",
        "bench",
        "soak",
        "sensitivity",
        "shake",
    }


@pytest.mark.parametrize("command", sorted(DELEGATED))
def test_delegated_commands_take_the_module_arguments(command, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([command, "--help"])
    assert exit_info.value.code == 0
    assert f"usage: python -m {DELEGATED[command][0]}" in capsys.readouterr().out


def test_delegated_command_errors_are_the_module_errors(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["soak", "--steps", "0"])
    assert exit_info.value.code == 2
    assert "--steps and --max-cycles must be ≥ 1" in capsys.readouterr().err
