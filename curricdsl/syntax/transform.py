"""Grammar rule -> AST node: one method per rule, run by the LALR parser as it reduces (no parse tree).

Nodes are built with `make` (model_construct without its cost: the grammar guarantees their shape). A node's
span runs from its first token (a statement's keyword is a named terminal, so it is kept) to its last, widened
over the brackets the grammar drops: `dist(a, b)`, `(x, y)`, `(a + b) * c` and `award (k)` cover their brackets.
"""

from __future__ import annotations

import bisect

from lark import Token
from lark.exceptions import LarkError

from curricdsl.syntax import ast as A

MAX_DEPTH = 200  # operators and calls nested in one expression; deeper input is refused as it is read


class TooDeep(LarkError):
    """An expression nested more than MAX_DEPTH deep (every later stage walks expressions recursively)."""

    def __init__(self, node):
        super().__init__(f"an expression nested more than {MAX_DEPTH} deep")
        self.node = node


_ASSESS_FIELDS = {"start_stmt": "starts", "steps": "steps", "pass_when": "passes", "episodes": "episodes",
                  "pass_rate": "pass_rate"}
_SUMMATIVE_FIELDS = {"selector": "hierarchy", "hold": "holds", "concurrent": "concurrent", "baseline": "baseline",
                     "expert_compare": "expert"}


def unquote(token: str) -> str:
    """A STRING token's text: quotes removed, \\" and \\\\ undone."""
    body = token[1:-1]
    return body.replace('\\"', '"').replace("\\\\", "\\") if "\\" in body else body


class Item:
    """A tagged intermediate value: a statement of a block before the block's node is built."""

    __slots__ = ("tag", "value", "span")

    def __init__(self, tag: str, value, span: A.Span):
        self.tag, self.value, self.span = tag, value, span


def _closing(source: str, at: int, opener: str = "(", closer: str = ")") -> int | None:
    """The offset of the closer matching the first opener at or after `at`, on the same line; else None."""
    depth = 0
    for i in range(at, len(source)):
        ch = source[i]
        if ch == opener:
            depth += 1
        elif ch == closer:
            depth -= 1
            if depth == 0:
                return i
        elif ch == "\n" or ch == "\\":
            return None
    return None


def _skip(source: str, at: int, step: int, bracket: str, count: int) -> int | None:
    """From `at`, moving by `step` over blanks and `bracket`s, the offset of the count-th bracket."""
    while 0 <= at < len(source):
        ch = source[at]
        if ch == bracket:
            count -= 1
            if count == 0:
                return at
        elif ch not in " \t":
            return None
        at += step
    return None


def _first(value):
    """(line, column) where a child starts, or None."""
    if isinstance(value, Token):
        return (value.line, value.column) if value.line is not None else None
    if isinstance(value, (A.Node, Item)):
        s = value.span
        return (s.line, s.column) if s is not A.NOWHERE else None
    if isinstance(value, (list, tuple)):
        for item in value:
            found = _first(item)
            if found:
                return found
    return None


def _last(value):
    """(end_line, end_column) where a child ends, or None."""
    if isinstance(value, Token):
        return (value.end_line, value.end_column) if value.end_line is not None else None
    if isinstance(value, (A.Node, Item)):
        s = value.span
        return (s.end_line, s.end_column) if s is not A.NOWHERE else None
    if isinstance(value, (list, tuple)):
        for item in reversed(value):
            found = _last(item)
            if found:
                return found
    return None


_SETATTR = object.__setattr__
_NEW = object.__new__
_LAYOUT: dict[type, dict[str, object]] = {}
_REQUIRED = object()


def make(cls, **fields):
    """A node built from trusted values, without validation (what `model_construct` does, minus its cost)."""
    layout = _LAYOUT.get(cls)
    if layout is None:  # every field, in declaration order, with its default (required ones: a marker)
        layout = _LAYOUT[cls] = {name: _REQUIRED if f.is_required() else f.default
                                 for name, f in cls.model_fields.items()}
    obj = _NEW(cls)
    _SETATTR(obj, "__dict__", {**layout, **fields})
    _SETATTR(obj, "__pydantic_fields_set__", set(fields))
    _SETATTR(obj, "__pydantic_extra__", None)
    _SETATTR(obj, "__pydantic_private__", None)
    return obj


