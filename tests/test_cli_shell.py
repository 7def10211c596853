"""The command line as a shell user meets it: --version, did-you-mean, shared flags and metavariables, OS errors
as usage errors, a closed pipe, several files at once. Every case runs `curricc` as a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from curricdsl import __version__
from curricdsl.cli import COMMANDS, build_parser

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = str(ROOT / "curricula" / "tutorial.curric")
BROKEN = str(ROOT / "tests" / "golden" / "diagnostics" / "E020_unknown_name.curric")


def curricc(*args, cwd=None, python_flags=()):
    env = {k: v for k, v in os.environ.items() if k != "CURRICC_DEBUG"}
    return subprocess.run([sys.executable, *python_flags, "-m", "curricdsl", *args], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=300)


def one_usage_error(result, *words):
    """Exit 2, no traceback and no internal error, the message on one line (a hint may follow) with `words`."""
    assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr
    lines = [line for line in result.stderr.splitlines() if not line.startswith(("  hint:", "(try "))]
    assert len(lines) == 1, result.stderr
    for word in words:
        assert word in lines[0], (word, lines[0])


# ---------------------------------------------------------------- --version, did-you-mean


@pytest.mark.parametrize("flag", ["--version", "-V"])
def test_version_is_printed_without_importing_numba(flag):
    result = curricc(flag, python_flags=("-X", "importtime"))
    assert result.returncode == 0 and result.stdout.strip() == f"curricc {__version__}"
    imported = {line.split("|")[-1].strip() for line in result.stderr.splitlines() if "|" in line}
    assert "numba" not in imported and "numpy" not in imported and "curricdsl.cli" in imported


def test_help_and_check_do_not_import_numba():
    for args in (["--help"], ["check", TUTORIAL], ["fmt", "--check", TUTORIAL]):
        result = curricc(*args, python_flags=("-X", "importtime"))
        assert result.returncode == 0, result.stderr
        imported = {line.split("|")[-1].strip() for line in result.stderr.splitlines() if "|" in line}
        assert "numba" not in imported, args


@pytest.mark.parametrize("typed, meant", [("chek", "check"), ("evalute", "evaluate"), ("complie", "compile"),
                                          ("fomt", "fmt"), ("reprot", "report"), ("simulte", "simulate")])
def test_a_misspelt_command_gets_a_did_you_mean(typed, meant):
    result = curricc(typed, TUTORIAL)
    one_usage_error(result, f"unknown command '{typed}'")
    assert f"did you mean '{meant}'?" in result.stderr


def test_a_word_like_no_command_gets_no_guess():
    result = curricc("xyzzyplugh")
    one_usage_error(result, "unknown command 'xyzzyplugh'")
    assert "did you mean" not in result.stderr


def test_a_misspelt_choice_gets_a_did_you_mean():
    result = curricc("check", "--format", "jsno", TUTORIAL)
    assert result.returncode == 2 and "did you mean 'json'?" in result.stderr
    result = curricc("bench", "prase")
    assert result.returncode == 2 and "did you mean 'parse'?" in result.stderr


@pytest.mark.parametrize("words, typed, meant", [
    (["train", TUTORIAL, "--skill", "driving"], "--generatoins", "--generations"),
    (["train", TUTORIAL], "--seeds=3", "--seed"),
    (["evaluate", TUTORIAL], "--wokers", "--workers"),
    (["run", TUTORIAL], "--scedular", "--scheduler"),
    (["check", TUTORIAL], "--formt", "--format"),
    (["report", "results"], "-O", "-o"),
    (["simulate"], "--sheeps", "--sheep"),
    (["verify", "results"], "--retrian", "--retrain"),
    (["bench", "parse"], "--repat", "--repeat"),
    ([], "--versoin", "--version"),
])
def test_a_misspelt_flag_is_refused_by_its_command_with_a_did_you_mean(words, typed, meant):
    result = curricc(*words, typed, *["1"][:len(words)])  # (a word after a bare `curricc --flag` is a command)
    command = "curricc" + "".join(f" {w}" for w in words[:2 if words[:1] == ["bench"] else 1])
    one_usage_error(result, f"{command}: error: unrecognized arguments: {typed}")
    assert f"did you mean '{meant}'?" in result.stderr and f"(try '{command} --help')" in result.stderr


def test_a_flag_of_another_command_says_whose_it_is():
    result = curricc("train", TUTORIAL, "--preset", "smoke")
    one_usage_error(result, "curricc train: error: unrecognized arguments: --preset smoke")
    assert "--preset is a flag of `curricc run` and `curricc evaluate`" in result.stderr
    assert "did you mean" not in result.stderr  # not --resume: the dashes alone make them alike


def test_a_flag_like_none_gets_no_guess():
    result = curricc("check", TUTORIAL, "--xyzzyplugh")
    one_usage_error(result, "curricc check: error: unrecognized arguments: --xyzzyplugh")
    assert "hint" not in result.stderr


def test_an_unambiguous_prefix_of_a_flag_is_still_taken_for_it():
    result = curricc("check", "--form", "json", TUTORIAL)
    assert result.returncode == 0 and result.stdout.strip() == "[]", result.stderr
    one_usage_error(curricc("train", TUTORIAL, "--gen", "x"), "argument --generations: invalid int value")
    one_usage_error(curricc("train", TUTORIAL, "--s", "1"), "ambiguous option: --s could match --skill, --seed")


def test_a_misspelt_preset_gets_a_did_you_mean(tmp_path):
    result = curricc("evaluate", TUTORIAL, "--preset", "quik", "--out", str(tmp_path / "out"))
    one_usage_error(result, "invalid choice: 'quik'")
    assert "did you mean 'quick'?" in result.stderr and not (tmp_path / "out").exists()


# ---------------------------------------------------------------- shared flags and metavariables


def _leaf_parsers():
    """(command words, parser) of every runnable command, bench's benchmarks included."""
    for name in COMMANDS:
        parser = build_parser(name)
        command = parser._subparsers._group_actions[0].choices[name]
        inner = [a for a in command._actions if a.__class__.__name__ == "_SubParsersAction"]
        if inner:
            for sub, leaf in inner[0].choices.items():
                yield f"{name} {sub}", leaf
        else:
            yield name, command


