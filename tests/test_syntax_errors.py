"""Raw parse failures become friendly diagnostics: code, place, message and hint are pinned."""

from __future__ import annotations

import pytest

from curricdsl.syntax import CurricSyntaxError, parse, parse_bytes

HEAD = 'curriculum x "t"\n'


def failure(text: str):
    with pytest.raises(CurricSyntaxError) as info:
        parse(text, "bad.curric")
    (d,) = info.value.diagnostics
    return d


@pytest.mark.parametrize("text, code, line, column, words", [
    (HEAD + "goal\n    world strombom\n", "E002", 2, 5, "missing `:`"),
    (HEAD + "analysis:\n    skill a\n        skill b measure 1\n", "E002", 3, 12, "missing `:`"),
    (HEAD + "const a = (1 + 2\n", "E003", 2, 11, "`(` is never closed"),
    (HEAD + "entry:\n    act heading in [0, 1\n", "E003", 3, 20, "`[` is never closed"),
    (HEAD + "analysys:\n    skill a measure 1\n", "E004", 2, 1, "unknown section keyword `analysys`"),
    (HEAD + "entry:\n    sens gcm\n", "E004", 3, 5, "unknown statement keyword `sens`"),
    (HEAD + "goal:\n\t world strombom\n", "E005", 3, 1, "mix of tabs and spaces"),
    (HEAD + "goal:\n\tworld strombom\nanalysis:\n    skill a measure 1\n", "E005", 5, 1, "line 3 with tabs"),
    (HEAD + "  const a = 1\n", "E006", 2, 1, "unexpected indentation"),
    (HEAD + "goal:\n    world strombom\n  expert strombom\n", "E006", 4, 1, "matches no enclosing block"),
    (HEAD + "const a = 1 2\n", "E007", 2, 13, "after a complete expression"),
    (HEAD + "objective a: \"open\n", "E008", 2, 14, "not closed"),
    ("const a = 1\n", "E010", 1, 1, "starts with `curriculum"),
    (HEAD + "analysis:\n", "E013", 2, 1, "the file ends after `analysis:`: the block is empty"),
    (HEAD + "const a = 1 +\n", "E001", 2, 14, "ends too early"),
    (HEAD + "const a = 1 $ 2\n", "E001", 2, 13, "unexpected character `$`"),
    (HEAD + "goal:\n    world strombom\ngoal:\n    expert strombom\n", "E011", 4, 1, "a second `goal`"),
])
def test_friendly_syntax_errors(text, code, line, column, words):
    d = failure(text)
    assert (d.code, d.span.line, d.span.column) == (code, line, column), d.render(text)
    assert words in d.message
    assert d.span.file == "bad.curric"


def test_misspelt_keyword_suggests_the_right_one():
    d = failure(HEAD + "sumative on e:\n    expert\n")
    assert "did you mean `summative`?" in d.hints


def test_second_section_points_at_the_first():
    d = failure(HEAD + "formative:\n    train a with b on c\nformative:\n    train a with b on c\n")
    ((what, where),) = d.related
    assert "first" in what and where.line == 2


def test_rendering_shows_the_line_and_a_caret_under_the_span():
    text = HEAD + "const a = 1 +\n"
    lines = failure(text).render(text).splitlines()
    assert lines[0].startswith("bad.curric:2:14: error[E001]: ")
    assert lines[1].endswith("const a = 1 +")
    assert lines[2].index("^") == lines[1].index("const") + len("const a = 1 +")


def test_bytes_that_are_not_text():
    with pytest.raises(CurricSyntaxError) as info:
        parse_bytes(HEAD.encode() + b"const a = \xff\n", "b.curric")
    (d,) = info.value.diagnostics
    assert (d.code, d.span.line, d.span.column) == ("E009", 2, 11)
    with pytest.raises(CurricSyntaxError) as info:
        parse_bytes(b"\x7fELF\x02\x01\x00\x00", "b.curric")
    assert info.value.diagnostics[0].code == "E009"


@pytest.mark.parametrize("line, hint", [
    ("learner spann_r nonfinite = worst", "write `nonfinite worst`"),
    ("learner spann_r population=30", "write `population 30`"),
    ("hidden 10 until =", "write `until 1`"),
])
def test_a_setting_written_with_an_equals_sign_gets_its_spelling(line, hint):
    """A train hint once taught `nonfinite = worst`; settings are `name value` pairs."""
    d = failure(HEAD + "strategy:\n    " + line + "\n")
    assert d.code == "E001" and "without `=`" in d.message and d.span.line == 3
    assert d.hints[0] == hint


@pytest.mark.parametrize("text, code, line, column, header", [
    (HEAD + "goal:\nanalysis:\n    skill a measure 1\n", "E001", 2, 1, "goal:"),
    (HEAD + "entry:\n    # nothing yet\n\nconst c = 1\n", "E001", 2, 1, "entry:"),
    (HEAD + "assessment a:\nstrategy:\n    learner spann_r\n", "E001", 2, 1, "assessment a:"),
    (HEAD + "instruction i teaches s:\nformative:\n", "E001", 2, 1, "instruction i teaches s:"),
    (HEAD + "revise a as b:\nconst c = 1\n", "E001", 2, 1, "revise a as b:"),
    (HEAD + "summative on a:\nconst c = 1\n", "E001", 2, 1, "summative on a:"),
    (HEAD + "analysis:\n    skill top:\n    skill b measure 1\n", "E001", 3, 5, "skill top:"),
    (HEAD + "analysis:\n    skill top:\nentry:\n", "E001", 3, 5, "skill top:"),
    (HEAD + "formative:  # later\n", "E013", 2, 1, "formative:"),
])
def test_an_empty_block_is_reported_at_its_header(text, code, line, column, header):
    """Not as `unexpected analysis` at the next section."""
    d = failure(text)
    assert (d.code, d.span.line, d.span.column) == (code, line, column)
    assert f"`{header}`" in d.message and "empty" in d.message
    assert d.hints[0].startswith("indent its statements under it, e.g. `    ")


def test_a_non_ascii_letter_is_refused_with_a_hint_that_names_are_ascii():
    d = failure(HEAD + "const αβ = 1\n")
    assert (d.code, d.span.line, d.span.column) == ("E001", 2, 7) and "`α`" in d.message
    assert d.hints[0].startswith("names are ASCII letters (a-z, A-Z), digits and `_`")
