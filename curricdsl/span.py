"""A source range: the place a node or a diagnostic refers to."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class Span(BaseModel):
    """A source range: 1-based line and column; end_column is one past the last character."""

    model_config = ConfigDict(frozen=True)

    file: str = "<string>"
    line: int = 1
    column: int = 1
    end_line: int = 1
    end_column: int = 1

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


def source_lines(text: str) -> list[str]:
    """The lines of a source text, counted as the parser counts them: a line ends at "\\n" (a "\\r" just
    before it belongs to the line ending). Every other character, a lone "\\r", a vertical tab, a form feed,
    U+0085 or U+2028 included, is part of its line. Every part of the tool that turns positions into lines
    (diagnostics, the formatter, the compiler's rule texts) splits with this."""
    lines = text.split("\n")
    if lines[-1] == "":  # a final newline ends the last line; it does not start another
        lines.pop()
    return [line[:-1] if line.endswith("\r") else line for line in lines]