LEAVES = dict(_leaf_parsers())


@pytest.mark.parametrize("words", sorted(LEAVES))
def test_every_command_takes_colour_and_quiet(words):
    by_flag = {s: a for a in LEAVES[words]._actions for s in a.option_strings}
    assert {"--colour", "--color", "-q", "--quiet"} <= set(by_flag)
    assert tuple(by_flag["--colour"].choices) == ("auto", "always", "never") and by_flag["-q"].dest == "quiet"


def test_shared_flags_before_the_command_are_told_where_they_go():
    result = curricc("-q", "check", TUTORIAL)
    one_usage_error(result, "-q goes after the command")
    assert "curricc check -q" in result.stderr
    one_usage_error(curricc("--colour", "never", "fmt", TUTORIAL), "--colour goes after the command")


def test_files_and_directories_have_one_spelling():
    for words, parser in LEAVES.items():
        for action in parser._actions:
            dest = action.dest
            if dest in ("file", "files") or dest == "output":
                assert action.metavar == "FILE", (words, dest, action.metavar)
            if dest in ("dir", "out", "reuse", "sweep"):
                assert action.metavar == "DIR", (words, dest, action.metavar)


def test_run_takes_every_flag_of_evaluate_and_report():
    flags = {words: {s for a in LEAVES[words]._actions for s in a.option_strings} for words in LEAVES}
    assert flags["evaluate"] | flags["report"] <= flags["run"]


def test_quiet_silences_the_count_line_and_colour_never_the_escapes():
    loud = curricc("check", "--colour", "always", BROKEN)
    quiet = curricc("check", "-q", "--colour", "never", BROKEN)
    assert loud.returncode == quiet.returncode == 1
    assert "\x1b[" in loud.stdout and "\x1b[" not in quiet.stdout
    assert "checked" in loud.stderr and quiet.stderr == ""
    assert quiet.stdout.splitlines()[0].endswith("error[E020]: unknown name `gmc` in a sensed quantity")


# ---------------------------------------------------------------- OS errors are usage errors


@pytest.fixture
def a_file(tmp_path):
    path = tmp_path / "a_file"
    path.write_text("not a directory\n")
    return path


@pytest.mark.parametrize("command", [["train", TUTORIAL, "--skill", "driving"], ["evaluate", TUTORIAL],
                                     ["run", TUTORIAL]])
