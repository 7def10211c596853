"""Scale: a world whose numbers float64 can move. Every value may be in its own range and the world still be
frozen, every fitness 0, with no error from the run:

- a sheep's heading is h H + c C + rho_a Ra + rho_s Rs + e eps (unit vectors), the shepherd's (cos, sin) + e eps;
  each is made a unit vector through its length squared, which overflows once the weights add up to about
  1e154: the unit vector is then 0 (or nan), and no sheep (with e, nor the shepherd) moves;
- positions are float64: at a distance X from the origin a step shorter than about X / 2^52 is lost in rounding
  (x + step == x). A world whose field, goal or starts lie more than 1e12 of its smallest step from the origin
  moves in steps rounded to nothing or to a few bits, and no episode can cross it anyway;
- distances are computed through their squares, which overflow beyond about 1e154: also for positions an
  episode's steps carry there (steps x delta);
- a shepherd whose step delta_s is 0 never moves: the learner acts on nothing.

These are refused (E060) with the value, the limit and why, at the value's place.
"""

from __future__ import annotations

from curricdsl.check.context import Context
from curricdsl.check.folding import Folder, shown
from curricdsl.diagnostics import error
from curricdsl.schema import AssessmentSettings
from curricdsl.syntax import ast as A

WEIGHTS = ("h", "c", "rho_a", "rho_s", "e")
MAX_WEIGHTS = 1e150  # the heading weights together: their sum squared (twice) stays below the float range
MAX_EXTENT = 1e150  # a coordinate: a squared distance between two of them stays below the float range
STEPS_ACROSS = 1e12  # the farthest a coordinate may be from the origin, in the world's smallest step


def scale(ctx: Context) -> None:
    world = ctx.world
    if world is None:
        return
    goal = ctx.curriculum.goal
    params = goal.world.params if goal is not None and goal.world is not None else ()
    spans = {p.name: p.value.span for p in params}
    where = goal.world.span if params else ctx.curriculum.span
    _weights(ctx, world, spans, where)
    _speeds(ctx, world, spans, where)
    _still_shepherd(ctx, world, spans, where)
    _extent(ctx, world, spans, where)


def _weights(ctx: Context, world, spans: dict, where) -> None:
    total = sum(getattr(world, name) for name in WEIGHTS)
    if total <= MAX_WEIGHTS:
        return
    name = max(WEIGHTS, key=lambda k: getattr(world, k))
    moved = "no sheep moves, nor the shepherd (e is its noise too)" if name == "e" else "no sheep moves"
    ctx.report(error("E060", f"world parameter `{name}` = {shown(getattr(world, name))} is too large: the weights "
                             f"of a sheep's heading (h + c + rho_a + rho_s + e = {shown(total)}) must add up to at "
                             f"most {shown(MAX_WEIGHTS)}", spans.get(name, where),
                     f"beyond it the heading's length squared overflows and {moved}; Strömbom's weights are "
                     "h = 0.5, c = 1.05, rho_a = 2, rho_s = 1, e = 0.3"))


def _speeds(ctx: Context, world, spans: dict, where) -> None:
    """A step so long that an episode carries a sheep or the shepherd beyond MAX_EXTENT."""
    steps = max([_steps(ctx, a) for a in ctx.curriculum.assessments] or [AssessmentSettings().steps])
    for name, who in (("delta", "a sheep"), ("delta_s", "the shepherd")):
        step = getattr(world, name)
        if step * steps > MAX_EXTENT:
            ctx.report(error("E060", f"world parameter `{name}` = {shown(step)} is too large: in {steps} steps "
                                     f"{who} would go {shown(step * steps)} far, beyond {shown(MAX_EXTENT)}",
                             spans.get(name, where),
                             "beyond it squared distances overflow and the world stops; Strömbom's steps are "
                             "delta = 1 (sheep) and delta_s = 1.5 (shepherd)"))


