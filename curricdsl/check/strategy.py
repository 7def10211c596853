"""Strategy: the strategy section, and each `train` line's settings over it, make a valid
curricdsl.schema.Strategy - the one the learner is given: known settings, numbers in TrainSettings' limits,
words among their choices, parents below the population, a seed for every run - and the networks they ask
for fit the entry's `network hidden <= H`."""

from __future__ import annotations

from curricdsl.check.context import Context
from curricdsl.check.folding import Folder, shown
from curricdsl.check.values import known, validated
from curricdsl.diagnostics import did_you_mean, error
from curricdsl.schema import WORDS, Strategy, example
from curricdsl.syntax import ast as A


ACROSS = {"parents": "keep fewer parents than networks: parents below the population",  # the rules across settings
          "seed": "lower the seed, or run fewer runs: run k trains with seed + k - 1"}


# the words of a `train` line that are not settings, read as settings when they follow one
_LINE_WORDS = {word: "a `train` line reads `train SKILL with INSTRUCTION on ASSESSMENT as NAME after LINE` and then "
                     "its settings: move `as` and `after` before the settings"
               for word in ("as", "after")}


def strategy(ctx: Context) -> None:
    s = ctx.curriculum.strategy
    written, spans = _written(ctx, s.settings if s is not None else ())
    where = s.span if s is not None else ctx.curriculum.span
    validated(ctx, Strategy, written, spans, "`{name}`", where, across=ACROSS)
    limit = hidden_limit(ctx)
    _fits(ctx, written, spans, limit)
    formative = ctx.curriculum.formative
    for train in formative.trains if formative is not None else ():
        _evaluation_wide(ctx, train)
        # refused as the line's: not checked again as values
        own, own_spans = _written(ctx, [s for s in train.settings if s.name not in EVALUATION_WIDE])
        validated(ctx, Strategy, written | own, spans | own_spans, "`{name}`", train.span, across=ACROSS)
        _fits(ctx, own, own_spans, limit)


# Settings that the evaluation gives every line alike: the summative evaluation of seed s composes the skills'
# runs of seed s, so every row trains the runs seed, seed + 1, ... of the strategy (or of --runs / --seed).
# Written on a line they were accepted and not used: `runs` by neither `train` nor `evaluate`, `seed` by `train`
# alone, so the two commands trained different runs of one line.
EVALUATION_WIDE = ("runs", "seed")
FLAGS = {"runs": "--runs to `curricc train` or `curricc evaluate`", "seed": "--seed to `curricc train`"}


def _evaluation_wide(ctx: Context, train: A.Train) -> None:
    for s in train.settings:
        if s.name in EVALUATION_WIDE:
            ctx.report(error("E084", f"`{s.name}` cannot be set on a formative line: every line of an evaluation "
                                     "trains the strategy's runs, from its seed", s.name_span,
                             f"set `{s.name}` in the strategy section, or give {FLAGS[s.name]}"))


def written_settings(ctx: Context, settings) -> dict:
    """The values of settings as written (numbers folded, words as words), those that have one."""
    return _written(ctx, settings, report=False)[0]


def hidden_limit(ctx: Context) -> float | None:
    entry = ctx.curriculum.entry
    for limit in entry.limits if entry is not None else ():
        if limit.name == "hidden":
            value = Folder(ctx, world=True, report=False).site(limit.value)
            return value if isinstance(value, float) else None
    return None


def _written(ctx: Context, settings, report: bool = True) -> tuple[dict, dict]:
    values, spans = {}, {}
    folder = Folder(ctx, world=True, report=False)  # the numbers are folded and reported by `known`
    for s in settings:
        if s.name not in Strategy.model_fields:
            if report:
                hint = _LINE_WORDS.get(s.name) or did_you_mean(s.name, Strategy.model_fields) or \
                    "settings: " + ", ".join(Strategy.model_fields)
                ctx.report(error("E052", f"unknown setting `{s.name}`", s.name_span, hint))
            continue
        if s.name in spans:
            if report:
                ctx.report(error("E024", f"setting `{s.name}` is given twice", s.name_span,
                                 "keep one of them", related=[("the first one", spans[s.name][0])]))
            continue
        value = _word(ctx, s, report) if s.name in WORDS else _number(ctx, s, folder, report)
        if value is not None:
            values[s.name], spans[s.name] = value, (s.name_span, s.value)
    return values, spans


def _word(ctx: Context, s: A.Setting, report: bool) -> str | None:
    words = tuple(WORDS[s.name])
    word = s.value.id if isinstance(s.value, A.Name) else None
    if word in words:
        return word
    if report:
        ctx.report(error("E056", f"`{s.name}` must be one of: {', '.join(words)}", s.value.span,
                         (did_you_mean(word, words) if word else None) or f"write for example `{s.name} {words[0]}`"))
    return None


def _number(ctx: Context, s: A.Setting, folder: Folder, report: bool):
    if isinstance(s.value, A.Name) and s.value.id in ctx.consts:
        ctx.used.add(s.value.id)  # a name alone is no site of the names pass (scope._setting_sites): used here
    if isinstance(s.value, A.Name) and s.value.id not in ctx.consts and folder.site(s.value) is None:
        if report:
            ctx.report(error("E056", f"`{s.name}` takes a number, not the word `{s.value.id}`", s.value.span,
                             f"write for example `{s.name} {example(s.name)}`"))
        return None
    value = known(ctx, s.value, f"`{s.name}`") if report else folder.site(s.value)
    return value if isinstance(value, float) else None


def _fits(ctx: Context, written: dict, spans: dict, limit: float | None) -> None:
    hidden = written.get("hidden")
    if limit is not None and isinstance(hidden, float) and hidden > limit:
        entry = ctx.curriculum.entry
        line = next(x for x in entry.limits if x.name == "hidden")
        ctx.report(error("E060", f"`hidden` = {shown(hidden)} is out of range: the entry allows at most "
                                 f"{shown(limit)} hidden units", spans["hidden"][1].span,
                         f"valid range: [1, {shown(limit)}]",
                         related=[("the entry's limit", line.span)]))
