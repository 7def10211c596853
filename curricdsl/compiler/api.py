"""`build(path)`: parse, check, lower, generate, write, import; and the CompiledCurriculum the learner uses."""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

from curricdsl.check import analyse
from curricdsl.compiler import emit, ir
from curricdsl.compiler.build import build_root, load, module_name, write
from curricdsl.compiler.plan import RESERVED, make_plan, source_text  # noqa: F401 (re-exported)
from curricdsl.compiler.settings import (DEFAULT_EPISODES, DEFAULT_PASS_RATE, INT_SETTINGS,  # noqa: F401
                                         STRATEGY_DEFAULTS, AssessmentSpec, FormativeLine, HandOverSpec,
                                         SummativeSpec, actions, assessment_spec, formative, formative_lines,
                                         formative_settings, hidden_limit, hierarchy_lines, line_needs,
                                         resolve_strategy, spec_data, summative)
from curricdsl.diagnostics import render_all
from curricdsl.errors import UsageError, WorkError
from curricdsl.span import source_lines
from curricdsl.syntax import CurricSyntaxError, parse_bytes
from curricdsl.syntax import ast as A
from sim.settings import WorldSettings


@dataclass(frozen=True)
class RuleInfo:
    index: int  # 1-based position among the instruction's rules
    label: str | None
    line: int
    text: str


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
    formative_lines: list[FormativeLine] = field(default_factory=list)
    hierarchy_lines: dict[str, str] = field(default_factory=dict, repr=False)  # skill -> line (hierarchy_line)
    needs: dict[str, tuple[str, ...]] = field(default_factory=dict, repr=False)  # line -> lines trained first
    hands_over_kernels: dict[str, str] = field(default_factory=dict, repr=False)  # skill -> kernel name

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

    def hierarchy_line(self, skill: str) -> str:
        """The formative line whose networks the hierarchy uses for a skill: the last stage of the chain that
        starts at the first line training it (each line followed by its first successor in file order)."""
        if skill not in self.hierarchy_lines:
            raise KeyError(f"`{skill}` is not a skill of the hierarchy; have: {', '.join(self.hierarchy_lines)}")
        return self.hierarchy_lines[skill]

    def hands_over(self, skill: str):
        """PASSES_SIG kernel: the hierarchy (its holds reading the frame's memory) picks `skill` at this frame."""
        if skill not in self.hands_over_kernels:
            raise KeyError(f"`{skill}` is not a skill of the hierarchy; have: {', '.join(self.hands_over_kernels)}")
        return getattr(self.module, self.hands_over_kernels[skill])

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
        plan = make_plan(curriculum, ctx, source_lines(text), path, source_hash)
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
        strategy=resolve_strategy(ctx), formative=formative(ctx), formative_settings=formative_settings(ctx),
        summative=summative(ctx, g.plan), actions=actions(ctx), hidden_limit=hidden_limit(ctx),
        instructions={ins.name: ins for ins in g.plan.instructions},
        assessments={a.name: assessment_spec(ctx, a) for a in c.assessments},
        formative_lines=formative_lines(ctx), hierarchy_lines=hierarchy_lines(ctx, g.plan), needs=line_needs(ctx),
        hands_over_kernels=_hands_over_kernels(g.plan),
    )


def _hands_over_kernels(plan) -> dict[str, str]:
    return {plan.hierarchy_skills[k]: emit.ident(name, "hands_over_") for k, name in plan.hands_over}


# ---------------------------------------------------------------- non-finite rewards


def explain_nonfinite(compiled: CompiledCurriculum, name: str, prev_frame, cur_frame) -> str:
    """Why the reward of `name` is not finite on (prev, cur): the first rule whose contribution is not, with its
    line and text, or that the finite contributions summed to inf/nan. `name` may be an instruction, a revision,
    or "concurrent" (the summative's sum, explained part by part).

    The default strategy (`nonfinite error`) stops the evaluation with this message; `nonfinite worst` scores
    the network as the worst of the population instead (the learner applies it).
    """
    import numpy as np

    # copies: a `once` rule's kernel writes its memory slot into the current frame
    prev = np.array(prev_frame, dtype=np.float64, copy=True)
    cur = np.array(cur_frame, dtype=np.float64, copy=True)
    spec = compiled.summative
    if name == "concurrent" and spec is not None and spec.concurrent:  # the summative's sum: each part in turn
        parts = [explain_nonfinite(compiled, part, prev, cur) for part in spec.concurrent]
        bad = [text for text in parts if "finite (" not in text]
        return "concurrent " + " + ".join(spec.concurrent) + ": " + ("; ".join(bad) if bad else parts[0])
    infos = compiled.rules(name)
    out = np.zeros(max(len(infos), 1))
    compiled.reward_rules(name)(prev, cur.copy(), out)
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
    kernels += [emit.ident(name, "hands_over_") for _, name in plan.hands_over]
    kernels += [f"{prefix}{ins.name}" for ins in plan.instructions for prefix in ("reward_", "rules_")]
    kernels += (["reward_concurrent"] if plan.concurrent else []) + [f"passes_{a[0]}" for a in plan.assessments]
    spec = summative(ctx, plan)
    return {
        "curriculum": g.curriculum.name,
        "source": plan.path,
        "source_sha256": g.source_hash,
        "module": module_name(g.curriculum.name, g.code),
        "kernels": kernels,
        "n_obs": sum(2 if node.type == ir.VECTOR else 1 for node, _, _ in plan.senses),
        "observation": [{"line": line, "text": text, "width": 2 if node.type == ir.VECTOR else 1}
                        for node, line, text in plan.senses],
        "frame": {"line": plan.frame[1], "text": plan.frame[2]} if plan.frame is not None else None,
        "hierarchy_skills": list(plan.hierarchy_skills),
        "instructions": {ins.name: {"kind": ins.kind, "rules": [
            {"index": r.index, "label": r.label, "line": r.line, "text": r.text} for r in ins.rules]}
            for ins in plan.instructions},
        "assessments": {a.name: spec_data(assessment_spec(ctx, a)) for a in g.curriculum.assessments},
        "strategy": resolve_strategy(ctx),
        "formative": [list(x) for x in formative(ctx)],
        "formative_lines": [dict(line.__dict__) for line in formative_lines(ctx)],
        "hierarchy_lines": hierarchy_lines(ctx, plan),
        "summative": None if spec is None else {k: (list(v) if isinstance(v, tuple) else v)
                                                for k, v in spec.__dict__.items()},
        "actions": {k: list(v) for k, v in actions(ctx).items()},
        "world": ctx.world.model_dump() if ctx.world is not None else None,
    }
