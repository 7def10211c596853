"""`curricc fmt --diff` previews and `fmt -` filters: before, `--diff` without `--check` rewrote the file and
printed nothing, and `-` was "no such file"."""

from __future__ import annotations

import subprocess
import sys

from conftest import ROOT

UGLY = 'curriculum   x "y"\n'
CANONICAL = 'curriculum x "y"\n'


def _fmt(*args, stdin=None):
    return subprocess.run([sys.executable, "-m", "curricdsl", "fmt", *args], input=stdin, capture_output=True,
                          text=True, timeout=120)


def test_diff_alone_prints_the_change_and_writes_nothing(tmp_path):
    path = tmp_path / "u.curric"
    path.write_text(UGLY)
    res = _fmt("--diff", str(path))
    assert res.returncode == 1, res.stderr
    assert "-curriculum   x" in res.stdout and "+curriculum x" in res.stdout
    assert path.read_text() == UGLY


def test_a_dash_formats_standard_input_to_standard_output():
    res = _fmt("-", stdin=UGLY)
    assert (res.returncode, res.stdout) == (0, CANONICAL), res.stderr
    shipped = (ROOT / "curricula" / "shepherding.curric").read_text()
    assert _fmt("-", stdin=shipped).stdout == shipped  # canonical already: the same text back


def test_a_dash_with_check_says_so_and_prints_no_text():
    res = _fmt("--check", "-", stdin=UGLY)
    assert res.returncode == 1 and res.stdout == ""
    assert "<stdin>: not in canonical form (run `curricc fmt -`)" in res.stderr
    assert _fmt("--check", "-", stdin=CANONICAL).returncode == 0


def test_a_syntax_error_on_standard_input_is_placed_in_it():
    res = _fmt("-", stdin='curriculum x "y\n')
    assert res.returncode == 1
    assert "<stdin>:1:14: error[E008]" in res.stdout + res.stderr
