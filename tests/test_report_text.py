"""Text from the curriculum in the report (a paper's title, the curriculum's path, names, rule sources): shown
as written in both renderers, never read as HTML or Markdown, and never breaking a Markdown table; the report's
own markup (code spans, links to its sections) still works."""

from __future__ import annotations

from html.parser import HTMLParser
from pathlib import Path

import pytest

from curricdsl.report import html, markdown, sections, verdict
from curricdsl.report.document import Document, Heading, Image, Para, Table, literal, plain
from curricdsl.report.load import Evaluation
from curricdsl.report.paper import Paper
from curricdsl.report.replayed import Replayed

markdown_it = pytest.importorskip("markdown_it")

TITLE = (r'<script>alert(1)</script> & &amp; a < b | c \| d "q" `tick` **bold** _it_ 2*x + 3*y ~~gone~~ '
         r"[link](#verdict) <b>b</b> # αβγ — " + "very long " * 40 + "\\")
PATH = r"curricula/my `odd` <i>|*file*|</i>.curric"


def md_tokens(text: str):
    """The inline tokens of a Markdown document, as a GFM-like reader sees it (tables, strikethrough)."""
    parser = markdown_it.MarkdownIt("commonmark").enable(["table", "strikethrough"])
    return parser.parse(text)


def md_cells(text: str) -> list[list[str]]:
    """Each table row's cells (th or td), as plain text, from the Markdown."""
    rows, row = [], None
    for token in md_tokens(text):
        if token.type == "tr_open":
            row = []
        elif token.type == "tr_close":
            rows.append(row)
            row = None
        elif token.type == "inline" and row is not None:
            row.append("".join(c.content for c in token.children if c.type in ("text", "code_inline")))
    return rows


def md_markup(text: str) -> set[str]:
    """The kinds of inline markup in a Markdown text (raw HTML, emphasis, strikethrough, code, links), but for
    the renderer's own anchors (`<a id="..."></a>` before a heading)."""
    kinds = set()
    for token in md_tokens(text.replace('<a id="formative-x"></a>', "")):
        if token.type == "html_block":
            kinds.add("html_block")
        for child in token.children or ():
            if child.type in ("html_inline", "em_open", "strong_open", "s_open", "code_inline", "link_open"):
                kinds.add(child.type)
    return kinds


class Page(HTMLParser):
    """Every element's tag and the text of the page's paragraphs and table cells."""

    def __init__(self):
        super().__init__()
        self.tags, self.texts, self._text = [], [], None

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        if tag in ("p", "th", "td"):
            self._text = []

    def handle_endtag(self, tag):
        if tag in ("p", "th", "td") and self._text is not None:
            self.texts.append("".join(self._text))
            self._text = None

    def handle_data(self, data):
        if self._text is not None:
            self._text.append(data)


def page(doc: Document) -> Page:
    p = Page()
    p.feed(html.render(doc))
    return p


def evaluation(path: str = PATH) -> Evaluation:
    summary = {"curriculum": {"name": "odd", "path": path}, "preset": {"name": "smoke"}, "seeds": [1], "rows": []}
    return Evaluation(Path("."), summary, None, None, [], {})


def verdict_doc(title: str = TITLE) -> Document:
    doc = Document("Evaluation of odd")
    doc.add(*verdict.blocks(evaluation(), [], Paper(title, {})))
    return doc


def test_a_papers_title_shows_as_written_in_the_markdown_and_reads_as_no_markup():
    text = markdown.render(verdict_doc())
    assert md_markup(text) <= {"em_open"}  # the caption's own emphasis, nothing from the title
    paragraph = next(t for t in md_tokens(text) if t.type == "inline" and "reproduces" in t.content)
    shown = "".join(c.content for c in paragraph.children if c.type == "text")
    assert shown == f"0 of 0 rows passed; the diagnoses found 0 faults in 0 rows. The curriculum reproduces {TITLE}: " \
                    "its rates stand beside ours."


def test_a_papers_title_with_pipes_and_backslashes_keeps_the_markdown_table_whole():
    rows = md_cells(markdown.render(verdict_doc()))
    assert rows[0] == ["row", "verdict", "success rate [95% CI]", f"paper ({TITLE})",
                       "the paper's rate within our interval"]


def test_a_papers_title_is_escaped_text_in_the_html():
    p = page(verdict_doc())
    assert "script" not in p.tags and "b" not in p.tags and "code" not in p.tags and "a" not in p.tags
    assert f"paper ({TITLE})" in p.texts
    assert any(f"reproduces {TITLE}:" in t for t in p.texts)


