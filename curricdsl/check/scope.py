"""Where each expression lives and what it may name: built-in signatures, scopes, the list of all expressions."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterator

from sim.vocabulary import BY_NAME
from curricdsl.syntax import ast as A

SCALAR, VECTOR, BOOLEAN = "scalar", "vector", "boolean"

# name -> (argument types, result type); "same" means: the type of the first argument.
BUILTINS: dict[str, tuple[tuple[str, ...], str]] = {
    "dist": ((VECTOR, VECTOR), SCALAR),
    "norm": ((VECTOR,), SCALAR),
    "unit": ((VECTOR,), VECTOR),
    "angle": ((SCALAR, SCALAR), SCALAR),
    "bearing": ((VECTOR, VECTOR), SCALAR),
    "heading": ((VECTOR,), SCALAR),
    "abs": ((SCALAR,), SCALAR),
    "clip": ((SCALAR, SCALAR, SCALAR), SCALAR),
    "sqrt": ((SCALAR,), SCALAR),
    "exp": ((SCALAR,), SCALAR),
    "log": ((SCALAR,), SCALAR),
    "cos": ((SCALAR,), SCALAR),
    "sin": ((SCALAR,), SCALAR),
    "atan2": ((SCALAR, SCALAR), SCALAR),
    "prev": (("any",), "same"),
    "change": (("number",), "same"),
}
VARIADIC = {"min", "max"}  # two or more scalars -> scalar
FUNCTIONS = set(BUILTINS) | VARIADIC
CONSTANTS = {"pi": 3.141592653589793}
STATIC_WORLD = ("N", "n", "L", "r_a", "r_s", "delta_s", "goal_radius", "f_N")  # known before a run starts
BIAS = "bias"


@dataclass
class Scope:
    """What an expression may refer to. `static`: only numbers known before a run (consts, world params)."""

    where: str  # words for messages: "the const `dtheta`", "a rule of `collect`"
    static: bool = False
    params: tuple[str, ...] = ()
    lets: dict[str, A.Let] = field(default_factory=dict)
    later_lets: dict[str, A.Let] = field(default_factory=dict)
    sense: bool = False  # `bias` is visible
    def_name: str | None = None


def vocabulary_kind(name: str) -> str | None:
    q = BY_NAME.get(name)
    return q.kind if q is not None else None


@dataclass
class Site:
    """One expression to check: the node, its scope, and what type the place wants (None: any)."""

    expr: A.Node
    scope: Scope
    want: tuple[str, ...] | None = None
    role: str = "expression"  # words: "a `when` condition", "a reward amount"


def sites(ctx) -> Iterator[Site]:
    """Every expression of the curriculum with its scope, in source order of sections."""
    c = ctx.curriculum
    for node in c.body:
        yield from _SECTION_SITES[node.kind](ctx, node)


def _goal(ctx, goal: A.Goal):
    for world in [goal.world] if goal.world else []:
        for p in world.params:
            yield Site(p.value, Scope(f"the world parameter `{p.name}`", static=True), (SCALAR,), "a world parameter")


def _analysis(ctx, analysis: A.Analysis):
    stack = list(analysis.skills)
    while stack:
        skill = stack.pop(0)
        if skill.measure is not None:
            yield Site(skill.measure, Scope(f"the measure of skill `{skill.name}`"), (SCALAR, BOOLEAN), "a measure")
        stack[0:0] = list(skill.subskills)


def _entry(ctx, entry: A.Entry):
    for expr in entry.senses:
        yield Site(expr, Scope("a sensed quantity", sense=True), None, "a sensed quantity")  # method: E047
    for action in entry.actions:
        for bound in (action.low, action.high):
            yield Site(bound, Scope(f"the range of `{action.name}`", static=True), (SCALAR,), "a range bound")
    for limit in entry.limits:
        yield Site(limit.value, Scope(f"the limit `{limit.name}`", static=True), (SCALAR,), "a limit")


def _assessment(ctx, a: A.Assessment):
    static = Scope(f"assessment `{a.name}`", static=True)
    for placement in a.start:
        for expr in _placement_exprs(placement):
            yield Site(expr, static, (SCALAR,), "a coordinate")
    for field_name, role in (("steps", "a step count"), ("episodes", "an episode count"),
                             ("pass_rate", "a pass rate")):
        value = getattr(a, field_name)
        if value is not None:
            yield Site(value, static, (SCALAR,), role)
    if a.passes is not None:
        yield Site(a.passes, Scope(f"the pass criterion of `{a.name}`"), (BOOLEAN,), "a pass criterion")


def _placement_exprs(p: A.Placement):
    if p.region is not None:
        yield from p.region.children()
    for point in p.points:
        yield point.x
        yield point.y


def _strategy(ctx, s: A.Strategy):
    return iter(())  # strategy values are words or numbers; curricdsl.check.values checks them


def _const(ctx, const: A.Const):
    yield Site(const.value, Scope(f"the const `{const.name}`", static=True), (SCALAR,), "a const")


def _def(ctx, d: A.Def):
    yield Site(d.body, Scope(f"the def `{d.name}`", params=d.params, def_name=d.name), None, "a def body")


def instruction_sites(name: str, items, only: set[int] | None = None):
    """The expressions of an instruction body; lets are visible after their definition."""
    lets: dict[str, A.Let] = {}
    all_lets = {item.name: item for item in items if isinstance(item, A.Let)}
    for item in items:
        later = {k: v for k, v in all_lets.items() if k not in lets}
        scope = Scope(f"instruction `{name}`", lets=dict(lets), later_lets=later)
        if only is None or id(item) in only:
            if isinstance(item, A.Let):
                yield Site(item.value, scope, None, f"the let `{item.name}`")
            else:
                yield from _rule_sites(item, scope)
        if isinstance(item, A.Let):
            lets[item.name] = item


def _rule_sites(rule: A.Rule, scope: Scope):
    while rule is not None:
        yield Site(rule.amount, scope, (SCALAR,), "a reward amount")
        if rule.when is not None:
            yield Site(rule.when, scope, (BOOLEAN,), "a `when` condition")
        rule = rule.else_


def _instruction(ctx, ins: A.Instruction):
    yield from instruction_sites(ins.name, ins.body)


def _revision(ctx, rev: A.Revision):
    body = ctx.bodies.get(rev.name)
    own = {id(edit.item) for edit in rev.edits if not isinstance(edit, A.Remove)}
    if body is None:  # the base is unknown: check the new items on their own
        body = tuple(edit.item for edit in rev.edits if not isinstance(edit, A.Remove))
    yield from instruction_sites(rev.name, body, only=own)


def _summative(ctx, s: A.Summative):
    selector = s.hierarchy
    while selector is not None:
        if selector.when is not None:
            yield Site(selector.when, Scope("the hierarchy's selector"), (BOOLEAN,), "a selector condition")
        selector = selector.else_
    for cond in s.concurrent.conditions if s.concurrent is not None else ():
        yield Site(cond, Scope("the concurrent switch"), (BOOLEAN,), "a switch condition")


def _nothing(ctx, node):
    return iter(())


_SECTION_SITES = {
    "goal": _goal, "analysis": _analysis, "entry": _entry, "objective": _nothing, "assessment": _assessment,
    "strategy": _strategy, "const": _const, "def": _def, "instruction": _instruction, "formative": _nothing,
    "revision": _revision, "summative": _summative,
}


def walk_expr(expr) -> Iterator[A.Node]:
    """Every expression node under (and including) expr, iteratively (deep input must not overflow)."""
    stack = [expr]
    while stack:
        node = stack.pop()
        yield node
        if isinstance(node, A.Call):
            stack.extend(reversed(node.args))
        elif isinstance(node, (A.Binary, A.Compare, A.Logic)):
            stack.append(node.right)
            stack.append(node.left)
        elif isinstance(node, (A.Unary, A.Not)):
            stack.append(node.operand)
        elif isinstance(node, A.Vector):
            stack.append(node.y)
            stack.append(node.x)
