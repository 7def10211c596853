"""Diagnostics: what is wrong, where, and how to fix it; rendered like a compiler's messages or as JSON."""

from __future__ import annotations

import json
from typing import Iterable, Literal, Sequence

from pydantic import BaseModel, ConfigDict

from curricdsl.span import Span, source_lines

Severity = Literal["error", "warning"]

_RED, _YELLOW, _BLUE, _BOLD, _RESET = "\033[31m", "\033[33m", "\033[34m", "\033[1m", "\033[0m"


class Diagnostic(BaseModel):
    """One problem found in a curriculum. `code` is E0nn (error) or W0nn (warning); see docs/errors.md."""

    model_config = ConfigDict(frozen=True)

    code: str
    severity: Severity = "error"
    message: str
    span: Span
    hints: tuple[str, ...] = ()
    related: tuple[tuple[str, Span], ...] = ()  # (what, where): e.g. the first of two duplicate definitions

    @property
    def is_error(self) -> bool:
        return self.severity == "error"

    def to_json(self) -> dict:
        """The editor-facing form: code, severity, message, span (file, line, column, end), hints."""
        return {
            "code": self.code,
            "severity": self.severity,
            "message": self.message,
            "span": self.span.model_dump(),
            "hints": list(self.hints),
            "related": [{"message": what, "span": where.model_dump()} for what, where in self.related],
        }

    def render(self, source: str | None = None, colour: bool = False) -> str:
        """`path:line:col: error[E0nn]: message`, the source line, a caret/tilde run under the span, hints."""
        paint = (lambda text, code: f"{code}{text}{_RESET}") if colour else (lambda text, code: text)
        tone = _RED if self.is_error else _YELLOW
        lines = [
            f"{paint(str(self.span), _BOLD)}: {paint(f'{self.severity}[{self.code}]', tone + _BOLD)}: {self.message}"
        ]
        lines += _excerpt(source, self.span, paint, tone)
        for what, where in self.related:
            lines.append(f"{where}: note: {what}")
            lines += _excerpt(source if where.file == self.span.file else None, where, paint, _BLUE)
        for hint in self.hints:
            lines.append(f"  {paint('hint', _BLUE + _BOLD)}: {hint}")
        return "\n".join(lines)


_LINES_CACHE: dict[int, tuple[str, list[str]]] = {}


def _lines_of(source: str) -> list[str]:
    """The source's lines (curricdsl.span.source_lines), remembered for the source last rendered (many
    diagnostics share one file)."""
    cached = _LINES_CACHE.get(id(source))
    if cached is None or cached[0] is not source:
        _LINES_CACHE.clear()
        cached = _LINES_CACHE[id(source)] = (source, source_lines(source))
    return cached[1]


_INVISIBLE = {code: "\ufffd" for code in [*range(0x20), 0x7F, 0x85, 0x2028, 0x2029]}


def _visible(line: str) -> str:
    """A source line safe to print: control characters and line separators (a lone CR, a form feed, U+2028)
    shown as one replacement character each, so the terminal does not break the line and the caret stays in
    its column."""
    return line.translate(_INVISIBLE)


def _excerpt(source: str | None, span: Span, paint, tone) -> list[str]:
    if source is None:
        return []
    text_lines = _lines_of(source)
    if not 1 <= span.line <= len(text_lines):
        return []
    line = _visible(text_lines[span.line - 1].expandtabs(1))
    if len(line) > 200:  # a huge line: show the part around the column
        lo = max(0, span.column - 80)
        line, offset = line[lo : lo + 160], lo
    else:
        offset = 0
    start = max(span.column - 1 - offset, 0)
    room = max(len(line) - start, 1)  # a caret past the end of the line still shows
    width = span.end_column - span.column if span.end_line == span.line else room  # multi-line: to the end
    width = min(max(width, 1), room)
    marker = "^" + "~" * (width - 1)
    gutter = f"{span.line:>4} | "
    return [f"{gutter}{line}", " " * len(gutter) + " " * start + paint(marker, tone)]


def render_all(diagnostics: Iterable[Diagnostic], sources: dict[str, str] | None = None, colour: bool = False) -> str:
    sources = sources or {}
    return "\n".join(d.render(sources.get(d.span.file), colour) for d in diagnostics)


def to_json(diagnostics: Sequence[Diagnostic]) -> str:
    return json.dumps([d.to_json() for d in diagnostics], indent=2)


def sort_key(d: Diagnostic) -> tuple:
    return (d.span.file, d.span.line, d.span.column, d.code)


def _diagnostic(severity: Severity, code: str, message: str, span: Span, hints, related) -> Diagnostic:
    # built from our own checked values: construct without validation (a big file can have thousands)
    return Diagnostic.model_construct(code=code, severity=severity, message=message, span=span,
                                      hints=tuple(h for h in hints if h), related=tuple(related))


def error(code: str, message: str, span: Span, *hints: str, related=()) -> Diagnostic:
    return _diagnostic("error", code, message, span, hints, related)


def warning(code: str, message: str, span: Span, *hints: str, related=()) -> Diagnostic:
    return _diagnostic("warning", code, message, span, hints, related)


def did_you_mean(word: str, candidates: Iterable[str]) -> str | None:
    """A 'did you mean' hint for a misspelt word, or None."""
    import difflib

    found = difflib.get_close_matches(word, sorted(set(candidates)), n=1, cutoff=0.6)
    if not found:
        lowered = {c.lower(): c for c in candidates}
        if word.lower() in lowered:
            found = [lowered[word.lower()]]
    return f"did you mean `{found[0]}`?" if found else None
