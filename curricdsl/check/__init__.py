"""Semantic checks of a parsed curriculum: one module per concern, run in the order PASSES declares.

`check(curriculum) -> list[Diagnostic]` runs every pass and returns all problems, errors and warnings, sorted by
place. `analyse(curriculum) -> Context` returns the whole state, among it `types` (id(expression node) ->
"scalar" | "vector" | "boolean") and the resolved tables the compiler reuses. `load(path)` reads, parses and
checks a file.
"""

from __future__ import annotations

from pathlib import Path

from curricdsl.check.context import Context
from curricdsl.check.hand_over import hand_over
from curricdsl.check.inlining import inlining
from curricdsl.check.memory import memory
from curricdsl.check.method import method
from curricdsl.check.names import names
from curricdsl.check.one_frame import one_frame
from curricdsl.check.reproduction import reproduction
from curricdsl.check.shaping import shaping
from curricdsl.check.stages import stages
from curricdsl.check.strategy import strategy
from curricdsl.check.symbols import symbols
from curricdsl.check.types import types
from curricdsl.check.usage import usage
from curricdsl.check.values import values
from curricdsl.diagnostics import Diagnostic, error, sort_key
from curricdsl.syntax import CurricSyntaxError, parse_bytes
from curricdsl.syntax.ast import Curriculum, Span

# Run order: tables first; names before types (types skip what names reported); inlining once the defs are
# typed; values need the world, the strategy the values; shaping's discounts are values; stages need each
# line's strategy, and hand-over starts the hierarchy the method checked; one_frame reads the defs as typed;
# memory counts the rules as resolved; the paper a curriculum reproduces last.
PASSES = (symbols, names, types, method, inlining, one_frame, values, shaping, strategy, hand_over, stages, memory,
          usage, reproduction)


def analyse(curriculum: Curriculum) -> Context:
    ctx = Context(curriculum)
    for run in PASSES:
        try:
            run(ctx)
        except RecursionError:
            ctx.report(error("E012", "an expression is nested too deeply to check", curriculum.span,
                             "split long expressions with `let` or `def`"))
            break
    ctx.diagnostics = _unique(sorted(ctx.diagnostics, key=sort_key))
    return ctx


def check(curriculum: Curriculum) -> list[Diagnostic]:
    """All problems of a parsed curriculum, errors and warnings, in source order."""
    return analyse(curriculum).diagnostics


def load(path: str | Path) -> tuple[Curriculum | None, list[Diagnostic]]:
    """Read, parse and check a file: (the curriculum or None when it does not parse, diagnostics).
    Raises OSError when the file cannot be read."""
    data = Path(path).read_bytes()
    try:
        curriculum = parse_bytes(data, str(path))
    except CurricSyntaxError as exc:
        return None, exc.diagnostics
    return curriculum, check(curriculum)


def _unique(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    seen, out = set(), []
    for d in diagnostics:
        key = (d.code, d.span, d.message)
        if key not in seen:
            seen.add(key)
            out.append(d)
    return out


__all__ = ["PASSES", "analyse", "check", "load", "Context", "Span"]
