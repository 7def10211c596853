"""`curricc check` and `curricc fmt` as subprocesses: output forms and exit statuses 0, 1, 2."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from curricdsl.cli import main  # in-process runs where a subprocess would add only start-up time

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = [str(ROOT / "curricula" / "shepherding.curric"), str(ROOT / "curricula" / "tutorial.curric")]
GOLDEN = ROOT / "tests" / "golden" / "diagnostics"


def curricc(*args, cwd=None):
    env = {k: v for k, v in os.environ.items() if k != "CURRICC_DEBUG"}
    return subprocess.run([sys.executable, "-m", "curricdsl", *args], capture_output=True, text=True, cwd=cwd,
                          env=env, timeout=120)


def test_clean_curricula_exit_0():
    result = curricc("check", *SHIPPED)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "2 files checked: 0 errors, 0 warnings" in result.stderr


def test_warnings_alone_exit_0_errors_exit_1():
    warn = curricc("check", str(GOLDEN / "W001_unused_const.curric"))
    assert warn.returncode == 0 and "warning[W001]" in warn.stdout
    bad = curricc("check", str(GOLDEN / "E020_unknown_name.curric"), *SHIPPED)
    assert bad.returncode == 1
    first = bad.stdout.splitlines()[0]
    assert first.endswith("error[E020]: unknown name `gmc` in a sensed quantity")
    assert first.startswith(str(GOLDEN / "E020_unknown_name.curric") + ":14:34: ")
    assert "did you mean `gcm`?" in bad.stdout and "\x1b[" not in bad.stdout  # no colour off a terminal


def test_colour_when_asked(capsys):
    assert main(["check", "--colour", "always", str(GOLDEN / "E020_unknown_name.curric")]) == 1
    assert "\x1b[31m" in capsys.readouterr().out


def test_json_for_editors():
    result = curricc("check", "--format", "json", str(GOLDEN / "E024_duplicate_const.curric"))
    assert result.returncode == 1
    (d,) = json.loads(result.stdout)
    assert d["code"] == "E024" and d["severity"] == "error"
    assert (d["span"]["line"], d["span"]["column"]) == (32, 7)
    assert d["related"][0]["span"]["line"] == 31 and d["hints"]


def test_syntax_errors_and_binary_files_exit_1_without_traceback():
    names = ("E002_missing_colon_goal.curric", "E009_binary_file.curric", "E009_not_utf8.curric")
    result = curricc("check", *(str(GOLDEN / name) for name in names))
    assert result.returncode == 1 and "Traceback" not in result.stderr + result.stdout
    for name in names:
        assert f"{name}:" in result.stdout and f"error[{name[:4]}]" in result.stdout


def test_unreadable_files_exit_2(tmp_path):
    missing = curricc("check", str(tmp_path / "nope.curric"))
    assert missing.returncode == 2 and "no such file" in missing.stderr


def test_a_directory_is_unreadable_in_process(tmp_path, capsys):
    assert main(["check", str(tmp_path)]) == 2
    assert "directory" in capsys.readouterr().err


def test_fmt_check_and_rewrite(tmp_path, capsys):
    assert main(["fmt", "--check", *SHIPPED]) == 0
    messy = tmp_path / "messy.curric"
    messy.write_text((ROOT / "curricula" / "tutorial.curric").read_text().replace("    steps 400", "    steps   400"))
    assert main(["fmt", "--check", "--diff", str(messy)]) == 1
    assert "+    steps 400" in capsys.readouterr().out
    assert main(["fmt", str(messy)]) == 0
    assert messy.read_text() == (ROOT / "curricula" / "tutorial.curric").read_text()
    broken = tmp_path / "broken.curric"
    broken.write_text("curriculum x\ngoal\n")
    capsys.readouterr()
    assert main(["fmt", str(broken)]) == 1
    assert "error[E002]" in capsys.readouterr().out and broken.read_text() == "curriculum x\ngoal\n"


def test_bench_parse_reports_figures_for_a_clean_generated_curriculum(capsys):
    from curricdsl.bench.parse import generated_curriculum
    from curricdsl.check import check
    from curricdsl.syntax import parse

    text = generated_curriculum(600)
    assert abs(text.count("\n") - 600) < 40 and check(parse(text)) == []
    assert main(["bench", "parse", "--json", "--repeat", "1", "--lines", "300"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["large"]["errors"] == 0 and figures["shipped"]["errors"] == 0
    assert 0 < figures["large"]["parse_s"] and figures["large"]["lines"] > 250
