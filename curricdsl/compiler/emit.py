"""Python source generation: one module of @njit kernels per curriculum, deterministic text for people too.

Only two kinds of user text reach the module: identifiers that pass `ident` (ASCII, [A-Za-z_][A-Za-z0-9_]*,
always behind a prefix such as `reward_` or `v_`, so no keyword or builtin can be named), and numbers
printed by `number` (repr of a float, or math.inf / math.nan). Source text shown in comments goes through
`comment_text` (printable ASCII only, everything else escaped, one line). The emitter dispatches on IR node
type and refuses a node it has no rule for.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from curricdsl.compiler import ir
from curricdsl.prelude import FUNCTIONS, MAX_NAME
from sim.vocabulary import S_MEMORY as _S_MEMORY
from sim.vocabulary import VOCABULARY

FORMAT = 1  # bump when the shape of generated modules changes
_IDENT = re.compile(rf"[A-Za-z_][A-Za-z0-9_]{{0,{MAX_NAME - 1}}}", re.ASCII)
KERNEL_OPTIONS = 'cache=True, error_model="numpy"'
HELPER_OPTIONS = 'error_model="numpy"'


def ident(name: str, prefix: str) -> str:
    """A validated, prefixed Python identifier for a user name; CompileError for anything else."""
    if not isinstance(name, str) or not _IDENT.fullmatch(name):
        raise ir.CompileError(f"`{comment_text(str(name))}` is not a plain ASCII name the compiler can use",
                              hint="names are ASCII letters (a-z, A-Z), digits and _, starting with a letter or _")
    if not prefix or not _IDENT.fullmatch(prefix) or not prefix.endswith("_"):
        raise ValueError(f"bad prefix {prefix!r}")
    out = prefix + name
    assert out.isidentifier() and out.isascii()
    return out


def plain(name: str) -> bool:
    """Whether a name can follow a prefix in an identifier of the module (what `ident` takes)."""
    return isinstance(name, str) and _IDENT.fullmatch(name) is not None


def let_name(name: str, version: int) -> str:
    """The local of a let: v_<name>, and v2_<name>, v3_<name>, ... when the name is bound again."""
    return ident(name, "v_" if version == 0 else f"v{int(version) + 1}_")


def number(value: float) -> str:
    """A float literal: repr for finite values, math.inf / math.nan otherwise."""
    value = float(value)
    if math.isnan(value):
        return "math.nan"
    if math.isinf(value):
        return "math.inf" if value > 0 else "-math.inf"
    text = repr(value)
    assert re.fullmatch(r"-?(\d+\.\d*|\d+\.?\d*e[+-]?\d+)", text), text
    return text


def comment_text(text: str, limit: int = 160) -> str:
    """Source text made safe for a one-line comment: printable ASCII, others escaped, whitespace collapsed."""
    out = []
    for ch in text:
        code = ord(ch)
        if ch in "\t\n\r":
            out.append(" ")
        elif 0x20 <= code <= 0x7E:
            out.append(ch)
        elif code <= 0xFF:
            out.append(f"\\x{code:02x}")
        elif code <= 0xFFFF:
            out.append(f"\\u{code:04x}")
        else:
            out.append(f"\\U{code:08x}")
    flat = " ".join("".join(out).split())
    return flat if len(flat) <= limit else flat[: limit - 3] + "..."


# ---------------------------------------------------------------- helpers the kernels call

# name -> (helpers it needs, source). Each performs the IEEE operations of its reference implementation in
# curricdsl.prelude, in the same order, so kernels and interpreter give the same bits.
HELPERS: dict[str, tuple[tuple[str, ...], str]] = {
    "_fmin": ((), "def _fmin(a, b):\n    return a if (a < b or a != a) else b\n"),
    "_fmax": ((), "def _fmax(a, b):\n    return a if (a > b or a != a) else b\n"),
    "_clip": (("_fmin", "_fmax"), "def _clip(x, lo, hi):\n    return _fmin(_fmax(x, lo), hi)\n"),
    "_hypot": ((), "def _hypot(x, y):\n"
                   "    q = x * x + y * y\n"
                   "    if 1e-290 < q < 1e290:\n        return math.sqrt(q)  # no square under- or overflowed\n"
                   "    ax = abs(x)\n    ay = abs(y)\n"
                   "    if ax == math.inf or ay == math.inf:\n        return math.inf\n"
                   "    if ax != ax or ay != ay:\n        return math.nan\n"
                   "    big, small = (ax, ay) if ax >= ay else (ay, ax)\n"
                   "    if big == 0.0:\n        return 0.0\n"
                   "    r = small / big  # no square overflows: |v| = big * sqrt(1 + r^2)\n"
                   "    return big * math.sqrt(1.0 + r * r)\n"),
    "_norm": (("_hypot",), "def _norm(v):\n    return _hypot(v[0], v[1])\n"),
    "_dist": (("_hypot",), "def _dist(a, b):\n    return _hypot(a[0] - b[0], a[1] - b[1])\n"),
    "_unit": (("_hypot",), "def _unit(v):\n    n = _hypot(v[0], v[1])\n    if n == 0.0:\n"
                           "        return (0.0, 0.0)  # the zero vector stays zero, as in the world\n"
                           "    return (v[0] / n, v[1] / n)\n"),
    "_angle": (("_fmin",), "def _angle(a, b):\n    d = abs(a - b)\n"
                           "    if not d < TWO_PI:  # below 2 pi the % is the identity: skip its fmod\n"
                           "        d = d % TWO_PI\n    return _fmin(d, TWO_PI - d)\n"),
    "_bearing": ((), "def _bearing(a, b):\n"
                     "    dx = b[0] - a[0]\n    dy = b[1] - a[1]\n"
                     "    if dx == 0.0 and dy == 0.0:\n        return 0.0  # a = b, signed zeros too\n"
                     "    theta = math.atan2(dy, dx)\n"
                     "    if theta < 0.0:\n        theta += TWO_PI\n"
                     "        if theta >= TWO_PI:\n            theta = 0.0  # a tiny negative angle rounds up to 2 pi\n"
                     "    return theta + 0.0  # -0.0 becomes 0.0\n"),
    "_vadd": ((), "def _vadd(a, b):\n    return (a[0] + b[0], a[1] + b[1])\n"),
    "_vsub": ((), "def _vsub(a, b):\n    return (a[0] - b[0], a[1] - b[1])\n"),
    "_vneg": ((), "def _vneg(v):\n    return (-v[0], -v[1])\n"),
    "_vscale": ((), "def _vscale(v, s):\n    return (v[0] * s, v[1] * s)\n"),
    "_vdiv": ((), "def _vdiv(v, s):\n    return (v[0] / s, v[1] / s)\n"),
}
_CALLS = {name: f.kernel for name, f in FUNCTIONS.items() if f.kernel is not None}

OR, AND, NOT, CMP, ADD, MUL, UNARY, POW, ATOM = range(1, 10)
_PREC = {"+": ADD, "-": ADD, "*": MUL, "/": MUL}


class Expressions:
    """Prints IR expressions as Python; records the helpers and frame slots used."""

    def __init__(self, frames: dict[str, str]):
        self.frames = frames  # IR frame -> the kernel's argument name
        self.helpers: set[str] = set()
        self.slots: set[str] = set()
        self.temps: dict[ir.Node, str] = {}  # shared sub-expressions already held in a local
        self.reads: dict[tuple[str, str], ir.Read] = {}  # (frame argument, quantity) -> a read of it

    def code(self, node: ir.Node) -> str:
        return self._code(node)[0]

    def define(self, node: ir.Node) -> str:
        """`_eK = <code>` for a shared sub-expression; later uses print `_eK`."""
        name = f"_e{len(self.temps) + 1}"
        line = f"{name} = {self.code(node)}"
        self.temps[node] = name
        return line

    def _wrap(self, node, least: int) -> str:
        text, prec = self._code(node)
        return text if prec >= least else f"({text})"

    def _code(self, node) -> tuple[str, int]:
        if self.temps and node in self.temps:
            return self.temps[node], ATOM
        method = getattr(self, "_" + type(node).__name__.lower(), None)
        if method is None:
            raise ir.CompileError(f"the emitter has no rule for {type(node).__name__}")
        return method(node)

    def _use(self, helper: str) -> str:
        if helper.startswith("_"):
            stack = [helper]
            while stack:
                h = stack.pop()
                if h not in self.helpers:
                    self.helpers.add(h)
                    stack.extend(HELPERS[h][0])
        return helper

    def _const(self, node: ir.Const):
        text = number(node.value)
        return text, (UNARY if text.startswith("-") else ATOM)

    def _bool(self, node: ir.Bool):
        return ("True" if node.value else "False"), ATOM

    def _read(self, node: ir.Read):
        frame = self.frames[node.frame]
        self.slots.add(node.name)
        self.reads.setdefault((frame, node.name), node)
        return ident(node.name, f"{frame}_"), ATOM

    def prologue(self) -> list[str]:
        """The frame reads the kernel's expressions use, as named locals, in vocabulary order."""
        lines = []
        for frame in ("prev", "cur", "frame"):
            for q in VOCABULARY:
                node = self.reads.get((frame, q.name))
                if node is None:
                    continue
                local, slot = ident(q.name, f"{frame}_"), ident(q.name, "S_")
                if node.type == ir.VECTOR:
                    value = f"({frame}[{slot}], {frame}[{slot} + 1])"
                elif node.type == ir.BOOLEAN:
                    value = f"{frame}[{slot}] > 0.5"
                else:
                    value = f"{frame}[{slot}]"
                lines.append(f"    {local} = {value}")
        return lines

    def _local(self, node: ir.Local):
        return let_name(node.name, node.version), ATOM

    def _pack(self, node: ir.Pack):
        return f"({self._wrap(node.x, OR)}, {self._wrap(node.y, OR)})", ATOM

    def _neg(self, node: ir.Neg):
        if node.type == ir.VECTOR:
            return f"{self._use('_vneg')}({self.code(node.x)})", ATOM
        return f"-{self._wrap(node.x, UNARY)}", UNARY

    def _arith(self, node: ir.Arith):
        op, ta, tb = node.op, node.a.type, node.b.type
        if ta == tb == ir.SCALAR:
            if op == "**":
                return f"{self._wrap(node.a, ATOM)} ** {self._wrap(node.b, UNARY)}", POW
            prec = _PREC[op]
            return f"{self._wrap(node.a, prec)} {op} {self._wrap(node.b, prec + 1)}", prec
        if op in "+-":
            helper = self._use("_vadd" if op == "+" else "_vsub")
            return f"{helper}({self.code(node.a)}, {self.code(node.b)})", ATOM
        if op == "*":
            v, s = (node.b, node.a) if ta == ir.SCALAR else (node.a, node.b)
            return f"{self._use('_vscale')}({self.code(v)}, {self.code(s)})", ATOM
        return f"{self._use('_vdiv')}({self.code(node.a)}, {self.code(node.b)})", ATOM

    def _cmp(self, node: ir.Cmp):
        return f"{self._wrap(node.a, CMP + 1)} {node.op} {self._wrap(node.b, CMP + 1)}", CMP

    def _logic(self, node: ir.Logic):
        prec = AND if node.op == "and" else OR
        return f"{self._wrap(node.a, prec)} {node.op} {self._wrap(node.b, prec + 1)}", prec

    def _not(self, node: ir.Not):
        return f"not {self._wrap(node.x, NOT)}", NOT

    def _call(self, node: ir.Call):
        func = self._use(_CALLS[node.func])
        return f"{func}({', '.join(self._wrap(a, OR) for a in node.args)})", ATOM


