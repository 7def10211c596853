"""The report as Markdown: report.md beside its PNG and GIF files."""

from __future__ import annotations

import re

from curricdsl.report.document import MARKUP, Animation, Code, Document, Heading, Image, Missing, Para, Table, plain
from curricdsl.report.html import inline as html_inline

# what a Markdown reader takes for markup the report's text never means: the start of an HTML tag, comment or
# autolink (`<s`, `</`, `<!`, `<?`; `<=` is no tag), an entity (`&amp;`), and runs of `*`, `_` or `~` that
# could open or close emphasis or a strikethrough (a run between spaces cannot, nor `_` inside a word)
_TAG = re.compile(r"<(?=[A-Za-z/!?])|&(?=#?[A-Za-z0-9]+;)")
_RUN = re.compile(r"\*+|_+|~+")


def _run(text: str, m: re.Match) -> str:
    before = text[m.start() - 1] if m.start() else " "
    after = text[m.end()] if m.end() < len(text) else " "
    if (before.isspace() and after.isspace()) or (m[0][0] == "_" and before.isalnum() and after.isalnum()):
        return m[0]
    return "".join("\\" + c for c in m[0])


def _escape(text: str) -> str:
    text = _TAG.sub(lambda m: "\\" + m[0], text)
    return _RUN.sub(lambda m: _run(text, m), text)  # the runs' neighbours in the text as escaped


def text(t: str) -> str:
    """Report text (document.py) as Markdown: its code spans, links and escapes kept, and every other
    character a Markdown reader would take for markup escaped, so that it shows as written."""
    t, out, at = str(t), [], 0
    for m in MARKUP.finditer(t):
        inner = f"[{text(m['text'])}](#{m['anchor']})" if m["text"] is not None else m[0]
        out += [_escape(t[at:m.start()]), inner]
        at = m.end()
    return "".join(out) + _escape(t[at:])


def cell(t: str) -> str:
    """Markdown text as a table cell: every `|` not already escaped is (in a code span too: GFM splits the
    row before it reads the spans), and a line break is a space."""
    return re.sub(r"(\\.)|\|", lambda m: m[1] or "\\|", str(t)).replace("\n", " ")


def table(t: Table) -> str:
    align = ["---:" if j in t.numeric else "---" for j in range(len(t.header))]
    lines = ["| " + " | ".join(cell(text(h)) for h in t.header) + " |", "|" + "|".join(align) + "|"]
    lines += ["| " + " | ".join(cell(text(c)) for c in row) + " |" for row in t.rows]
    if t.caption:
        lines += ["", f"*{text(t.caption)}*"]
    return "\n".join(lines)


def alt(t: str) -> str:
    """An image's alt text: plain text, without what would end it early."""
    return _escape(re.sub(r"[\[\]`]", "", plain(t)).replace("\n", " "))


def fence(text: str, language: str) -> str:
    ticks = "```"
    while ticks in text:
        ticks += "`"
    return f"{ticks}{language}\n{text.rstrip()}\n{ticks}"


def block(b) -> str:
    if isinstance(b, Heading):
        anchor = f'<a id="{b.anchor}"></a>\n' if b.anchor else ""
        return f"{anchor}{'#' * b.level} {text(b.text)}"
    if isinstance(b, Para):
        return text(b.text)
    if isinstance(b, Table):
        return table(b)
    if isinstance(b, Image):
        return f"![{alt(b.alt or b.caption)}]({b.name})\n\n*{text(b.caption)}*"
    if isinstance(b, Animation):
        still = f"![{alt(b.still.alt or b.still.caption)}]({b.still.name})\n\n" if b.still is not None else ""
        return f"{still}*{text(b.caption)}* Animated: [{b.name}]({b.name})."
    if isinstance(b, Code):
        fenced = fence(b.text, b.language)
        if not b.summary:
            return fenced
        summary = html_inline(b.summary)  # no Markdown inside HTML
        return f"<details><summary>{summary}</summary>\n\n{fenced}\n\n</details>"
    if isinstance(b, Missing):
        return f"> **missing:** {text(b.what)}"
    raise TypeError(f"no Markdown for a {type(b).__name__} block")


def render(doc: Document) -> str:
    toc = [f"- [{text(h.text)}](#{h.anchor})" for h in doc.headings(2) if h.anchor]
    return "\n\n".join([f"# {text(doc.title)}", "\n".join(toc), *(block(b) for b in doc.blocks)]) + "\n"


def files(doc: Document) -> dict[str, bytes]:
    """Every file report.md links: name -> bytes."""
    out: dict[str, bytes] = {}
    for b in doc.blocks:
        if isinstance(b, Image):
            out[b.name] = b.data
        elif isinstance(b, Animation):
            out[b.name] = b.data
            if b.still is not None:
                out[b.still.name] = b.still.data
    return out
