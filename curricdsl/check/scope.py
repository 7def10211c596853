"""Where each expression lives and what it may name: built-in signatures, scopes, the list of all expressions."""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Iterator

from curricdsl.schema import WORDS, Strategy
from curricdsl.prelude import BIAS, BOOLEAN, CONSTANTS, FUNCTIONS, SCALAR, VECTOR  # noqa: F401 (the passes' names)
from curricdsl.syntax import ast as A
from sim.vocabulary import BY_NAME

STATIC_WORLD = ("N", "n", "L", "r_a", "r_s", "delta_s", "goal_radius", "f_N")  # known before a run starts


class Lets:
    """The lets of one instruction body, bound in order; `before(k)` views them as they stand at item k
    (lookups by bisection, no copies: a body of many lets is checked in linear time)."""

    def __init__(self, items=()):
        self.bound: dict[str, list[tuple[int, A.Let]]] = {}
        for position, item in enumerate(items):
            if isinstance(item, A.Let):
                self.bind(position, item)

    def bind(self, position: int, let: A.Let) -> None:
        self.bound.setdefault(let.name, []).append((position, let))

    def visible(self, name: str, before: int) -> tuple[int, A.Let] | None:
        """(position, let) of the last let of this name bound before item `before`, else None."""
        found = self.bound.get(name)
        if not found:
            return None
        k = bisect.bisect_left(found, before, key=lambda entry: entry[0])
        return found[k - 1] if k else None

    def before(self, position: int) -> "LetView":
        return LetView(self, position)


class LetView:
    """The lets visible at one item (a mapping name -> Let), and `later`: those not yet bound there."""

    def __init__(self, lets: Lets, position: int):
        self.lets, self.position = lets, position

    def get(self, name: str, default=None):
        found = self.lets.visible(name, self.position)
        return found[1] if found is not None else default

    def __contains__(self, name: str) -> bool:
        return self.lets.visible(name, self.position) is not None

    def __getitem__(self, name: str) -> A.Let:
        found = self.get(name)
        if found is None:
            raise KeyError(name)
        return found

    def __iter__(self):
        return (name for name in self.lets.bound if name in self)

    def later(self, name: str) -> A.Let | None:
        """The first let of this name bound at or after this item, when none is visible here."""
        found = self.lets.bound.get(name)
        if not found or name in self:
            return None
        return found[0][1]


_NO_LETS = LetView(Lets(), 0)


@dataclass
class Scope:
    """What an expression may refer to. `static`: only numbers known before a run (consts, world params)."""

    where: str  # words for messages: "the const `dtheta`", "a rule of `collect`"
    static: bool = False
    params: tuple[str, ...] = ()
    lets: LetView = _NO_LETS  # the lets bound before the expression's item (lets.later: those after it)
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


def section_sites(ctx) -> Iterator[Site]:
    """Every expression of the curriculum with its scope, in source order of sections, but those of the
    instruction bodies: a pass checks those with curricdsl.check.revisions.each_body and instruction_sites."""
    c = ctx.curriculum
    for node in c.body:
        yield from _SECTION_SITES[node.kind](ctx, node)


def sites(ctx) -> Iterator[Site]:
    """Every expression of the curriculum with its scope, in source order of sections (an instruction's
    items in its own lets; a revision's own items in the lets of the body its edits make): for tools that
    look at what is written, such as the language server."""
    c = ctx.curriculum
    for node in c.body:
        if node.kind == "instruction":
            yield from instruction_sites(node.name, node.body)
        elif node.kind == "revision":
            own = {id(e.item) for e in node.edits if not isinstance(e, A.Remove)}
            body = ctx.bodies.get(node.name) or tuple(e.item for e in node.edits if not isinstance(e, A.Remove))
            yield from (site for site, item in _sites_with_items(node.name, body) if id(item) in own)
        else:
            yield from _SECTION_SITES[node.kind](ctx, node)