def test_the_curriculums_path_shows_as_written_in_both_renderers():
    doc = Document("Evaluation of odd")
    sections.intro(doc, evaluation(), Replayed([]))
    doc.add(Table(("what", "value"), (("curriculum", f"odd ({literal(PATH)})"),)))
    text = markdown.render(doc)
    assert md_markup(text) == {"code_inline"}  # `odd` and `smoke`, the report's own code spans
    assert any(f"({PATH})" in t for t in page(doc).texts)
    assert md_cells(text)[1] == ["curriculum", f"odd ({PATH})"]
    intro = next(t for t in md_tokens(text) if t.type == "inline" and t.content.startswith("Curriculum"))
    assert f"({PATH})" in "".join(c.content for c in intro.children if c.type == "text")


@pytest.mark.parametrize("name", ["_x_", "__init__", "a_b_c"])
def test_a_name_with_underscores_is_no_emphasis_in_the_markdown(name):
    doc = Document("Evaluation of odd")
    doc.add(Heading(2, f"{name} ({name})", "formative-x"),
            Table(("row", "source"), ((f"[{name} (drive)](#formative-x)", f"award 2*{name} + 3*{name}"),)))
    text = markdown.render(doc)
    assert md_markup(text) == {"link_open"}
    assert md_cells(text)[1] == [f"{name} (drive)", f"award 2*{name} + 3*{name}"]
    tokens = md_tokens(text)
    heading = next(tokens[k + 1] for k, t in enumerate(tokens) if t.type == "heading_open" and t.tag == "h2")
    assert "".join(c.content for c in heading.children) == f"{name} ({name})"


def test_the_reports_own_code_spans_and_links_still_work_in_both_renderers():
    doc = Document("Evaluation of odd")
    doc.add(Para("the rule `a|b` of [the row](#formative-x), `` a`b ``, and \\[not a link\\](#x)"),
            Table(("rule",), (("`a|b`",),)))
    text = markdown.render(doc)
    assert md_markup(text) == {"code_inline", "link_open"}
    assert md_cells(text)[1] == ["a|b"]
    rendered = html.render(doc)
    assert "<code>a|b</code>" in rendered and '<a href="#formative-x">the row</a>' in rendered
    assert "<code>a`b</code>" in rendered and "[not a link](#x)" in rendered


def test_alt_texts_and_titles_are_plain_text():
    assert plain(f"the `rule` of [the row](#x) {literal('a[b]`c`')}") == "the rule of the row a[b]`c`"
    doc = Document("Evaluation of `odd`")
    doc.add(Image("x.png", b"", "caption", f"alt of {literal('<b>` [x]')}"))
    rendered = html.render(doc)
    assert 'alt="alt of &lt;b&gt;` [x]"' in rendered and "<title>Evaluation of odd</title>" in rendered
    assert "![alt of \\<b> x](x.png)" in markdown.render(doc)


REASON = r"<script>x</script> & | `a` **b** | [c](#verdict) \| d"


def revised_evaluation() -> Evaluation:
    from curricdsl.report.load import Row

    source = (Path(__file__).parent.parent / "curricula" / "tutorial.curric").read_text()
    source += f'\nrevise drive as drive_quiet "{REASON.replace(chr(92), chr(92) * 2)}":\n    remove deliver\n'
    base = {"kind": "formative", "skill": "driving", "assessment": "drive_env", "runs": 1, "evaluated_runs": 0,
            "successful_runs": 0, "success_rate": None, "fitness": None, "pass_rates": []}
    rows = [Row(base | {"key": "formative/drive", "label": "driving (drive)", "instruction": "drive"}, []),
            Row(base | {"key": "formative/drive_quiet", "label": "driving (drive_quiet, revises drive)",
                        "instruction": "drive_quiet", "revises": "drive"}, [])]
    return Evaluation(Path("."), {"rows": [r.summary for r in rows]}, None, source, rows, {})


def test_a_revisions_reason_is_in_its_section_as_written():
    from curricdsl.report.code import Compiled

    doc = Document("Evaluation of tutorial")
    sections.revisions(doc, revised_evaluation(), Compiled(None, "not compiled here", {}))
    text = markdown.render(doc)
    why = next(t for t in md_tokens(text) if t.type == "inline" and t.content.startswith("Why"))
    assert "".join(c.content for c in why.children if c.type in ("text", "code_inline")) == \
        f"Why drive_quiet revises drive: {REASON}"
    assert {c.type for c in why.children} <= {"text", "code_inline"}
    assert f"Why drive_quiet revises drive: {REASON}" in page(doc).texts


@pytest.mark.parametrize(("written", "escaped"), [("<i>x <b> a_b", "\\<i>x \\<b> a_b"),
                                                ("<i> <i> <i>a _b", "\\<i> \\<i> \\<i>a \\_b"),
                                                ("&amp; a__b_c *d*", "\\&amp; a__b_c \\*d\\*")])
def test_the_markdown_escapes_what_it_must_and_no_more(written, escaped):
    """A tag escaped before a run of `_` or `*` once shifted where the run's neighbours were looked up: a name's
    `_` was escaped for nothing, and a run near the end of the text raised IndexError."""
    assert markdown.text(written) == escaped
    assert md_markup(escaped) == set()
