"""The report's content, section by section, as document blocks: the verdict, the results table, the
diagnoses, one section per row, the revisions beside their originals, the settings, the compiled code, and the
provenance."""

from __future__ import annotations

from curricdsl.report import chains, diagnoses, parallel, verdict
from curricdsl.report import figures as F
from curricdsl.report import maps as M
from curricdsl.report import tables as T
from curricdsl.report.animation import generations_gif
from curricdsl.report.code import Compiled, reward_function, regenerate
from curricdsl.report.document import Animation, Code, Document, Heading, Image, Missing, Para, Table, literal
from curricdsl.report.load import Evaluation, Row
from curricdsl.report.paper import Paper, paper_of
from curricdsl.report.reasons import reasons_of
from curricdsl.report.replayed import Replayed, replay

KIND_TEXT = {
    "formative": "formative: the skill trained alone with its instruction on its assessment",
    "hierarchy": "summative: the formatively trained skill networks, switched by the curriculum's selector",
    "concurrent": "summative: one network trained on the summed instructions",
    "baseline": "summative: one network trained on the baseline reward",
    "expert": "summative: Strömbom's hand-written heuristic",
}


def image(fig, name: str, caption: str, missing: str, alt: str = ""):
    if fig is None:
        return Missing(missing)
    return Image(name, F.png(fig), caption, alt)


def world_of(evaluation: Evaluation) -> dict | None:
    return next((r.settings.get("world") for row in evaluation.rows for r in row.runs
                 if r.settings and r.settings.get("world")), None)


def blue_entity(row: Row) -> str:
    """What the footprint shows beside the shepherd: the furthest sheep for collecting, else the GCM."""
    skill = (row.summary.get("skill") or "").split(".")[-1]
    return "furthest" if row.kind == "formative" and "collect" in skill else "gcm"


def build(evaluation: Evaluation, log=lambda message: None, animate: bool = True,
          workers: int | None = None) -> Document:
    """The report's document; the rows' sections are built by `workers` processes (parallel.row_blocks: one per
    core by default)."""
    cur = evaluation.summary.get("curriculum") or {}
    doc = Document(f"Evaluation of {cur.get('name', 'a curriculum')}")
    compiled = regenerate(evaluation.source, str(cur.get("path") or "curriculum.curric"))
    paper = paper_of(evaluation.source)
    replayed = replay(evaluation, log)
    world = world_of(evaluation)
    intro(doc, evaluation, replayed)
    doc.add(Heading(2, "Verdict", "verdict"), *verdict.blocks(evaluation, replayed.findings, paper, replayed.error))
    results(doc, evaluation, paper)
    doc.add(*diagnoses.section(evaluation, replayed.findings, replayed.error))

    def one_row(row: Row) -> list:
        section = Document(row.key)
        row_section(section, evaluation, row, compiled, world, animate, replayed.findings)
        return section.blocks

    for blocks in parallel.row_blocks(one_row, evaluation.rows, workers, log):
        doc.add(*blocks)
    revisions(doc, evaluation, compiled)
    doc.add(*chains.section(evaluation, image, log))
    settings(doc, evaluation)
    code(doc, evaluation, compiled)
    doc.add(Heading(2, "Versions, seeds and hashes", "provenance"), T.provenance(evaluation))
    return doc


def intro(doc: Document, evaluation: Evaluation, replayed: Replayed) -> None:
    s = evaluation.summary
    cur, preset = s.get("curriculum") or {}, s.get("preset") or {}
    doc.add(Para(f"Curriculum `{cur.get('name', '?')}` ({literal(cur.get('path', '?'))}), preset `{preset.get('name', '?')}`, "
                 f"{len(evaluation.seeds)} run(s) per trained row (seeds {', '.join(map(str, evaluation.seeds))}). "
                 "Built from the evaluation directory: what a run store lacks (held-out episodes, recorded "
                 "generations, reward attribution) is replayed from its networks and seeds, bit for bit; nothing "
                 "is trained."))
    for problem in replayed.problems:
        doc.add(Missing(f"replay: {problem}"))


