"""The typed IR of the compiler and the lowering of checked expressions into it.

The IR is a small closed set of frozen nodes, each with a `type` in {"scalar", "vector", "boolean"}:

    Const(value) scalar      Bool(value) boolean      Read(name, frame) a vocabulary quantity of frame
    Local(name, type)        a `let` of the instruction being lowered (current frame)
    Neg(x)  Arith(op, a, b)  Cmp(op, a, b)  Logic(op, a, b)  Not(x)  Call(func, args)  Pack(x, y)

Lowering (`Lowerer`) resolves every name: `pi`, `bias` and consts become constants (a const's value is the one
the checker computed before the run), defs are inlined (a def's arguments are substituted by name, so `prev`
inside a def applies to the caller's expressions), lets
become `Local` reads in the current frame and are re-lowered in the previous frame under `prev`, and every
vocabulary name becomes a `Read` of the current or the previous frame. `prev(x)` lowers x with frame "prev"
(any sub-expression: an entity's position, a let, a def call); `change(x)` is `x - prev(x)`; `potential(x,
gamma)` is `gamma * x - prev(x)` (`x - prev(x)` for gamma 1, its default). A `once` clause is a Branch with
the memory slot that remembers it paid. Frames hold one
step of history, so `prev` inside `prev` is refused (the checker refuses it first, E016). Kernels with a
single frame (pass tests, observation, selector) read "prev" from the current frame: at t = 0, prev(x) is x.

Constant folding: a node whose operands are all constants is evaluated at compile time by the reference
implementations of curricdsl.prelude (`apply`, which the interpreter uses too), so folded and run-time values
follow the same IEEE rules. World parameters named in an expression (N, L, f_N, ...) are read from the frame.

The limits of lowering (curricdsl.check.inlining: nodes built per instruction, depth of an expression, defs
nested) are the checker's; a curriculum the checker accepts never meets them here.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

from curricdsl import prelude
from curricdsl.check.inlining import MAX_NODES
from curricdsl.errors import WorkError
from curricdsl.prelude import BIAS, BOOLEAN, CONSTANTS, FUNCTIONS, SCALAR, VECTOR
from curricdsl.syntax import ast as A
from sim.vocabulary import BY_NAME

CUR, PREV = "cur", "prev"


class CompileError(WorkError):
    """The curriculum passed the checker but cannot be compiled (e.g. prev of prev)."""

    def __init__(self, message: str, span: A.Span | None = None, hint: str | None = None):
        where = f"{span}: " if span is not None and span.line > 0 else ""
        super().__init__(where + message, hint)
        self.span = span


# ---------------------------------------------------------------- nodes


@dataclass(frozen=True)
class Node:
    @property
    def children(self) -> tuple["Node", ...]:
        return ()


@dataclass(frozen=True)
class Const(Node):
    value: float
    type: str = SCALAR

    def __eq__(self, other):  # by bits: 0.0 and -0.0 differ (1/x tells them apart), nan equals nan
        return isinstance(other, Const) and repr(self.value) == repr(other.value)

    def __hash__(self):
        return hash(("Const", repr(self.value)))


@dataclass(frozen=True)
class Bool(Node):
    value: bool
    type: str = BOOLEAN


@dataclass(frozen=True)
class Read(Node):
    name: str  # a vocabulary quantity
    frame: str  # CUR | PREV
    type: str = SCALAR

    @property
    def slot(self) -> int:
        return BY_NAME[self.name].slots[0]


@dataclass(frozen=True)
class Local(Node):
    name: str
    type: str
    version: int = 0  # a let bound again under the same name is a new variable


@dataclass(frozen=True)
class Neg(Node):
    x: Node
    type: str = SCALAR

    @property
    def children(self):
        return (self.x,)


@dataclass(frozen=True)
class Arith(Node):
    op: str  # + - * / **
    a: Node
    b: Node
    type: str = SCALAR

    @property
    def children(self):
        return (self.a, self.b)


@dataclass(frozen=True)
class Cmp(Node):
    op: str  # < <= > >= == !=
    a: Node
    b: Node
    type: str = BOOLEAN

    @property
    def children(self):
        return (self.a, self.b)


@dataclass(frozen=True)
class Logic(Node):
    op: str  # and | or
    a: Node
    b: Node
    type: str = BOOLEAN

    @property
    def children(self):
        return (self.a, self.b)


@dataclass(frozen=True)
class Not(Node):
    x: Node
    type: str = BOOLEAN

    @property
    def children(self):
        return (self.x,)


@dataclass(frozen=True)
class Call(Node):
    func: str  # a built-in (min and max take exactly two arguments here)
    args: tuple[Node, ...]
    type: str = SCALAR

    @property
    def children(self):
        return self.args


@dataclass(frozen=True)
class Pack(Node):
    x: Node
    y: Node
    type: str = VECTOR

    @property
    def children(self):
        return (self.x, self.y)


def _cached_hash(self) -> int:
    """Structural hash, computed once per node (shared sub-expressions are looked up by structure)."""
    h = self.__dict__.get("_hash")
    if h is None:
        h = hash((type(self).__name__,) + tuple(getattr(self, f) for f in self.__dataclass_fields__))
        object.__setattr__(self, "_hash", h)
    return h


for _cls in (Bool, Read, Local, Neg, Arith, Cmp, Logic, Not, Call, Pack):
    _cls.__hash__ = _cached_hash


# Built-ins after lowering: argument types and result type (min and max take two scalars; heading, prev and
# change are resolved away).
SIGNATURES: dict[str, tuple[tuple[str, ...], str]] = {
    f.name: ((SCALAR, SCALAR) if f.variadic else f.params, f.result) for f in FUNCTIONS.values() if f.reference}
ARITH_TYPES = prelude.ARITHMETIC


# ---------------------------------------------------------------- typed constructors with folding


def _is_constant(node: Node) -> bool:
    return isinstance(node, (Const, Bool)) or (isinstance(node, Pack) and _is_constant(node.x)
                                                 and _is_constant(node.y))


def _constant_value(node: Node):
    return (node.x.value, node.y.value) if isinstance(node, Pack) else node.value


def apply(node: Node, args: list):
    """The value of one operation node on the values of its children (curricdsl.prelude's semantics)."""
    if isinstance(node, Arith):
        return prelude.arith(node.op, args[0], args[1], node.a.type, node.b.type)
    if isinstance(node, Neg):
        return prelude.negate(args[0], node.type)
    if isinstance(node, Cmp):
        return prelude.compare(node.op, args[0], args[1])
    if isinstance(node, Logic):
        return prelude.logic(node.op, args[0], args[1])
    if isinstance(node, Not):
        return not args[0]
    if isinstance(node, Call):
        return prelude.call(node.func, args)
    if isinstance(node, Pack):
        return (args[0], args[1])
    raise TypeError(f"no operation for {type(node).__name__}")


def _fold(node: Node) -> Node:
    if not node.children or not all(_is_constant(c) for c in node.children):
        return node
    return constant(apply(node, [_constant_value(c) for c in node.children]), node.type)


def constant(value, type_: str) -> Node:
    """The IR constant for an interpreter value of the given type."""
    if type_ == BOOLEAN:
        return Bool(bool(value))
    if type_ == VECTOR:
        return Pack(Const(float(value[0])), Const(float(value[1])))
    return Const(float(value))


def neg(x: Node) -> Node:
    if x.type == BOOLEAN:
        raise CompileError("cannot negate a boolean")
    return _fold(Neg(x, x.type))


def arith(op: str, a: Node, b: Node) -> Node:
    result = ARITH_TYPES.get((op, a.type, b.type))
    if result is None:
        raise CompileError(f"`{op}` cannot combine a {a.type} and a {b.type}")
    return _fold(Arith(op, a, b, result))


def cmp(op: str, a: Node, b: Node) -> Node:
    if not (a.type == b.type == SCALAR or (op in ("==", "!=") and a.type == b.type == BOOLEAN)):
        raise CompileError(f"`{op}` cannot compare a {a.type} with a {b.type}")
    return _fold(Cmp(op, a, b))


def logic(op: str, a: Node, b: Node) -> Node:
    if a.type != BOOLEAN or b.type != BOOLEAN:
        raise CompileError(f"`{op}` needs booleans")
    return _fold(Logic(op, a, b))


def not_(x: Node) -> Node:
    if x.type != BOOLEAN:
        raise CompileError("`not` needs a boolean")
    return _fold(Not(x))


def call(func: str, args: tuple[Node, ...]) -> Node:
    if func in FUNCTIONS and FUNCTIONS[func].variadic and len(args) > 2:  # min(a, b, c) = min(min(a, b), c)
        out = call(func, args[:2])
        for arg in args[2:]:
            out = call(func, (out, arg))
        return out
    if func not in SIGNATURES:
        raise CompileError(f"the compiler has no built-in `{func}`")
    params, result = SIGNATURES[func]
    if tuple(a.type for a in args) != params:
        raise CompileError(f"`{func}` takes ({', '.join(params)}), got ({', '.join(a.type for a in args)})")
    return _fold(Call(func, tuple(args), result))


def pack(x: Node, y: Node) -> Node:
    if x.type != SCALAR or y.type != SCALAR:
        raise CompileError("a vector's parts must be scalars")
    return Pack(x, y)


def read(name: str, frame: str) -> Node:
    q = BY_NAME.get(name)
    if q is None:
        raise CompileError(f"`{name}` is not in the world's vocabulary")
    return Read(name, frame, q.kind)


def walk(node: Node):
    """Every node under (and including) node, pre-order, iteratively."""
    stack = [node]
    while stack:
        n = stack.pop()
        yield n
        stack.extend(reversed(n.children))


def size(node: Node) -> int:
    return sum(1 for _ in walk(node))


# ---------------------------------------------------------------- instruction-level IR


@dataclass(frozen=True)
class LetIR:
    name: str
    value: Node
    line: int
    version: int = 0  # how many lets of this name the instruction bound before this one


@dataclass(frozen=True)
class Branch:
    sign: int  # +1 award, -1 punish
    amount: Node
    when: Node | None
    once: int | None = None  # `once`: the frame slot that remembers it paid (a paid branch is as if `when` failed)


@dataclass(frozen=True)
class RuleIR:
    index: int  # 1-based position among the instruction's rules
    label: str | None
    line: int
    text: str  # the rule's source text, on one line (not yet neutralised for comments)
    branches: tuple[Branch, ...]  # the first whose `when` holds (or has none) gives sign * amount, else 0


@dataclass(frozen=True)
class InstructionIR:
    name: str
    kind: str  # "instruction" | "revision"
    items: tuple[LetIR | RuleIR, ...]

    @property
    def rules(self) -> tuple[RuleIR, ...]:
        return tuple(item for item in self.items if isinstance(item, RuleIR))


# ---------------------------------------------------------------- lowering


class LetTable:
    """The lets of one instruction, bound in order: name -> [(position, value AST, type, version)]. An Env
    sees the lets bound before its position (looked up by bisection: no copies per let)."""

    def __init__(self):
        self.bound: dict[str, list[tuple[int, A.Node, str, int]]] = {}

    def bind(self, position: int, name: str, value: A.Node, type_: str, version: int) -> None:
        self.bound.setdefault(name, []).append((position, value, type_, version))

    def visible(self, name: str, before: int):
        found = self.bound.get(name)
        if not found:
            return None
        k = bisect.bisect_left(found, before, key=lambda entry: entry[0])
        return found[k - 1] if k else None


@dataclass
class Env:
    """What names mean where an expression is lowered: def parameters (each an AST with its own env) and the
    lets bound before item `at` of the instruction."""

    params: dict[str, tuple[A.Node, "Env"]] = field(default_factory=dict)
    lets: LetTable | None = None
    at: int = 0
    sense: bool = False


EMPTY = Env()


class Lowerer:
    """Lowers checked AST expressions of one curriculum (the values of its consts, its defs) to IR."""

    def __init__(self, consts: dict[str, float], defs: dict[str, A.Def]):
        self.consts = consts
        self.defs = defs
        self.budget = MAX_NODES
        self.interned: dict[Node, Node] = {}  # equal sub-trees become one object: comparisons stay O(1)

    def top(self, node, env: Env = EMPTY) -> Node:
        """Lower one top-level expression (a sense, a pass test, a selector condition) with a fresh budget."""
        self.budget = MAX_NODES
        return self.expr(node, env, CUR)

    def expr(self, node, env: Env = EMPTY, frame: str = CUR) -> Node:
        self.budget -= 1
        if self.budget < 0:
            raise CompileError("the expressions grow too large when defs are inlined", node.span,
                               "use `let` for repeated parts instead of nested defs")
        method = getattr(self, "_" + type(node).__name__.lower(), None)
        if method is None:
            raise CompileError(f"the compiler cannot lower a `{node.kind}` expression", node.span)
        result = method(node, env, frame)
        return self.interned.setdefault(result, result)

    def _number(self, node: A.Number, env, frame):
        return Const(float(node.value))

    def _name(self, node: A.Name, env: Env, frame):
        name = node.id
        if name in env.params:
            arg, arg_env = env.params[name]
            return self.expr(arg, arg_env, frame)
        if name in CONSTANTS:
            return Const(CONSTANTS[name])
        if env.sense and name == BIAS:
            return Const(1.0)
        found = env.lets.visible(name, env.at) if env.lets is not None else None
        if found is not None:  # on the previous frame, the let's value is lowered again, as it stood
            position, value, type_, version = found
            return Local(name, type_, version) if frame == CUR else self.expr(value, Env(lets=env.lets, at=position),
                                                                                frame)
        if name in self.consts:
            return Const(float(self.consts[name]))
        if name in BY_NAME:
            return read(name, frame)
        raise CompileError(f"unknown name `{name}`", node.span)

    def _unary(self, node: A.Unary, env, frame):
        return neg(self.expr(node.operand, env, frame))

    def _binary(self, node: A.Binary, env, frame):
        return self._typed(arith, node.op, node, env, frame)

    def _compare(self, node: A.Compare, env, frame):
        return self._typed(cmp, node.op, node, env, frame)

    def _logic(self, node: A.Logic, env, frame):
        return self._typed(logic, node.op, node, env, frame)

    def _typed(self, make, op, node, env, frame):
        a, b = self.expr(node.left, env, frame), self.expr(node.right, env, frame)
        try:
            return make(op, a, b)
        except CompileError as exc:
            raise CompileError(exc.message, node.span) from None

    def _not(self, node: A.Not, env, frame):
        return not_(self.expr(node.operand, env, frame))

    def _vector(self, node: A.Vector, env, frame):
        return pack(self.expr(node.x, env, frame), self.expr(node.y, env, frame))

    def _call(self, node: A.Call, env: Env, frame):
        func = node.func
        if func in self.defs and func not in FUNCTIONS:
            return self._inline(node, env, frame)
        if func in ("prev", "change", "potential"):
            if frame == PREV:
                raise CompileError(f"`{func}` inside `prev` would reach two steps back; frames hold one step",
                                   node.span, "write the difference with one `prev`, e.g. x - prev(x)")
            past = self.expr(node.args[0], env, PREV)
            if func == "prev":
                return past
            now = self.expr(node.args[0], env, frame)
            if func == "potential":
                return self._potential(node, now, past, env, frame)
            return arith("-", now, past)
        if func == "heading":
            return self._heading(node, env, frame)
        args = tuple(self.expr(a, env, frame) for a in node.args)
        try:
            return call(func, args)
        except CompileError as exc:
            raise CompileError(exc.message, node.span) from None

    def _potential(self, node: A.Call, now: Node, past: Node, env, frame):
        """gamma * x - prev(x) (Ng, Harada and Russell 1999); x - prev(x) for gamma 1, the default."""
        gamma = self.expr(node.args[1], env, frame) if len(node.args) > 1 else Const(prelude.POTENTIAL_GAMMA)
        if gamma.type != SCALAR:
            raise CompileError("the discount of `potential` must be a scalar", node.span)
        if gamma == Const(1.0):
            return arith("-", now, past)
        return arith("-", arith("*", gamma, now), past)

    def _heading(self, node: A.Call, env, frame):
        arg = node.args[0]
        if isinstance(arg, A.Call) and arg.func == "prev" and len(arg.args) == 1:
            if frame == PREV:
                raise CompileError("`prev` inside `prev` would reach two steps back", arg.span)
            arg, frame = arg.args[0], PREV
        q = BY_NAME.get(arg.id) if isinstance(arg, A.Name) else None
        if q is None or q.heading is None:
            raise CompileError("`heading` takes an entity that has a heading in the world", arg.span)
        return read(q.heading, frame)

    def _inline(self, node: A.Call, env: Env, frame):
        d = self.defs[node.func]
        if len(node.args) != len(d.params):
            raise CompileError(f"`{d.name}` takes {len(d.params)} arguments", node.span)
        inner = Env(params={p: (a, env) for p, a in zip(d.params, node.args)})
        return self.expr(d.body, inner, frame)

    # ------------------------------------------------------------ instructions

    def instruction(self, name: str, kind: str, body, text_of, slots: dict[int, int] | None = None) -> InstructionIR:
        """Lower an instruction's (or a revision's resolved) body; text_of(node) gives a rule's source text,
        slots[id(clause)] the memory slot of each `once` clause (curricdsl.check.memory)."""
        self.budget = MAX_NODES
        table = LetTable()
        items, index, versions = [], 0, {}
        for position, item in enumerate(body):
            env = Env(lets=table, at=position)
            if isinstance(item, A.Let):
                value = self.expr(item.value, env, CUR)
                version = versions.get(item.name, -1) + 1
                versions[item.name] = version
                items.append(LetIR(item.name, value, item.span.line, version))
                table.bind(position, item.name, item.value, value.type, version)
                continue
            index += 1
            branches, rule = [], item
            while rule is not None:
                amount = self.expr(rule.amount, env, CUR)
                if amount.type != SCALAR:
                    raise CompileError(f"a reward amount must be a scalar, not a {amount.type}", rule.amount.span)
                when = self.expr(rule.when, env, CUR) if rule.when is not None else None
                if when is not None and when.type != BOOLEAN:
                    raise CompileError("a `when` condition must be a boolean", rule.when.span)
                once = None
                if rule.once:
                    if slots is None or id(rule) not in slots:
                        raise CompileError("a `once` clause has no memory slot", rule.span)
                    once = slots[id(rule)]
                branches.append(Branch(rule.sign, amount, when, once))
                rule = rule.else_ if when is not None else None
            items.append(RuleIR(index, item.label, item.span.line, text_of(item), tuple(branches)))
        return InstructionIR(name, kind, tuple(items))


# ---------------------------------------------------------------- a readable dump (`curricc compile --emit ir`)


def show(node: Node) -> str:
    """One IR expression as an S-expression with types, e.g. (dist:s (read cur shepherd) (read cur gcm))."""
    t = {SCALAR: "s", VECTOR: "v", BOOLEAN: "b"}[node.type]
    if isinstance(node, Const):
        return repr(node.value)
    if isinstance(node, Bool):
        return "true" if node.value else "false"
    if isinstance(node, Read):
        return f"({node.frame} {node.name}:{t})"
    if isinstance(node, Local):
        return f"(let {node.name}{'@' + str(node.version) if node.version else ''}:{t})"
    head = {Neg: "neg", Not: "not", Pack: "vec"}.get(type(node))
    if head is None:
        head = getattr(node, "op", None) or getattr(node, "func", type(node).__name__.lower())
    return f"({head}:{t} {' '.join(show(c) for c in node.children)})"


def show_instruction(ins: InstructionIR) -> list[str]:
    lines = [f"{ins.kind} {ins.name}"]
    for item in ins.items:
        if isinstance(item, LetIR):
            lines.append(f"  let {item.name} = {show(item.value)}    ; line {item.line}")
            continue
        label = f" {item.label}" if item.label else ""
        lines.append(f"  rule {item.index}{label}    ; line {item.line}")
        for branch in item.branches:
            sign = "award" if branch.sign > 0 else "punish"
            cond = f" when {show(branch.when)}" if branch.when is not None else ""
            once = f" once(slot {branch.once})" if branch.once is not None else ""
            lines.append(f"    {sign}{once} {show(branch.amount)}{cond}")
    return lines