# ---------------------------------------------------------------- the module


@dataclass(frozen=True)
class Plan:
    """Everything the module holds, in emission order (built by curricdsl.compiler.api)."""

    name: str  # the curriculum's name
    title: str | None
    path: str
    source_hash: str
    version: str
    senses: tuple[tuple[ir.Node, int, str], ...]  # (expression, line, source text)
    instructions: tuple[ir.InstructionIR, ...]
    assessments: tuple[tuple[str, ir.Node, int, str], ...]  # (name, pass test, line, text)
    hierarchy: tuple[tuple[int, ir.Node | None, str], ...]  # (skill index, condition or None, skill)
    hierarchy_line: int
    hierarchy_text: str
    hierarchy_skills: tuple[str, ...]
    concurrent: tuple[str, ...]
    concurrent_switch: tuple[ir.Node, ...] = ()  # condition k picks concurrent[k]; empty: the rewards are summed
    concurrent_text: str = ""
    holds: tuple[tuple[int, ir.Node, int, str], ...] = ()  # (skill index, condition, line, source text)
    hands_over: tuple[tuple[int, str], ...] = ()  # (skill index, kernel name) for every hierarchy skill
    selected: int = 0  # the slot holding the hierarchy's previous choice + 1 (read by the holds)
    frame: tuple[ir.Node, int, str] | None = None  # the learner's frame: (angle, line, source text) or None


