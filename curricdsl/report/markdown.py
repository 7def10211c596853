"""The report as Markdown: report.md beside its PNG and GIF files."""

from __future__ import annotations

import html
import re

from curricdsl.report.document import Animation, Code, Document, Heading, Image, Missing, Para, Table


def cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def table(t: Table) -> str:
    align = ["---:" if j in t.numeric else "---" for j in range(len(t.header))]
    lines = ["| " + " | ".join(cell(h) for h in t.header) + " |", "|" + "|".join(align) + "|"]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in t.rows]
    if t.caption:
        lines += ["", f"*{t.caption}*"]
    return "\n".join(lines)


def alt(text: str) -> str:
    """An image's alt text, without what would end it early."""
    return re.sub(r"[\[\]`]", "", text).replace("\n", " ")


def fence(text: str, language: str) -> str:
    ticks = "```"
    while ticks in text:
        ticks += "`"
    return f"{ticks}{language}\n{text.rstrip()}\n{ticks}"


def block(b) -> str:
    if isinstance(b, Heading):
        anchor = f'<a id="{b.anchor}"></a>\n' if b.anchor else ""
        return f"{anchor}{'#' * b.level} {b.text}"
    if isinstance(b, Para):
        return b.text
    if isinstance(b, Table):
        return table(b)
    if isinstance(b, Image):
        return f"![{alt(b.alt or b.caption)}]({b.name})\n\n*{b.caption}*"
    if isinstance(b, Animation):
        still = f"![{alt(b.still.alt or b.still.caption)}]({b.still.name})\n\n" if b.still is not None else ""
        return f"{still}*{b.caption}* Animated: [{b.name}]({b.name})."
    if isinstance(b, Code):
        text = fence(b.text, b.language)
        if not b.summary:
            return text
        summary = re.sub(r"`([^`]+)`", r"<code>\1</code>", html.escape(b.summary))  # no Markdown inside HTML
        return f"<details><summary>{summary}</summary>\n\n{text}\n\n</details>"
    if isinstance(b, Missing):
        return f"> **missing:** {b.what}"
    raise TypeError(f"no Markdown for a {type(b).__name__} block")


def render(doc: Document) -> str:
    toc = [f"- [{h.text}](#{h.anchor})" for h in doc.headings(2) if h.anchor]
    return "\n\n".join([f"# {doc.title}", "\n".join(toc), *(block(b) for b in doc.blocks)]) + "\n"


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
