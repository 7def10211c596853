"""Any input at all - random, mutated, binary, non-UTF-8, empty, huge, deeply nested - gets diagnostics from
parse and check, never an exception; what parses also formats and re-parses."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings, strategies as st

from curricdsl.check import check
from curricdsl.diagnostics import Diagnostic, render_all
from curricdsl.syntax import CurricSyntaxError, parse, parse_bytes
from curricdsl.syntax.ast import Curriculum, to_data
from curricdsl.syntax.formatter import print_curriculum

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = [ROOT / "curricula" / "shepherding.curric", ROOT / "curricula" / "tutorial.curric"]
TEXTS = [p.read_text(encoding="utf-8") for p in SHIPPED]
FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def run_everything(data: bytes) -> list[Diagnostic]:
    """The whole front end on raw bytes: only CurricSyntaxError may escape parse, nothing may escape check."""
    try:
        curriculum = parse_bytes(data, "fuzz.curric")
    except CurricSyntaxError as exc:
        assert exc.diagnostics, "a syntax error carries at least one diagnostic"
        diagnostics = exc.diagnostics
        assert all(d.is_error for d in diagnostics)
    else:
        assert isinstance(curriculum, Curriculum)
        diagnostics = check(curriculum)
        try:
            text = print_curriculum(curriculum, data.decode("utf-8"))
        except CurricSyntaxError as exc:  # only "too deep to print" is allowed
            assert {d.code for d in exc.diagnostics} == {"E012"}
        else:
            if "E050" not in {d.code for d in diagnostics}:  # a repeated statement is printed once: not kept
                assert to_data(parse(text, "fuzz.curric")) == to_data(curriculum)
    for d in diagnostics:
        assert d.code[0] in "EW" and len(d.code) == 4
        assert d.span.line >= 1 and d.span.column >= 1
    render_all(diagnostics, {"fuzz.curric": data.decode("utf-8", errors="replace")})
    return diagnostics


@FUZZ
@given(st.binary(max_size=400))
def test_random_bytes(data):
    run_everything(data)


@FUZZ
@given(st.text(alphabet=st.characters(codec="utf-8"), max_size=300))
def test_random_text(text):
    run_everything(text.encode("utf-8"))


_PIECES = st.sampled_from(["curriculum x\n", "goal:\n", "    ", "\t", "skill a", " measure ", "dist(", ")",
                           "(", "[", "]", ",", ":", "award ", "punish ", " when ", " else ", "let ", "=", "1",
                           "gcm", "shepherd", "\n", "#", '"', "instruction i teaches a:\n", "analysis:\n",
                           "revise i as j:\n", "replace 1 with ", "remove 2\n", "summative on e:\n", "-", "**",
                           "and", "not ", "prev(", "const c = ", "def f(x) = ", "assessment e:\n", "start ",
                           "sheep scattered in box(0, 0, 1, 1)", ";", "1e999", "\x00", "\r\n"])


@FUZZ
@given(st.lists(_PIECES, max_size=40))
def test_token_soup(pieces):
    run_everything("".join(pieces).encode("utf-8"))


@st.composite
def mutated(draw):
    text = draw(st.sampled_from(TEXTS))
    for _ in range(draw(st.integers(1, 4))):
        at = draw(st.integers(0, len(text)))
        action = draw(st.sampled_from(["delete", "insert", "duplicate_line", "swap"]))
        if action == "delete":
            text = text[:at] + text[at + draw(st.integers(1, 30)):]
        elif action == "insert":
            text = text[:at] + draw(st.sampled_from([":", "(", ")", "\n", "    ", "\t", "#", "x", "1", '"', "and",
                                                     "\ufeff", "é"])) + text[at:]
        elif action == "duplicate_line":
            lines = text.splitlines(True)
            i = min(at % max(len(lines), 1), len(lines) - 1)
            lines.insert(i, lines[i])
            text = "".join(lines)
        else:
            lines = text.splitlines(True)
            i = at % max(len(lines) - 1, 1)
            lines[i:i + 2] = lines[i:i + 2][::-1]
            text = "".join(lines)
    return text


@FUZZ
@given(mutated())
def test_mutated_shipped_curricula(text):
    run_everything(text.encode("utf-8"))


def test_empty_and_blank_inputs():
    for data in (b"", b"\n\n", b"   ", b"# just a comment\n", b"\xef\xbb\xbf"):
        assert [d.code for d in run_everything(data)] == ["E010"]


def test_binary_and_non_utf8():
    assert run_everything(b"curriculum x\n\x00\x01")[0].code == "E009"
    latin1 = TEXTS[1].replace("flock", "fl\xf6ck").encode("latin-1")
    d = run_everything(latin1)[0]
    assert d.code == "E009" and d.span.line == TEXTS[1].splitlines().index(
        next(line for line in TEXTS[1].splitlines() if "flock" in line)) + 1


def test_deeply_nested_brackets():
    deep = "curriculum x\nconst c = " + "(" * 500 + "1" + ")" * 500 + "\n"
    assert [d.code for d in run_everything(deep.encode())] == ["E012"]


def test_huge_flat_expression():
    long_sum = "curriculum x\nconst c = " + " + ".join(["1"] * 5000) + "\n"
    codes = {d.code for d in run_everything(long_sum.encode())}
    assert codes <= {"E012", "E049", "W001"} and codes


def test_huge_file_of_consts():
    text = "curriculum x\n" + "".join(f"const c{i} = {i}\n" for i in range(3000))
    diagnostics = run_everything(text.encode())
    assert sum(d.code == "W001" for d in diagnostics) == 3000
