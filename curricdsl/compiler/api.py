"""`build(path)`: parse, check, lower, generate, write, import; and the CompiledCurriculum the learner uses."""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

from curricdsl import __version__
from curricdsl.check import analyse
from curricdsl.check.values import NotStatic, static_value
from curricdsl.compiler.build import build_root, load, module_name, write
from curricdsl.compiler import emit, ir
from curricdsl.diagnostics import render_all
from curricdsl.errors import UsageError, WorkError
from curricdsl.syntax import CurricSyntaxError, parse_bytes
from curricdsl.syntax import ast as A
from sim.settings import WorldSettings
from sim.starts import (Clustered, Given, Scattered, SheepStart, ShepherdAt, ShepherdInBox, ShepherdStart,
                        default_starts)

# Defaults of the strategy (the paper's settings where it gives them, REFERENCE §2 and §4 otherwise).
STRATEGY_DEFAULTS: dict[str, float | int | bool | str] = {
    "learner": "spann_r",
    "population": 50,  # paper
    "generations": 250,  # paper
    "parents": 8,  # paper: "8 selected parents", read as the survivor cap
    "runs": 10,  # paper: 10 independent runs per behaviour
    "hidden": 20,  # paper: at most 20 hidden units (the entry's `network hidden <= H` if given)
    "episodes": 8,  # training episodes per network and generation (REFERENCE §4)
    "seed": 0,
    "resample": "fixed",  # the same training starts every generation (REFERENCE §4: fresh ones collapse PDE)
    "repair": "clip",
    "diversity": "both",
    "nonfinite": "error",  # a non-finite reward stops the evaluation; `worst` scores the network as worst
}
INT_SETTINGS = {"population", "generations", "parents", "runs", "hidden", "episodes", "seed"}
DEFAULT_EPISODES = 20  # evaluation episodes of an assessment that names none (REFERENCE §4: 20 held-out starts)
DEFAULT_PASS_RATE = 0.5  # fraction of an assessment's episodes to pass, when the curriculum names none
RESERVED = {"concurrent"}  # instruction names whose kernels would clash with generated ones


@dataclass(frozen=True)
class RuleInfo:
    index: int  # 1-based position among the instruction's rules
    label: str | None
    line: int
    text: str


@dataclass(frozen=True)
class AssessmentSpec:
    name: str
    sheep: SheepStart
    shepherd: ShepherdStart
    steps: int
    episodes: int
    pass_rate: float


@dataclass(frozen=True)
class SummativeSpec:
    assessment: str
    hierarchy_skills: tuple[str, ...]
    concurrent: tuple[str, ...]  # instruction names learnt together (their rewards summed)
    concurrent_assessment: str | None
    baseline: str | None  # the baseline instruction
    baseline_assessment: str | None
    expert: bool


@dataclass
class CompiledCurriculum:
    """A checked curriculum with its generated kernels imported (see curricdsl.compiler for the contract)."""

    source_path: Path
    source_hash: str
    module: ModuleType
    module_path: Path
    curriculum: A.Curriculum
    world: WorldSettings
    n_obs: int
    hierarchy_skills: tuple[str, ...]
    strategy: dict
    formative: list[tuple[str, str, str]]
    formative_settings: list[dict]
    summative: SummativeSpec | None
    actions: dict[str, tuple[float, float]]
    hidden_limit: int | None  # the entry's `network hidden <= H`, if given
    instructions: dict[str, ir.InstructionIR] = field(repr=False)
    assessments: dict[str, AssessmentSpec] = field(repr=False)

    @property
    def observe(self):
        return self.module.observe

    @property
    def observe_hierarchy(self):
        return getattr(self.module, "observe_hierarchy", None)

    @property
    def select_hierarchy(self):
        return getattr(self.module, "select_hierarchy", None)

    @property
    def concurrent_reward(self):
        return getattr(self.module, "reward_concurrent", None)

    def _instruction(self, name: str) -> ir.InstructionIR:
        if name not in self.instructions:
            raise KeyError(f"no instruction or revision `{name}`; have: {', '.join(self.instructions)}")
        return self.instructions[name]

    def reward(self, name: str):
        """REWARD_SIG kernel of an instruction or a revision."""
        self._instruction(name)
        return getattr(self.module, emit.ident(name, "reward_"))

    def reward_rules(self, name: str):
        """Kernel void(prev, cur, out): out[k] = the contribution of rule k + 1."""
        self._instruction(name)
        return getattr(self.module, emit.ident(name, "rules_"))

    def rules(self, name: str) -> list[RuleInfo]:
        return [RuleInfo(r.index, r.label, r.line, r.text) for r in self._instruction(name).rules]

    def passes(self, name: str):
        """PASSES_SIG kernel of an assessment."""
        self.assessment(name)
        return getattr(self.module, emit.ident(name, "passes_"))

    def assessment(self, name: str) -> AssessmentSpec:
        if name not in self.assessments:
            raise KeyError(f"no assessment `{name}`; have: {', '.join(self.assessments)}")
        return self.assessments[name]


