"""The report as a list of blocks, written once and rendered twice: as HTML (html.py) and as Markdown
(markdown.py). Text may hold `code` spans in backticks, links to the report's own sections, [text](#anchor),
and backslash escapes (`\\[` is a bracket, not a link); both renderers understand them, and nothing else: any
other character is shown as it is. Text from the curriculum (a paper's title, a file's path) goes in through
literal(), so that its backticks and brackets are shown, not read as the report's own markup."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

# the markup of the report's text: a code span (a run of backticks closed by a run of the same length), a
# backslash escape of an ASCII punctuation character, a link to an anchor of the page
CODE = r"(?P<ticks>`+)(?P<code>.+?)(?<!`)(?P=ticks)(?!`)"
ESCAPE = r"\\(?P<escaped>[!-/:-@\[-`{-~])"
LINK = r"\[(?P<text>(?:\\.|[^\]\\])+)\]\(#(?P<anchor>[A-Za-z0-9_.:-]+)\)"
MARKUP = re.compile(f"{CODE}|{ESCAPE}|{LINK}")


def literal(text: str) -> str:
    """`text` as report text that shows every character of it: its backslashes, backticks and brackets
    escaped."""
    return re.sub(r"([\\`\[\]])", r"\\\1", str(text))


def code_text(match: re.Match) -> str:
    """The content of a code span, as CommonMark reads it: one space stripped from each end when both have
    one (so that a span may begin or end with a backtick)."""
    body = match["code"]
    return body[1:-1] if len(body) > 2 and body[0] == body[-1] == " " and body.strip() else body


def plain(text: str) -> str:
    """Report text without its markup (for an alt text or a page title): code spans' content, links' text,
    escapes undone."""
    def one(m: re.Match) -> str:
        if m["ticks"]:
            return code_text(m)
        return m["escaped"] if m["escaped"] is not None else plain(m["text"])

    return MARKUP.sub(one, str(text))


@dataclass(frozen=True)
class Heading:
    level: int
    text: str
    anchor: str = ""


@dataclass(frozen=True)
class Para:
    text: str


@dataclass(frozen=True)
class Table:
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str = ""
    numeric: tuple[int, ...] = ()  # columns aligned right
    classes: tuple[str, ...] = ()  # a CSS class per row ("" for none), e.g. "revision"


@dataclass(frozen=True)
class Image:
    name: str  # file name beside report.md
    data: bytes  # PNG
    caption: str
    alt: str = ""  # what the figure shows, for a reader who cannot see it (the caption when empty)


@dataclass(frozen=True)
class Animation:
    name: str  # the GIF's file name
    data: bytes  # GIF
    still: Image | None  # the static small multiples the Markdown shows (the HTML shows the GIF alone)
    caption: str
    alt: str = ""


@dataclass(frozen=True)
class Code:
    text: str
    summary: str = ""  # when given, the block is folded under this line
    language: str = ""


@dataclass(frozen=True)
class Missing:
    what: str  # e.g. "Pareto front: no front.npz (the run failed or is missing)"


@dataclass
class Document:
    title: str
    blocks: list = field(default_factory=list)

    def add(self, *blocks) -> None:
        self.blocks.extend(b for b in blocks if b is not None)

    def images(self) -> list[Image]:
        out = []
        for b in self.blocks:
            if isinstance(b, Image):
                out.append(b)
            elif isinstance(b, Animation) and b.still is not None:
                out.append(b.still)
        return out

    def headings(self, level: int = 2) -> list[Heading]:
        return [b for b in self.blocks if isinstance(b, Heading) and b.level == level]
