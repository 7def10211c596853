"""Parse .curric text into the AST: `parse(text, path) -> Curriculum`, raising CurricSyntaxError with diagnostics."""

from __future__ import annotations

import gc

from lark.exceptions import LarkError

from curricdsl.diagnostics import Diagnostic, error
from curricdsl.syntax import ast
from curricdsl.syntax.ast import Curriculum, Span
from curricdsl.span import normalised, source_lines
from curricdsl.syntax.decode import decode
from curricdsl.syntax.errors import from_lark
from curricdsl.syntax.parser import parse_tokens
from curricdsl.syntax.transform import MAX_DEPTH, Item, TooDeep, make

__all__ = ["parse", "parse_bytes", "CurricSyntaxError", "ast", "Curriculum", "MAX_NESTING", "MAX_DEPTH"]

MAX_NESTING = 64  # brackets open at once; deeper input is refused before parsing
MAX_BYTES = 20_000_000

# Curriculum fields holding one section, and those holding a sequence.
_SINGLE = {"goal": "goal", "analysis": "analysis", "entry": "entry", "strategy": "strategy",
           "formative": "formative", "summative": "summative"}
_MANY = {"objective": "objectives", "assessment": "assessments", "const": "consts", "def": "defs",
         "instruction": "instructions", "revision": "revisions"}


class CurricSyntaxError(Exception):
    """The text is not a curriculum; `diagnostics` says where and why."""

    def __init__(self, diagnostics: list[Diagnostic]):
        super().__init__("; ".join(f"{d.span}: {d.message}" for d in diagnostics))
        self.diagnostics = diagnostics


def parse_bytes(data: bytes, path: str = "<string>") -> Curriculum:
    """Decode (UTF-8, refusing binary and other encodings: curricdsl.syntax.decode) and parse."""
    text = decode(data, path)
    if isinstance(text, Diagnostic):
        raise CurricSyntaxError([text])
    return parse(text, path)


def parse(text: str, path: str = "<string>") -> Curriculum:
    """Parse curriculum text; raise CurricSyntaxError (never anything else) when it is not one. Lines end at
    \\n, \\r\\n or \\r, and a leading byte-order mark is skipped (curricdsl.span.normalised): every position is
    the (line, column) an editor shows."""
    text = normalised(text)
    problems = _prescan(text, path)
    if problems:
        raise CurricSyntaxError(problems)
    source = text if text.endswith("\n") else text + "\n"
    collecting = gc.isenabled()
    gc.disable()  # the parse allocates many small nodes and no cycles: the cyclic collector only costs time
    try:
        header, *sections = parse_tokens(source, path)
    except TooDeep as exc:
        raise CurricSyntaxError([_too_deep(exc.node)]) from None
    except LarkError as exc:
        raise CurricSyntaxError([from_lark(exc, path, source)]) from None
    except RecursionError:
        raise CurricSyntaxError([error("E012", "this file is nested too deeply to read", Span(file=path),
                                       "split long expressions with `let` or `def`")]) from None
    finally:
        if collecting:
            gc.enable()
    return assemble(header, sections, path)


def _too_deep(node) -> Diagnostic:
    s = node.span
    return error("E012", f"this expression is nested more than {MAX_DEPTH} deep", s.model_copy(
        update={"end_line": s.line, "end_column": s.end_column if s.end_line == s.line else s.column + 1}),
        "split it with `let` or `def`: every operator and call adds a level")


def assemble(header: Item, sections: list, path: str) -> Curriculum:
    """The Curriculum node: one field per section, `body` in source order; a repeated section is an error."""
    fields: dict = {"objectives": [], "assessments": [], "consts": [], "defs": [], "instructions": [],
                    "revisions": []}
    problems = []
    for node in sections:
        kind = node.kind
        if kind in _SINGLE:
            first = fields.get(kind)
            if first is not None:
                problems.append(error("E011", f"a second `{kind}` section", _head(node),
                                      f"merge it into the first `{kind}` section",
                                      related=[(f"the first `{kind}` section is here", _head(first))]))
                continue
            fields[kind] = node
        else:
            fields[_MANY[kind]].append(node)
    if problems:
        raise CurricSyntaxError(problems)
    name, title = header.value
    for key in _MANY.values():
        fields[key] = tuple(fields[key])
    return make(Curriculum, name=name, title=title, body=tuple(sections), span=header.span, **fields)


