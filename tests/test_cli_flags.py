"""Flags a new user gets wrong: each refused before any work, in the user's terms, with exit 2 and no
traceback, and a flag that would be ignored is refused too."""

from __future__ import annotations

import pytest

from conftest import ROOT

SHIPPED = str(ROOT / "curricula" / "shepherding.curric")
TUTORIAL = str(ROOT / "curricula" / "tutorial.curric")


def _refused(res, *words):
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr and "internal error" not in res.stderr
    for word in words:
        assert word in res.stderr, res.stderr


@pytest.mark.parametrize("command", ["train", "evaluate"])
@pytest.mark.parametrize("runs", ["0", "1001", "100000000"])
def test_runs_beyond_what_a_strategy_may_ask_are_refused(tmp_path, cli, command, runs):
    extra = ["--skill", "driving"] if command == "train" else []
    res = cli(command, TUTORIAL, *extra, "--runs", runs, "--out", str(tmp_path / "out"))
    _refused(res, "--runs must be from 1 to 1000", runs)
    assert not (tmp_path / "out").exists()


def test_runs_whose_last_seed_is_beyond_the_limit_are_refused(tmp_path, cli):
    res = cli("train", TUTORIAL, "--skill", "driving", "--seed", "2147483000", "--runs", "1000",
              "--out", str(tmp_path / "out"))
    _refused(res, "the last run would have seed")


def test_a_negative_seed_of_simulate_is_refused(cli):
    _refused(cli("simulate", "--seed", "-1"), "--seed must be >= 0")


@pytest.mark.parametrize("flags, words", [
    (["--skill", "collecting", "--line", "drive"], ["--line drive", "--skill collecting"]),
    (["--line", "drive", "--instruction", "collect"], ["--line drive", "--instruction collect"]),
])
def test_a_flag_that_contradicts_the_line_is_refused(tmp_path, cli, flags, words):
    _refused(cli("train", SHIPPED, *flags, "--out", str(tmp_path / "out")), *words)


@pytest.mark.parametrize("flags, words", [
    (["--population", "8"], ["--population", "parents (8)", "hint", "above"]),
    (["--population", "2"], ["--population 2: must be at least 4"]),
    (["--generations", "0"], ["--generations 0: must be at least 1"]),
])
def test_a_refused_setting_names_its_flag(tmp_path, cli, flags, words):
    _refused(cli("train", SHIPPED, "--skill", "collecting", *flags, "--out", str(tmp_path / "out")), *words)
    assert not (tmp_path / "out").exists()


def test_fmt_reports_a_file_that_is_not_utf8_and_formats_the_others(tmp_path, cli):
    (tmp_path / "latin1.curric").write_bytes('goal:\n    "caf\xe9"\n'.encode("latin-1"))
    (tmp_path / "ugly.curric").write_text('curriculum   x "y"\n')
    res = cli("fmt", str(tmp_path / "latin1.curric"), str(tmp_path / "ugly.curric"))
    assert res.returncode == 1 and "E009" in res.stdout + res.stderr and "Traceback" not in res.stderr
    assert (tmp_path / "ugly.curric").read_text() == 'curriculum x "y"\n'


def test_an_evaluation_into_a_directory_of_the_users_own_files_is_refused(tmp_path, cli):
    (tmp_path / "summary.json").write_text("mine\n")
    (tmp_path / "curriculum.curric").write_text("# mine\n")
    res = cli("evaluate", TUTORIAL, "--preset", "smoke", "--out", str(tmp_path))
    _refused(res, "holds no evaluation", "hint")
    assert (tmp_path / "summary.json").read_text() == "mine\n"
    assert (tmp_path / "curriculum.curric").read_text() == "# mine\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["curriculum.curric", "summary.json"]


LAST_SEED = "the last run would have seed 2147483649 (2 runs from seed 2147483648), above 2147483648"


def test_the_last_seed_bound_is_one_message_in_the_checker_train_and_evaluate(tmp_path, cli):
    from pathlib import Path

    from curricdsl.check import check
    from curricdsl.schema import MAX_SEED, last_seed_beyond
    from curricdsl.syntax import parse

    assert last_seed_beyond(MAX_SEED - 1, 2) is None and last_seed_beyond(MAX_SEED, 2) == LAST_SEED
    text = Path(TUTORIAL).read_text(encoding="utf-8")
    seeded = text.replace("hidden 10 episodes 4", f"hidden 10 episodes 4 seed {MAX_SEED}")  # its 2 runs: E060
    assert [(d.code, d.message) for d in check(parse(seeded)) if d.is_error] == [("E060", LAST_SEED)]
    # train: --seed with the strategy's 2 runs, refused before the first run trains
    res = cli("train", TUTORIAL, "--skill", "driving", "--seed", str(MAX_SEED), "--generations", "1",
              "--population", "8", "--episodes", "1", "--out", str(tmp_path / "runs"))
    _refused(res, f"curricc train: error: --seed {MAX_SEED}: {LAST_SEED}", "hint: ask for fewer --runs")
    assert not (tmp_path / "runs").exists()
    # evaluate: a strategy of 1 run from that seed, and the quick preset's 2 runs
    one = tmp_path / "one.curric"
    one.write_text(seeded.replace("runs 2", "runs 1"), encoding="utf-8")
    res = cli("evaluate", str(one), "--out", str(tmp_path / "results"))
    _refused(res, f"curricc evaluate: error: the quick preset's 2 runs: {LAST_SEED}", "hint: ask for fewer runs")
    assert not (tmp_path / "results").exists()


def test_an_instruction_alone_trains_its_first_line(tmp_path, cli):
    res = cli("train", SHIPPED, "--instruction", "drive_quiet", "--generations", "1", "--population", "9",
              "--episodes", "1", "--runs", "1", "--out", str(tmp_path / "out"))
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "out" / "shepherding" / "driving-drive_quiet" / "seed-1" / "run.json").is_file()


@pytest.mark.parametrize("instruction, words", [
    ("eq1", ["--instruction eq1: it is the summative's", "curricc evaluate"]),
    ("collect_once", ["it is the summative's"]),
    ("nope", ["no formative line trains with instruction 'nope'", "collect, drive, collect_literal"]),
])
def test_an_instruction_alone_that_no_line_trains_is_refused(tmp_path, cli, instruction, words):
    _refused(cli("train", SHIPPED, "--instruction", instruction, "--out", str(tmp_path / "out")), *words)
