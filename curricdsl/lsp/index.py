"""What an editor asks of one curriculum text: its diagnostics, its symbols, and every occurrence of each name.

`analyse_text(text, path)` parses and checks the text once and returns a `Document`: the checker's diagnostics,
the declarations (skills, instructions, revisions, assessments, consts, defs, lets) as `Symbol`s, and every
`Occurrence` of a name (declaration or reference) with its span and the symbol it names. Hover, definition,
references and completion all read this record; none of it needs the editor protocol.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from curricdsl.check.folding import shown
from curricdsl.diagnostics import Diagnostic
from curricdsl.span import Span, source_lines
from curricdsl.syntax import ast as A


@dataclass(eq=False)
class Symbol:
    """A name the curriculum declares (or the language or the world provides, with span None)."""

    kind: str  # skill | instruction | revision | assessment | const | def | let | parameter | quantity | builtin
    name: str
    span: Span | None
    hover: str  # markdown
    owner: str | None = None  # the instruction or revision a let belongs to, the def a parameter belongs to
    qualified: str = ""  # a skill's dotted path


@dataclass(frozen=True)
class Occurrence:
    span: Span
    symbol: Symbol
    declaration: bool = False


@dataclass
class Document:
    """One analysed text. `curriculum` is None when it does not parse (then only `diagnostics` are filled)."""

    text: str
    path: str
    diagnostics: list[Diagnostic]
    curriculum: A.Curriculum | None = None
    symbols: list[Symbol] = field(default_factory=list)
    occurrences: list[Occurrence] = field(default_factory=list)

    def at(self, line: int, column: int) -> Occurrence | None:
        """The occurrence under a 1-based (line, column): the innermost span holding it (its end included, so
        the cursor just after a name still finds it)."""
        found = [o for o in self.occurrences if _holds(o.span, line, column)]
        return min(found, key=lambda o: (o.span.end_line - o.span.line, o.span.end_column - o.span.column),
                   default=None)

    def references(self, symbol: Symbol, declaration: bool = True) -> list[Occurrence]:
        return [o for o in self.occurrences if o.symbol is symbol and (declaration or not o.declaration)]

    def source(self, span: Span) -> str:
        """The text a span covers (its first line only, for a span over several)."""
        lines = source_lines(self.text)
        if not 1 <= span.line <= len(lines):
            return ""
        line = lines[span.line - 1]
        end = span.end_column - 1 if span.end_line == span.line else len(line)
        return line[span.column - 1:end]


def _holds(span: Span, line: int, column: int) -> bool:
    if span.line == span.end_line:
        return span.line == line and span.column <= column <= span.end_column
    return (span.line < line < span.end_line or (line == span.line and column >= span.column)
            or (line == span.end_line and column <= span.end_column))


def analyse_text(text: str, path: str) -> Document:
    """Parse and check `text`; index its names when it parses."""
    from curricdsl.check import analyse
    from curricdsl.syntax import CurricSyntaxError, parse

    try:
        curriculum = parse(text, path)
    except CurricSyntaxError as exc:
        return Document(text, path, list(exc.diagnostics))
    ctx = analyse(curriculum)
    doc = Document(text, path, list(ctx.diagnostics), curriculum)
    _Indexer(doc, ctx).run()
    return doc


class _Indexer:
    """Fills a Document's symbols and occurrences from the checked curriculum and the checker's tables."""

    def __init__(self, doc: Document, ctx):
        self.doc, self.ctx = doc, ctx
        self.skills: dict[tuple[str, ...], Symbol] = {}
        self.instructions: dict[str, Symbol] = {}
        self.assessments: dict[str, Symbol] = {}
        self.consts: dict[str, Symbol] = {}
        self.defs: dict[str, Symbol] = {}
        self.lets: dict[int, Symbol] = {}  # id(Let node) -> its symbol
        self.params: dict[tuple[str, str], Symbol] = {}
        self.world: dict[str, Symbol] = {}

    def run(self) -> None:
        from curricdsl.lsp import words

        self.world = {name: Symbol(kind, name, None, text) for name, (kind, text) in words.world_names().items()}
        self._declare_all()
        self._expressions()
        self._references_between_sections()

    # ------------------------------------------------------------ declarations

    def _declare(self, table: dict, key, kind: str, name: str, span: Span, hover: str, owner: str | None = None,
                 qualified: str = ""):
        symbol = Symbol(kind, name, span, hover, owner, qualified or name)
        table.setdefault(key, symbol)
        self.doc.symbols.append(symbol)
        self.doc.occurrences.append(Occurrence(span, table[key], declaration=True))
        return symbol

    def _declare_all(self) -> None:
        c, ctx = self.doc.curriculum, self.ctx
        objectives = {}
        for o in c.objectives:
            path, _ = ctx.resolve_skill(o.skill)
            if path is not None:
                objectives.setdefault(path, o.text)
        for path, skill in ctx.skills.items():
            measure = f"\n\nmeasure: `{self.doc.source(skill.measure.span)}`" if skill.measure is not None else ""
            objective = f"\n\n{objectives[path]}" if path in objectives else ""
            self._declare(self.skills, path, "skill", skill.name, _name_span(skill),
                          f"**skill** `{'.'.join(path)}`{objective}{measure}", qualified=".".join(path))
        for ins in c.instructions:
            teaches = ".".join(ctx.teaches.get(ins.name) or ins.skill.path)
            title = f"\n\n{ins.title}" if ins.title else ""
            self._declare(self.instructions, ins.name, "instruction", ins.name, _name_span(ins),
                          f"**instruction** `{ins.name}` teaches `{teaches}`{title}\n\n{len(ins.rules)} rules")
        for rev in c.revisions:
            title = f"\n\n{rev.title}" if rev.title else ""
            self._declare(self.instructions, rev.name, "revision", rev.name, _name_span(rev),
                          f"**revision** `{rev.name}` of `{rev.base}`{title}\n\n{len(rev.edits)} edits")
        for a in c.assessments:
            self._declare(self.assessments, a.name, "assessment", a.name, _name_span(a), self._assessment_hover(a))
        for const in c.consts:
            value = ctx.static.get(const.name)
            value_text = f" = {shown(value)}" if isinstance(value, (int, float)) else ""
            self._declare(self.consts, const.name, "const", const.name, _name_span(const),
                          f"**const** `{const.name}`{value_text}\n\n`{self.doc.source(const.value.span)}`")
        for d in c.defs:
            self._declare(self.defs, d.name, "def", d.name, _name_span(d),
                          f"**def** `{d.name}({', '.join(d.params)}) = {self.doc.source(d.body.span)}`")
            for p, span in zip(d.params, self._param_spans(d)):
                self._declare(self.params, (d.name, p), "parameter", p, span, f"parameter `{p}` of def `{d.name}`",
                              d.name)
        for owner, items in ctx.bodies.items():
            for item in items or ():
                if isinstance(item, A.Let) and id(item) not in self.lets:
                    self.lets[id(item)] = self._declare(
                        {}, None, "let", item.name, _name_span(item),
                        f"**let** `{item.name} = {self.doc.source(item.value.span)}` in `{owner}`", owner)

    def _param_spans(self, d: A.Def) -> list[Span]:
        """Where each parameter is written in `def NAME(p, q)` (the AST keeps their names only)."""
        head = _name_span(d)
        lines = source_lines(self.doc.text)
        line = lines[head.line - 1] if 1 <= head.line <= len(lines) else ""
        open_at = line.find("(", head.end_column - 1)
        spans, at = [], open_at + 1
        for p in d.params:
            found = re.search(rf"\b{re.escape(p)}\b", line[at:]) if open_at >= 0 else None
            if found is None:
                spans.append(head)
                continue
            start = at + found.start()
            spans.append(Span(file=head.file, line=head.line, column=start + 1, end_line=head.line,
                              end_column=start + 1 + len(p)))
            at = start + len(p)
        return spans

    def _assessment_hover(self, a: A.Assessment) -> str:
        parts = [f"**assessment** `{a.name}`"]
        if a.steps is not None:
            parts.append(f"steps `{self.doc.source(a.steps.span)}`")
        if a.passes is not None:
            parts.append(f"pass when `{self.doc.source(a.passes.span)}`")
        return "\n\n".join(parts)

    # ------------------------------------------------------------ names inside expressions

    def _expressions(self) -> None:
        from curricdsl.check.scope import sites, walk_expr

        for site in sites(self.ctx):
            for node in walk_expr(site.expr):
                if isinstance(node, A.Name):
                    symbol = self._resolve(node.id, site.scope)
                    if symbol is not None:
                        self.doc.occurrences.append(Occurrence(node.span, symbol))
                elif isinstance(node, A.Call):
                    symbol = self.defs.get(node.func) or self.world.get(node.func)
                    if symbol is not None and node.func_span.line > 0:
                        span = node.func_span
                        span = Span(file=span.file, line=span.line, column=span.column, end_line=span.line,
                                    end_column=span.column + len(node.func))
                        self.doc.occurrences.append(Occurrence(span, symbol))

    def _resolve(self, name: str, scope) -> Symbol | None:
        """As the checker resolves a name: def parameters, earlier lets, the vocabulary, consts, pi and bias."""
        if scope.def_name is not None and name in scope.params:
            return self.params.get((scope.def_name, name))
        let = scope.lets.get(name)
        if let is not None:
            return self.lets.get(id(let))
        if name in self.world and self.world[name].kind == "quantity":
            return self.world[name]
        return self.consts.get(name) or self.world.get(name)

    # ------------------------------------------------------------ names between sections

    def _references_between_sections(self) -> None:
        c = self.doc.curriculum
        refs = [o.skill for o in c.objectives] + [i.skill for i in c.instructions]
        if c.formative is not None:
            for train in c.formative.trains:
                refs.append(train.skill)
                self._name(self.instructions, train.instruction, train.instruction_span)
                self._name(self.assessments, train.assessment, train.assessment_span)
        for rev in c.revisions:
            self._name(self.instructions, rev.base, rev.base_span)
        for a in c.assessments:
            for start in a.starts:
                if start.hand_over is not None:
                    refs.append(start.hand_over.skill)
                    self._name(self.assessments, start.hand_over.source, start.hand_over.source_span)
        s = c.summative
        if s is not None:
            for name, span in zip(s.assessments or (s.assessment,), s.assessment_spans or (s.assessment_span,)):
                self._name(self.assessments, name, span)
            selector = s.hierarchy
            while selector is not None:
                refs.append(selector.skill)
                selector = selector.else_
            refs += [hold.skill for hold in s.holds]
            if s.concurrent is not None:
                for name, span in zip(s.concurrent.instructions, s.concurrent.name_spans):
                    self._name(self.instructions, name, span)
                if s.concurrent.assessment:
                    self._name(self.assessments, s.concurrent.assessment, s.concurrent.assessment_span)
            if s.baseline is not None:
                self._name(self.instructions, s.baseline.instruction, s.baseline.instruction_span)
                if s.baseline.assessment:
                    self._name(self.assessments, s.baseline.assessment, s.baseline.assessment_span)
        for ref in refs:
            path, _ = self.ctx.resolve_skill(ref)
            if path in self.skills:
                self.doc.occurrences.append(Occurrence(ref.span, self.skills[path]))

    def _name(self, table: dict, name: str, span: Span) -> None:
        if name in table and span is not None and span.line > 0:
            self.doc.occurrences.append(Occurrence(span, table[name]))


def _name_span(node) -> Span:
    span = getattr(node, "name_span", None)
    return span if span is not None and span.line > 0 else node.span