def _still_shepherd(ctx: Context, world, spans: dict, where) -> None:
    """delta_s = 0: the learner's only act is the shepherd's step, so no network differs from another (every
    one scores the same), and the diagnoses' travel (a share of delta_s) is 0 / 0. Sheep that stand still
    (delta = 0) are another matter: the shepherd can still learn to reach a place."""
    if world.delta_s == 0:
        ctx.report(error("E060", "world parameter `delta_s` = 0 is out of range: the shepherd never moves, so "
                                 "nothing the learner (or the expert) does changes an episode",
                         spans.get("delta_s", where), "give the shepherd a step above 0: Strömbom's is "
                                                      "delta_s = 1.5 (delta = 0, sheep that stand still, is allowed)"))


def _steps(ctx: Context, a: A.Assessment) -> int:
    value = Folder(ctx, world=True, report=False).site(a.steps) if a.steps is not None else None
    return int(value) if isinstance(value, float) and 1 <= value <= 1e9 else AssessmentSettings().steps


def _extent(ctx: Context, world, spans: dict, where) -> None:
    """The field, the goal and every start within the reach of the world's smallest step (and of MAX_EXTENT).
    A step the curriculum gave, so short that the field itself is beyond it, is the step's fault: one error,
    at the step (else each thing out of reach is told, at its place)."""
    moving = [(getattr(world, name), name) for name in ("delta", "delta_s") if getattr(world, name) > 0]
    step, name = min(moving) if moving else (None, None)
    if step is not None and name in spans and STEPS_ACROSS * step < world.L:
        ctx.report(error("E060", f"world parameter `{name}` = {shown(step)} is too small: a field of side "
                                 f"{shown(world.L)} is more than 1e12 such steps across, and there a step this "
                                 "short is rounded away (a position is a float64: it keeps 16 digits)",
                         spans.get(name, where), f"make `{name}` at least {shown(world.L / STEPS_ACROSS)}; "
                                                 "Strömbom's steps are delta = 1 and delta_s = 1.5"))
        return
    limit = min(MAX_EXTENT, STEPS_ACROSS * step) if step is not None else MAX_EXTENT
    if limit < MAX_EXTENT:
        why = (f"more than 1e12 steps of {name} = {shown(step)} out, where a position (a float64, 16 digits) keeps "
               "too few digits of a step to mean anything (beyond 4.5e15 steps, none: nothing moves)")
        hint = f"keep the world within {shown(limit)} of the origin (1e12 steps of {name} = {shown(step)})"
    else:
        why, hint = f"beyond {shown(MAX_EXTENT)} squared distances overflow", f"keep the world within {MAX_EXTENT:g}"
    for what, reach, span in _reaches(ctx, world, spans, where):
        if reach > limit:
            ctx.report(error("E060", f"{what} reaches {shown(reach)} from the origin: {why}", span,
                             f"{hint}; the field is 0 to L = {shown(world.L)}"))


def _reaches(ctx: Context, world, spans: dict, where):
    """(what, its farthest coordinate from the origin, its place) for the field, the goal and each start."""
    yield "the field side `L`", world.L, spans.get("L", where)
    for name in ("goal_x", "goal_y"):
        yield f"the goal's `{name}`", abs(getattr(world, name)), spans.get(name, where)
    folder = Folder(ctx, world=True, report=False)  # each coordinate was folded (and reported) before
    for a in ctx.curriculum.assessments:
        for p in (p for start in a.starts for p in start.placements):
            reach = _placement_reach(folder, p)
            if reach is not None:
                yield f"the {p.entity}'s start in assessment `{a.name}`", reach, p.span


def _placement_reach(folder: Folder, p: A.Placement) -> float | None:
    region = p.region
    if isinstance(region, A.Box):
        values = [folder.site(e) for e in (region.x0, region.y0, region.x1, region.y1)]
        extra = 0.0
    elif isinstance(region, A.Disc):
        values = [folder.site(e) for e in (region.cx, region.cy)]
        extra = folder.site(region.r)
    else:
        values = [folder.site(e) for point in p.points for e in (point.x, point.y)]
        extra = 0.0
    if not values or not all(isinstance(v, float) for v in values) or not isinstance(extra, float):
        return None
    return max(abs(v) for v in values) + abs(extra)
