"""The Pygments lexer: found through its entry point, no error token in any shipped or documented curriculum nor in
any text the parser accepts, and no character lost."""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from pygments.lexers import get_lexer_by_name, get_lexer_for_filename
from pygments.token import Error, Keyword, Name

from curricdsl.highlight import CurricLexer, highlight_html
from curricdsl.syntax import CurricSyntaxError, parse

ROOT = Path(__file__).resolve().parents[1]


def shipped_and_documented() -> dict[str, str]:
    """Every curriculum a user is shown: shipped files, files under docs/, and the examples inside the docs
    (```curric blocks anywhere, and language.md's indented blocks)."""
    texts = {}
    for path in sorted([*ROOT.glob("curricula/*.curric"), *ROOT.glob("docs/**/*.curric")]):
        text = path.read_text(encoding="utf-8")
        if text not in texts.values():  # run stores keep copies of the same few files
            texts[str(path.relative_to(ROOT))] = text
    for path in [ROOT / "README.md", *sorted(ROOT.glob("docs/*.md"))]:
        doc = path.read_text(encoding="utf-8")
        for k, block in enumerate(re.findall(r"```curric\n(.*?)```", doc, re.S)):
            texts[f"{path.name} block {k + 1}"] = block
    language = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
    blocks = re.findall(r"(?:^\n)((?:(?: {4}.*)?\n)+)", language, re.M)
    for k, block in enumerate(b for b in blocks if b.strip()):
        texts[f"language.md indented block {k + 1}"] = textwrap.dedent(block)
    return texts


DOCUMENTED = shipped_and_documented()


def errors(text: str) -> list[tuple[int, str]]:
    tokens = list(CurricLexer().get_tokens_unprocessed(text))
    assert "".join(value for _, _, value in tokens) == text  # nothing lost, nothing added
    return [(index, value) for index, kind, value in tokens if kind in Error]


def test_the_entry_point_finds_the_lexer():
    assert isinstance(get_lexer_by_name("curric"), CurricLexer)
    assert isinstance(get_lexer_for_filename("herd.curric"), CurricLexer)


def test_the_docs_hold_curricula_to_lex():
    assert len(DOCUMENTED) >= 10 and any("language.md" in name for name in DOCUMENTED)


@pytest.mark.parametrize("name", sorted(DOCUMENTED))
def test_no_error_token_in_a_shipped_or_documented_curriculum(name):
    assert errors(DOCUMENTED[name]) == [], name


def test_the_words_get_their_kinds():
    kinds = {value: kind for kind, value in CurricLexer().get_tokens(
        'goal:\n    world strombom(N = 10)\nconst bonus = 1\ninstruction drive teaches driving:\n'
        '    done: award bonus * (T - t) when dist(gcm, goal) <= goal_radius\n')}
    assert kinds["goal"] in Name.Variable.Magic  # the last `goal` is a quantity; the section's is a keyword
    assert kinds["world"] in Keyword and kinds["dist"] in Name.Builtin and kinds["gcm"] in Name.Variable.Magic
    assert kinds["done"] in Name.Label and kinds["bonus"] in Name and kinds["drive"] in Name.Class


@pytest.mark.parametrize("text", ["const a = 1 $ 2\n", "award 1 ` 2\n", 'objective a: "no end\n'])
def test_what_the_grammar_cannot_hold_is_an_error_token(text):
    assert errors(text)


def _parses(text: str) -> bool:
    try:
        parse(text, "doc.curric")
    except CurricSyntaxError:
        return False
    return True


WHOLE = sorted(name for name, text in DOCUMENTED.items() if _parses(text))
_FREE_TEXT = st.text(st.characters(codec="utf-8", exclude_characters='"\\\n\r\x00\x0b\x0c\x1c\x1d\x1e'
                                   '\x85\u2028\u2029'), max_size=30)
_NUMBERS = st.one_of(st.integers(0, 10**9).map(str), st.floats(0, 1e12, allow_nan=False).map(repr),
                     st.sampled_from(["1e-3", "2.", ".5", "7E+2", "0.25e1"]))


@st.composite
def edited_curricula(draw):
    """A documented curriculum with new numbers, comments and strings: edits that keep it parsing."""
    text = DOCUMENTED[draw(st.sampled_from(WHOLE))]
    numbers = list(re.finditer(r"(?<![\w.])\d+(\.\d*)?(?![\w.])", text))
    for match in sorted(draw(st.sets(st.sampled_from(numbers), max_size=5)) if numbers else [],
                        key=lambda m: -m.start()):
        text = text[:match.start()] + draw(_NUMBERS) + text[match.end():]
    lines = text.split("\n")
    for k in draw(st.sets(st.integers(0, len(lines) - 1), max_size=4)):
        lines[k] += "  # " + draw(_FREE_TEXT)
    text = "\n".join(lines)
    return re.sub(r'"[^"\n]*"', lambda m: '"' + draw(_FREE_TEXT) + '"', text, count=draw(st.integers(0, 3)))


def test_some_documented_curricula_parse_whole():
    assert len(WHOLE) >= 4


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(edited_curricula())
def test_text_the_parser_accepts_has_no_error_token(text):
    if _parses(text):
        assert errors(text) == []
    else:  # the lexer still keeps every character
        assert "".join(v for _, _, v in CurricLexer().get_tokens_unprocessed(text)) == text


def test_html_for_the_report():
    html = highlight_html("award 1 when force  # a comment\n", cssclass="curric")
    assert '<div class="curric">' in html and "a comment" in html


def test_the_report_page_shows_the_curriculum_highlighted():
    from curricdsl.report.document import Code, Document
    from curricdsl.report.html import render

    doc = Document("t")
    doc.add(Code("instruction go teaches x \"a\":\n    award 1 when force  # why\n", "the curriculum", "curric"),
            Code("x = 1 < 2\n", "python code", "python"))
    page = render(doc)
    assert '<div class="curric"' in page and 'style="' in page  # colours inline: the page stays one file
    assert "<span" in page.split("python code")[0] and "why" in page
    assert "x = 1 &lt; 2" in page  # other code stays escaped text
