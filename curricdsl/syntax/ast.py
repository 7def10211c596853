"""The .curric AST: frozen pydantic nodes, one class per construct, every node with a source Span.

The contract the compiler consumes
==================================

``curricdsl.syntax.parse(text, path) -> Curriculum``. Every node is a frozen pydantic model with a ``span``
(file, line, column, end_line, end_column; 1-based, end exclusive column) and a class-level ``kind`` string.
Sequences are tuples. Nodes are plain data: no methods beyond ``children()`` and small conveniences.

Curriculum (one field per Dick-and-Carey step; ``body`` keeps every top-level item in source order)
    name, title, goal: Goal | None, analysis: Analysis | None, entry: Entry | None,
    objectives, assessments, strategy: Strategy | None, consts, defs, instructions,
    formative: Formative | None, revisions, summative: Summative | None, body

Sections
    Goal(world: World | None, expert: Expert | None, reproduces: Reproduces | None)
        World(name, params: (Param(name, value),...))   Reproduces(paper, rates: (PaperRate(row, rate),...))
    Analysis(skills: (Skill,...))   Skill(name, measure: Expr | None, subskills: (Skill,...))  a leaf has none
    Entry(senses: (Expr,...) (the name ``bias`` is the constant input 1), frames: (Expr,...) the angle of the
          learner's frame (at most one), actions: (Action(name, low, high),...),
          limits: (Limit(name, value),...) e.g. hidden <= 20)
    Objective(skill: SkillRef, text)     SkillRef(path: (str,...)) written ``collecting.reach``
    Assessment(name, starts: (Start,...), steps, passes: Expr (boolean), episodes, pass_rate)  (Expr | None each)
        Start(placements: (Placement,...), hand_over: HandOver | None): one `start` line; several are layouts
        HandOver(skill: SkillRef, source): `start at hand-over to SKILL from SOURCE`
        ``assessment.start`` is the first start line's placements.
        Placement(entity "sheep"|"shepherd", how "scattered"|"clustered"|"inside"|"at", region, points)
        region: Box(x0, y0, x1, y1) | Disc(cx, cy, r) | None;  points: ((x, y) Exprs) for ``at``
    Strategy(learner: str | None, settings: (Setting(name, value: Expr),...))  keys: population, generations,
        parents, runs, hidden, episodes, resample, seed, ...
    Const(name, value)   Def(name, params: (str,...), body)
    Instruction(name, skill: SkillRef, title, body: (Let | Rule,...))
        Let(name, value)
        Award / Punish (both Rule): amount: Expr, when: Expr | None, else_: Rule | None, label: str | None,
        once: bool. An Award adds ``amount`` to the step's reward, a Punish subtracts it; ``else_`` applies when
        ``when`` is false; a ``once`` clause pays at most once per episode (once paid, as if ``when`` failed). Labels (``heading: award ...``) name rules for revisions; rules also answer to their
        1-based position among the instruction's rules (lets excluded).
    Formative(trains: (Train(skill, instruction, assessment, settings, name, after),...))
        ``name``: `as NAME` or None (``train.line_name`` is it, else the instruction's name); ``after``: the
        line whose final population this one starts from, or None.
    Revision(base, name, title, edits: (Add(item) | Replace(key, item) | Remove(key),...)); key is str | int
    Summative(assessment, assessments, hierarchy: Selector | None, holds: (Hold,...), concurrent: Concurrent | None,
              baseline: Baseline | None, expert: ExpertCompare | None)   (assessment: the first of assessments)
        Selector(skill, when: Expr | None, else_: Selector | None): "skill when cond else <selector>"
        Hold(skill, when): "hold skill while cond" (hysteresis of the hierarchy)
        Concurrent(instructions: (str,...), assessment: str | None)  Baseline(instruction, assessment)

Expressions (a closed set)
    Number(value: float)  Name(id)  Unary(op "-", operand)  Binary(op in + - * / **, left, right)
    Compare(op in < <= > >= == !=, left, right)  Logic(op "and"|"or", left, right)  Not(operand)
    Call(func, args)  -- built-ins, user defs, and the temporal forms ``prev(x)`` / ``change(x)``
    Vector(x, y)

``prev(x)`` is x evaluated on the previous frame, for any sub-expression x (at t = 0 it is x);
``change(x)`` is ``x - prev(x)``; ``potential(x, gamma)`` is ``gamma * x - prev(x)`` (gamma 1 by default). ``heading(e)`` is the entity's heading quantity (``Quantity.heading``;
``heading(shepherd)`` reads ``shepherd_heading``, the heading commanded this step). Names resolve, innermost
first: def parameters, earlier lets of the instruction, the vocabulary (sim.vocabulary.BY_NAME), consts, ``pi``.

Besides ``span``, declarations carry ``name_span`` (the name's token), and references carry the span of the
name they refer to (``Train.instruction_span``, ``Revision.base_span``, ``Call.func_span``, ...).

What the checker adds (``ctx = curricdsl.check.analyse(curriculum)``; use it only when ctx has no errors):
    ctx.types[id(expr)]  "scalar" | "vector" | "boolean" for every checked expression node
    ctx.static[name]     the value of every const (consts may use world parameters: ``3 * r_a``)
    ctx.world            the validated sim.settings.WorldSettings of the goal's world
    ctx.bodies[name]     the rules and lets of every instruction and revision (revisions applied)
    ctx.teaches[name]    the skill path an instruction or revision teaches
    ctx.refs[id(ref)]    the skill path a SkillRef resolves to
    ctx.skills[path]     every skill by its path, e.g. ("shepherding", "collecting", "reach")
Rule semantics: a step's reward is the sum over an instruction's rules of +amount (Award) or -amount (Punish)
for the first rule of each else-chain whose ``when`` holds (a rule without ``when`` always holds).
The summative hierarchy uses, for each skill, the networks of the last stage of the chain that starts at the
first formative ``train`` line of that skill (following each line's first successor: curricdsl.check.stages).
"""