def _head(node) -> Span:
    s = node.span
    return Span(file=s.file, line=s.line, column=s.column, end_line=s.line, end_column=s.column + len(node.kind))


def _prescan(text: str, path: str) -> list[Diagnostic]:
    """Problems lark would report badly: empty input, NUL bytes, tab/space mixes, runaway nesting."""
    if "\x00" in text:
        offset = text.index("\x00")
        line = text.count("\n", 0, offset) + 1
        column = offset - (text.rfind("\n", 0, offset) + 1) + 1
        return [error("E009", "this is a binary file, not curriculum text",
                      Span(file=path, line=line, column=column, end_line=line, end_column=column + 1),
                      "a .curric file is UTF-8 text")]
    if len(text) > MAX_BYTES:
        return [error("E012", f"this file is too large ({len(text)} characters; the limit is {MAX_BYTES})",
                      Span(file=path), "split the curriculum")]
    if not any(line.split("#", 1)[0].strip() for line in source_lines(text)):
        return [error("E010", "this file is empty: a curriculum starts with `curriculum NAME \"title\"`",
                      Span(file=path), "write for example: curriculum shepherding \"Collect, then drive.\"")]
    return _indentation(text, path) + _nesting(text, path)


def _indentation(text: str, path: str) -> list[Diagnostic]:
    first_style = None  # (line number, "tab" | "space")
    for number, line in enumerate(source_lines(text), 1):
        stripped = line.lstrip(" \t")
        if not stripped or stripped.startswith("#"):
            continue
        lead = line[: len(line) - len(stripped)]
        if " " in lead and "\t" in lead:
            return [error("E005", "this line is indented with a mix of tabs and spaces",
                          Span(file=path, line=number, column=1, end_line=number, end_column=len(lead) + 1),
                          "indent with spaces only (4 per level is the canonical style; `curricc fmt` fixes it)")]
        if lead:
            style = "tab" if "\t" in lead else "space"
            if first_style is None:
                first_style = (number, style)
            elif first_style[1] != style:
                return [error("E005", f"this line is indented with {style}s but line {first_style[0]} with "
                                      f"{first_style[1]}s",
                              Span(file=path, line=number, column=1, end_line=number, end_column=len(lead) + 1),
                              "indent with spaces only (4 per level is the canonical style)")]
    return []


def _nesting(text: str, path: str) -> list[Diagnostic]:
    """E012 at the first bracket opened beyond MAX_NESTING. A logical line may continue over `\\` line ends,
    so brackets open at such an end stay open on the next physical line."""
    if text.count("(") + text.count("[") <= MAX_NESTING:  # too few brackets to nest too deeply: skip the scan
        return []
    depth = 0  # brackets open where the line starts (non-zero only after a continued line)
    for number, line in enumerate(source_lines(text), 1):
        could_continue = line.rstrip(" \t").endswith("\\")
        if not could_continue and depth + line.count("(") + line.count("[") <= MAX_NESTING:
            depth = 0  # this line cannot go too deep, and it ends its statement
            continue
        depth, column, continued = _brackets(line, depth)
        if column is not None:
            return [error("E012", f"brackets nested more than {MAX_NESTING} deep",
                          Span(file=path, line=number, column=column, end_line=number, end_column=column + 1),
                          "split the expression with `let` or `def`")]
        if not continued:
            depth = 0
    return []


def _brackets(line: str, depth: int) -> tuple[int, int | None, bool]:
    """(brackets open at the end of the line, the column of the first one beyond MAX_NESTING or None,
    whether a `\\` continues the line), strings and comments skipped as the grammar reads them."""
    in_string, escaped, last = False, False, ""
    for column, ch in enumerate(line, 1):
        if in_string:
            escaped, in_string = (False, True) if escaped else (ch == "\\", ch != '"')
            continue
        if ch == "#":
            return depth, None, False
        if ch == '"':
            in_string = True
        elif ch in "([":
            depth += 1
            if depth > MAX_NESTING:
                return depth, column, False
        elif ch in ")]":
            depth = max(depth - 1, 0)
        if ch not in " \t":
            last = ch
    return depth, None, last == "\\" and not in_string