def _sites_with_items(name: str, items):
    lets = Lets(items)
    for position, item in enumerate(items):
        scope = Scope(f"instruction `{name}`", lets=lets.before(position))
        if isinstance(item, A.Let):
            yield Site(item.value, scope, None, f"the let `{item.name}`"), item
        else:
            yield from ((site, item) for site in _rule_sites(item, scope))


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
    for expr in entry.frames:
        yield Site(expr, Scope("the learner's frame"), (SCALAR,), "the frame's angle")
    for action in entry.actions:
        for bound in (action.low, action.high):
            yield Site(bound, Scope(f"the range of `{action.name}`", static=True), (SCALAR,), "a range bound")
    for limit in entry.limits:
        yield Site(limit.value, Scope(f"the limit `{limit.name}`", static=True), (SCALAR,), "a limit")


def _assessment(ctx, a: A.Assessment):
    static = Scope(f"assessment `{a.name}`", static=True)
    for placement in (p for start in a.starts for p in start.placements):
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
    return _setting_sites(s.settings, "the strategy")


def _formative(ctx, f: A.Formative):
    for train in f.trains:
        yield from _setting_sites(train.settings, f"the line `{train.line_name}`")


def _setting_sites(settings, where: str):
    """The numbers of settings, known before the run. Words (`resample fixed`) and single names, which may be
    words mistaken for numbers, are curricdsl.check.strategy's (E052, E056)."""
    for s in settings:
        if s.name in Strategy.model_fields and s.name not in WORDS and not isinstance(s.value, A.Name):
            yield Site(s.value, Scope(f"the setting `{s.name}` of {where}", static=True), (SCALAR,), "a setting")


def _const(ctx, const: A.Const):
    yield Site(const.value, Scope(f"the const `{const.name}`", static=True), (SCALAR,), "a const")


def _def(ctx, d: A.Def):
    yield Site(d.body, Scope(f"the def `{d.name}`", params=d.params, def_name=d.name), None, "a def body")


def instruction_sites(name: str, items):
    """The expressions of an instruction body; lets are visible after their definition."""
    lets = Lets(items)
    for position, item in enumerate(items):
        scope = Scope(f"instruction `{name}`", lets=lets.before(position))
        if isinstance(item, A.Let):
            yield Site(item.value, scope, None, f"the let `{item.name}`")
        else:
            yield from _rule_sites(item, scope)


def _rule_sites(rule: A.Rule, scope: Scope):
    while rule is not None:
        yield Site(rule.amount, scope, (SCALAR,), "a reward amount")
        if rule.when is not None:
            yield Site(rule.when, scope, (BOOLEAN,), "a `when` condition")
        rule = rule.else_


def _summative(ctx, s: A.Summative):
    selector = s.hierarchy
    while selector is not None:
        if selector.when is not None:
            yield Site(selector.when, Scope("the hierarchy's selector"), (BOOLEAN,), "a selector condition")
        selector = selector.else_
    for hold in s.holds:
        yield Site(hold.when, Scope(f"the hold of `{hold.skill.text}`"), (BOOLEAN,), "a hold condition")
    for cond in s.concurrent.conditions if s.concurrent is not None else ():
        yield Site(cond, Scope("the concurrent switch"), (BOOLEAN,), "a switch condition")


def _nothing(ctx, node):
    return iter(())


_SECTION_SITES = {
    "goal": _goal, "analysis": _analysis, "entry": _entry, "objective": _nothing, "assessment": _assessment,
    "strategy": _strategy, "const": _const, "def": _def, "instruction": _nothing, "formative": _formative,
    "revision": _nothing, "summative": _summative,
}


_PAIRS = (A.Binary, A.Compare, A.Logic)
_SINGLES = (A.Unary, A.Not)