from __future__ import annotations

from typing import ClassVar, Iterator, Union

from pydantic import BaseModel, ConfigDict

from curricdsl.span import Span


NOWHERE = Span()


class Node(BaseModel):
    """Base of every AST node: frozen, with a span."""

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)
    kind: ClassVar[str] = "node"

    span: Span = NOWHERE

    def children(self) -> Iterator["Node"]:
        """Direct child nodes, in field order."""
        for name in type(self).model_fields:
            if name == "span":
                continue
            yield from _nodes_in(getattr(self, name))

    def walk(self) -> Iterator["Node"]:
        """This node and every node below it, pre-order."""
        stack = [self]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(list(node.children())))


def _nodes_in(value) -> Iterator[Node]:
    if isinstance(value, Node):
        yield value
    elif isinstance(value, tuple):
        for item in value:
            yield from _nodes_in(item)


# ---------------------------------------------------------------- expressions


class Number(Node):
    kind: ClassVar[str] = "number"
    value: float


class Name(Node):
    kind: ClassVar[str] = "name"
    id: str


class Unary(Node):
    kind: ClassVar[str] = "unary"
    op: str
    operand: "Expr"


class Binary(Node):
    kind: ClassVar[str] = "binary"
    op: str
    left: "Expr"
    right: "Expr"


class Compare(Node):
    kind: ClassVar[str] = "compare"
    op: str
    left: "Expr"
    right: "Expr"


class Logic(Node):
    kind: ClassVar[str] = "logic"
    op: str
    left: "Expr"
    right: "Expr"


class Not(Node):
    kind: ClassVar[str] = "not"
    operand: "Expr"


class Call(Node):
    kind: ClassVar[str] = "call"
    func: str
    args: tuple["Expr", ...] = ()
    func_span: Span = NOWHERE


class Vector(Node):
    kind: ClassVar[str] = "vector"
    x: "Expr"
    y: "Expr"


