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


BOM = "\ufeff"  # a byte-order mark, as Windows editors start a UTF-8 file: a signature, not a character


def normalised(text: str) -> str:
    """The text as the parser reads it: without a leading byte-order mark, every line ending "\\n".

    A line ends at "\\n", "\\r\\n" or a lone "\\r" (Python's universal newlines, and the language server
    protocol's): a file saved with old-Mac line ends is lines, not one line. The mark is not a column: the
    first character after it is column 1. Ending a line changes no column, so a position in this text is the
    same (line, column) in the file as the user's editor shows it."""
    text = text.removeprefix(BOM)
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    return text


def source_lines(text: str) -> list[str]:
    """The lines of a source text, counted as the parser counts them (`normalised`): a line ends at "\\n",
    "\\r\\n" or "\\r", and a leading byte-order mark is no part of the first line. Every other character, a
    vertical tab, a form feed, U+0085 or U+2028 included, is part of its line. Every part of the tool that
    turns positions into lines (diagnostics, the formatter, the compiler's rule texts, the language server)
    splits with this."""
    lines = normalised(text).split("\n")
    if lines[-1] == "":  # a final newline ends the last line; it does not start another
        lines.pop()
    return lines