def module(plan: Plan) -> str:
    """The generated module's source text."""
    body: list[str] = []
    slots: set[str] = {"t"}
    helpers: set[str] = set()

    def expressions(frames):
        e = Expressions(frames)
        kernels.append(e)
        return e

    kernels: list[Expressions] = []
    body += _observe(plan, expressions)
    for ins in plan.instructions:
        body += _reward(ins, expressions({ir.CUR: "cur", ir.PREV: "prev"}), rules=False)
        body += _reward(ins, expressions({ir.CUR: "cur", ir.PREV: "prev"}), rules=True)
    if plan.concurrent:
        body += _concurrent(plan, expressions({ir.CUR: "cur", ir.PREV: "prev"}))
    for name, test, line, text in plan.assessments:
        body += _passes(name, test, line, text, expressions({ir.CUR: "frame", ir.PREV: "frame"}))
    for e in kernels:
        slots |= e.slots
        helpers |= e.helpers
    memory = _memory(plan)
    return "\n".join(_header(plan) + _slots(slots, memory) + _helpers(helpers) + body).rstrip("\n") + "\n"


def _memory(plan: Plan) -> list[str]:
    """The memory slots' names the kernels use (none when no rule or hold remembers anything)."""
    out = []
    if any(b.once is not None for ins in plan.instructions for rule in ins.rules for b in rule.branches):
        out.append(f"S_MEMORY = {int(_S_MEMORY)}  # the frame's memory: zero at an episode's start, carried on")
    if plan.holds:
        out.append(f"S_SELECTED = {int(plan.selected)}  # the hierarchy's previous choice + 1 (0: none yet)")
    return out


