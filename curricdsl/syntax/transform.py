"""The lark tree -> AST transformer: one method per grammar rule, building frozen nodes and nothing else."""

from __future__ import annotations

from lark import Token, Transformer, v_args

from curricdsl.syntax import ast as A

# Positional assessment / summative statements, by tree node name.
_ASSESS_FIELDS = {"start_stmt": "start", "steps": "steps", "pass_when": "passes", "episodes": "episodes",
                  "pass_rate": "pass_rate"}


def unquote(token: str) -> str:
    """A STRING token's text: quotes removed, \\" and \\\\ undone."""
    body = token[1:-1]
    return body.replace('\\"', '"').replace("\\\\", "\\") if "\\" in body else body


class Item:
    """A tagged intermediate value: a statement of a block before the block's node is built."""

    __slots__ = ("tag", "value", "span")

    def __init__(self, tag: str, value, span: A.Span):
        self.tag, self.value, self.span = tag, value, span


@v_args(meta=True)
class ToAst(Transformer):
    """Builds the AST; `file` is stamped into every span."""

    def __init__(self, file: str):
        super().__init__(visit_tokens=False)
        self.file = file

    # ------------------------------------------------------------ spans
    def sp(self, meta) -> A.Span:
        if getattr(meta, "empty", True) and not hasattr(meta, "line"):
            return A.Span(file=self.file)
        return A.Span(file=self.file, line=meta.line, column=meta.column, end_line=meta.end_line,
                      end_column=meta.end_column)

    def tsp(self, tok: Token) -> A.Span:
        return A.Span(file=self.file, line=tok.line, column=tok.column, end_line=tok.end_line,
                      end_column=tok.end_column)

    # ------------------------------------------------------------ file
    def start(self, meta, children):
        return children  # [header, *sections]; parse() assembles the Curriculum

    def header(self, meta, children):
        name, title = children
        return Item("header", (str(name), unquote(title) if title is not None else None), self.sp(meta))

    # ------------------------------------------------------------ 1. goal
    def goal(self, meta, children):
        world = next((c for c in children if isinstance(c, A.World)), None)
        expert = next((c for c in children if isinstance(c, A.Expert)), None)
        extra = tuple(c for c in children if c is not world and c is not expert)
        return A.Goal(world=world, expert=expert, extra=extra, span=self.sp(meta))

    def world(self, meta, children):
        name, params = children
        return A.World(name=str(name), params=params, name_span=self.tsp(name), span=self.sp(meta))

    def world_params(self, meta, children):
        return tuple(c for c in children if c is not None)

    def param(self, meta, children):
        return A.Param(name=str(children[0]), value=children[1], name_span=self.tsp(children[0]), span=self.sp(meta))

    def expert(self, meta, children):
        return A.Expert(name=str(children[0]), name_span=self.tsp(children[0]), span=self.sp(meta))

    # ------------------------------------------------------------ 2. analysis
    def analysis(self, meta, children):
        return A.Analysis(skills=tuple(children), span=self.sp(meta))

    def leaf_skill(self, meta, children):
        name, measure = children
        return A.Skill(name=str(name), measure=measure, name_span=self.tsp(name), span=self.sp(meta))

    def composite_skill(self, meta, children):
        name, measure, *subs = children
        return A.Skill(name=str(name), measure=measure, subskills=tuple(subs), composite=True,
                       name_span=self.tsp(name), span=self.sp(meta))

    def measure(self, meta, children):
        return children[0]

    # ------------------------------------------------------------ 3. entry
    def entry(self, meta, children):
        senses, actions, limits = [], [], []
        for tag, values in children:
            {"sense": senses, "act": actions, "network": limits}[tag].extend(values)
        return A.Entry(senses=tuple(senses), actions=tuple(actions), limits=tuple(limits), span=self.sp(meta))

    def sense(self, meta, children):
        return ("sense", children)

    def act(self, meta, children):
        return ("act", children)

    def network(self, meta, children):
        return ("network", children)

    def action(self, meta, children):
        name, low, high = children
        return A.Action(name=str(name), low=low, high=high, name_span=self.tsp(name), span=self.sp(meta))

    def limit(self, meta, children):
        return A.Limit(name=str(children[0]), value=children[1], name_span=self.tsp(children[0]), span=self.sp(meta))

    # ------------------------------------------------------------ 4. objectives
    def objective(self, meta, children):
        ref, text = children
        return A.Objective(skill=ref, text=unquote(text), span=self.sp(meta))

    def skill_ref(self, meta, children):
        return A.SkillRef(path=tuple(str(c) for c in children), span=self.sp(meta))

    # ------------------------------------------------------------ 5. assessments
    def assessment(self, meta, children):
        name, *stmts = children
        fields, order, extra = {}, [], []
        for item in stmts:
            key = _ASSESS_FIELDS[item.tag]
            order.append(item.tag)
            if key in fields:
                extra.append((item.tag, item.span))
                continue
            fields[key] = item.value
        return A.Assessment(name=str(name), order=tuple(order), repeated=tuple(extra), name_span=self.tsp(name),
                            span=self.sp(meta), **fields)

    def start_stmt(self, meta, children):
        return Item("start_stmt", tuple(children), self.sp(meta))

    def _placement(self, meta, how, children, multi=False):
        entity, *rest = children
        region = rest[0] if how in ("scattered", "clustered", "inside") else None
        points = tuple(rest) if how == "at" else ()
        return A.Placement(entity=str(entity), how=how, region=region, points=points, multi=multi,
                           span=self.sp(meta))

    def scattered(self, meta, children):
        return self._placement(meta, "scattered", children)

    def clustered(self, meta, children):
        return self._placement(meta, "clustered", children)

    def inside(self, meta, children):
        return self._placement(meta, "inside", children)

    def at_point(self, meta, children):
        return self._placement(meta, "at", children)

    def at_points(self, meta, children):
        return self._placement(meta, "at", children, multi=True)

    def box(self, meta, children):
        x0, y0, x1, y1 = children
        return A.Box(x0=x0, y0=y0, x1=x1, y1=y1, span=self.sp(meta))

    def disc(self, meta, children):
        cx, cy, r = children
        return A.Disc(cx=cx, cy=cy, r=r, span=self.sp(meta))

    def point(self, meta, children):
        return A.Point(x=children[0], y=children[1], span=self.sp(meta))

    def steps(self, meta, children):
        return Item("steps", children[0], self.sp(meta))

    def pass_when(self, meta, children):
        return Item("pass_when", children[0], self.sp(meta))

    def episodes(self, meta, children):
        return Item("episodes", children[0], self.sp(meta))

    def pass_rate(self, meta, children):
        return Item("pass_rate", children[0], self.sp(meta))

    # ------------------------------------------------------------ 6. strategy
    def strategy(self, meta, children):
        learner, learner_span, settings, lines, learners = None, A.Span(file=self.file), [], [], 0
        for item in children:
            if item.tag == "learner":
                learners += 1
                if learner is None:
                    learner, learner_span = item.value[0], item.span
            settings.extend(item.value[1])
            lines.append(len(item.value[1]) if item.tag == "settings_line" else -1 - len(item.value[1]))
        return A.Strategy(learner=learner, learner_span=learner_span, settings=tuple(settings), lines=tuple(lines),
                          learners=learners, span=self.sp(meta))

    def learner(self, meta, children):
        name, *settings = children
        return Item("learner", (str(name), settings), self.tsp(name))

    def settings_line(self, meta, children):
        return Item("settings_line", (None, children), self.sp(meta))

    def setting(self, meta, children):
        return A.Setting(name=str(children[0]), value=children[1], name_span=self.tsp(children[0]),
                         span=self.sp(meta))

    # ------------------------------------------------------------ consts and defs
    def const_decl(self, meta, children):
        return A.Const(name=str(children[0]), value=children[1], name_span=self.tsp(children[0]), span=self.sp(meta))

    def def_decl(self, meta, children):
        name, *params, body = children
        return A.Def(name=str(name), params=tuple(str(p) for p in params if p is not None), body=body,
                     name_span=self.tsp(name), span=self.sp(meta))

    # ------------------------------------------------------------ 7. instruction
    def instruction(self, meta, children):
        name, ref, title, *body = children
        return A.Instruction(name=str(name), skill=ref, title=unquote(title) if title is not None else None,
                             body=tuple(body), name_span=self.tsp(name), span=self.sp(meta))

    def let_stmt(self, meta, children):
        return A.Let(name=str(children[0]), value=children[1], name_span=self.tsp(children[0]), span=self.sp(meta))

    def rule_stmt(self, meta, children):
        label, rule = children
        if label is None:
            return rule
        span = A.Span(file=self.file, line=label.line, column=label.column, end_line=rule.span.end_line,
                      end_column=rule.span.end_column)
        return rule.model_copy(update={"label": str(label), "span": span})

    def rule(self, meta, children):
        verb, amount, *guard = children
        when = guard[0] if guard else None
        else_ = guard[1] if len(guard) > 1 else None
        cls = A.Award if verb.type == "AWARD" else A.Punish
        last = (else_ or when or amount).span
        span = A.Span(file=self.file, line=verb.line, column=verb.column, end_line=last.end_line,
                      end_column=last.end_column)
        return cls(amount=amount, when=when, else_=else_, span=span)

    def else_clause(self, meta, children):
        return children[0]

    # ------------------------------------------------------------ 8. formative
    def formative(self, meta, children):
        return A.Formative(trains=tuple(children), span=self.sp(meta))

    def train(self, meta, children):
        ref, instruction, assessment, *settings = children
        return A.Train(skill=ref, instruction=str(instruction), assessment=str(assessment),
                       settings=tuple(settings), instruction_span=self.tsp(instruction),
                       assessment_span=self.tsp(assessment), span=self.sp(meta))

    # ------------------------------------------------------------ 9. revision
    def revision(self, meta, children):
        base, name, title, *edits = children
        return A.Revision(base=str(base), name=str(name), title=unquote(title) if title is not None else None,
                          edits=tuple(edits), base_span=self.tsp(base), name_span=self.tsp(name),
                          span=self.sp(meta))

    def add(self, meta, children):
        return A.Add(item=children[0], span=self.sp(meta))

    def replace(self, meta, children):
        (key, key_span), item = children
        return A.Replace(key=key, item=item, key_span=key_span, span=self.sp(meta))

    def remove(self, meta, children):
        key, key_span = children[0]
        return A.Remove(key=key, key_span=key_span, span=self.sp(meta))

    def rule_key(self, meta, children):
        tok = children[0]
        return (int(tok) if tok.type == "INT" else str(tok)), self.tsp(tok)

    # ------------------------------------------------------------ 10. summative
    def summative(self, meta, children):
        name, *stmts = children
        fields, order, extra = {}, [], []
        for node in stmts:
            key = {"selector": "hierarchy", "concurrent": "concurrent", "baseline": "baseline",
                   "expert_compare": "expert"}[node.kind]
            order.append(key)
            if key in fields:
                extra.append(node)
                continue
            fields[key] = node
        return A.Summative(assessment=str(name), order=tuple(order), extra=tuple(extra), span=self.sp(meta),
                           assessment_span=self.tsp(name),
                           **fields)

    def hierarchy(self, meta, children):
        return children[0]

    def select_when(self, meta, children):
        ref, when, rest = children
        return A.Selector(skill=ref, when=when, else_=rest, span=self.sp(meta))

    def select_skill(self, meta, children):
        return A.Selector(skill=children[0], span=self.sp(meta))

    def concurrent(self, meta, children):
        *names, assessment = children
        return A.Concurrent(instructions=tuple(str(n) for n in names),
                            assessment=str(assessment) if assessment is not None else None,
                            name_spans=tuple(self.tsp(n) for n in names),
                            assessment_span=self.tsp(assessment) if assessment is not None else A.NOWHERE,
                            span=self.sp(meta))

    def baseline(self, meta, children):
        name, assessment = children
        return A.Baseline(instruction=str(name), assessment=str(assessment) if assessment is not None else None,
                          instruction_span=self.tsp(name),
                          assessment_span=self.tsp(assessment) if assessment is not None else A.NOWHERE,
                          span=self.sp(meta))

    def expert_cmp(self, meta, children):
        name = children[0]
        return A.ExpertCompare(name=str(name) if name is not None else None, span=self.sp(meta))

    # ------------------------------------------------------------ expressions
    def number(self, meta, children):
        return A.Number(value=float(children[0]), span=self.sp(meta))

    def name(self, meta, children):
        return A.Name(id=str(children[0]), span=self.sp(meta))

    def call(self, meta, children):
        func, *args = children
        args = tuple(a for a in args if a is not None)
        return A.Call(func=str(func), args=args, func_span=self.tsp(func), span=self.sp(meta))

    def vector(self, meta, children):
        return A.Vector(x=children[0], y=children[1], span=self.sp(meta))

    def neg(self, meta, children):
        op, operand = children
        if op == "+":
            return operand
        return A.Unary(op="-", operand=operand, span=self.sp(meta))

    def binary(self, meta, children):
        left, op, right = children
        return A.Binary(op=str(op), left=left, right=right, span=self.sp(meta))

    def compare(self, meta, children):
        left, op, right = children
        return A.Compare(op=str(op), left=left, right=right, span=self.sp(meta))

    def or_(self, meta, children):
        return A.Logic(op="or", left=children[0], right=children[1], span=self.sp(meta))

    def and_(self, meta, children):
        return A.Logic(op="and", left=children[0], right=children[1], span=self.sp(meta))

    def not_(self, meta, children):
        return A.Not(operand=children[0], span=self.sp(meta))
