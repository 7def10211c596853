"""The report as a list of blocks, written once and rendered twice: as HTML (html.py) and as Markdown
(markdown.py). Text may hold `code` spans in backticks and links to the report's own sections,
[text](#anchor); both renderers understand them."""

from __future__ import annotations

from dataclasses import dataclass, field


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