def results(doc: Document, evaluation: Evaluation, paper: Paper | None) -> None:
    layout = f" (the layout of {literal(paper.title)})" if paper is not None else ""
    doc.add(Heading(2, "Results", "results"))
    formative = [r.summary for r in evaluation.rows if r.kind == "formative"]
    summative = [r.summary for r in evaluation.rows if r.kind != "formative"]
    if formative:
        doc.add(Heading(3, "Formative: each skill trained alone"),
                T.results(formative, T.RESULTS_CAPTION.replace("Min,", f"Formative rows{layout}: min,", 1)))
    if summative:
        doc.add(Heading(3, "Summative: the composed behaviour on the summative assessment"),
                T.results(summative, f"Summative variants{layout} (fitness: of the training runs; the hierarchy "
                          "and the expert are not trained)."))
    doc.add(T.summative_variants(evaluation))
    failed = [(r.label, f) for r in evaluation.rows for f in r.summary.get("failed") or []]
    for label, f in failed:
        doc.add(Missing(f"{label}, seed {f.get('seed', '?')}: the run failed: {f.get('error', '?')}"))
    doc.add(image(F.overview([r.summary for r in evaluation.rows]), "overview.png",
                  "Success rate of every row with its 95% interval, and the final best fitness of every run.",
                  "overview: summary.json has no rows",
                  "Two panels, one row per line of the results: left, horizontal bars of each row's success rate "
                  "with its interval; right, each run's final best fitness as a dot, the mean in red."))
    originals = footprint_rows(evaluation)
    if originals:
        panels = [(r.label, [x.episodes for x in r.runs], blue_entity(r)) for r in originals]
        doc.add(image(M.footprints(panels, world_of(evaluation)), "footprints.png",
                      "Footprints of the formative skills: where the shepherd spent its steps over every run's held-out "
                      "episodes (heat map, % of its steps per cell), and the furthest sheep (collecting) or the GCM "
                      "(driving) as blue contours.", "footprints: no held-out episodes of the formative rows",
                      "Side-by-side heat maps of the field, one per formative skill, showing where the shepherd "
                      "was over the held-out episodes, with the flock's positions as contours and the goal circled."))


def footprint_rows(evaluation: Evaluation) -> list[Row]:
    """The rows whose footprints the results show side by side: the formative lines that are no revision."""
    return [r for r in evaluation.rows if r.kind == "formative" and not r.summary.get("revises")]


def row_section(doc: Document, evaluation: Evaluation, row: Row, compiled: Compiled, world, animate: bool,
                findings=()) -> None:
    s = row.summary
    doc.add(Heading(2, s["label"], row.anchor))
    facts = [KIND_TEXT.get(row.kind, row.kind)]
    if s.get("skill"):
        facts.append(f"skill `{s['skill']}`")
    if row.instruction and row.kind != "concurrent":
        facts.append(f"instruction `{row.instruction}`" + (f" (revises `{s['revises']}`)" if s.get("revises") else ""))
    facts.append(f"assessment `{s.get('assessment', '?')}`")
    doc.add(Para("; ".join(facts) + "."), T.results([s], "This row in the results' layout."),
            T.runs_table(row, evaluation), diagnoses.row_table(row, findings))
    label = s["label"]
    # a trained variant on a later summative assessment judges the networks its first row trained
    judged_only = row.kind in ("concurrent", "baseline") and "@" in s.get("key", "")
    trained = row.kind not in ("hierarchy", "expert") and not judged_only
    if judged_only:
        first = s["key"].split("@")[0]
        doc.add(Para(f"The networks of the row `{first}`, trained on its own assessment, judged here on "
                     f"`{s.get('assessment', '?')}`: their training (fitness, fronts, generations, attribution) is "
                     "in that row's section."))
    if trained:
        doc.add(image(F.fitness_curves(label, [r.history for r in row.runs]), f"{row.anchor}-fitness.png",
                      "Population fitness per generation: min, mean and max.",
                      "fitness curves: no history.jsonl in any run of this row",
                      f"Line chart of {label}'s population fitness per generation: the median over runs of the "
                      "min, mean and max, with the range over runs shaded."))
        doc.add(image(F.pareto_fronts(label, [(r.seed, r.front) for r in row.runs]), f"{row.anchor}-front.png",
                      "The final Pareto front of every run: fitness against active hidden units.",
                      "Pareto front: no front.npz in any run of this row",
                      f"Step plot of each run's final Pareto front for {label}: fitness against active hidden "
                      "units, one colour per seed."))
    blue = blue_entity(row)
    if row in footprint_rows(evaluation):
        doc.add(Para("This row's footprint is in the [results](#results), beside the other skills'."))
    else:
        who = "furthest sheep" if blue == "furthest" else "GCM"
        doc.add(image(M.footprint(label, [r.episodes for r in row.runs], blue, world), f"{row.anchor}-footprint.png",
                      f"Footprint over every run's held-out episodes: where the shepherd spent its steps (heat map, % "
                      f"of its steps per cell, log scale) and the {who} (blue contours).",
                      "footprint: no episodes.npz in any run of this row",
                      f"Heat map of the field showing where the shepherd of {label} was over the held-out "
                      f"episodes, with the {who}'s positions as contours and the goal circled."))
    if trained:
        generations(doc, row, world, animate)
        attribution(doc, row)
        if row.instruction and row.kind != "concurrent":
            body = reward_function(compiled.code, row.instruction)
            doc.add(Code(body, f"compiled reward of `{row.instruction}`", "python") if body else
                    Missing(f"compiled reward of `{row.instruction}`: {compiled.error or 'not in the module'}"))


