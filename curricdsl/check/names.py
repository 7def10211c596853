"""Names: every reference resolves - vocabulary, consts, defs, lets, skills, instructions, assessments."""

from __future__ import annotations

from curricdsl.check.context import Context
from curricdsl.check.revisions import each_body
from curricdsl.check.scope import (BIAS, CONSTANTS, FUNCTIONS, STATIC_WORLD, Scope, instruction_sites,
                                   section_sites, walk_expr)
from curricdsl.diagnostics import did_you_mean, error
from curricdsl.syntax import ast as A
from sim.vocabulary import BY_NAME

WORLDS = ("strombom",)
EXPERTS = ("strombom",)
LEARNERS = ("spann_r",)
_TRUTH = {"true": 1, "false": 0, "yes": 1, "no": 0, "on": 1, "off": 0}  # words people write for a switch


def names(ctx: Context) -> None:
    for site in section_sites(ctx):
        _expression(ctx, site.expr, site.scope)
    each_body(ctx, lambda name, body: [_expression(ctx, site.expr, site.scope)
                                       for site in instruction_sites(name, body)])
    _skill_refs(ctx)
    _stage_refs(ctx)
    _goal(ctx)


# ---------------------------------------------------------------- expressions


def _visible(ctx: Context, scope: Scope) -> list[str]:
    out = list(ctx.consts) + list(CONSTANTS)
    if scope.static:
        return out + list(STATIC_WORLD)
    out += list(BY_NAME) + list(scope.params) + list(scope.lets)
    return out + ([BIAS] if scope.sense else [])


def _expression(ctx: Context, expr, scope: Scope) -> None:
    for node in walk_expr(expr):
        if isinstance(node, A.Name):
            _name(ctx, node, scope)
        elif isinstance(node, A.Call):
            _call(ctx, node, scope)


def _name(ctx: Context, node: A.Name, scope: Scope) -> None:
    name = node.id
    if name in scope.params or name in scope.lets or name in CONSTANTS:
        return
    if scope.sense and name == BIAS:
        return
    if name in ctx.consts and name not in BY_NAME:
        ctx.used.add(name)
        return
    if name in BY_NAME:
        if scope.static and name not in STATIC_WORLD:
            ctx.report(error("E038", f"`{name}` changes during a run, but {scope.where} must be known before it",
                             node.span, "use numbers, consts and world parameters (N, n, L, r_a, r_s, delta_s, "
                                        "goal_radius, f_N) here"))
        return
    if name in ctx.defs:
        ctx.used.add(name)
        ctx.report(error("E020", f"`{name}` is a def: call it with its arguments", node.span,
                         f"write {name}({', '.join(ctx.defs[name].params)})"))
        return
    later = scope.lets.later(name)
    if later is not None:
        ctx.report(error("E020", f"`{name}` is used before its `let` (line {later.span.line})", node.span,
                         "move the `let` above the first rule that uses it"))
        return
    hint = did_you_mean(name, _visible(ctx, scope))
    if name.lower() in ("true", "false") or (scope.static and name.lower() in _TRUTH):
        hint = f"there are no truth words: a switch is 1 (on) or 0 (off), so write {_TRUTH[name.lower()]}"
    if name == BIAS:
        hint = "`bias` (the constant input 1) is only a sensed quantity of the entry section"
    ctx.report(error("E020", f"unknown name `{name}` in {scope.where}", node.span,
                     hint or "names come from the world's vocabulary (docs/vocabulary.md), const, def and let"))


def _call(ctx: Context, node: A.Call, scope: Scope) -> None:
    func = node.func
    if func in FUNCTIONS:
        return
    if func in ctx.defs:
        ctx.used.add(func)
        return
    if func in BY_NAME or func in ctx.consts or func in scope.lets or func in scope.params:
        ctx.report(error("E035", f"`{func}` is a value, not a function", node.func_span,
                         f"use `{func}` without brackets"))
        return
    hint = did_you_mean(func, list(FUNCTIONS) + list(ctx.defs))
    ctx.report(error("E035", f"unknown function `{func}`", node.func_span,
                     hint or "built-ins: " + ", ".join(sorted(FUNCTIONS)) + "; or declare it with `def`"))


# ---------------------------------------------------------------- skills


def _skill_refs(ctx: Context) -> None:
    c = ctx.curriculum
    for objective in c.objectives:
        _resolve(ctx, objective.skill, "objective")
    for ins in c.instructions:
        ctx.teaches[ins.name] = _resolve(ctx, ins.skill, "instruction")
    for rev in c.revisions:  # a revision teaches what its chain of bases starts from (each chain walked once)
        chain, seen, node = [], set(), rev
        while isinstance(node, A.Revision) and node.name not in ctx.teaches and node.name not in seen:
            chain.append(node.name)
            seen.add(node.name)
            node = ctx.instructions.get(node.base)
        taught = ctx.teaches.get(node.name) if node is not None else None
        for name in chain:
            ctx.teaches[name] = taught
    if c.formative is not None:
        for train in c.formative.trains:
            _resolve(ctx, train.skill, "formative")
    for a in c.assessments:
        for start in a.starts:
            if start.hand_over is not None:
                _resolve(ctx, start.hand_over.skill, "hand_over")
    if c.summative is not None:
        selector = c.summative.hierarchy
        while selector is not None:
            _resolve(ctx, selector.skill, "summative")
            selector = selector.else_
        for hold in c.summative.holds:
            _resolve(ctx, hold.skill, "hold")


