"""The outline of a curriculum: its sections under the numbers of the ten Dick-and-Carey steps, with their parts."""

from __future__ import annotations

from dataclasses import dataclass, field

from curricdsl.lsp.words import STEP_OF
from curricdsl.span import Span
from curricdsl.syntax import ast as A


@dataclass
class Entry:
    """One outline entry: `kind` is an LSP SymbolKind name (Module, Class, Function, ...)."""

    name: str
    detail: str
    kind: str
    span: Span
    selection: Span
    children: list["Entry"] = field(default_factory=list)


def outline(curriculum: A.Curriculum) -> list[Entry]:
    """The header, then one entry per section in source order."""
    head = Entry(f"curriculum {curriculum.name}", curriculum.title or "", "File", curriculum.span, curriculum.span)
    return [head] + [_section(node) for node in curriculum.body]


def _section(node) -> Entry:
    step = STEP_OF[node.kind]
    name, detail, kind, children = _DESCRIBE[node.kind](node)
    return Entry(f"{step}. {name}", detail, kind, node.span, _name_span(node), children)


def _name_span(node) -> Span:
    span = getattr(node, "name_span", None)
    if span is not None and span.line > 0:
        return span
    s = node.span  # the section's keyword
    return Span(file=s.file, line=s.line, column=s.column, end_line=s.line, end_column=s.column + len(node.kind))


def _skills(skills) -> list[Entry]:
    return [Entry(f"skill {s.name}", "measurable" if s.measure is not None else "", "Class", s.span,
                  _name_span(s), _skills(s.subskills)) for s in skills]


def _items(items) -> list[Entry]:
    out = []
    for k, item in enumerate(items, 1):
        if isinstance(item, A.Let):
            out.append(Entry(f"let {item.name}", "", "Variable", item.span, _name_span(item)))
        elif isinstance(item, A.Rule):
            name = item.label or f"{item.kind} (rule)"
            out.append(Entry(name, item.kind, "Event", item.span, item.span))
    return out


_DESCRIBE = {
    "goal": lambda n: ("goal", n.world.name if n.world else "", "Namespace", []),
    "analysis": lambda n: ("analysis", f"{len(n.skills)} skills", "Namespace", _skills(n.skills)),
    "entry": lambda n: ("entry", f"{len(n.senses)} senses", "Namespace", []),
    "objective": lambda n: (f"objective {n.skill.text}", n.text, "String", []),
    "assessment": lambda n: (f"assessment {n.name}", "", "Struct", []),
    "strategy": lambda n: ("strategy", n.learner or "", "Namespace", []),
    "const": lambda n: (f"const {n.name}", "", "Constant", []),
    "def": lambda n: (f"def {n.name}({', '.join(n.params)})", "", "Function", []),
    "instruction": lambda n: (f"instruction {n.name}", f"teaches {n.skill.text}", "Class", _items(n.body)),
    "formative": lambda n: ("formative", f"{len(n.trains)} trains", "Namespace",
                            [Entry(f"train {t.skill.text} with {t.instruction} on {t.assessment}",
                                   t.line_name + (f" after {t.after}" if t.after else ""), "Event",
                                   t.span, t.skill.span) for t in n.trains]),
    "revision": lambda n: (f"revise {n.base} as {n.name}", n.title or "", "Class", []),
    "summative": lambda n: (f"summative on {', '.join(n.assessments or (n.assessment,))}", "", "Namespace", []),
}