Expr = Union[Number, Name, Unary, Binary, Compare, Logic, Not, Call, Vector]
EXPRESSIONS = (Number, Name, Unary, Binary, Compare, Logic, Not, Call, Vector)


# ---------------------------------------------------------------- sections 1-6


class Param(Node):
    kind: ClassVar[str] = "param"
    name: str
    name_span: Span = NOWHERE
    value: Expr


class World(Node):
    kind: ClassVar[str] = "world"
    name: str
    name_span: Span = NOWHERE
    params: tuple[Param, ...] = ()


class Expert(Node):
    kind: ClassVar[str] = "expert"
    name: str
    name_span: Span = NOWHERE


class PaperRate(Node):
    """`collect = 0.9` of a `reproduces` line: the paper's success rate of a row."""

    kind: ClassVar[str] = "paper_rate"
    row: str  # an instruction trained by the formative plan, or hierarchy | concurrent | baseline | expert
    row_span: Span = NOWHERE
    rate: float


class Reproduces(Node):
    """`reproduces "paper" success a = 0.9, ...`: the curriculum reproduces a paper, whose rates the report shows."""

    kind: ClassVar[str] = "reproduces"
    paper: str
    rates: tuple[PaperRate, ...] = ()


class Goal(Node):
    kind: ClassVar[str] = "goal"
    world: World | None = None
    expert: Expert | None = None
    reproduces: Reproduces | None = None
    extra: tuple[Node, ...] = ()  # a second world, expert or reproduces line, reported by the checker


class Skill(Node):
    kind: ClassVar[str] = "skill"
    name: str
    name_span: Span = NOWHERE
    measure: Expr | None = None
    subskills: tuple["Skill", ...] = ()  # empty for a leaf
    composite: bool = False  # written with ":" and a block (a leaf never is)

    @property
    def is_leaf(self) -> bool:
        return not self.subskills


class Analysis(Node):
    kind: ClassVar[str] = "analysis"
    skills: tuple[Skill, ...] = ()


class SkillRef(Node):
    kind: ClassVar[str] = "skill_ref"
    path: tuple[str, ...]

    @property
    def text(self) -> str:
        return ".".join(self.path)


class Action(Node):
    kind: ClassVar[str] = "action"
    name: str
    name_span: Span = NOWHERE
    low: Expr
    high: Expr


class Limit(Node):
    kind: ClassVar[str] = "limit"
    name: str
    name_span: Span = NOWHERE
    value: Expr


class Entry(Node):
    kind: ClassVar[str] = "entry"
    senses: tuple[Expr, ...] = ()
    frames: tuple[Expr, ...] = ()  # the learner's frame of reference: one angle (more is E050)
    actions: tuple[Action, ...] = ()
    limits: tuple[Limit, ...] = ()
    lines: tuple[tuple[str, int], ...] = ()  # its lines in source order: (sense|frame|act|network, items), for the printer


class Objective(Node):
    kind: ClassVar[str] = "objective"
    skill: SkillRef
    text: str


class Box(Node):
    kind: ClassVar[str] = "box"
    x0: Expr
    y0: Expr
    x1: Expr
    y1: Expr


class Disc(Node):
    kind: ClassVar[str] = "disc"
    cx: Expr
    cy: Expr
    r: Expr


class Point(Node):
    kind: ClassVar[str] = "point"
    x: Expr
    y: Expr


class Placement(Node):
    kind: ClassVar[str] = "placement"
    entity: str
    how: str  # scattered | clustered | inside | at
    region: Box | Disc | None = None
    points: tuple[Point, ...] = ()
    multi: bool = False  # `at [p, q]` rather than `at p`


class HandOver(Node):
    """`start at hand-over to SKILL from ASSESSMENT`: the states where the summative hierarchy, run from the
    source assessment's starts, first picks the skill."""

    kind: ClassVar[str] = "hand_over"
    skill: SkillRef
    source: str
    source_span: Span = NOWHERE


class Start(Node):
    """One `start` line: a layout (where the sheep and the shepherd are placed), or a hand-over start."""

    kind: ClassVar[str] = "start"
    placements: tuple[Placement, ...] = ()
    hand_over: HandOver | None = None


