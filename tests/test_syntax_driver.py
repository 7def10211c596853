"""The parser's own lexer and LALR loop (curricdsl.syntax.parser.Driver) against lark's (`lark_parse`): on
the shipped curricula, mutated ones and token soup, both give the same AST with the same spans, or the same
diagnostics. And the one line-splitting rule: characters other editors call line breaks (a form feed,
U+2028, ...) inside comments and strings change no line number anywhere; a lone CR ends a line, as \n and \r\n
do (tests/test_source_reading.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import curricdsl.syntax as syntax
from curricdsl.diagnostics import render_all
from curricdsl.syntax import CurricSyntaxError, parse
from curricdsl.syntax.ast import to_data
from curricdsl.syntax.formatter import format_source
from curricdsl.syntax.parser import lark_parse
from test_syntax_fuzz import _PIECES, TEXTS, mutated

ROOT = Path(__file__).resolve().parents[1]
SAME = settings(max_examples=60, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def same(ours, theirs) -> bool:
    """Equal, or ours refuses a keyword glued to a name (E015), which lark's contextual lexer let through."""
    return ours == theirs or (isinstance(ours, list) and [d[0] for d in ours] == ["E015"])


def both(text: str, monkeypatch):
    """(what our parse gives, what lark's gives): the AST as data with spans, or the diagnostics."""
    def run():
        try:
            return to_data(parse(text, "x.curric"), spans=True)
        except CurricSyntaxError as exc:
            return [(d.code, d.span, d.message, d.hints) for d in exc.diagnostics]

    ours = run()
    with monkeypatch.context() as patch:
        patch.setattr(syntax, "parse_tokens", lark_parse)
        theirs = run()
    return ours, theirs


@pytest.mark.parametrize("text", TEXTS, ids=["shepherding", "tutorial"])
def test_the_shipped_curricula_parse_the_same(text, monkeypatch):
    ours, theirs = both(text, monkeypatch)
    assert ours == theirs and isinstance(ours, dict)


@SAME
@given(mutated())
def test_mutated_curricula_parse_or_fail_the_same(monkeypatch, text):
    ours, theirs = both(text, monkeypatch)
    assert same(ours, theirs)


@SAME
@given(st.lists(_PIECES, max_size=40))
def test_token_soup_parses_or_fails_the_same(monkeypatch, pieces):
    ours, theirs = both("".join(pieces), monkeypatch)
    assert same(ours, theirs)


@pytest.mark.parametrize("snippet", ["<=", "+", "1", "let", "award"])
def test_a_token_is_what_the_parser_state_accepts(snippet, monkeypatch):
    """`<=` in a network limit, `+` in a concurrent line, digits as a rule's position, keywords as names."""
    text = (ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8")
    text = text.replace("    learner spann_r", f"    learner spann_r\n    {snippet} 3", 1) if snippet in ("let", "award") \
        else text
    ours, theirs = both(text, monkeypatch)
    assert ours == theirs


# ---------------------------------------------------------------- one line-splitting rule

ODD = st.sampled_from(["\x0b", "\x0c", "\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\u2029"])


@settings(max_examples=25, deadline=None, derandomize=True)
@given(comment=ODD, string=ODD, tail=ODD)
def test_line_separators_inside_comments_and_strings_move_no_line(comment, string, tail):
    text = TEXTS[1].replace("# progress against", f"# progress{comment} against").replace(
        '"Get behind the flock', f'"Get{string} behind the flock').replace(
        "approach: award approach", f"approach: award approach  # tail{tail}x")
    c = parse(text, "odd.curric")
    rule = c.instructions[0].rules[1]  # `deliver`, on the same line as in the plain tutorial
    assert rule.span.line == TEXTS[1].split("\n").index("    deliver: award -2 * change(dist(gcm, goal))") + 1
    once = format_source(text, "odd.curric")
    assert format_source(once, "odd.curric") == once  # fmt is idempotent: no comment grows
    assert once.count("\n") == format_source(TEXTS[1]).count("\n")
    broken = text.replace("award -2 * change(dist(gcm, goal))", "award -2 * change(dist(gmc, goal))")
    from curricdsl.check import check

    (d,) = [d for d in check(parse(broken, "odd.curric")) if d.code == "E020"]
    shown = render_all([d], {"odd.curric": broken}).splitlines()[1]
    assert shown.endswith("deliver: award -2 * change(dist(gmc, goal))")  # the right line under the position


def test_the_compiler_quotes_the_rule_from_its_own_line():
    from curricdsl.compiler.api import generate

    text = TEXTS[1].replace("# progress against", "# progress\u2028\x0c against")
    g = generate(text.encode("utf-8"), "odd.curric")
    texts = [r.text for r in g.plan.instructions[0].rules]
    assert texts == ["approach: award approach", "deliver: award -2 * change(dist(gcm, goal))",
                     "done: award bonus * (T - t) when dist(gcm, goal) <= goal_radius"]


def test_outside_comments_and_strings_a_separator_is_an_unexpected_character():
    for odd in ("\x0c", "\u2028"):
        with pytest.raises(CurricSyntaxError) as err:
            parse(TEXTS[1].replace("steps 400", f"steps{odd} 400"), "x.curric")
        (d,) = err.value.diagnostics
        line = TEXTS[1].split("\n").index("    steps 400") + 1
        assert (d.code, d.span.line, d.span.column) == ("E001", line, 10)