# ---------------------------------------------------------------- entry points


def read_source(path: str | Path) -> bytes:
    try:
        return Path(path).read_bytes()
    except OSError as exc:
        raise UsageError(f"cannot read {path}: {exc.strerror or exc}") from None


def frontend(data: bytes, path: str):
    """(curriculum, check context, text) or WorkError with the rendered diagnostics."""
    text = data.decode("utf-8", errors="replace")
    try:
        curriculum = parse_bytes(data, path)
    except CurricSyntaxError as exc:
        raise _diagnostics_error(exc.diagnostics, path, text) from None
    ctx = analyse(curriculum)
    errors = [d for d in ctx.diagnostics if d.is_error]
    if errors:
        raise _diagnostics_error(errors, path, text)
    return curriculum, ctx, text


def _diagnostics_error(diagnostics, path: str, text: str) -> WorkError:
    count = sum(d.is_error for d in diagnostics)
    err = WorkError(f"{path}: {count} error{'s' if count != 1 else ''}\n" + render_all(diagnostics, {path: text}))
    err.diagnostics = diagnostics
    return err


@dataclass(frozen=True)
class Generated:
    curriculum: A.Curriculum
    ctx: object
    plan: emit.Plan
    code: str
    source_hash: str


def generate(data: bytes, path: str) -> Generated:
    """Everything up to the module's text (nothing written, nothing imported)."""
    curriculum, ctx, text = frontend(data, path)
    source_hash = hashlib.sha256(data).hexdigest()
    try:
        plan = make_plan(curriculum, ctx, text.splitlines(), path, source_hash)
        code = emit.module(plan)
    except RecursionError:
        raise ir.CompileError("an expression is nested too deeply to compile", curriculum.span,
                              "split long expressions with `let` or `def`") from None
    return Generated(curriculum, ctx, plan, code, source_hash)


def build(path: str | Path) -> CompiledCurriculum:
    """Parse, check, generate, write and import the kernels of a curriculum (cached by content hash)."""
    path = Path(path)
    data = read_source(path)
    g = generate(data, str(path.resolve()))  # one module per file, however its path is spelt
    name = module_name(g.curriculum.name, g.code)
    module_path = write(g.code, name, build_root(path))
    module = load(name, module_path)
    return compiled(g, path, module, module_path)


def compiled(g: Generated, path: Path, module: ModuleType, module_path: Path) -> CompiledCurriculum:
    c, ctx = g.curriculum, g.ctx
    return CompiledCurriculum(
        source_path=path, source_hash=g.source_hash, module=module, module_path=module_path, curriculum=c,
        world=ctx.world, n_obs=int(module.N_OBS), hierarchy_skills=g.plan.hierarchy_skills,
        strategy=resolve_strategy(ctx), formative=_formative(ctx), formative_settings=_formative_settings(ctx),
        summative=_summative(ctx, g.plan), actions=_actions(ctx), hidden_limit=_hidden_limit(ctx),
        instructions={ins.name: ins for ins in g.plan.instructions},
        assessments={a.name: assessment_spec(ctx, a) for a in c.assessments},
    )


# ---------------------------------------------------------------- the plan: everything lowered