def generations(doc: Document, row: Row, world, animate: bool = True) -> None:
    first = row.first
    gens = first.generations if first else None
    if gens is None:
        doc.add(Missing("trajectories of the recorded generations: no generations.npz in the first run "
                        f"(seed {first.seed if first else '?'})"))
        return
    still = M.trajectories(row.label, gens, world)
    gif = generations_gif(row.label, gens, world) if animate else None
    caption = (f"The best network of each recorded generation of seed {first.seed}, on held-out episode 0: "
               "shepherd in red, sheep in blue, the goal dashed green.")
    alt = (f"Small multiples, one panel per recorded generation of {row.label}: the paths of the shepherd and "
           "of every sheep over held-out episode 0, each titled with its generation, outcome and fitness.")
    still_image = Image(f"{row.anchor}-generations.png", F.png(still), caption, alt) if still is not None else None
    if gif is None:
        doc.add(still_image or Missing("trajectories: generations.npz holds no generation"))
    else:
        doc.add(Animation(f"{row.anchor}-generations.gif", gif, still_image, caption,
                          alt.replace("Small multiples", "Animation, in step") + " Played step by step."))


def _combination(label: str) -> str:
    """How a concurrent row combines its instructions, read from its label (curricdsl.evaluate.plan writes the
    switch's source, `a when c else b`, or the sum, `a + b`, in it): a switch is no sum."""
    return "a switch of instructions" if " when " in label else "a sum of instructions"


def attribution(doc: Document, row: Row) -> None:
    first = row.first
    att = first.attribution if first else None
    if att is None:
        why = f"the concurrent reward is {_combination(row.label)}" if row.kind == "concurrent" else \
            f"no attribution.npz in the first run (seed {first.seed if first else '?'})"
        doc.add(Missing(f"reward attribution: {why}"))
        return
    doc.add(image(F.attribution(row.label, att), f"{row.anchor}-attribution.png",
                  "Each rule's reward over held-out episode 0 of the final best network: where the fitness comes "
                  "from.", "reward attribution: attribution.npz holds no rules",
                  f"Two panels for {row.label}: each rule's cumulative reward over the steps of held-out episode 0, "
                  "and a horizontal bar of each rule's total."))
    per_rule = att["per_rule"]
    totals = per_rule.sum(axis=0) if per_rule.ndim == 2 else []
    body = tuple((str(int(i)), str(lab), str(int(line)), str(text), T.number(tot))
                 for i, lab, line, text, tot in zip(att["index"], att["label"], att["line"], att["text"], totals))
    doc.add(Table(("rule", "label", "line", "source", "reward over the episode"), body,
                  f"The rules of `{row.instruction}` and their share of the episode's reward "
                  f"({per_rule.shape[0]} steps).", numeric=(0, 2, 4)))