def _span(file: str, line: int, column: int, end_line: int, end_column: int) -> A.Span:
    """A Span built without validation (the parser makes tens of thousands)."""
    obj = _NEW(A.Span)
    _SETATTR(obj, "__dict__", {"file": file, "line": line, "column": column, "end_line": end_line,
                               "end_column": end_column})
    _SETATTR(obj, "__pydantic_fields_set__", {"file", "line", "column", "end_line", "end_column"})
    _SETATTR(obj, "__pydantic_extra__", None)
    _SETATTR(obj, "__pydantic_private__", None)
    return obj


class ToAst:
    """The parser's callbacks. `file` is stamped into every span; set it before each parse."""

    def __init__(self, file: str = "<string>"):
        self.file = file
        self.source = ""  # the text being parsed: spans are widened over the brackets the grammar drops
        self._starts: list[int] | None = None  # offsets of the source's line starts, made when first needed
        self.depths: dict[int, int] = {}  # id(expression) -> its depth, for those deeper than 1

    def begin(self, file: str, source: str) -> None:
        """Make ready for one parse."""
        self.file, self.source, self._starts, self.depths = file, source, None, {}

    def deep(self, node, *children):
        """node, whose depth is one more than its deepest child's; TooDeep beyond MAX_DEPTH."""
        depths = self.depths
        d = 1 + max([depths.get(id(c), 1) for c in children]) if children else 1
        if d > 1:
            if d > MAX_DEPTH:
                raise TooDeep(node)
            depths[id(node)] = d
        return node

    # ------------------------------------------------------------ spans
    def sp(self, children) -> A.Span:
        start, end = _first(children), _last(children)
        if start is None or end is None:
            return _span(self.file, 1, 1, 1, 1)
        return _span(self.file, start[0], start[1], end[0], end[1])

    def between(self, first: A.Span, last: A.Span) -> A.Span:
        """From the start of one span to the end of another (both known to be real)."""
        return _span(self.file, first.line, first.column, last.end_line, last.end_column)

    # ------------------------------------------------------------ brackets the grammar drops
    def _line_starts(self) -> list[int]:
        if self._starts is None:
            starts, at = [0], self.source.find("\n")
            while at != -1:
                starts.append(at + 1)
                at = self.source.find("\n", at + 1)
            self._starts = starts
        return self._starts

    def _offset(self, line: int, column: int) -> int:
        starts = self._line_starts()
        return starts[line - 1] + column - 1 if 0 < line <= len(starts) else -1

    def _position(self, offset: int) -> tuple[int, int]:
        starts = self._line_starts()
        line = bisect.bisect_right(starts, offset)
        return line, offset - starts[line - 1] + 1

    def through(self, tok: Token, fallback: A.Span, opener: str = "(", closer: str = ")") -> A.Span:
        """From where `fallback` starts to the closer matching the first opener after `tok`: a call, box(...),
        heading in [...]; `fallback` itself when there is no such closer."""
        close = _closing(self.source, tok.end_pos, opener, closer)
        if close is None:
            return fallback
        line, column = self._position(close)
        return _span(self.file, fallback.line, fallback.column, line, column + 1)

    def closing_brackets(self, span: A.Span) -> A.Span:
        """A statement's span, extended over the brackets that close groups of its last expression."""
        src, end = self.source, self._offset(span.end_line, span.end_column)
        if end < 0:
            return span
        start, last = end, end
        while end < len(src) and src[end] in " \t)]":
            if src[end] in ")]":
                last = end + 1
            end += 1
        if last == start:
            return span
        line, column = self._position(last - 1)
        return _span(self.file, span.line, span.column, line, column + 1)

    def around(self, first: A.Span, last: A.Span) -> A.Span:
        """From first to last, widened over the brackets that group them: in `(a + b) * (c)` the product runs
        from the first `(` to the last `)`, though a + b and c are spans without their brackets."""
        src = self.source
        start, first_end = self._offset(first.line, first.column), self._offset(first.end_line, first.end_column)
        last_start, end = self._offset(last.line, last.column), self._offset(last.end_line, last.end_column)
        if min(start, first_end, last_start, end) < 0 or first_end > last_start:
            return self.between(first, last)
        closes, opens = src.count(")", first_end, last_start), src.count("(", first_end, last_start)
        if closes == opens == 0:
            return self.between(first, last)
        left = _skip(src, start - 1, -1, "(", closes) if closes else start
        right = _skip(src, end, 1, ")", opens) if opens else end - 1
        if left is None or right is None:
            return self.between(first, last)
        (line, column), (end_line, end_column) = self._position(left), self._position(right)
        return _span(self.file, line, column, end_line, end_column + 1)

    def pair(self, x, y, fallback: A.Span) -> A.Span:
        """The span of `(x, y)`: brackets grouping x or y themselves are counted past."""
        src = self.source
        x_start, x_end = self._offset(x.span.line, x.span.column), self._offset(x.span.end_line, x.span.end_column)
        y_start, y_end = self._offset(y.span.line, y.span.column), self._offset(y.span.end_line, y.span.end_column)
        comma = src.find(",", x_end, y_start)
        if min(x_start, x_end, y_start, y_end) < 0 or comma < 0:
            return fallback
        left = _skip(src, x_start - 1, -1, "(", src.count(")", x_end, comma) + 1)
        right = _skip(src, y_end, 1, ")", src.count("(", comma, y_start) + 1)
        if left is None or right is None:
            return fallback
        (line, column), (end_line, end_column) = self._position(left), self._position(right)
        return _span(self.file, line, column, end_line, end_column + 1)

    def tsp(self, tok: Token) -> A.Span:
        return _span(self.file, tok.line, tok.column, tok.end_line, tok.end_column)

    # ------------------------------------------------------------ file
    def start(self, children):
        return children  # [header, *sections]; parse() assembles the Curriculum

    def header(self, children):
        _, name, title = children
        return Item("header", (str(name), unquote(title) if title is not None else None), self.sp(children))

    # ------------------------------------------------------------ 1. goal
    def goal(self, children):
        stmts = children[1:]
        world = next((c for c in stmts if isinstance(c, A.World)), None)
        expert = next((c for c in stmts if isinstance(c, A.Expert)), None)
        reproduces = next((c for c in stmts if isinstance(c, A.Reproduces)), None)
        extra = tuple(c for c in stmts if c is not world and c is not expert and c is not reproduces)
        return make(A.Goal, world=world, expert=expert, reproduces=reproduces, extra=extra, span=self.sp(children))

    def world(self, children):
        _, name, params = children
        span = self.through(name, self.sp(children)) if params else self.sp(children)
        return make(A.World, name=str(name), params=params, name_span=self.tsp(name), span=span)

    def world_params(self, children):
        return tuple(c for c in children if c is not None)

    def param(self, children):
        name, value = children
        return make(A.Param, name=str(name), value=value, name_span=self.tsp(name), span=self.sp(children))

    def expert(self, children):
        _, name = children
        return make(A.Expert, name=str(name), name_span=self.tsp(name), span=self.sp(children))

    def reproduces(self, children):
        _, paper, *rates = children
        return make(A.Reproduces, paper=unquote(paper), rates=tuple(r for r in rates if r is not None),
                    span=self.sp(children))

    def paper_rate(self, children):
        name, rate = children
        return make(A.PaperRate, row=str(name), rate=float(rate), row_span=self.tsp(name), span=self.sp(children))

    # ------------------------------------------------------------ 2. analysis
    def analysis(self, children):
        return make(A.Analysis, skills=tuple(children[1:]), span=self.sp(children))

    def leaf_skill(self, children):
        _, name, measure = children
        return make(A.Skill, name=str(name), measure=measure, subskills=(), composite=False,
                                       name_span=self.tsp(name), span=self.sp(children))

    def composite_skill(self, children):
        _, name, measure, *subs = children
        return make(A.Skill, name=str(name), measure=measure, subskills=tuple(subs), composite=True,
                                       name_span=self.tsp(name), span=self.sp(children))

    def measure(self, children):
        return children[0]

    # ------------------------------------------------------------ 3. entry
    def entry(self, children):
        senses, frames, actions, limits, lines = [], [], [], [], []
        for item in children[1:]:
            {"sense": senses, "frame": frames, "act": actions, "network": limits}[item.tag].extend(item.value)
            lines.append((item.tag, len(item.value)))
        return make(A.Entry, senses=tuple(senses), frames=tuple(frames), actions=tuple(actions),
                    limits=tuple(limits), lines=tuple(lines), span=self.sp(children))

    def sense(self, children):
        return Item("sense", children[1:], self.sp(children))

    def frame(self, children):
        return Item("frame", children[1:], self.sp(children))

    def act(self, children):
        return Item("act", children[1:], self.sp(children))

    def network(self, children):
        return Item("network", children[1:], self.sp(children))

    def action(self, children):
        name, low, high = children
        return make(A.Action, name=str(name), low=low, high=high, name_span=self.tsp(name),
                    span=self.through(name, self.sp(children), "[", "]"))

    def limit(self, children):
        name, value = children
        return make(A.Limit, name=str(name), value=value, name_span=self.tsp(name), span=self.sp(children))

    # ------------------------------------------------------------ 4. objectives
    def objective(self, children):
        _, ref, text = children
        return make(A.Objective, skill=ref, text=unquote(text), span=self.sp(children))

    def skill_ref(self, children):
        return make(A.SkillRef, path=tuple(str(c) for c in children), span=self.sp(children))

    # ------------------------------------------------------------ 5. assessments
    def assessment(self, children):
        _, name, *stmts = children
        fields, order, repeated, starts = {}, [], [], []
        for item in stmts:
            key = _ASSESS_FIELDS[item.tag]
            order.append(item.tag)
            if key == "starts":  # several start lines: the layouts
                starts.append(item.value)
                continue
            if key in fields:
                repeated.append((item.tag, item.span, item.value))
                continue
            fields[key] = item.value
        return make(A.Assessment,
            name=str(name), starts=tuple(starts), steps=fields.get("steps"), passes=fields.get("passes"),
            episodes=fields.get("episodes"), pass_rate=fields.get("pass_rate"), order=tuple(order),
            repeated=tuple(repeated), name_span=self.tsp(name), span=self.sp(children))

    def start_stmt(self, children):
        span = self.sp(children)
        return Item("start_stmt", make(A.Start, placements=tuple(children[1:]), hand_over=None, span=span), span)

    def start_hand_over(self, children):
        _, ref, source = children
        span = self.sp(children)
        hand_over = make(A.HandOver, skill=ref, source=str(source), source_span=self.tsp(source),
                         span=self.between(ref.span, self.tsp(source)))  # `to SKILL from ASSESSMENT`'s names
        return Item("start_stmt", make(A.Start, placements=(), hand_over=hand_over, span=span), span)

    def _placement(self, how, children, multi=False):
        entity, *rest = children
        region = rest[0] if how in ("scattered", "clustered", "inside") else None
        points = tuple(rest) if how == "at" else ()
        return make(A.Placement, entity=str(entity), how=how, region=region, points=points, multi=multi,
                                           span=self.sp(children))

    def scattered(self, children):
        return self._placement("scattered", children)

    def clustered(self, children):
        return self._placement("clustered", children)

    def inside(self, children):
        return self._placement("inside", children)

    def at_point(self, children):
        return self._placement("at", children)

    def at_points(self, children):
        return self._placement("at", children, multi=True)

    def box(self, children):
        keyword, x0, y0, x1, y1 = children
        return make(A.Box, x0=x0, y0=y0, x1=x1, y1=y1, span=self.through(keyword, self.sp(children)))

    def disc(self, children):
        keyword, cx, cy, r = children
        return make(A.Disc, cx=cx, cy=cy, r=r, span=self.through(keyword, self.sp(children)))

    def point(self, children):
        x, y = children
        return make(A.Point, x=x, y=y, span=self.pair(x, y, self.sp(children)))

    def steps(self, children):
        return Item("steps", children[1], self.sp(children))

    def pass_when(self, children):
        return Item("pass_when", children[1], self.sp(children))

    def episodes(self, children):
        return Item("episodes", children[1], self.sp(children))

    def pass_rate(self, children):
        return Item("pass_rate", children[1], self.sp(children))

    # ------------------------------------------------------------ 6. strategy
    def strategy(self, children):
        learner, learner_span, settings, lines, learners, repeated = None, A.NOWHERE, [], [], 0, []
        for item in children[1:]:
            if item.tag == "learner":
                learners += 1
                if learner is None:
                    learner, learner_span = item.value[0], item.span
                else:
                    repeated.append((item.value[0], item.span))
            settings.extend(item.value[1])
            lines.append(len(item.value[1]) if item.tag == "settings_line" else -1 - len(item.value[1]))
        return make(A.Strategy, learner=learner, learner_span=learner_span, settings=tuple(settings),
                    lines=tuple(lines), learners=learners, repeated=tuple(repeated), span=self.sp(children))

    def learner(self, children):
        _, name, *settings = children
        return Item("learner", (str(name), settings), self.tsp(name))

    def settings_line(self, children):
        return Item("settings_line", (None, children), self.sp(children))

    def setting(self, children):
        name, value = children
        return make(A.Setting, name=str(name), value=value, name_span=self.tsp(name),
                                         span=self.sp(children))

    # ------------------------------------------------------------ consts and defs
    def const_decl(self, children):
        _, name, value = children
        return make(A.Const, name=str(name), value=value, name_span=self.tsp(name),
                    span=self.closing_brackets(self.sp(children)))

    def def_decl(self, children):
        _, name, *params, body = children
        return make(A.Def, name=str(name), params=tuple(str(p) for p in params if p is not None),
                    body=body, name_span=self.tsp(name), span=self.closing_brackets(self.sp(children)))

    # ------------------------------------------------------------ 7. instruction
    def instruction(self, children):
        _, name, ref, title, *body = children
        return make(A.Instruction, name=str(name), skill=ref,
                                             title=unquote(title) if title is not None else None, body=tuple(body),
                                             name_span=self.tsp(name), span=self.sp(children))

    def let_stmt(self, children):
        _, name, value = children
        return make(A.Let, name=str(name), value=value, name_span=self.tsp(name),
                    span=self.closing_brackets(self.sp(children)))

    def rule_stmt(self, children):
        label, rule = children
        if label is None:
            return rule
        return rule.model_copy(update={"label": str(label), "span": self.sp(children)})

    def rule(self, children):
        verb, once, amount, *guard = children
        when = guard[0] if guard else None
        else_ = guard[1] if len(guard) > 1 else None
        cls = A.Award if verb.type == "AWARD" else A.Punish
        span = self.closing_brackets(self.sp(children))
        return make(cls, amount=amount, when=when, else_=else_, label=None, once=once is not None, span=span)

    def else_clause(self, children):
        return children[0]

    # ------------------------------------------------------------ 8. formative
    def formative(self, children):
        return make(A.Formative, trains=tuple(children[1:]), span=self.sp(children))

    def train(self, children):
        _, ref, instruction, assessment, name, after, *settings = children
        return make(A.Train, skill=ref, instruction=str(instruction), assessment=str(assessment),
                    settings=tuple(settings), instruction_span=self.tsp(instruction),
                    assessment_span=self.tsp(assessment),
                    name=str(name) if name is not None else None,
                    name_span=self.tsp(name) if name is not None else A.NOWHERE,
                    after=str(after) if after is not None else None,
                    after_span=self.tsp(after) if after is not None else A.NOWHERE, span=self.sp(children))

    # ------------------------------------------------------------ 9. revision
    def revision(self, children):
        _, base, name, title, *edits = children
        return make(A.Revision, base=str(base), name=str(name),
                                          title=unquote(title) if title is not None else None, edits=tuple(edits),
                                          base_span=self.tsp(base), name_span=self.tsp(name), span=self.sp(children))

    def add(self, children):
        return make(A.Add, item=children[1], span=self.sp(children))

    def replace(self, children):
        _, (key, key_span), item = children
        return make(A.Replace, key=key, item=item, key_span=key_span, span=self.sp(children))

    def remove(self, children):
        _, (key, key_span) = children
        return make(A.Remove, key=key, key_span=key_span, span=self.sp([children[0], Item("key", None, key_span)]))

    def rule_key(self, children):
        tok = children[0]
        return (int(tok) if tok.type == "INT" else str(tok)), self.tsp(tok)

    # ------------------------------------------------------------ 10. summative
    def summative(self, children):
        names = [c for c in children[1:] if isinstance(c, Token)]
        stmts = children[1 + len(names):]
        fields, order, extra, holds = {}, [], [], []
        for node in stmts:
            key = _SUMMATIVE_FIELDS[node.kind]
            order.append(key)
            if key == "holds":  # one per skill (the checker says so)
                holds.append(node)
                continue
            if key in fields:
                extra.append(node)
                continue
            fields[key] = node
        return make(A.Summative,
            assessment=str(names[0]), assessments=tuple(str(n) for n in names), hierarchy=fields.get("hierarchy"),
            holds=tuple(holds), concurrent=fields.get("concurrent"), baseline=fields.get("baseline"),
            expert=fields.get("expert"), order=tuple(order), extra=tuple(extra), assessment_span=self.tsp(names[0]),
            assessment_spans=tuple(self.tsp(n) for n in names), span=self.sp(children))

    def hierarchy(self, children):
        return children[1]

    def hold(self, children):
        _, ref, when = children
        return make(A.Hold, skill=ref, when=when, span=self.closing_brackets(self.sp(children)))

    def select_when(self, children):
        ref, when, rest = children
        return make(A.Selector, skill=ref, when=when, else_=rest, span=self.sp(children))

    def select_skill(self, children):
        return make(A.Selector, skill=children[0], when=None, else_=None, span=self.sp(children))

    def concurrent(self, children):
        _, *names, assessment = children
        return self._concurrent(names, (), assessment, self.sp(children))

    def concurrent_switch(self, children):
        keyword, (names, conditions), assessment = children
        # the switch is a plain tuple, which carries no position: span from the keyword to the last name
        return self._concurrent(names, conditions, assessment, self.sp([keyword, names[-1], assessment]))

    def _concurrent(self, names, conditions, assessment, span) -> A.Concurrent:
        return make(A.Concurrent,
            instructions=tuple(str(n) for n in names), conditions=tuple(conditions),
            assessment=str(assessment) if assessment is not None else None,
            name_spans=tuple(self.tsp(n) for n in names),
            assessment_span=self.tsp(assessment) if assessment is not None else A.NOWHERE, span=span)

    def switch_when(self, children):
        """(names, conditions) of `a when c else b when d else e`: one condition fewer than names."""
        name, when, rest = children
        names, conditions = rest if isinstance(rest, tuple) else ((rest,), ())
        return (name, *names), (when, *conditions)

    def baseline(self, children):
        _, name, assessment = children
        return make(A.Baseline, 
            instruction=str(name), assessment=str(assessment) if assessment is not None else None,
            instruction_span=self.tsp(name),
            assessment_span=self.tsp(assessment) if assessment is not None else A.NOWHERE, span=self.sp(children))

    def expert_cmp(self, children):
        _, name = children
        return make(A.ExpertCompare, name=str(name) if name is not None else None, span=self.sp(children))

    # ------------------------------------------------------------ expressions
    def number(self, children):
        tok = children[0]
        return make(A.Number, value=float(tok), span=self.tsp(tok))

    def name(self, children):
        tok = children[0]
        return make(A.Name, id=str(tok), span=self.tsp(tok))

    def call(self, children):
        func, *args = children
        args = tuple(a for a in args if a is not None)
        span = self.through(func, self.sp(children))  # to the `)`, which the grammar does not keep
        return self.deep(make(A.Call, func=str(func), args=args, func_span=self.tsp(func), span=span), *args)

    def vector(self, children):
        x, y = children
        return self.deep(make(A.Vector, x=x, y=y, span=self.pair(x, y, self.sp(children))), x, y)

    def neg(self, children):
        op, operand = children
        if op == "+":
            return operand
        return self.deep(make(A.Unary, op="-", operand=operand, span=self.around(self.tsp(op), operand.span)), operand)

    def binary(self, children):
        left, op, right = children
        return self.deep(make(A.Binary, op=str(op), left=left, right=right, span=self.around(left.span, right.span)),
                         left, right)

    def compare(self, children):
        left, op, right = children
        return self.deep(make(A.Compare, op=str(op), left=left, right=right, span=self.around(left.span, right.span)),
                         left, right)

    def or_(self, children):
        left, right = children
        return self.deep(make(A.Logic, op="or", left=left, right=right, span=self.around(left.span, right.span)),
                         left, right)

    def and_(self, children):
        left, right = children
        return self.deep(make(A.Logic, op="and", left=left, right=right, span=self.around(left.span, right.span)),
                         left, right)

    def not_(self, children):
        keyword, operand = children
        return self.deep(make(A.Not, operand=operand, span=self.around(self.tsp(keyword), operand.span)), operand)