def _header(plan: Plan) -> list[str]:
    title = f" {comment_text(plan.title)}" if plan.title else ""
    return [
        f"# Generated by curricc compile (curricdsl {comment_text(plan.version)}, format {FORMAT}). Do not edit:",
        "# edit the curriculum and compile again.",
        f"# source: {comment_text(plan.path, 400)}",
        f"# source sha256: {_hex(plan.source_hash)}",
        f"# curriculum {ident(plan.name, 'c_')[2:]}:{title}",
        f'"""Kernels of the curriculum `{ident(plan.name, "c_")[2:]}`: rewards, pass tests, observation, selector."""',
        "",
        "import math",
        "",
        "from numba import njit, types",
        "",
        "from sim.kernel_types import OBSERVE_SIG, PASSES_SIG, REWARD_SIG",
        "",
        f'SOURCE_SHA256 = "{_hex(plan.source_hash)}"',
        "SELECT_SIG = types.int64(types.float64[::1])",
        f"N_OBS = {sum(width for _, width, _ in _sense_layout(plan))}",
        "TWO_PI = 2.0 * math.pi",
        "",
    ]


def _hex(text: str) -> str:
    if not re.fullmatch(r"[0-9a-f]{64}", text):
        raise ValueError("the source hash must be 64 hex digits")
    return text


def _slots(used: set[str], memory: list[str]) -> list[str]:
    lines = ["# feature-frame slots (sim.vocabulary)"]
    for q in VOCABULARY:
        if q.name in used:
            lines.append(f"{ident(q.name, 'S_')} = {int(q.slots[0])}")
    return lines + memory + ["", ""]


def _helpers(used: set[str]) -> list[str]:
    lines = []
    for name in HELPERS:  # a fixed order
        if name in used:
            lines += [f"@njit({HELPER_OPTIONS})", HELPERS[name][1], ""]
    return lines


