"""The canonical printer: AST (+ the source's comments and blank lines) -> .curric text.

`format_source(text, path)` parses and prints; `print_curriculum(c)` prints an AST without comments.
One handler per node kind; a node without a handler is refused (ValueError), never printed wrongly.
Canonical form: 4-space indents, single spaces around operators, the fewest brackets that keep the meaning,
a rule on one line when it fits in WIDTH columns and no comment sits between its lines (else `when` / `else`
on indented lines, link by link down its else-chain), comments kept where they were (own-line comments before
the line that followed them, at its depth or, indented deeper, at the depth of the block or rule they end;
trailing comments at the end of their line), at most one blank line in a row.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

from curricdsl.span import source_lines
from curricdsl.syntax import ast as A

WIDTH = 100
INDENT = "    "

# Binding strength of each expression form (higher binds tighter).
_PREC = {"or": 1, "and": 2, "not": 3, "compare": 4, "+": 5, "-": 5, "*": 6, "/": 6, "neg": 7, "**": 8, "atom": 9}


@dataclass
class Line:
    depth: int
    text: str
    source: int  # the source line this output line stands for (0: none)


# ---------------------------------------------------------------- expressions


def expr(node) -> str:
    """An expression in canonical form."""
    return _expr(node)[0]


def _expr(node) -> tuple[str, int]:
    handler = _EXPR.get(type(node))
    if handler is None:
        raise ValueError(f"the printer has no rule for {type(node).__name__}")
    return handler(node)


def number(value: float) -> str:
    if value == float("inf"):
        return "1e999"  # what the text said (any literal beyond the float range reads as infinity)
    if value == int(value) and abs(value) < 1e16:
        return str(int(value))
    return repr(value)


def _wrap(node, minimum: int) -> str:
    text, prec = _expr(node)
    return f"({text})" if prec < minimum else text


def _binary(node: A.Binary) -> tuple[str, int]:
    prec = _PREC[node.op]
    if node.op == "**":  # right-associative: atom ** unary
        return f"{_wrap(node.left, _PREC['atom'])} ** {_wrap(node.right, _PREC['neg'])}", prec
    return f"{_wrap(node.left, prec)} {node.op} {_wrap(node.right, prec + 1)}", prec


def _compare(node: A.Compare) -> tuple[str, int]:
    return f"{_wrap(node.left, 5)} {node.op} {_wrap(node.right, 5)}", _PREC["compare"]


def _logic(node: A.Logic) -> tuple[str, int]:
    prec = _PREC[node.op]
    return f"{_wrap(node.left, prec)} {node.op} {_wrap(node.right, prec + 1)}", prec


_EXPR = {
    # a negative number (built, never parsed) binds as a negation: `(-8) ** 0.5`, not -(8 ** 0.5)
    A.Number: lambda n: (number(n.value), _PREC["neg"] if number(n.value).startswith("-") else _PREC["atom"]),
    A.Name: lambda n: (n.id, _PREC["atom"]),
    A.Call: lambda n: (f"{n.func}({', '.join(expr(a) for a in n.args)})", _PREC["atom"]),
    A.Vector: lambda n: (f"({expr(n.x)}, {expr(n.y)})", _PREC["atom"]),
    A.Unary: lambda n: (f"-{_wrap(n.operand, _PREC['neg'])}", _PREC["neg"]),
    A.Not: lambda n: (f"not {_wrap(n.operand, _PREC['not'])}", _PREC["not"]),
    A.Binary: _binary,
    A.Compare: _compare,
    A.Logic: _logic,
}


def string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


# ---------------------------------------------------------------- statements


def _entry_item(tag: str, node) -> str:
    if tag == "act":
        return f"{node.name} in [{expr(node.low)}, {expr(node.high)}]"
    if tag == "network":
        return f"{node.name} <= {expr(node.value)}"
    return expr(node)


class Comments:
    """The source's comments, by line: which lie within a range of lines."""

    def __init__(self, comments: list[tuple[int, bool, str]]):
        self.items = sorted(comments)
        self.lines = [n for n, _, _ in self.items]

    def within(self, first: int, last: int) -> list[tuple[int, bool, str]]:
        return self.items[bisect.bisect_left(self.lines, first):bisect.bisect_right(self.lines, last)]