def _resolve(ctx: Context, ref: A.SkillRef, used_by: str):
    path, candidates = ctx.resolve_skill(ref)
    if path is not None:
        ctx.refs[id(ref)] = path
        return path
    if candidates:
        shown = ", ".join("`" + ".".join(p) + "`" for p in candidates)
        ctx.report(error("E029", f"`{ref.text}` could mean several skills: {shown}", ref.span,
                         "write the skill's path, e.g. `parent.skill`"))
        return None
    known = [".".join(p) for p in ctx.skills] + [p[-1] for p in ctx.skills]
    hint = did_you_mean(ref.text, known)
    if not ctx.skills:
        hint = "declare the skill in the `analysis` section"
    ctx.report(error("E021", f"{_owner(used_by)} names `{ref.text}`, which is not a skill of the analysis",
                     ref.span, hint or "skills: " + ", ".join(sorted(set(p[-1] for p in ctx.skills)))))
    return None


def _owner(used_by: str) -> str:
    return {"objective": "this objective", "instruction": "this instruction", "formative": "this `train` line",
            "summative": "the hierarchy", "hand_over": "this hand-over start", "hold": "this hold"}[used_by]


# ---------------------------------------------------------------- instructions and assessments


def _stage_refs(ctx: Context) -> None:
    c = ctx.curriculum
    if c.formative is not None:
        for train in c.formative.trains:
            _instruction(ctx, train.instruction, train.instruction_span)
            _assessment(ctx, train.assessment, train.assessment_span)
            if train.after is not None:
                _line(ctx, train.after, train.after_span)
    for a in c.assessments:
        for start in a.starts:
            if start.hand_over is not None:
                _assessment(ctx, start.hand_over.source, start.hand_over.source_span)
    s = c.summative
    if s is None:
        return
    listed: dict[str, A.Span] = {}
    for name, span in zip(s.assessments or (s.assessment,), s.assessment_spans or (s.assessment_span,)):
        _assessment(ctx, name, span)
        if name in listed:
            ctx.report(error("E024", f"the summative lists assessment `{name}` twice", span, "list it once",
                             related=[("listed first here", listed[name])]))
        listed.setdefault(name, span)
    if s.concurrent is not None:
        for name, span in zip(s.concurrent.instructions, s.concurrent.name_spans):
            _instruction(ctx, name, span)
        if s.concurrent.assessment is not None:
            _assessment(ctx, s.concurrent.assessment, s.concurrent.assessment_span)
    if s.baseline is not None:
        _instruction(ctx, s.baseline.instruction, s.baseline.instruction_span)
        if s.baseline.assessment is not None:
            _assessment(ctx, s.baseline.assessment, s.baseline.assessment_span)


def _instruction(ctx: Context, name: str, span: A.Span) -> None:
    if name in ctx.instructions:
        return
    ctx.report(error("E022", f"unknown instruction `{name}`", span,
                     did_you_mean(name, ctx.instructions) or "declare it with `instruction NAME teaches SKILL:`"))


def _line(ctx: Context, name: str, span: A.Span) -> None:
    if name in ctx.lines:
        return
    ctx.report(error("E070", f"`after {name}`: no formative line is called `{name}`", span,
                     did_you_mean(name, ctx.lines) or "a line is called by its `as NAME`, else by its instruction's "
                     "name; lines: " + (", ".join(ctx.lines) or "(none)")))


def _assessment(ctx: Context, name: str, span: A.Span) -> None:
    if name in ctx.assessments:
        return
    ctx.report(error("E023", f"unknown assessment `{name}`", span,
                     did_you_mean(name, ctx.assessments) or "declare it with `assessment NAME:`"))


# ---------------------------------------------------------------- goal and strategy words


def _goal(ctx: Context) -> None:
    goal, strategy = ctx.curriculum.goal, ctx.curriculum.strategy
    if goal is not None and goal.world is not None and goal.world.name not in WORLDS:
        w = goal.world
        ctx.report(error("E025", f"unknown world `{w.name}`", w.name_span,
                         did_you_mean(w.name, WORLDS) or "the worlds are: " + ", ".join(WORLDS)))
    if goal is not None and goal.expert is not None and goal.expert.name not in EXPERTS:
        e = goal.expert
        ctx.report(error("E027", f"unknown expert `{e.name}`", e.name_span,
                         did_you_mean(e.name, EXPERTS) or "the experts are: " + ", ".join(EXPERTS)))
    if strategy is not None and strategy.learner is not None and strategy.learner not in LEARNERS:
        ctx.report(error("E028", f"unknown learner `{strategy.learner}`", strategy.learner_span,
                         did_you_mean(strategy.learner, LEARNERS) or "the learners are: " + ", ".join(LEARNERS)))