@pytest.mark.parametrize("where", ["the file", "below the file"])
def test_an_out_that_cannot_be_a_directory(command, where, a_file, tmp_path):
    out = a_file if where == "the file" else a_file / "sub"
    one_usage_error(curricc(*command, "--out", str(out), cwd=tmp_path), str(out))


@pytest.mark.parametrize("command", [["train", "--skill", "driving"], ["evaluate"], ["run"], ["compile"],
                                     ["check"], ["fmt"]])
def test_a_directory_given_as_file(command, tmp_path):
    one_usage_error(curricc(command[0], str(tmp_path), *command[1:]), str(tmp_path), "is a directory")


@pytest.mark.parametrize("command", [["report"], ["evaluate", TUTORIAL, "--reuse"]])
def test_a_file_given_as_directory(command, a_file):
    one_usage_error(curricc(*command, str(a_file)), str(a_file), "is a file")


def test_compile_output_that_cannot_be_written(tmp_path):
    one_usage_error(curricc("compile", TUTORIAL, "-o", str(tmp_path)), str(tmp_path), "is a directory")
    blocked = tmp_path / "a_file"
    blocked.write_text("")
    target = blocked / "kernels.py"
    one_usage_error(curricc("compile", TUTORIAL, "-o", str(target)), str(blocked))


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs /proc")
def test_an_out_under_proc_is_a_usage_error(tmp_path):
    one_usage_error(curricc("evaluate", TUTORIAL, "--preset", "smoke", "--out", "/proc/curricc-test/out",
                            cwd=tmp_path), "/proc/curricc-test")


# ---------------------------------------------------------------- several files, closed pipes


def test_check_checks_every_file_and_exits_with_the_worst(tmp_path):
    missing = str(tmp_path / "missing.curric")
    result = curricc("check", missing, BROKEN, str(tmp_path), TUTORIAL)
    assert result.returncode == 2
    assert "error[E020]" in result.stdout  # the files after the missing one were checked
    assert f"{missing}: no such file" in result.stderr and f"{tmp_path}: is a directory" in result.stderr
    assert "2 files checked: 1 error, 0 warnings; 2 could not be read" in result.stderr
    assert curricc("check", BROKEN, TUTORIAL).returncode == 1
    assert curricc("check", TUTORIAL, TUTORIAL).returncode == 0


def test_fmt_formats_every_file_and_exits_with_the_worst(tmp_path):
    ugly = tmp_path / "ugly.curric"
    ugly.write_text(Path(TUTORIAL).read_text().replace("N = 10, n = 9", "N=10,n=9"))
    ugly.chmod(0o640)
    result = curricc("fmt", str(tmp_path / "missing.curric"), str(ugly))
    assert result.returncode == 2 and f"formatted {ugly}" in result.stderr
    assert ugly.read_text() == Path(TUTORIAL).read_text() and (ugly.stat().st_mode & 0o777) == 0o640
    assert curricc("fmt", "--check", str(ugly), TUTORIAL).returncode == 0


@pytest.mark.parametrize("args", [["compile", TUTORIAL], ["check", BROKEN, BROKEN],
                                  ["compile", TUTORIAL, "--emit", "ir"]])
def test_a_closed_pipe_ends_quietly(args):
    proc = subprocess.Popen([sys.executable, "-m", "curricdsl", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader is gone before the first byte: `curricc ... | head -0`
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141
    assert err == "" or err.endswith("checked: 2 errors, 0 warnings\n"), err


def test_a_pipe_closed_midway_ends_quietly(tmp_path):
    big = tmp_path / "many.curric"  # hundreds of long diagnostics: more than a pipe buffer holds
    text = Path(BROKEN).read_text()
    big.write_text(text + "".join(f"const c{k} = {'g' * 120}_{k}\n" for k in range(400)))
    proc = subprocess.Popen([sys.executable, "-m", "curricdsl", "check", str(big)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    assert proc.stdout.readline()  # `| head -1`
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141 and err == "", err


def test_a_commands_flag_and_its_value_before_the_command_are_told_where_they_go():
    result = curricc("--preset", "smoke", "evaluate", TUTORIAL)  # was: unknown command 'smoke'
    one_usage_error(result, "--preset goes after the command")
    assert "curricc evaluate --preset smoke ..." in result.stderr
    assert "unknown command" in curricc("smoke", "evaluate").stderr  # a word first is still a command word