class Printer:
    """Collects output lines, each tied to the source line it stands for."""

    def __init__(self, comments: Comments | None = None):
        self.lines: list[Line] = []
        self.comments = comments or Comments([])

    def emit(self, depth: int, text: str, node_or_line) -> None:
        source = node_or_line if isinstance(node_or_line, int) else node_or_line.span.line
        self.lines.append(Line(depth, text, source))

    def section(self, node, depth: int = 0) -> None:
        handler = getattr(self, f"_{node.kind}", None)
        if handler is None:
            raise ValueError(f"the printer has no rule for a `{node.kind}` section")
        handler(node, depth)

    # 1
    def _goal(self, g: A.Goal, d: int) -> None:
        self.emit(d, "goal:", g)
        for item in sorted([x for x in (g.world, g.expert, g.reproduces) if x is not None] + list(g.extra),
                           key=lambda x: (x.span.line, x.span.column)):
            if isinstance(item, A.World):
                params = ", ".join(f"{p.name} = {expr(p.value)}" for p in item.params)
                self.emit(d + 1, f"world {item.name}({params})" if item.params else f"world {item.name}", item)
            elif isinstance(item, A.Reproduces):
                rates = ", ".join(f"{r.row} = {number(r.rate)}" for r in item.rates)
                self.emit(d + 1, f"reproduces {string(item.paper)}" + (f" success {rates}" if rates else ""), item)
            else:
                self.emit(d + 1, f"expert {item.name}", item)

    # 2
    def _analysis(self, a: A.Analysis, d: int) -> None:
        self.emit(d, "analysis:", a)
        for skill in a.skills:
            self._skill(skill, d + 1)

    def _skill(self, s: A.Skill, d: int) -> None:
        text = f"skill {s.name}" + (f" measure {expr(s.measure)}" if s.measure is not None else "")
        if s.composite:
            self.emit(d, text + ":", s)
            for sub in s.subskills:
                self._skill(sub, d + 1)
        else:
            self.emit(d, text, s)

    # 3
    def _entry(self, e: A.Entry, d: int) -> None:
        self.emit(d, "entry:", e)
        items = {"sense": list(e.senses), "frame": list(e.frames), "act": list(e.actions), "network": list(e.limits)}
        # each line as written, in source order (two sense lines stay two); an entry made without source: one
        # line of each statement, and one per frame
        lines = e.lines or (("sense", len(e.senses)), *(("frame", 1) for _ in e.frames), ("act", len(e.actions)),
                            ("network", len(e.limits)))
        for tag, count in lines:
            taken, items[tag] = items[tag][:count], items[tag][count:]
            if taken:
                self.emit(d + 1, f"{tag} " + ", ".join(_entry_item(tag, x) for x in taken), taken[0])

    # 4
    def _objective(self, o: A.Objective, d: int) -> None:
        self.emit(d, f"objective {o.skill.text}: {string(o.text)}", o)

    # 5
    def _assessment(self, a: A.Assessment, d: int) -> None:
        self.emit(d, f"assessment {a.name}:", a)
        # every statement in source order, a repeated one too (an error the checker reports: printed, not dropped)
        given = {"start_stmt": list(a.starts), "steps": [a.steps], "pass_when": [a.passes],
                 "episodes": [a.episodes], "pass_rate": [a.pass_rate]}
        for tag, _, value in a.repeated:
            given[tag].append(value)
        words = {"steps": "steps", "pass_when": "pass when", "episodes": "episodes", "pass_rate": "pass rate"}
        for tag in a.order:
            node = given[tag].pop(0) if given[tag] else None
            if node is None:
                continue
            if tag == "start_stmt":  # every start line, in order: the layouts
                self.emit(d + 1, f"start {start_line(node)}", node)
            else:
                self.emit(d + 1, f"{words[tag]} {expr(node)}", node)

    # 6
    def _strategy(self, s: A.Strategy, d: int) -> None:
        self.emit(d, "strategy:", s)
        settings = list(s.settings)
        learners = [(s.learner, s.learner_span), *s.repeated]  # a second learner line is an error, kept as written
        for count in s.lines:
            if count < 0:  # a learner line and its settings
                n = -1 - count
                taken, settings = settings[:n], settings[n:]
                learner, span = learners.pop(0)
                text = " ".join([f"learner {learner}"] + [_setting(x) for x in taken])
                self.emit(d + 1, text, span.line)
            else:
                taken, settings = settings[:count], settings[count:]
                self.emit(d + 1, " ".join(_setting(x) for x in taken), taken[0])

    # constants
    def _const(self, c: A.Const, d: int) -> None:
        self.emit(d, f"const {c.name} = {expr(c.value)}", c)

    def _def(self, f: A.Def, d: int) -> None:
        self.emit(d, f"def {f.name}({', '.join(f.params)}) = {expr(f.body)}", f)

    # 7
    def _instruction(self, i: A.Instruction, d: int) -> None:
        title = f" {string(i.title)}" if i.title is not None else ""
        self.emit(d, f"instruction {i.name} teaches {i.skill.text}{title}:", i)
        for item in i.body:
            self.item(item, d + 1)

    def item(self, item, d: int, prefix: str = "") -> None:
        if isinstance(item, A.Let):
            self.emit(d, f"{prefix}let {item.name} = {expr(item.value)}", item)
            return
        label = f"{item.label}: " if item.label else ""
        self.rule(item, d, prefix + label)

    def rule(self, rule: A.Rule, d: int, prefix: str) -> None:
        """A rule on one line when it fits and no comment sits inside it; else `when` and `else` on lines
        indented one more, and so on down the else-chain (a comment between two lines of a rule stays between
        them: folding the lines would move it). A loop, not recursion: chains of any length."""
        while True:
            head = f"{prefix}{_verb(rule)} {expr(rule.amount)}"
            if rule.when is None:
                self.emit(d, head, rule)
                return
            whole = f"{prefix}{rule_inline(rule)}"
            if len(INDENT * d + whole) <= WIDTH and self.foldable(rule):
                self.emit(d, whole, rule)
                return
            self.emit(d, head, rule)
            self.emit(d + 1, f"when {expr(rule.when)}", rule.when)
            if rule.else_ is None:
                return
            rule, d, prefix = rule.else_, d + 1, "else "

    def foldable(self, node) -> bool:
        """Whether the source lines of `node` may become one line: no comment of its own line between them,
        and at most one trailing comment (two would run together at the end of the one line)."""
        inside = self.comments.within(node.span.line, node.span.end_line)
        return not inside or (len(inside) == 1 and not inside[0][1])

    # 8
    def _formative(self, f: A.Formative, d: int) -> None:
        self.emit(d, "formative:", f)
        for t in f.trains:
            named = (f" as {t.name}" if t.name is not None else "") + (f" after {t.after}" if t.after else "")
            extra = "".join(" " + _setting(x) for x in t.settings)
            self.emit(d + 1, f"train {t.skill.text} with {t.instruction} on {t.assessment}{named}{extra}", t)

    # 9
    def _revision(self, r: A.Revision, d: int) -> None:
        title = f" {string(r.title)}" if r.title is not None else ""
        self.emit(d, f"revise {r.base} as {r.name}{title}:", r)
        for edit in r.edits:
            if isinstance(edit, A.Add):
                self.item(edit.item, d + 1, "add ")
            elif isinstance(edit, A.Replace):
                self.item(edit.item, d + 1, f"replace {edit.key} with ")
            elif isinstance(edit, A.Remove):
                self.emit(d + 1, f"remove {edit.key}", edit)
            else:
                raise ValueError(f"the printer has no rule for a `{edit.kind}` edit")

    # 10
    def _summative(self, s: A.Summative, d: int) -> None:
        self.emit(d, f"summative on {', '.join(s.assessments or (s.assessment,))}:", s)
        parts = {"hierarchy": [s.hierarchy], "holds": list(s.holds), "concurrent": [s.concurrent],
                 "baseline": [s.baseline], "expert": [s.expert]}
        for extra in s.extra:  # a repeated statement (an error the checker reports) is printed, not dropped
            parts[{"selector": "hierarchy", "expert_compare": "expert"}.get(extra.kind, extra.kind)].append(extra)
        for key in s.order:
            if not parts.get(key):
                continue
            node = parts[key].pop(0)
            if key == "hierarchy":
                self.emit(d + 1, f"hierarchy: {selector(node)}", node)
            elif key == "holds":
                self.emit(d + 1, f"hold {node.skill.text} while {expr(node.when)}", node)
            elif key == "concurrent":
                on = f" on {node.assessment}" if node.assessment else ""
                self.emit(d + 1, f"concurrent {concurrent(node)}{on}", node)
            elif key == "baseline":
                on = f" on {node.assessment}" if node.assessment else ""
                self.emit(d + 1, f"baseline {node.instruction}{on}", node)
            else:
                self.emit(d + 1, "expert" + (f" {node.name}" if node.name else ""), node)


