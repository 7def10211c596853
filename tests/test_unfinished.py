"""An evaluation interrupted before its summary.json: every reader of an evaluation directory (`report`, `verify`,
`bench report`, `evaluate --reuse`) calls it unfinished and gives the command that resumes it, which does."""

from __future__ import annotations

import json
import re
import shlex

import pytest

from conftest import ROOT, converted_interrupt
from curricdsl.cli import main

TUTORIAL = str(ROOT / "curricula" / "tutorial.curric")
READERS = (["report"], ["verify"], ["bench", "report"])


@pytest.fixture
def interrupted(tmp_path, monkeypatch, capsys):
    """A smoke evaluation of the tutorial stopped by a Ctrl-C in its first run (the directory as it leaves it)."""
    import curricdsl.evaluate.runs as runs

    train = runs.train
    monkeypatch.setattr(runs, "train", converted_interrupt())
    out = tmp_path / "tutorial"
    assert main(["evaluate", TUTORIAL, "--preset", "smoke", "--formative", "--out", str(out)]) == 130
    assert "run the same command again to resume" in capsys.readouterr().err
    assert (out / "evaluation.json").is_file() and not (out / "summary.json").exists()
    monkeypatch.setattr(runs, "train", train)
    return out


def _refused(command: list[str], directory, capsys) -> str:
    assert main([*command, str(directory)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "not an evaluation directory" not in err
    assert f"{directory} holds an unfinished evaluation: no summary.json yet" in err
    assert f"then `curricc {' '.join(command)} {directory}`" in err
    return re.search(r"resume it with `([^`]+)`", err).group(1)


@pytest.mark.slow
def test_the_readers_say_unfinished_and_the_command_they_give_resumes_it(interrupted, capsys):
    resumes = {_refused(command, interrupted, capsys) for command in READERS}
    assert len(resumes) == 1
    resume = shlex.split(resumes.pop())
    assert resume[:2] == ["curricc", "evaluate"] and resume[-2:] == ["--out", str(interrupted)]
    assert "--formative" in resume and resume[resume.index("--runs") + 1] == "1"
    assert main([*resume[1:], "-q"]) == 0
    assert json.loads((interrupted / "summary.json").read_text())["rows"][0]["evaluated_runs"] == 1
    assert main(["verify", str(interrupted), "--retrain", "0", "-q"]) == 0


@pytest.mark.slow
def test_reuse_of_an_unfinished_evaluation_says_so_and_of_no_evaluation_is_refused(interrupted, tmp_path, capsys):
    assert main(["evaluate", TUTORIAL, "--preset", "smoke", "--formative", "--out", str(tmp_path / "new"),
                 "--reuse", str(interrupted)]) == 0
    assert f"--reuse {interrupted}: an unfinished evaluation (no summary.json)" in capsys.readouterr().out
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["evaluate", TUTORIAL, "--preset", "smoke", "--out", str(tmp_path / "other"), "--reuse",
                 str(empty)]) == 2
    err = capsys.readouterr().err
    assert f"--reuse {empty}: not an evaluation directory" in err and "hint:" in err


def test_a_ctrl_c_of_run_gives_the_resume_line_too(tmp_path, monkeypatch, capsys):
    import curricdsl.evaluate.runs as runs

    monkeypatch.setattr(runs, "train", converted_interrupt())
    assert main(["run", TUTORIAL, "--preset", "smoke", "--formative", "--out", str(tmp_path / "t")]) == 130
    assert "run the same command again to resume" in capsys.readouterr().err


def test_an_older_directory_without_the_resume_arguments_gets_its_command_too(tmp_path, capsys):
    """evaluation.json as versions before `resume` wrote it, a finished run and an unfinished one: the command is
    made of its curriculum and preset; a relative curriculum path not found from here says where it was."""
    out = tmp_path / "old"
    (out / "formative" / "drive" / "seed-1").mkdir(parents=True)
    (out / "formative" / "drive" / "seed-2").mkdir(parents=True)
    (out / "formative" / "drive" / "seed-1" / "run.json").write_text('{"status": "finished"}')
    (out / "formative" / "drive" / "seed-2" / "run.json").write_text('{"status": "running"}')
    (out / "evaluation.json").write_text(json.dumps({"curriculum": {"path": "herds/herd.curric", "name": "herd"},
                                                     "preset": {"name": "quick"}}))
    for command in READERS:
        assert _refused(command, out, capsys) == f"curricc evaluate herds/herd.curric --preset quick --out {out}"
    main(["report", str(out)])
    err = capsys.readouterr().err
    assert "1 run(s) finished" in err
    assert "run it where the evaluation was started: herds/herd.curric is not here" in err


def test_a_directory_with_no_evaluation_at_all_is_still_called_so(tmp_path, capsys):
    for command in READERS:
        assert main([*command, str(tmp_path)]) == 2
        err = capsys.readouterr().err
        assert "not an evaluation directory" in err and "unfinished" not in err


def test_a_finished_evaluation_asked_again_with_more_runs_and_interrupted_is_unfinished(tmp_path, monkeypatch,
                                                                                        capsys):
    import curricdsl.evaluate.runs as runs

    out = tmp_path / "tutorial"
    assert main(["evaluate", TUTORIAL, "--preset", "smoke", "--formative", "--out", str(out)]) == 0
    monkeypatch.setattr(runs, "train", converted_interrupt())
    assert main(["evaluate", TUTORIAL, "--preset", "smoke", "--formative", "--out", str(out)]) == 0
    assert (out / "summary.json").is_file()  # the same plan again: nothing to train, its summary is still its own
    monkeypatch.setattr(runs, "train", converted_interrupt())
    assert main(["evaluate", TUTORIAL, "--preset", "smoke", "--formative", "--runs", "2", "--out", str(out)]) == 130
    capsys.readouterr()
    command = _refused(["report"], out, capsys)  # not the summary of one run, read as the result of two
    assert "--runs 2" in command
