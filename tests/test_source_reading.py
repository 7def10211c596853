"""How a .curric file's bytes are read: any line ending (\\n, \\r\\n, a lone \\r) gives the same lines, a UTF-8
byte-order mark is no column, and a file in another encoding (UTF-16, UTF-32) is refused by name; `fmt` keeps
a file's byte-order mark and never writes another encoding back as UTF-8."""

from __future__ import annotations

import codecs
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from curricdsl.check import check
from curricdsl.diagnostics import render_all
from curricdsl.span import source_lines
from curricdsl.syntax import CurricSyntaxError, parse, parse_bytes
from test_syntax_fuzz import TEXTS, mutated

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = TEXTS[1]
ENDINGS = ["\n", "\r\n", "\r"]
BOM = codecs.BOM_UTF8
SAME = settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


def places(data: bytes) -> list[tuple]:
    """Every diagnostic of the bytes (syntax errors, or the checker's), as (code, line, column, end, message)."""
    try:
        found = check(parse_bytes(data, "x.curric"))
    except CurricSyntaxError as exc:
        found = exc.diagnostics
    return [(d.code, d.span.line, d.span.column, d.span.end_line, d.span.end_column, d.message) for d in found]


def ended(text: str, ending: str) -> str:
    return text.replace("\n", ending)


def curricc(*args, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "curricdsl", *args], capture_output=True, text=True, cwd=cwd)


# ---------------------------------------------------------------- line endings


@SAME
@given(mutated(), st.sampled_from(ENDINGS[1:]), st.booleans())
def test_every_line_ending_gives_the_same_diagnostics_at_the_same_places(text, ending, mark):
    """The same curriculum with \\n, \\r\\n or \\r line ends, with or without a UTF-8 byte-order mark: the same
    diagnostics at the same lines and columns, and the same lines printed under them."""
    plain = text.encode("utf-8")
    other = (BOM if mark else b"") + ended(text, ending).encode("utf-8")
    assert places(other) == places(plain)
    try:
        found = check(parse_bytes(other, "x.curric"))
    except CurricSyntaxError as exc:
        found = exc.diagnostics
    shown = render_all(found, {"x.curric": other.decode("utf-8", errors="replace")})
    assert shown == render_all(found, {"x.curric": text})


def test_an_old_mac_file_is_lines_not_empty():
    data = ended(TUTORIAL, "\r").encode("utf-8")
    assert places(data) == places(TUTORIAL.encode("utf-8")) == []  # was E010: "this file is empty"
    assert len(source_lines(ended(TUTORIAL, "\r"))) == len(source_lines(TUTORIAL))


def test_mixed_line_endings_count_one_line_each():
    lines = TUTORIAL.split("\n")
    order = ["\n", "\r", "\r\n"]  # never a lone \r before an empty line's \n: that would be one \r\n
    mixed = "".join(line + order[k % 3] for k, line in enumerate(lines[:-1]))
    broken = mixed.replace("steps 400", "steps 400 400")
    (d,) = [x for x in places(broken.encode()) if x[0] == "E007"]
    assert d[1:3] == (lines.index("    steps 400") + 1, 15)


def test_a_lone_cr_ends_a_comment_and_a_string():
    """The CR ends the comment: what follows it is read as a statement; a string cannot run over it."""
    text = TUTORIAL.replace("const bonus = 10  #", "# a comment\rconst bonus = 10  #")
    assert places(text.encode()) == []
    broken = TUTORIAL.replace('"Get behind the flock', '"Get\r behind the flock')
    (d,) = places(broken.encode())
    line = next(line for line in TUTORIAL.split("\n") if "Get behind" in line)
    assert d[:3] == ("E008", TUTORIAL.split("\n").index(line) + 1, line.index('"Get') + 1)


def test_the_cli_checks_a_cr_file_as_its_lf_twin(tmp_path):
    broken = TUTORIAL.replace("(gcm - goal) / L", "(gmc - goal) / L").replace("N = 10, n = 9", "N = 10, n = 19")
    for name, ending in (("lf", "\n"), ("crlf", "\r\n"), ("cr", "\r")):
        (tmp_path / f"{name}.curric").write_bytes(ended(broken, ending).encode())
    outputs = {name: curricc("check", f"{name}.curric", cwd=tmp_path) for name in ("lf", "crlf", "cr")}
    assert {r.returncode for r in outputs.values()} == {1}
    lf = outputs["lf"].stdout
    assert "E020" in lf and "E060" in lf
    for name in ("crlf", "cr"):
        assert outputs[name].stdout.replace(f"{name}.curric", "lf.curric") == lf


# ---------------------------------------------------------------- a UTF-8 byte-order mark


FIRST_LINE = {  # a problem on the first line: (the line, its code); the column is the one without the mark
    "parser": ('curriculum 1x "t"\n', "E001"),
    "keyword glued": ('curriculumx "t"\n', "E015"),
    "unclosed string": ('curriculum x "t\n', "E008"),
    "nesting": ('curriculum x "t" ' + "(" * 70 + "\n", "E012"),
    "NUL": ('curriculum x "t" \x00\n', "E009"),
    "indented": ('  curriculum x "t"\n', "E049"),
}