class Assessment(Node):
    kind: ClassVar[str] = "assessment"
    name: str
    name_span: Span = NOWHERE
    starts: tuple[Start, ...] = ()  # the `start` lines in order: its layouts, one drawn per episode
    steps: Expr | None = None
    passes: Expr | None = None
    episodes: Expr | None = None
    pass_rate: Expr | None = None
    order: tuple[str, ...] = ()  # the statements in source order, for the printer
    # a statement given again: (statement, where, its value), reported by the checker, kept for the printer
    repeated: tuple[tuple[str, Span, "Expr"], ...] = ()

    @property
    def start(self) -> tuple[Placement, ...]:
        """The placements of the first start line (its first layout)."""
        return self.starts[0].placements if self.starts else ()


class Setting(Node):
    kind: ClassVar[str] = "setting"
    name: str
    name_span: Span = NOWHERE
    value: Expr


class SettingsLine(Node):
    kind: ClassVar[str] = "settings_line"
    settings: tuple[Setting, ...]


class Strategy(Node):
    kind: ClassVar[str] = "strategy"
    learner: str | None = None
    learner_span: Span = NOWHERE
    settings: tuple[Setting, ...] = ()
    lines: tuple[int, ...] = ()  # per source line, its settings: k on a settings line, -1-k on a learner line
    learners: int = 0  # number of learner lines (more than one is an error)
    repeated: tuple[tuple[str, Span], ...] = ()  # the learner lines after the first: (learner, where), an error


class Const(Node):
    kind: ClassVar[str] = "const"
    name: str
    name_span: Span = NOWHERE
    value: Expr


class Def(Node):
    kind: ClassVar[str] = "def"
    name: str
    name_span: Span = NOWHERE
    params: tuple[str, ...] = ()
    body: Expr


# ---------------------------------------------------------------- 7. instruction


class Let(Node):
    kind: ClassVar[str] = "let"
    name: str
    name_span: Span = NOWHERE
    value: Expr


class Rule(Node):
    kind: ClassVar[str] = "rule"
    amount: Expr
    when: Expr | None = None
    else_: Union["Award", "Punish", None] = None
    label: str | None = None
    once: bool = False  # `award once x`: this clause pays at most once per episode
    sign: ClassVar[int] = 0


class Award(Rule):
    kind: ClassVar[str] = "award"
    sign: ClassVar[int] = 1


class Punish(Rule):
    kind: ClassVar[str] = "punish"
    sign: ClassVar[int] = -1


InstrItem = Union[Let, Award, Punish]


class Instruction(Node):
    kind: ClassVar[str] = "instruction"
    name: str
    name_span: Span = NOWHERE
    skill: SkillRef
    title: str | None = None
    body: tuple[InstrItem, ...] = ()

    @property
    def rules(self) -> tuple[Rule, ...]:
        return tuple(item for item in self.body if isinstance(item, Rule))


# ---------------------------------------------------------------- 8-10


class Train(Node):
    kind: ClassVar[str] = "train"
    skill: SkillRef
    instruction: str
    assessment: str
    settings: tuple[Setting, ...] = ()
    instruction_span: Span = NOWHERE
    assessment_span: Span = NOWHERE
    name: str | None = None  # `as NAME`, as written (the line's name is the instruction's without it)
    name_span: Span = NOWHERE
    after: str | None = None  # `after NAME`: the line whose final population this one starts from
    after_span: Span = NOWHERE

    @property
    def line_name(self) -> str:
        """The line's name: `as NAME`, else its instruction's name."""
        return self.name if self.name is not None else self.instruction


class Formative(Node):
    kind: ClassVar[str] = "formative"
    trains: tuple[Train, ...] = ()


class Add(Node):
    kind: ClassVar[str] = "add"
    item: InstrItem


class Replace(Node):
    kind: ClassVar[str] = "replace"
    key: str | int
    item: InstrItem
    key_span: Span = NOWHERE