def make_plan(c: A.Curriculum, ctx, lines: list[str], path: str, source_hash: str) -> emit.Plan:
    low = ir.Lowerer(ctx.consts, ctx.defs)

    def text_of(node) -> str:
        return source_text(lines, node.span, node)

    senses = tuple((low.top(e, ir.Env(sense=True)), e.span.line, text_of(e))
                   for e in (c.entry.senses if c.entry else ()))
    instructions = []
    for name, body in _instruction_bodies(c, ctx):
        if name in RESERVED:
            raise ir.CompileError(f"the instruction name `{name}` is reserved by the compiler",
                                  hint="rename the instruction")
        emit.ident(name, "reward_")
        kind = "revision" if isinstance(ctx.instructions.get(name), A.Revision) else "instruction"
        instructions.append(low.instruction(name, kind, body, text_of))
    assessments = tuple((a.name, low.top(a.passes), a.passes.span.line, text_of(a.passes))
                        for a in c.assessments if a.passes is not None)
    hierarchy, skills, h_line, h_text = _hierarchy(c, ctx, low, lines)
    s = c.summative
    concurrent = tuple(s.concurrent.instructions) if s is not None and s.concurrent is not None else ()
    return emit.Plan(name=c.name, title=c.title, path=path, source_hash=source_hash, version=__version__,
                     senses=senses, instructions=tuple(instructions), assessments=assessments,
                     hierarchy=hierarchy, hierarchy_line=h_line, hierarchy_text=h_text,
                     hierarchy_skills=skills, concurrent=concurrent)


def _instruction_bodies(c: A.Curriculum, ctx):
    for ins in c.instructions:
        yield ins.name, ctx.bodies.get(ins.name, ins.body)
    for rev in c.revisions:
        body = ctx.bodies.get(rev.name)
        if body is None:
            raise ir.CompileError(f"revision `{rev.name}` has no resolved body", rev.span)
        yield rev.name, body


def _hierarchy(c: A.Curriculum, ctx, low: ir.Lowerer, lines):
    s = c.summative
    if s is None or s.hierarchy is None:
        return (), (), 0, ""
    skills: list[str] = []
    entries = []
    selector = s.hierarchy
    while selector is not None:
        skill = _skill_name(ctx, selector.skill)
        if skill not in skills:
            skills.append(skill)
        cond = low.top(selector.when) if selector.when is not None else None
        entries.append((skills.index(skill), cond, skill))
        selector = selector.else_ if selector.when is not None else None
    return tuple(entries), tuple(skills), s.hierarchy.span.line, source_text(lines, s.hierarchy.span, s.hierarchy)


def _skill_name(ctx, ref: A.SkillRef) -> str:
    """A skill as the formative plan spells it (the first `train` line naming the same skill), else as written."""
    path = ctx.refs.get(id(ref))
    f = ctx.curriculum.formative
    for train in f.trains if f else ():
        if path is not None and ctx.refs.get(id(train.skill)) == path:
            return train.skill.text
    return ref.text


def source_text(lines: list[str], span: A.Span, node=None) -> str:
    """The source text of a span on one line, comments dropped and whitespace collapsed; the canonical
    printing of `node` instead when the span's text is not balanced (a span can leave out an opening bracket)."""
    text = _span_text(lines, span)
    if node is not None and (not text or not _balanced(text)):
        from curricdsl.syntax import formatter

        if isinstance(node, A.Rule):
            label = f"{node.label}: " if node.label else ""
            return label + formatter.rule_inline(node)
        if isinstance(node, A.Selector):
            return formatter.selector(node)
        return formatter.expr(node)
    return text


def _balanced(text: str) -> bool:
    depth = 0
    for ch in text:
        depth += {"(": 1, "[": 1, ")": -1, "]": -1}.get(ch, 0)
        if depth < 0:
            return False
    return depth == 0


def _span_text(lines: list[str], span: A.Span) -> str:
    if span.line < 1 or span.line > len(lines):
        return ""
    last = min(max(span.end_line, span.line), len(lines))
    parts = []
    for number in range(span.line, last + 1):
        line = lines[number - 1]
        lo = span.column - 1 if number == span.line else 0
        hi = span.end_column - 1 if number == span.end_line else len(line)
        parts.append(line[lo:hi].split("#", 1)[0])
    return " ".join(" ".join(parts).split())


# ---------------------------------------------------------------- settings and starts


def _static(ctx, expr, what: str) -> float:
    try:
        return float(static_value(ctx, expr))
    except NotStatic:
        raise ir.CompileError(f"{what} has no value before a run", expr.span) from None


def _setting_value(ctx, s: A.Setting):
    if isinstance(s.value, A.Name) and s.value.id not in ctx.consts and s.value.id != "pi" \
            and s.value.id not in ctx.static and s.value.id not in WorldSettings.model_fields:
        word = s.value.id
        return {"true": True, "false": False}.get(word, word)
    value = _static(ctx, s.value, f"the setting `{s.name}`")
    return int(value) if s.name in INT_SETTINGS and value == int(value) else value


