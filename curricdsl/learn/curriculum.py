"""From a compiled curriculum to training problems and strategy settings (the bridge learn -> compiler)."""

from __future__ import annotations

from curricdsl.errors import UsageError
from curricdsl.learn.problem import Assessment, Problem, TrainSettings
from curricdsl.schema import Strategy


def formative_line(compiled, skill: str, instruction: str | None = None) -> tuple[str, str, str]:
    """(skill, instruction, assessment) of the formative plan's line that trains `skill` (with `instruction`)."""
    lines = [tuple(x) for x in compiled.formative]
    # a skill answers to its full path (shepherding.driving) or to any trailing part of it (driving)
    named = lambda x: x[0] == skill or x[0].endswith("." + skill)  # noqa: E731
    full = sorted({x[0] for x in lines if named(x)})
    if len(full) > 1:
        raise UsageError(f"the skill name {skill!r} is ambiguous", hint=f"say one of: {', '.join(full)}")
    matches = [x for x in lines if named(x) and (instruction is None or x[1] == instruction)]
    if matches:
        return matches[0]
    skills = sorted({x[0] for x in lines})
    if instruction is not None and full:
        names = sorted({x[1] for x in lines if named(x)})  # a revision trained twice is named once
        raise UsageError(f"the formative plan does not train {skill!r} with {instruction!r}",
                         hint=f"instructions for {skill!r}: {', '.join(names)}")
    raise UsageError(f"the formative plan does not train a skill named {skill!r}",
                     hint=f"skills it trains: {', '.join(skills) or '(none)'}")


def assessment_of(compiled, name: str) -> Assessment:
    """The assessment as the learner takes it; several layouts as tuples of starts (sim.starts), one layout as
    its two starts. (A hand-over assessment's starts are the evaluation's to make: evaluate/replay.problem.)"""
    spec = compiled.assessment(name)
    layouts = spec.layouts
    sheep, shepherd = (spec.sheep, spec.shepherd) if len(layouts) == 1 else \
        (tuple(flock for flock, _ in layouts), tuple(dog for _, dog in layouts))
    return Assessment(name=spec.name, sheep=sheep, shepherd=shepherd, steps=int(spec.steps),
                      episodes=int(spec.episodes), pass_rate=float(spec.pass_rate))


def problem(compiled, skill: str, instruction: str, assessment: str, reward=None) -> Problem:
    """The training problem of one (skill, instruction, assessment); `reward` overrides the instruction's kernel
    (the summative's concurrent combination)."""
    from curricdsl.compiler import explain_nonfinite

    text = compiled.source_path.read_text(encoding="utf-8") if hasattr(compiled.source_path, "read_text") else ""
    return Problem(
        skill=skill,
        instruction=instruction,
        world=compiled.world,
        observe=compiled.observe,
        n_obs=compiled.n_obs,
        reward=reward if reward is not None else compiled.reward(instruction),
        passes=compiled.passes(assessment),
        assessment=assessment_of(compiled, assessment),
        explain_nonfinite=lambda prev, cur: explain_nonfinite(compiled, instruction, prev, cur),
        source_text=text,
        source_hash=compiled.source_hash,
        source_path=str(compiled.source_path),
    )


def line_settings(compiled, skill: str, instruction: str, assessment: str) -> dict:
    """The settings written on the formative line `train skill with instruction on assessment ...` (or {})."""
    for line, settings in zip(compiled.formative, getattr(compiled, "formative_settings", [])):
        if tuple(line) == (skill, instruction, assessment):
            return dict(settings)
    return {}


def strategy_settings(compiled, line: dict | None = None, **overrides) -> TrainSettings:
    """TrainSettings from the curriculum's strategy section, then the formative line's own settings, then the
    non-None overrides (a preset's or the command line's). The strategy's words and limits are those of
    curricdsl.schema.Strategy, which the checker validated the curriculum against."""
    written = {k: v for k, v in (dict(compiled.strategy) | dict(line or {})).items() if k in Strategy.model_fields}
    limit = getattr(compiled, "hidden_limit", None)
    if limit is not None:  # the entry's `network hidden <= H` is the default, and the most
        written["hidden"] = min(int(written.get("hidden", limit)), int(limit))
    return Strategy(**written).train_settings(**{k: v for k, v in overrides.items() if v is not None})
