"""The report as one self-contained HTML page: figures and the animation embedded as base64, no links out."""

from __future__ import annotations

import base64
import html
import re

from curricdsl.report.document import (MARKUP, Animation, Code, Document, Heading, Image, Missing, Para, Table,
                                       code_text, plain)

CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0 auto; max-width: 1180px;
       padding: 1em 2em 4em; color: #1d1d1f; line-height: 1.45; }
h1 { border-bottom: 2px solid #444; padding-bottom: .2em; }
h2 { border-bottom: 1px solid #bbb; margin-top: 2.2em; padding-bottom: .15em; }
h3 { margin-top: 1.6em; }
nav { background: #f4f4f6; padding: .6em 1em; border-radius: 6px; font-size: .92em; }
nav ol { margin: .2em 0; padding-left: 1.4em; columns: 2; }
table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: .86em; }
caption { caption-side: bottom; text-align: left; font-size: .9em; color: #555; padding-top: .3em; }
th, td { border: 1px solid #ccc; padding: .25em .55em; vertical-align: top; }
th { background: #eceef2; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr.revision td { background: #f6effa; }
tr.fault td { background: #fdecea; }
tr.pass td:nth-child(2) { color: #1a7f37; font-weight: 600; }
tr.fail td:nth-child(2) { color: #b42318; font-weight: 600; }
figure { margin: 1em 0 1.6em; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: .9em; color: #444; }
p.missing { background: #fff4e0; border-left: 4px solid #e69500; padding: .35em .7em; font-size: .92em; }
details { margin: .6em 0 1.2em; }
summary { cursor: pointer; font-weight: 600; }
pre { background: #f6f8fa; border: 1px solid #ddd; padding: .7em; overflow-x: auto; font-size: .8em;
      line-height: 1.35; }
code { font-family: ui-monospace, "SFMono-Regular", Menlo, Consolas, monospace; font-size: .92em; }
"""


def inline(text: str) -> str:
    """Report text (document.py) as HTML: `code` spans, [links](#anchor) to the page's own sections and
    backslash escapes read, every other character escaped."""
    def one(m: re.Match) -> str:
        if m["ticks"]:
            return f"<code>{html.escape(code_text(m), quote=False)}</code>"
        if m["escaped"] is not None:
            return html.escape(m["escaped"], quote=False)
        return f'<a href="#{m["anchor"]}">{inline(m["text"])}</a>'

    text, out, at = str(text), [], 0
    for m in MARKUP.finditer(text):
        out += [html.escape(text[at:m.start()], quote=False), one(m)]
        at = m.end()
    return "".join(out) + html.escape(text[at:], quote=False)


def _uri(data: bytes, mime: str) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def table(t: Table) -> str:
    out = ["<table>"]
    if t.caption:
        out.append(f"<caption>{inline(t.caption)}</caption>")
    out.append("<thead><tr>" + "".join(f"<th>{inline(h)}</th>" for h in t.header) + "</tr></thead><tbody>")
    for k, row in enumerate(t.rows):
        cls = t.classes[k] if k < len(t.classes) and t.classes[k] else ""
        cells = "".join(f"<td class=\"num\">{inline(c)}</td>" if j in t.numeric else f"<td>{inline(c)}</td>"
                        for j, c in enumerate(row))
        out.append(f"<tr class=\"{cls}\">{cells}</tr>" if cls else f"<tr>{cells}</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def figure(data: bytes, mime: str, caption: str, alt: str) -> str:
    return (f"<figure><img src=\"{_uri(data, mime)}\" alt=\"{html.escape(plain(alt))}\">"
            f"<figcaption>{inline(caption)}</figcaption></figure>")


def block(b) -> str:
    if isinstance(b, Heading):
        anchor = f" id=\"{html.escape(b.anchor)}\"" if b.anchor else ""
        return f"<h{b.level}{anchor}>{inline(b.text)}</h{b.level}>"
    if isinstance(b, Para):
        return f"<p>{inline(b.text)}</p>"
    if isinstance(b, Table):
        return table(b)
    if isinstance(b, Image):
        return figure(b.data, "image/png", b.caption, b.alt or b.caption)
    if isinstance(b, Animation):  # the still shows the same generations: the page carries the GIF alone
        return figure(b.data, "image/gif", b.caption + " (animation)", b.alt or b.caption)
    if isinstance(b, Code):
        pre = _curric(b.text) if b.language == "curric" else f"<pre><code>{html.escape(b.text)}</code></pre>"
        return f"<details><summary>{inline(b.summary)}</summary>{pre}</details>" if b.summary else pre
    if isinstance(b, Missing):
        return f"<p class=\"missing\">missing: {inline(b.what)}</p>"
    raise TypeError(f"no HTML for a {type(b).__name__} block")


def _curric(text: str) -> str:
    """A curriculum highlighted as the editors show it (curricdsl.highlight, Pygments), its colours inline so
    that the page stays one self-contained file."""
    from curricdsl.highlight import highlight_html

    return highlight_html(text, noclasses=True, cssclass="curric")


def render(doc: Document) -> str:
    toc = "".join(f"<li><a href=\"#{html.escape(h.anchor)}\">{inline(h.text)}</a></li>"
                  for h in doc.headings(2) if h.anchor)
    body = "\n".join(block(b) for b in doc.blocks)
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(plain(doc.title))}</title>\n<style>{CSS}</style>\n</head>\n<body>\n"
            f"<h1>{inline(doc.title)}</h1>\n<nav><strong>Contents</strong><ol>{toc}</ol></nav>\n{body}\n"
            "</body>\n</html>\n")