def revisions(doc: Document, evaluation: Evaluation, compiled: Compiled) -> None:
    pairs = evaluation.revision_pairs()
    if not pairs:
        return
    doc.add(Heading(2, "Revisions beside their originals", "revisions"),
            Para("Dick and Carey's step 9: each revision of an instruction trained on the same assessment as its "
                 "original, with the same seeds."))
    reasons = reasons_of(evaluation.source)
    for original, revision in pairs:
        o, r = original.instruction, revision.instruction
        doc.add(Heading(3, f"{r} beside {o}", f"revision-{revision.anchor}"))
        if r in reasons:  # the curriculum's own words: shown as written
            doc.add(Para(f"Why `{r}` revises `{o}`: {literal(reasons[r])}"))
        doc.add(T.results([original.summary, revision.summary], f"`{o}` and its revision `{r}`."))
        doc.add(image(F.revision_curves(o, [x.history for x in original.runs], r, [x.history for x in revision.runs]),
                      f"{revision.anchor}-vs-{original.anchor}.png", f"`{o}` (grey) and `{r}` (purple) per "
                      "generation: the criterion's pass rate of the best network on the training episodes "
                      "(left, the measure both share), and the best (solid) and mean (dashed) population fitness "
                      "of each on its own scale, since the two sum different rewards.",
                      "revision curves: neither row has a fitness history",
                      f"Three panels per generation: the training pass rate of {o}'s and {r}'s best networks on one "
                      "axis, then each one's best and mean fitness on its own axis."))
        doc.add(rule_diff(compiled, o, r))


def rule_diff(compiled: Compiled, original: str, revision: str):
    a, b = compiled.rules.get(original), compiled.rules.get(revision)
    if a is None or b is None:
        return Missing(f"rules of `{original}` and `{revision}`: {compiled.error or 'not in the compiled module'}")
    by_label = {rule.label or f"rule {rule.index}": rule for rule in a}
    body, labels = [], []
    for rule in b:
        labels.append(rule.label or f"rule {rule.index}")
    for label in list(by_label) + [x for x in labels if x not in by_label]:
        old = by_label.get(label)
        new = next((x for x in b if (x.label or f"rule {x.index}") == label), None)
        change = "same" if old and new and old.text == new.text else "added" if old is None else \
            "removed" if new is None else "changed"
        body.append((label, f"line {old.line}: {old.text}" if old else "-", f"line {new.line}: {new.text}" if new else "-",
                     change))
    return Table(("rule", original, revision, "change"), tuple(body), "The rules side by side, matched by label.",
                 classes=tuple("revision" if row[3] != "same" else "" for row in body))


def settings(doc: Document, evaluation: Evaluation) -> None:
    doc.add(Heading(2, "Settings", "settings"),
            Para("Generated from the settings models (each field's description) with the values resolved in "
                 "these runs' settings.json; where rows differ, each value names its rows."))
    doc.add(Heading(3, "Learner (SPANN-R)"), T.strategy_table(evaluation))
    doc.add(Heading(3, "World"), T.world_table(evaluation))
    doc.add(Heading(3, "Assessments"), T.assessment_table(evaluation))
    preset = T.preset_table(evaluation)
    if preset is not None:
        doc.add(Heading(3, "Preset"), preset)


def code(doc: Document, evaluation: Evaluation, compiled: Compiled) -> None:
    doc.add(Heading(2, "The compiled reward code", "code"))
    if compiled.code is None:
        doc.add(Missing(f"generated module: {compiled.error}"))
    else:
        doc.add(Para("The module `curricc` generates from the stored curriculum (regenerated as text, not run): "
                     "the curriculum line above each rule."),
                Code(compiled.code, f"generated module ({len(compiled.code.splitlines())} lines)", "python"))
    if evaluation.source is not None:
        doc.add(Code(evaluation.source, "the curriculum as evaluated (curriculum.curric)", "curric"))