def rule_inline(rule: A.Rule) -> str:
    """`award a when c else punish b ...` on one line (an else-chain of any length: no recursion)."""
    parts = []
    while rule is not None:
        parts.append(f"{_verb(rule)} {expr(rule.amount)}")
        if rule.when is None:
            break
        parts.append(f" when {expr(rule.when)}")
        rule = rule.else_
        if rule is not None:
            parts.append(" else ")
    return "".join(parts)


def _verb(rule: A.Rule) -> str:
    return f"{rule.kind} once" if rule.once else rule.kind


def start_line(start: A.Start) -> str:
    """What follows `start`: the placements of a layout, or a hand-over."""
    h = start.hand_over
    if h is not None:
        return f"at hand-over to {h.skill.text} from {h.source}"
    return "; ".join(_placement(p) for p in start.placements)


def concurrent(c: A.Concurrent) -> str:
    """`a + b`, or `a when c else b` for a switched combination."""
    if not c.conditions:
        return " + ".join(c.instructions)
    parts = [f"{name} when {expr(cond)} else" for name, cond in zip(c.instructions, c.conditions)]
    return " ".join(parts + [c.instructions[-1]])


def selector(s: A.Selector) -> str:
    """`a when c else b ...` (a chain of any length: no recursion)."""
    parts = []
    while s is not None:
        if s.when is None:
            parts.append(s.skill.text)
            break
        parts.append(f"{s.skill.text} when {expr(s.when)} else ")
        s = s.else_
    return "".join(parts)