def walk_expr(expr) -> Iterator[A.Node]:
    """Every expression node under (and including) expr, pre-order, iteratively (deep input must not
    overflow). Leaves (names, numbers) are the most common nodes: they are tested first."""
    stack = [expr]
    pop, push = stack.pop, stack.append
    Name, Number, Call, Vector = A.Name, A.Number, A.Call, A.Vector
    while stack:
        node = pop()
        yield node
        kind = type(node)
        if kind is Name or kind is Number:
            continue
        if kind is Call:
            stack.extend(reversed(node.args))
        elif kind in _PAIRS:
            push(node.right)
            push(node.left)
        elif kind in _SINGLES:
            push(node.operand)
        elif kind is Vector:
            push(node.y)
            push(node.x)


def dependency_order(graph: dict[str, list[str]]) -> tuple[list[str], list[list[str]]]:
    """(the names, each after every name it depends on, leaving out those on a cycle; the cycles, each as the
    path from its first name in `graph` order back to it). Iterative (Tarjan's strongly connected components),
    so a chain of any length and any number of paths cost linear time."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    components: list[list[str]] = []
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(graph[root]))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            name, edges = work[-1]
            nxt = next(edges, None)
            if nxt is not None:
                if nxt not in graph:
                    continue
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(graph[nxt])))
                elif nxt in on_stack:
                    low[name] = min(low[name], index[nxt])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[name])
            if low[name] == index[name]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == name:
                        break
                components.append(component)
    order, cycles, rank = [], [], {name: k for k, name in enumerate(graph)}
    for component in components:  # Tarjan finds a component after every one it depends on
        if len(component) == 1 and component[0] not in graph[component[0]]:
            order.append(component[0])
        else:
            cycles.append(_cycle_path(graph, min(component, key=rank.get), set(component)))
    return order, cycles


def cycle_text(path: list[str]) -> str:
    """A cycle for a message: `a -> b -> a`, the middle of a long one left out."""
    names = path + [path[0]]
    return " -> ".join(names if len(names) <= 8 else names[:4] + ["..."] + names[-3:])


def _cycle_path(graph, start: str, members: set[str]) -> list[str]:
    """The shortest path start -> ... -> start inside one strongly connected component."""
    came_from, frontier = {}, [start]
    while frontier:
        following = []
        for name in frontier:
            for nxt in graph[name]:
                if nxt == start:
                    path = [name]
                    while path[-1] != start:
                        path.append(came_from[path[-1]])
                    return path[::-1]
                if nxt in members and nxt not in came_from:
                    came_from[nxt] = name
                    following.append(nxt)
        frontier = following
    return [start]


def def_calls(defs: dict[str, A.Def]) -> dict[str, list[str]]:
    """def -> the defs its body calls."""
    return {name: list(dict.fromkeys(n.func for n in walk_expr(d.body) if isinstance(n, A.Call)
                                     and n.func in defs and n.func not in FUNCTIONS)) for name, d in defs.items()}


def decision_expressions(c: A.Curriculum):
    """The run-time conditions outside the instructions: the assessments' pass tests, the selector's
    conditions, the holds and the switched concurrent reward's conditions, in that order."""
    yield from (expr for expr, _ in state_conditions(c))
    s = c.summative
    yield from (s.concurrent.conditions if s is not None and s.concurrent is not None else ())


def state_conditions(c: A.Curriculum):
    """(condition, words for messages) of the decisions judged on the current frame alone: the pass tests, the
    selector's conditions and its holds (the switched concurrent reward's conditions see two frames)."""
    yield from ((a.passes, f"the pass test of `{a.name}`") for a in c.assessments if a.passes is not None)
    s = c.summative
    selector = s.hierarchy if s is not None else None
    while selector is not None:
        if selector.when is not None:
            yield selector.when, "a condition of the hierarchy"
        selector = selector.else_
    yield from ((hold.when, "a hold's condition") for hold in (s.holds if s is not None else ()))


def item_expressions(item):
    """The expressions of one instruction item: a let's value; a rule's amounts and conditions, down its
    else-chain (the order lowering takes them in)."""
    if isinstance(item, A.Let):
        yield item.value
        return
    rule = item
    while rule is not None:
        yield rule.amount
        if rule.when is None:
            return
        yield rule.when
        rule = rule.else_