def _sense_layout(plan: Plan):
    """(expression, width, comment) per sensed quantity."""
    out = []
    for node, line, text in plan.senses:
        width = 2 if node.type == ir.VECTOR else 1
        out.append((node, width, f"line {int(line)}: {comment_text(text)}"))
    return out


def _observe(plan: Plan, expressions) -> list[str]:
    e = expressions({ir.CUR: "frame", ir.PREV: "frame"})
    # inlined: a call that hands on arrays costs the observe kernel two atomic reference counts each step
    lines = [f"@njit({HELPER_OPTIONS}, inline=\"always\")", "def _observe_into(frame, obs, k):",
             '    """The sensed quantities, in the entry\'s order, from obs[k] on (a vector takes two)."""']
    at, body = 0, []
    if plan.frame is not None:  # vectors are sensed in the learner's frame: turned by minus its angle
        node, line, text = plan.frame
        body += [f"    # the learner's frame, line {int(line)}: {comment_text(text)}", f"    learner_turn = {e.code(node)}",
                 "    learner_cos = math.cos(learner_turn)", "    learner_sin = math.sin(learner_turn)"]
    for node, width, comment in _sense_layout(plan):
        body.append(f"    # {comment}")
        if width == 2 and plan.frame is not None:
            body += [f"    x = {e.code(node)}", f"    obs[k + {at}] = learner_cos * x[0] + learner_sin * x[1]",
                     f"    obs[k + {at + 1}] = learner_cos * x[1] - learner_sin * x[0]"]
        elif width == 2:
            body += [f"    x = {e.code(node)}", f"    obs[k + {at}] = x[0]", f"    obs[k + {at + 1}] = x[1]"]
        else:
            body.append(f"    obs[k + {at}] = {e.code(node)}")
        at += width
    if plan.frame is not None:  # the slot past the inputs: the policy turns its heading back by it (learn.network)
        body.append(f"    obs[k + {at}] = learner_turn")
    lines += e.prologue() + body
    lines += ["", "", f"@njit(OBSERVE_SIG, {KERNEL_OPTIONS})", "def observe(frame, obs):",
              '    """The network inputs for the current frame: N_OBS numbers."""', "    _observe_into(frame, obs, 0)",
              "", ""]
    if plan.hierarchy:
        lines += _selector(plan, expressions({ir.CUR: "frame", ir.PREV: "frame"}))
    return lines


def _selector(plan: Plan, e: Expressions) -> list[str]:
    lines = [f"# summative hierarchy, line {int(plan.hierarchy_line)}: {comment_text(plan.hierarchy_text)}",
             f"@njit(SELECT_SIG, {KERNEL_OPTIONS})", "def select_hierarchy(frame):",
             '    """The index into hierarchy_skills of the skill the hierarchy selects for this frame."""']
    body = []
    if plan.holds:
        body.append("    last = frame[S_SELECTED]  # the choice at the step before, + 1 (0: none yet)")
    for index, cond, line, text in plan.holds:
        skill = plan.hierarchy_skills[index]
        body += [f"    # hold {comment_text(skill)}, line {int(line)}: while {comment_text(text)}",
                 f"    if last == {number(index + 1)} and {e._wrap(cond, AND)}:", f"        return {int(index)}"]
    for index, cond, skill in plan.hierarchy:
        note = f"  # {comment_text(skill)}"
        if cond is None:
            body.append(f"    return {int(index)}{note}")
            break
        body += [f"    if {e.code(cond)}:", f"        return {int(index)}{note}"]
    else:
        body.append(f"    return {int(plan.hierarchy[-1][0])}")
    lines += e.prologue() + body
    remember = ["    choice = select_hierarchy(frame)",
                "    frame[S_SELECTED] = float(choice + 1)  # the holds read it at the next step (carried on)",
                "    obs[0] = float(choice)"] if plan.holds else ["    obs[0] = float(select_hierarchy(frame))"]
    lines += ["", "", f"@njit(OBSERVE_SIG, {KERNEL_OPTIONS})", "def observe_hierarchy(frame, obs):",
              '    """obs[0]: the selected skill\'s index; obs[1:]: the observation."""',
              *remember, "    _observe_into(frame, obs, 1)", "", ""]
    for index, name in plan.hands_over:
        skill = comment_text(plan.hierarchy_skills[index])
        lines += [f"# hand-over to {skill}: the pass test of a hierarchy run that stops where it is first picked",
                  f"@njit(PASSES_SIG, {KERNEL_OPTIONS})", f"def {ident(name, 'hands_over_')}(frame):",
                  f'    """The hierarchy picks `{skill}` at this frame (its holds reading the choice before)."""',
                  f"    return select_hierarchy(frame) == {int(index)}", "", ""]
    return lines


