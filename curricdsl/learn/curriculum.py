"""From a compiled curriculum to training problems and strategy settings (the bridge learn -> compiler)."""

from __future__ import annotations

from curricdsl.errors import UsageError
from curricdsl.learn.problem import Assessment, Problem, TrainSettings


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
        names = sorted(x[1] for x in lines if named(x))
        raise UsageError(f"the formative plan does not train {skill!r} with {instruction!r}",
                         hint=f"instructions for {skill!r}: {', '.join(names)}")
    raise UsageError(f"the formative plan does not train a skill named {skill!r}",
                     hint=f"skills it trains: {', '.join(skills) or '(none)'}")


def assessment_of(compiled, name: str) -> Assessment:
    spec = compiled.assessment(name)
    return Assessment(name=spec.name, sheep=spec.sheep, shepherd=spec.shepherd, steps=int(spec.steps),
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


_RESAMPLE_WORDS = {"fixed": False, "resample": True, "fresh": True, "true": True, "false": False}
# the strategy's `diversity` word -> (duplicate_removal, rate_restart); `repair random` is PDE's redraw
_DIVERSITY_WORDS = {"none": (False, False), "dedupe": (True, False), "restart": (False, True), "both": (True, True)}
_REPAIR_WORDS = {"clip": "clip", "reflect": "reflect", "random": "redraw", "redraw": "redraw"}


def line_settings(compiled, skill: str, instruction: str, assessment: str) -> dict:
    """The settings written on the formative line `train skill with instruction on assessment ...` (or {})."""
    for line, settings in zip(compiled.formative, getattr(compiled, "formative_settings", [])):
        if tuple(line) == (skill, instruction, assessment):
            return dict(settings)
    return {}


def strategy_settings(compiled, line: dict | None = None, **overrides) -> TrainSettings:
    """TrainSettings from the curriculum's strategy section, then the formative line's own settings, then the
    non-None overrides (a preset's or the command line's)."""
    s = dict(compiled.strategy) | dict(line or {})
    fields = TrainSettings.model_fields
    values = {k: s[k] for k in fields if k in s}
    if "resample" in values and isinstance(values["resample"], str):
        values["resample"] = _RESAMPLE_WORDS.get(values["resample"].lower(), values["resample"])
    if isinstance(s.get("diversity"), str) and s["diversity"] in _DIVERSITY_WORDS:
        values["duplicate_removal"], values["rate_restart"] = _DIVERSITY_WORDS[s["diversity"]]
    if isinstance(s.get("repair"), str):
        values["repair"] = _REPAIR_WORDS.get(s["repair"], s["repair"])
    limit = compiled.hidden_limit if getattr(compiled, "hidden_limit", None) else None
    if limit is not None:
        values["hidden"] = min(int(values.get("hidden", limit)), int(limit))
    values |= {k: v for k, v in overrides.items() if v is not None}
    for key in ("population", "generations", "parents", "hidden", "episodes", "seed", "record_every"):
        if key in values:
            values[key] = int(values[key])
    return TrainSettings(**values)