def _placement(p: A.Placement) -> str:
    if p.how == "at":
        points = ", ".join(f"({expr(q.x)}, {expr(q.y)})" for q in p.points)
        return f"{p.entity} at [{points}]" if p.multi else f"{p.entity} at {points}"
    region = p.region
    if isinstance(region, A.Box):
        shape = f"box({expr(region.x0)}, {expr(region.y0)}, {expr(region.x1)}, {expr(region.y1)})"
    else:
        shape = f"disc({expr(region.cx)}, {expr(region.cy)}, {expr(region.r)})"
    how = "in" if p.how == "inside" else f"{p.how} in"
    return f"{p.entity} {how} {shape}"


def _setting(s: A.Setting) -> str:
    return f"{s.name} {expr(s.value)}"


# ---------------------------------------------------------------- the whole file


def print_curriculum(c: A.Curriculum, source: str | None = None) -> str:
    """The canonical text of a curriculum; with its source, comments and blank lines are carried over.
    Raises CurricSyntaxError (E012) for an expression too deep to print."""
    try:
        return _print(c, source)
    except RecursionError:
        from curricdsl.diagnostics import error
        from curricdsl.syntax import CurricSyntaxError

        raise CurricSyntaxError([error("E012", "an expression is nested too deeply to print", c.span,
                                       "split long expressions with `let` or `def`")]) from None


def _print(c: A.Curriculum, source: str | None) -> str:
    comments, blank = scan_comments(source) if source is not None else ([], set())
    p = Printer(Comments(comments))
    title = f" {string(c.title)}" if c.title is not None else ""
    p.emit(0, f"curriculum {c.name}{title}", c)
    for node in c.body:
        p.section(node)
    if source is None:
        return _join(p.lines, [], set(), [], blank_between_sections=True)
    widths = [_indent_width(line) for line in source_lines(source)]
    return _join(p.lines, comments, blank, widths, blank_between_sections=False)


def scan_comments(source: str) -> tuple[list[tuple[int, bool, str]], set[int]]:
    """(line, own line?, text) of every comment, and the numbers of blank lines."""
    comments, blank = [], set()
    for number, line in enumerate(source_lines(source), 1):
        if not line.strip():
            blank.add(number)
            continue
        in_string = False
        for i, ch in enumerate(line):
            if in_string:
                if ch == "\\":
                    continue
                in_string = ch != '"' or line[i - 1] == "\\"
            elif ch == '"':
                in_string = True
            elif ch == "#":
                comments.append((number, not line[:i].strip(), line[i:].rstrip()))
                break
    return comments, blank


