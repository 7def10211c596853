"""The `curricc` command as a user runs it: help, exit statuses, one-line errors, JSON output."""

from __future__ import annotations

import json

import pytest

from curricdsl.cli import COMMANDS


def test_help_lists_every_command(cli):
    out = cli("--help")
    assert out.returncode == 0
    for name in COMMANDS:
        assert name in out.stdout


@pytest.mark.parametrize("name", COMMANDS)
def test_every_command_has_help(cli, name):
    out = cli(name, "--help")
    assert out.returncode == 0, out.stderr
    assert "usage:" in out.stdout


def test_simulate_json(cli):
    out = cli("simulate", "--controller", "strombom", "--sheep", "12", "--neighbours", "8", "--episodes", "3",
              "--seed", "4", "--steps", "1500", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["episodes"] == 3 and 0 <= data["success_rate"] <= 1
    assert {"success_rate", "mean_steps", "episodes", "N", "n", "seed"} <= set(data)


def test_simulate_table_and_random(cli):
    out = cli("simulate", "--controller", "random", "--sheep", "5", "--episodes", "2", "--steps", "100")
    assert out.returncode == 0, out.stderr
    assert "success_rate" in out.stdout


@pytest.mark.parametrize(
    "args, words",
    [
        (["simulate", "--sheep", "0"], "--sheep 0: must be at least 1"),
        (["simulate", "--sheep", "10", "--neighbours", "10"], "--neighbours 10 must be below --sheep 10"),
        (["simulate", "--episodes", "0"], "--episodes"),
        (["simulate", "--controller", "wolf"], "invalid choice"),
        (["simulate", "--sheep", "many"], "invalid int"),
        (["nonsense"], "unknown command"),
    ],
)
def test_usage_errors_exit_2_with_one_line_and_no_traceback(cli, args, words):
    out = cli(*args)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert words in out.stderr
    assert len(out.stderr.strip().splitlines()) <= 2


def test_a_file_named_like_a_flag_gets_a_hint(tmp_path, monkeypatch, capsys):
    from curricdsl import cli as command_line

    (tmp_path / "-herd.curric").write_text("")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as stopped:
        command_line.main(["check", "-herd.curric"])
    assert stopped.value.code == 2
    err = capsys.readouterr().err
    assert "hint: -herd.curric is taken for a flag; to name the file, write ./-herd.curric (or put -- before it)" in err
    with pytest.raises(SystemExit):
        command_line.main(["check", "-nothere.curric"])
    assert "taken for a flag" not in capsys.readouterr().err  # no such file: argparse's own words stand