def _hidden_limit(ctx) -> int | None:
    entry = ctx.curriculum.entry
    for limit in entry.limits if entry else ():
        if limit.name == "hidden":
            return int(_static(ctx, limit.value, "the network limit `hidden`"))
    return None


def resolve_strategy(ctx) -> dict:
    """The strategy's settings over STRATEGY_DEFAULTS; `hidden` defaults to the entry's limit."""
    out = dict(STRATEGY_DEFAULTS)
    limit = _hidden_limit(ctx)
    if limit is not None:
        out["hidden"] = limit
    s = ctx.curriculum.strategy
    if s is not None:
        if s.learner:
            out["learner"] = s.learner
        for setting in s.settings:
            out[setting.name] = _setting_value(ctx, setting)
    return out


def _formative(ctx) -> list[tuple[str, str, str]]:
    f = ctx.curriculum.formative
    return [(_skill_name(ctx, t.skill), t.instruction, t.assessment) for t in (f.trains if f else ())]


def _formative_settings(ctx) -> list[dict]:
    f = ctx.curriculum.formative
    return [{s.name: _setting_value(ctx, s) for s in t.settings} for t in (f.trains if f else ())]


def _summative(ctx, plan: emit.Plan) -> SummativeSpec | None:
    s = ctx.curriculum.summative
    if s is None:
        return None
    return SummativeSpec(
        assessment=s.assessment, hierarchy_skills=plan.hierarchy_skills, concurrent=plan.concurrent,
        concurrent_assessment=s.concurrent.assessment if s.concurrent else None,
        baseline=s.baseline.instruction if s.baseline else None,
        baseline_assessment=s.baseline.assessment if s.baseline else None,
        expert=s.expert is not None)


def _actions(ctx) -> dict[str, tuple[float, float]]:
    out = {"heading": (0.0, 2.0 * math.pi), "speed": (0.0, 1.0)}
    entry = ctx.curriculum.entry
    for action in entry.actions if entry else ():
        out[action.name] = (_static(ctx, action.low, f"the range of `{action.name}`"),
                            _static(ctx, action.high, f"the range of `{action.name}`"))
    return out


def assessment_spec(ctx, a: A.Assessment) -> AssessmentSpec:
    world = ctx.world or WorldSettings()
    sheep, shepherd = default_starts(world)
    for p in a.start:
        if p.entity == "sheep":
            sheep = _sheep_start(ctx, p)
        elif p.entity == "shepherd":
            shepherd = _shepherd_start(ctx, p)
    steps = int(_static(ctx, a.steps, "`steps`")) if a.steps is not None else 1000
    episodes = int(_static(ctx, a.episodes, "`episodes`")) if a.episodes is not None else DEFAULT_EPISODES
    rate = _static(ctx, a.pass_rate, "the pass rate") if a.pass_rate is not None else DEFAULT_PASS_RATE
    return AssessmentSpec(a.name, sheep, shepherd, steps, episodes, rate)


def _numbers(ctx, exprs) -> tuple[float, ...]:
    return tuple(_static(ctx, e, "a start coordinate") for e in exprs)


def _sheep_start(ctx, p: A.Placement) -> SheepStart:
    if p.how == "at":
        return Given(positions=tuple(_numbers(ctx, (q.x, q.y)) for q in p.points))
    region = p.region
    if isinstance(region, A.Disc):
        cx, cy, r = _numbers(ctx, (region.cx, region.cy, region.r))
        return Clustered(centre=(cx, cy), radius=r)
    x0, y0, x1, y1 = _numbers(ctx, (region.x0, region.y0, region.x1, region.y1))
    if p.how == "clustered":  # clustered in a box: the largest disc inside it
        return Clustered(centre=((x0 + x1) / 2, (y0 + y1) / 2), radius=min(x1 - x0, y1 - y0) / 2)
    return Scattered(box=(x0, y0, x1, y1))


