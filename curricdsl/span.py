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