def _reward(ins: ir.InstructionIR, e: Expressions, rules: bool) -> list[str]:
    name = ident(ins.name, "reward_" if not rules else "rules_")
    n = len(ins.rules)
    if rules:
        # compiled on first use (reports call it from Python; the rollout never takes it)
        lines = [f"@njit({KERNEL_OPTIONS})", f"def {name}(prev, cur, out):",
                 f'    """out[k] = the contribution of rule k + 1 of `{ident(ins.name, "i_")[2:]}` ({n} rules)."""']
    else:
        lines = [f"# {ins.kind} {ident(ins.name, 'i_')[2:]}: {n} rule{'' if n == 1 else 's'}",
                 f"@njit(REWARD_SIG, {KERNEL_OPTIONS})", f"def {name}(prev, cur):",
                 f'    """The reward of one step under `{ident(ins.name, "i_")[2:]}`: the sum of its {n} rules."""']
    lines += ["    if cur[S_t] <= 0.0:", "        prev = cur  # at t = 0, prev(x) is x"]
    body = [] if rules else ["    total = 0.0"]
    shared = _shared(ins.items)
    for i, item in enumerate(ins.items):
        if isinstance(item, ir.LetIR):
            body.append(f"    # let {ident(item.name, 'v_')[2:]}, line {int(item.line)}")
        else:
            label = f" ({comment_text(item.label)})" if item.label else ""
            body.append(f"    # rule {int(item.index)}{label}, line {int(item.line)}: {comment_text(item.text)}")
        body += [f"    {e.define(node)}  # used again below" for node in shared.get(i, ())]
        if isinstance(item, ir.LetIR):
            body.append(f"    {let_name(item.name, item.version)} = {e.code(item.value)}")
        else:
            body += _rule(item, e, rules)
    body.append("    return total" if not rules else "    return")
    return lines + e.prologue() + body + ["", ""]


CSE_LIMIT = 5000  # kernels larger than this (in IR nodes) are emitted without sharing


def _item_roots(item) -> list[ir.Node]:
    if isinstance(item, ir.LetIR):
        return [item.value]
    return [n for b in item.branches for n in (b.when, b.amount) if n is not None]


def _shared(items) -> dict[int, list[ir.Node]]:
    """Sub-expressions with a call in them that an instruction computes more than once: item index -> the
    ones to compute (once, into a local) just before that item, smallest first. All expressions are pure and
    IEEE (nothing raises), so computing one before the branch that needs it changes no value."""
    roots = [(i, root) for i, item in enumerate(items) for root in _item_roots(item)]
    if sum(ir.size(root) for _, root in roots) > CSE_LIMIT:
        return {}
    costly: dict[ir.Node, bool] = {}
    sizes: dict[ir.Node, int] = {}

    def size(node) -> int:
        if node not in sizes:
            sizes[node] = 1 + sum(size(c) for c in node.children)
        return sizes[node]

    def worth(node) -> bool:
        if node not in costly:
            costly[node] = isinstance(node, (ir.Call, ir.Arith, ir.Neg)) and (
                isinstance(node, ir.Call) or any(worth(c) for c in node.children))
        return costly[node]

    counts: dict[ir.Node, int] = {}
    first: dict[ir.Node, int] = {}
    for i, root in roots:
        for node in ir.walk(root):
            if worth(node):
                counts[node] = counts.get(node, 0) + 1
                first.setdefault(node, i)
    chosen = []
    for node in sorted((n for n, c in counts.items() if c >= 2), key=lambda n: -size(n)):
        if counts[node] < 2:
            continue
        chosen.append(node)
        for inner in list(ir.walk(node))[1:]:  # inside the shared one, its parts are computed once
            if inner in counts:
                counts[inner] -= counts[node] - 1
    out: dict[int, list[ir.Node]] = {}
    for node in sorted(chosen, key=lambda n: (first[n], size(n))):
        out.setdefault(first[node], []).append(node)
    return out