class Remove(Node):
    kind: ClassVar[str] = "remove"
    key: str | int
    key_span: Span = NOWHERE


Edit = Union[Add, Replace, Remove]


class Revision(Node):
    kind: ClassVar[str] = "revision"
    base: str
    name: str
    title: str | None = None
    edits: tuple[Edit, ...] = ()
    base_span: Span = NOWHERE
    name_span: Span = NOWHERE


class Selector(Node):
    kind: ClassVar[str] = "selector"
    skill: SkillRef
    when: Expr | None = None
    else_: "Selector | None" = None


class Hold(Node):
    """`hold SKILL while COND`: hysteresis; while COND holds, the hierarchy keeps SKILL if it chose it last."""

    kind: ClassVar[str] = "hold"
    skill: SkillRef
    when: Expr


class Concurrent(Node):
    """`concurrent a + b`: one network on the sum of the rewards; or `concurrent a when c else b`: on the reward
    of the first instruction whose condition holds at the step (conditions[k] is instruction k's; the last
    instruction has none)."""

    kind: ClassVar[str] = "concurrent"
    instructions: tuple[str, ...]
    conditions: tuple[Expr, ...] = ()
    assessment: str | None = None
    name_spans: tuple[Span, ...] = ()
    assessment_span: Span = NOWHERE


class Baseline(Node):
    kind: ClassVar[str] = "baseline"
    instruction: str
    assessment: str | None = None
    instruction_span: Span = NOWHERE
    assessment_span: Span = NOWHERE


class ExpertCompare(Node):
    kind: ClassVar[str] = "expert_compare"
    name: str | None = None


class Summative(Node):
    kind: ClassVar[str] = "summative"
    assessment: str  # the first of `assessments`
    assessment_span: Span = NOWHERE
    assessments: tuple[str, ...] = ()  # `summative on a, b`: every variant is evaluated on each
    assessment_spans: tuple[Span, ...] = ()
    hierarchy: Selector | None = None
    holds: tuple[Hold, ...] = ()
    concurrent: Concurrent | None = None
    baseline: Baseline | None = None
    expert: ExpertCompare | None = None
    order: tuple[str, ...] = ()
    extra: tuple[Node, ...] = ()


Section = Union[Goal, Analysis, Entry, Objective, Assessment, Strategy, Const, Def, Instruction, Formative,
                Revision, Summative]


class Curriculum(Node):
    kind: ClassVar[str] = "curriculum"
    name: str
    title: str | None = None
    goal: Goal | None = None
    analysis: Analysis | None = None
    entry: Entry | None = None
    objectives: tuple[Objective, ...] = ()
    assessments: tuple[Assessment, ...] = ()
    strategy: Strategy | None = None
    consts: tuple[Const, ...] = ()
    defs: tuple[Def, ...] = ()
    instructions: tuple[Instruction, ...] = ()
    formative: Formative | None = None
    revisions: tuple[Revision, ...] = ()
    summative: Summative | None = None
    body: tuple[Section, ...] = ()

    def children(self) -> Iterator[Node]:  # the sections once, through body
        yield from self.body


for _cls in list(globals().values()):
    if isinstance(_cls, type) and issubclass(_cls, BaseModel) and _cls is not BaseModel:
        _cls.model_rebuild()


def to_data(node, spans: bool = False):
    """A node as plain data (dicts, lists, numbers): for goldens, JSON and span-blind comparison."""
    if isinstance(node, Node):
        out = {"kind": node.kind}
        for name in type(node).model_fields:
            if not spans and (name == "span" or name.endswith("_span") or name.endswith("_spans")):
                continue
            if isinstance(node, Curriculum) and name == "body":
                continue
            out[name] = to_data(node.__dict__[name], spans)
        return out
    if isinstance(node, Span):  # one inside a field's data (a repeated statement's place)
        return [node.line, node.column, node.end_line, node.end_column] if spans else None
    if isinstance(node, tuple):
        return [to_data(item, spans) for item in node]
    return node
