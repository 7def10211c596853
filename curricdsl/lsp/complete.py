"""Completion: section keywords at the margin, a section's statements inside it, and the names in scope after them.

Read from the text around the cursor (which need not parse while it is being typed) and from the last
analysis of the document that did parse.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from curricdsl.lsp.index import Document
from curricdsl.span import source_lines
from curricdsl.lsp.words import SECTION_STATEMENTS, SECTIONS, strategy_settings, world_names

_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_.]*")


@dataclass(frozen=True)
class Item:
    label: str
    kind: str  # an LSP CompletionItemKind name: Keyword, Variable, Function, Constant, Class, Module, Field
    detail: str = ""


def completions(text: str, line: int, column: int, doc: Document | None) -> list[Item]:
    """What may be typed at the 1-based (line, column) of `text`; `doc` is its last analysis that parsed."""
    lines = source_lines(text)  # the checker's lines and columns: the server converted the editor's position
    current = lines[line - 1] if 1 <= line <= len(lines) else ""
    before = current[:column - 1]
    if "#" in before or before.count('"') % 2:  # in a comment or a string
        return []
    words = _WORD.findall(before)
    typing = bool(before) and (before[-1].isalnum() or before[-1] in "_.")
    previous = words[-2] if typing and len(words) > 1 else (words[-1] if words and not typing else None)
    if not before.strip() or (typing and len(words) == 1 and before.strip() == words[0]):
        if not current[:1].isspace():
            return [Item(word, "Keyword", "section") for word in SECTIONS]
        section = _section(lines, line)
        statements = [Item(word, "Keyword", f"in {section}") for word in SECTION_STATEMENTS.get(section, ())]
        if section == "strategy":
            statements += [Item(name, "Field", "strategy setting") for name in strategy_settings()]
        return statements
    return _after(previous, _section(lines, line), _header(lines, line), doc, _typed_lets(lines, line))


_LET = re.compile(r"^[ \t]+(?:add[ \t]+)?let[ \t]+([A-Za-z_][A-Za-z0-9_]*)[ \t]*=")


def _typed_lets(lines: list[str], line: int) -> list[str]:
    """The lets written above the cursor in its block, parsed or not (the text is being typed)."""
    names = []
    for k in range(min(line, len(lines)) - 2, -1, -1):
        text = lines[k]
        if text[:1] not in ("", " ", "\t", "#") and text.strip():
            break
        match = _LET.match(text)
        if match:
            names.append(match.group(1))
    return names[::-1]


def _after(previous: str | None, section: str, header: str, doc: Document | None,
           typed_lets: list[str] = ()) -> list[Item]:
    symbols = doc.symbols if doc is not None else []
    of = lambda *kinds: [s for s in symbols if s.kind in kinds]  # noqa: E731
    if previous in ("with", "revise", "baseline", "concurrent") and section != "assessment":
        return [Item(s.name, "Class", s.kind) for s in of("instruction", "revision")]
    if previous == "on":
        return [Item(s.name, "Module", "assessment") for s in of("assessment")]
    if previous in ("train", "teaches", "objective", "hierarchy"):
        return [Item(s.qualified, "Class", "skill") for s in of("skill")]
    names = [Item(name, "Function" if kind == "builtin" and name not in ("pi", "bias") else "Variable",
                  text.splitlines()[-1][:80]) for name, (kind, text) in world_names().items()]
    names += [Item(s.name, "Constant", "const") for s in of("const")]
    names += [Item(s.name, "Function", "def") for s in of("def")]
    owner = header.split()[1] if header.startswith(("instruction ", "revise ")) and len(header.split()) > 1 else None
    if header.startswith("revise ") and " as " in header:
        owner = header.split(" as ")[1].split()[0].rstrip(":")
    lets = [s.name for s in of("let") if s.owner == owner]
    names += [Item(name, "Variable", f"let in {owner}") for name in dict.fromkeys(lets + list(typed_lets))]
    if section == "def":
        params = re.search(r"\(([^)]*)\)", header)
        names += [Item(p.strip(), "Variable", "parameter") for p in (params.group(1).split(",") if params else [])
                  if p.strip()]
    return names


def _header(lines: list[str], line: int) -> str:
    """The section line the cursor is under: the nearest line above (or at) it that starts at the margin."""
    for k in range(min(line, len(lines)) - 1, -1, -1):
        text = lines[k]
        if text[:1] not in ("", " ", "\t", "#") and text.strip():
            return text.strip()
    return ""


def _section(lines: list[str], line: int) -> str:
    word = _header(lines, line).split(" ", 1)[0].rstrip(":")
    return word