@pytest.mark.parametrize("case", FIRST_LINE, ids=list(FIRST_LINE))
def test_the_byte_order_mark_is_no_column(case):
    line, code = FIRST_LINE[case]
    plain = places(line.encode())
    assert code in {p[0] for p in plain}
    assert places(BOM + line.encode()) == plain


def test_a_bad_byte_on_the_first_line_is_placed_without_the_mark():
    data = b'curriculum x "t" \xff\n'
    assert places(BOM + data)[0][:3] == places(data)[0][:3] == ("E009", 1, 18)


def test_the_line_under_a_diagnostic_is_printed_without_the_mark(tmp_path):
    (tmp_path / "plain.curric").write_bytes(b'curriculum x "t" ' + b"(" * 70 + b"\n")
    (tmp_path / "marked.curric").write_bytes(BOM + (tmp_path / "plain.curric").read_bytes())
    plain, marked = (curricc("check", f"{n}.curric", cwd=tmp_path).stdout for n in ("plain", "marked"))
    assert "\ufeff" not in marked and marked.replace("marked.curric", "plain.curric") == plain


def test_a_second_mark_is_a_character_not_a_signature():
    (d,) = places(BOM + "\ufeffcurriculum x \"t\"\n".encode())
    assert d[:3] == ("E001", 1, 1)


# ---------------------------------------------------------------- other encodings


@pytest.mark.parametrize("codec, name", [("utf-16-le", "UTF-16 (little-endian)"), ("utf-16-be", "UTF-16 (big-endian)"),
                                         ("utf-32-le", "UTF-32 (little-endian)"), ("utf-32-be", "UTF-32 (big-endian)")])
def test_another_encoding_is_refused_by_its_name(codec, name):
    mark = {"utf-16-le": codecs.BOM_UTF16_LE, "utf-16-be": codecs.BOM_UTF16_BE, "utf-32-le": codecs.BOM_UTF32_LE,
            "utf-32-be": codecs.BOM_UTF32_BE}[codec]
    with pytest.raises(CurricSyntaxError) as err:
        parse_bytes(mark + TUTORIAL.encode(codec), "w.curric")
    (d,) = err.value.diagnostics
    assert (d.code, d.span.line, d.span.column) == ("E009", 1, 1)
    assert name in d.message and "binary" not in d.message and "UTF-8" in d.hints[0]


def test_utf16_without_a_mark_is_named_as_a_guess():
    with pytest.raises(CurricSyntaxError) as err:
        parse_bytes(TUTORIAL.encode("utf-16-le"), "w.curric")
    (d,) = err.value.diagnostics
    assert d.code == "E009" and "looks like UTF-16 (little-endian)" in d.message
    with pytest.raises(CurricSyntaxError) as err:
        parse_bytes(b"curriculum x\n\x00\x01\x02", "b.curric")
    assert "binary" in err.value.diagnostics[0].message  # a NUL in UTF-8 text is still a binary file


def test_check_quotes_a_utf16_line_readably_and_fmt_leaves_the_file_alone(tmp_path):
    path = tmp_path / "windows.curric"
    data = TUTORIAL.replace("steps 400", "steps   400").encode("utf-16")  # with its mark, as Notepad saves it
    path.write_bytes(data)
    checked = curricc("check", "windows.curric", cwd=tmp_path)
    assert checked.returncode == 1 and "error[E009]: this file is UTF-16" in checked.stdout
    assert "   1 | # A one-skill curriculum" in checked.stdout  # the line as the user sees it, not NULs
    for args in (["fmt", "windows.curric"], ["fmt", "--check", "windows.curric"]):
        result = curricc(*args, cwd=tmp_path)
        assert result.returncode == 1 and "UTF-16" in result.stdout
        assert path.read_bytes() == data  # never written back as UTF-8


# ---------------------------------------------------------------- fmt


def test_fmt_keeps_a_utf8_mark_and_writes_newlines(tmp_path):
    canonical = (ROOT / "curricula" / "tutorial.curric").read_bytes()
    marked = tmp_path / "marked.curric"
    marked.write_bytes(BOM + canonical)
    assert curricc("fmt", "--check", "marked.curric", cwd=tmp_path).returncode == 0  # the mark is no format
    ugly = tmp_path / "ugly.curric"
    ugly.write_bytes(BOM + canonical.replace(b"steps 400", b"steps   400").replace(b"\n", b"\r"))
    assert curricc("fmt", "ugly.curric", cwd=tmp_path).returncode == 0
    assert ugly.read_bytes() == BOM + canonical


def test_format_source_reads_every_line_ending():
    from curricdsl.syntax.formatter import format_source

    for ending in ENDINGS:
        assert format_source(ended(TUTORIAL, ending)) == TUTORIAL
    assert parse(ended(TUTORIAL, "\r")).instructions[0].rules[1].span.line == \
        TUTORIAL.split("\n").index("    deliver: award -2 * change(dist(gcm, goal))") + 1