def _shepherd_start(ctx, p: A.Placement) -> ShepherdStart:
    if p.how == "at":
        return ShepherdAt(point=_numbers(ctx, (p.points[0].x, p.points[0].y)))
    if isinstance(p.region, A.Box):
        r = p.region
        return ShepherdInBox(box=_numbers(ctx, (r.x0, r.y0, r.x1, r.y1)))
    raise ir.CompileError("the shepherd can start at a point or in a box, not in a disc", p.span,
                          "write `shepherd in box(x0, y0, x1, y1)`")


# ---------------------------------------------------------------- non-finite rewards


def explain_nonfinite(compiled: CompiledCurriculum, name: str, prev_frame, cur_frame) -> str:
    """Why the reward of `name` is not finite on (prev, cur): the first rule whose contribution is not, with its
    line and text, or that the finite contributions summed to inf/nan. `name` may be an instruction, a revision,
    or "concurrent" (the summative's sum, explained part by part).

    The default strategy (`nonfinite error`) stops the evaluation with this message; `nonfinite worst` scores
    the network as the worst of the population instead (the learner applies it).
    """
    import numpy as np

    prev = np.ascontiguousarray(prev_frame, dtype=np.float64)
    cur = np.ascontiguousarray(cur_frame, dtype=np.float64)
    spec = compiled.summative
    if name == "concurrent" and spec is not None and spec.concurrent:  # the summative's sum: each part in turn
        parts = [explain_nonfinite(compiled, part, prev, cur) for part in spec.concurrent]
        bad = [text for text in parts if "finite (" not in text]
        return "concurrent " + " + ".join(spec.concurrent) + ": " + ("; ".join(bad) if bad else parts[0])
    infos = compiled.rules(name)
    out = np.zeros(max(len(infos), 1))
    compiled.reward_rules(name)(prev, cur, out)
    step = int(cur[ir.read("t", ir.CUR).slot])
    for info, value in zip(infos, out):
        if not math.isfinite(value):
            label = f" `{info.label}`" if info.label else ""
            return (f"instruction `{name}`, rule {info.index}{label} (line {info.line}: {info.text}) gave "
                    f"{value} at step {step}")
    total = float(compiled.reward(name)(prev, cur))
    if not math.isfinite(total):
        return f"instruction `{name}`: its rules are finite but sum to {total} at step {step}"
    return f"instruction `{name}`: the reward is finite ({total}) at step {step}"


# ---------------------------------------------------------------- `curricc compile --emit json`


def summary(g: Generated) -> dict:
    """What the module holds, as JSON-ready data: kernels, rules with lines, the observation, the settings."""
    ctx, plan = g.ctx, g.plan
    kernels = ["observe"] + (["select_hierarchy", "observe_hierarchy"] if plan.hierarchy else [])
    kernels += [f"{prefix}{ins.name}" for ins in plan.instructions for prefix in ("reward_", "rules_")]
    kernels += (["reward_concurrent"] if plan.concurrent else []) + [f"passes_{a[0]}" for a in plan.assessments]
    spec = _summative(ctx, plan)
    return {
        "curriculum": g.curriculum.name,
        "source": plan.path,
        "source_sha256": g.source_hash,
        "module": module_name(g.curriculum.name, g.code),
        "kernels": kernels,
        "n_obs": sum(2 if node.type == ir.VECTOR else 1 for node, _, _ in plan.senses),
        "observation": [{"line": line, "text": text, "width": 2 if node.type == ir.VECTOR else 1}
                        for node, line, text in plan.senses],
        "hierarchy_skills": list(plan.hierarchy_skills),
        "instructions": {ins.name: {"kind": ins.kind, "rules": [
            {"index": r.index, "label": r.label, "line": r.line, "text": r.text} for r in ins.rules]}
            for ins in plan.instructions},
        "assessments": {a.name: _spec_data(assessment_spec(ctx, a)) for a in g.curriculum.assessments},
        "strategy": resolve_strategy(ctx),
        "formative": [list(x) for x in _formative(ctx)],
        "summative": None if spec is None else {k: (list(v) if isinstance(v, tuple) else v)
                                                for k, v in spec.__dict__.items()},
        "actions": {k: list(v) for k, v in _actions(ctx).items()},
        "world": ctx.world.model_dump() if ctx.world is not None else None,
    }


def _spec_data(spec: AssessmentSpec) -> dict:
    return {"sheep": spec.sheep.model_dump(), "shepherd": spec.shepherd.model_dump(), "steps": spec.steps,
            "episodes": spec.episodes, "pass_rate": spec.pass_rate}