def _memory_slot(plan_slot: int) -> str:
    """A memory slot as the kernels write it: S_MEMORY + k."""
    return f"S_MEMORY + {int(plan_slot) - _S_MEMORY}"


def _rule(rule: ir.RuleIR, e: Expressions, rules: bool) -> list[str]:
    """A rule's branches as an if/elif chain. A `once` branch pays only while its slot of the frame before is
    0 (the rollout carries the memory to the current frame before the reward), and sets it in the current
    frame: read from prev, a second call on the same pair of frames (the per-rule kernel after the reward)
    reports what the first paid."""
    k = int(rule.index) - 1

    def sink(branch: ir.Branch, pad: str) -> list[str]:
        amount = e.code(branch.amount)
        if rules:
            value = amount if branch.sign > 0 else f"-{e._wrap(branch.amount, UNARY)}"
            out = [f"{pad}out[{k}] = {value}"]
        else:
            out = [f"{pad}total {'+' if branch.sign > 0 else '-'}= {amount}"]
        if branch.once is not None:
            out.append(f"{pad}cur[{_memory_slot(branch.once)}] = 1.0  # paid: once per episode")
        return out

    def test(branch: ir.Branch) -> str | None:
        parts = [f"prev[{_memory_slot(branch.once)}] == 0.0"] if branch.once is not None else []
        if branch.when is not None:
            parts.append(e._wrap(branch.when, AND) if parts else e.code(branch.when))
        return " and ".join(parts) or None

    lines, tests = [], [test(b) for b in rule.branches]
    if rules and tests[-1] is not None:
        lines.append(f"    out[{k}] = 0.0")
    for i, (branch, cond) in enumerate(zip(rule.branches, tests)):
        if cond is None:
            lines += sink(branch, "    ") if i == 0 else ["    else:", *sink(branch, "        ")]
            break
        lines += [f"    {'if' if i == 0 else 'elif'} {cond}:", *sink(branch, "        ")]
    return lines


def _concurrent(plan: Plan, e: Expressions) -> list[str]:
    names = ", ".join(ident(name, "i_")[2:] for name in plan.concurrent)
    if not plan.concurrent_switch:
        parts = " + ".join(f"{ident(name, 'reward_')}(prev, cur)" for name in plan.concurrent)
        return [f"# summative: {names} learnt concurrently, rewarded by their sum",
                f"@njit(REWARD_SIG, {KERNEL_OPTIONS})", "def reward_concurrent(prev, cur):",
                '    """The concurrent reward: the sum of the named instructions\' rewards."""',
                f"    return {parts}", "", ""]
    lines = [f"# summative: {names} learnt concurrently, switched: {comment_text(plan.concurrent_text)}",
             f"@njit(REWARD_SIG, {KERNEL_OPTIONS})", "def reward_concurrent(prev, cur):",
             '    """The concurrent reward: that of the first named instruction whose condition holds."""',
             "    if cur[S_t] <= 0.0:", "        prev = cur  # at t = 0, prev(x) is x"]
    body = []
    for name, cond in zip(plan.concurrent, plan.concurrent_switch):
        body += [f"    if {e.code(cond)}:", f"        return {ident(name, 'reward_')}(prev, cur)"]
    body.append(f"    return {ident(plan.concurrent[-1], 'reward_')}(prev, cur)")
    return lines + e.prologue() + body + ["", ""]


def _returning(e: Expressions, node: ir.Node) -> list[str]:
    value = e.code(node)
    return e.prologue() + [f"    return {value}"]


def _passes(name: str, test: ir.Node, line: int, text: str, e: Expressions) -> list[str]:
    fn = ident(name, "passes_")
    return [f"# assessment {ident(name, 'a_')[2:]}, line {int(line)}: pass when {comment_text(text)}",
            f"@njit(PASSES_SIG, {KERNEL_OPTIONS})", f"def {fn}(frame):",
            f'    """The pass criterion of assessment `{ident(name, "a_")[2:]}` on the current frame."""',
            *_returning(e, test), "", ""]