def _join(lines: list[Line], comments, blank: set[int], widths: list[int], blank_between_sections: bool) -> str:
    """The output text: the printed lines with the source's comments and blank lines put back (linear time:
    each comment placed by one sweep over the lines, however many there are)."""
    pending = [(n, text) for n, own, text in comments if own]
    tails, orphans = _trailing(lines, [(n, text) for n, own, text in comments if not own])
    pending = sorted(pending + orphans)
    out: list[list[str]] = []  # [code, trailing comment or ""]
    depths = _CommentDepth(widths)

    def put(text: str, source: int, tail: str = "") -> None:
        if out and out[-1][0] != "" and source - 1 in blank:
            out.append(["", ""])
        out.append([text, tail])

    next_comment = 0
    for index, line in enumerate(lines):
        while next_comment < len(pending) and pending[next_comment][0] < line.source:
            n, text = pending[next_comment]
            put(INDENT * depths.of(n, line) + text, n)
            next_comment += 1
        if blank_between_sections and line.depth == 0 and index > 0:
            out.append(["", ""])
        put(INDENT * line.depth + line.text, line.source, " ".join(tails.get(index, ())))
        depths.printed(line)
    for n, text in pending[next_comment:]:
        put(INDENT * depths.of(n, None) + text, n)
    while out and out[-1][0] == "":
        out.pop()
    return "\n".join(_aligned(out)) + "\n"


class _CommentDepth:
    """The depth of an own-line comment. That of the line after it; but a comment indented deeper than that
    line ends the block or the rule before it (the last comment of an instruction, one under a rule's `else`
    line), and takes the depth of the last printed line still open that is indented no deeper than it. A
    comment printed at a depth is found at that depth again (fmt is idempotent)."""

    def __init__(self, widths: list[int]):
        self.widths = widths  # the indentation of each source line
        self.open_widths: list[int] = []  # the printed lines a later line may sit inside: increasing indents
        self.open_depths: list[int] = []  # and their depths

    def width(self, source: int) -> int:
        return self.widths[source - 1] if 0 < source <= len(self.widths) else 0

    def printed(self, line: Line) -> None:
        column = self.width(line.source)
        while self.open_widths and self.open_widths[-1] >= column:
            self.open_widths.pop()
            self.open_depths.pop()
        self.open_widths.append(column)
        self.open_depths.append(line.depth)

    def of(self, comment_line: int, after: Line | None) -> int:
        column = self.width(comment_line)
        depth, after_column = (after.depth, self.width(after.source)) if after is not None else (0, 0)
        if column <= after_column:
            return depth
        at = bisect.bisect_right(self.open_widths, column) - 1
        return max(depth, self.open_depths[at]) if at >= 0 else depth


def _indent_width(line: str) -> int:
    """The indentation of a source line, counted as the parser's indenter counts it (a tab is 8)."""
    lead = line[:len(line) - len(line.lstrip(" \t"))]
    return lead.count(" ") + 8 * lead.count("\t")


def _trailing(lines: list[Line], comments: list[tuple[int, str]]):
    """(output line index -> its trailing comments, the comments no line takes). A comment goes to the last
    output line standing for its source line or one before it (a `when` line folded into its rule keeps its
    comment at the end of the rule's line): one sweep over the lines in source order."""
    order = sorted(range(len(lines)), key=lambda i: lines[i].source)
    tails: dict[int, list[str]] = {}
    orphans, at, best = [], 0, None
    for n, text in sorted(comments, key=lambda c: c[0]):
        while at < len(order) and lines[order[at]].source <= n:
            best = order[at] if best is None else max(best, order[at])
            at += 1
        if best is None:
            orphans.append((n, text))
        else:
            tails.setdefault(best, []).append(text)
    return tails, orphans


def _aligned(rows: list[list[str]]) -> list[str]:
    """Trailing comments of consecutive lines start in one column (two spaces after the longest code)."""
    text, i = [], 0
    while i < len(rows):
        j = i
        while j < len(rows) and rows[j][1]:
            j += 1
        if j == i:
            text.append(rows[i][0])
            i += 1
            continue
        column = max(len(code) for code, _ in rows[i:j]) + 2
        text.extend(code.ljust(column) + tail for code, tail in rows[i:j])
        i = j
    return text


def format_source(text: str, path: str = "<string>") -> str:
    """Parse and print canonically (raises CurricSyntaxError when the text does not parse)."""
    from curricdsl.syntax import parse

    return print_curriculum(parse(text, path), text)
