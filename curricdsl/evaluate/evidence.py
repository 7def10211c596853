"""The diagnoses' evidence, gathered from an evaluation directory: every run's held-out episodes replayed with
their frames and reduced to the arrays of curricdsl.diagnose.evidence, and the compact episodes on the way
(the report draws them when the run store lacks its episodes.npz)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from curricdsl.diagnose.evidence import Recorded, RowEvidence, RunEvidence
from curricdsl.errors import said
from curricdsl.evaluate.hand_overs import hand_over, training_starts
from curricdsl.evaluate.replay import HeldOut, Replay, episodes_npz, problem
from curricdsl.evaluate.rule_rewards import Completion, Rules, rule_totals, rules_of
from curricdsl.learn.runstore import DamagedRun
from sim.vocabulary import S_FORCE

@dataclass
class Gathered:
    rows: list[RowEvidence]
    episodes: dict[tuple[str, int], dict] = field(default_factory=dict)  # (row key, seed) -> episodes.npz arrays
    problems: list[str] = field(default_factory=list)  # runs that could not be replayed, and why


# ---------------------------------------------------------------- per episode


def travel(shepherd: np.ndarray, steps: np.ndarray, delta_s: float) -> np.ndarray:
    """(E,): the shepherd's path length over what full speed covers in the episode (1 for an episode of 0 steps)."""
    out = np.ones(len(steps))
    for e, t in enumerate(np.asarray(steps, dtype=int)):
        if t > 0:
            out[e] = np.linalg.norm(np.diff(shepherd[e, : t + 1], axis=0), axis=1).sum() / (delta_s * t)
    return out


def engaged(frames: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """(E,): share of steps 1..steps at which the shepherd exerted force on some sheep (1 for 0 steps)."""
    out = np.ones(len(steps))
    for e, t in enumerate(np.asarray(steps, dtype=int)):
        if t > 0:
            out[e] = float(np.mean(frames[e, 1 : t + 1, S_FORCE] > 0.5))
    return out


def criterion_gap(node, prev, cur) -> float:
    """How far (prev, cur) is from passing a pass test: 0 when a comparison holds, else how far its left side is
    past its bound (the right side, or a constant left side), relative to the bound; the largest over `and`,
    the smallest over `or`; NaN where there is no such distance (==, !=, not)."""
    from curricdsl.compiler import interpret, ir

    kind = type(node).__name__
    if kind == "Logic":
        a, b = criterion_gap(node.a, prev, cur), criterion_gap(node.b, prev, cur)
        return max(a, b) if node.op == "and" else min(a, b)
    if kind == "Read" and node.type == ir.BOOLEAN:
        return 0.0 if interpret.evaluate(node, prev, cur) else math.nan
    if kind != "Cmp" or node.op in ("==", "!="):
        return math.nan
    a, b = interpret.evaluate(node.a, prev, cur), interpret.evaluate(node.b, prev, cur)
    below = node.op in ("<", "<=")
    if isinstance(node.a, ir.Const) and not isinstance(node.b, ir.Const):  # `bound >= x`: the bound is on the left
        a, b, below = b, a, not below
    past = (a - b) if below else (b - a)
    return max(0.0, past) / max(abs(b), 1e-12)


def gaps(node, frames: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """(E,): criterion_gap at the last step of every episode."""
    if node is None:
        return np.full(len(steps), np.nan)
    return np.array([criterion_gap(node, frames[e, max(int(t) - 1, 0)], frames[e, int(t)])
                     for e, t in enumerate(steps)])


# ---------------------------------------------------------------- per run and per row


def recorded(replay: Replay, key: str, seed: int, history: list[dict]) -> Recorded | None:
    """The recorded generations' best networks on the run's held-out episodes, and their travel on episode 0."""
    from curricdsl.learn.loop import held_out_seeds
    from curricdsl.learn.network import spann_policy
    from sim.rollout import rollout

    kept = replay.store(key, seed).read_npz("best_networks.npz")
    names = sorted(k for k in kept if k.startswith("gen_"))
    if not names:
        return None
    prob = problem(replay.compiled, replay.rows[key], replay.directory, seed)
    a = prob.assessment
    params = np.vstack([kept[k] for k in names])
    batch = a.draw(prob.world, held_out_seeds(seed, replay.episodes or a.episodes))
    res = rollout(prob.world, batch, prob.observe, spann_policy, params, prob.reward, prob.passes, n_obs=prob.n_obs)
    gens = np.array([int(k[4:]) for k in names])
    by_gen = {int(h["generation"]): h for h in history}
    first = replay.generations(key, seed)
    return Recorded(gens, np.array([by_gen.get(int(g), {}).get("fitness_max", np.nan) for g in gens]),
                    np.array([by_gen.get(int(g), {}).get("best_train_pass_rate", np.nan) for g in gens]),
                    res.passed.mean(axis=1), travel(first["shepherd"], first["steps"], prob.world.delta_s))


def run_evidence(seed: int, held: HeldOut, limit: int, delta_s: float, gap_node, rules: Rules | None,
                 completion: Completion | None, history=(), recorded_=None, hand=None) -> RunEvidence:
    res = held.result
    steps = res.steps[0]
    paid, total = rule_totals(rules, held, completion)
    return RunEvidence(seed=seed, passed=res.passed[0].copy(), steps=steps.copy(), limit=int(limit),
                       travel=travel(res.shepherd, steps, delta_s), engaged=engaged(res.frames, steps),
                       gap=gaps(gap_node, res.frames, steps), rule_paid=paid, rule_total=total,
                       history=list(history), recorded=recorded_, hand_over=hand)


def gather(replay: Replay, summary_rows: list[dict], log=lambda message: None) -> Gathered:
    """The evidence of every row of summary.json that replays (the expert, hand-written, is left out)."""
    from curricdsl.compiler.api import generate

    compiled = replay.compiled
    plan = generate(compiled.source_path.read_bytes(), str(compiled.source_path.resolve())).plan
    tests = {name: node for name, node, _, _ in plan.assessments}
    passes = [compiled.passes(name) for name in tests]
    out = Gathered([])
    for entry in summary_rows:
        row = replay.rows.get(entry.get("key"))
        if row is None:
            continue
        log(f"replaying {row.key}")
        rules = rules_of(compiled, plan, row)
        completion = Completion(passes, len(rules.names)) if rules else None
        runs = []
        for seed in replay.seeds:
            try:
                runs.append(_run(replay, row, seed, tests, rules, completion, out))
            except DamagedRun as err:
                out.problems.append(f"{row.key} seed {seed}: {err.message} ({err.hint})")
            except (OSError, KeyError, ValueError, RuntimeError) as err:
                out.problems.append(f"{row.key} seed {seed}: {said(err)}")
        runs = [r for r in runs if r is not None]
        if row.kind == "expert":
            continue  # hand-written: nothing to revise
        starts = None
        if row.kind == "hierarchy" and any(r.hand_over for r in runs):
            starts = training_starts(replay, next(r.hand_over.next_skill for r in runs if r.hand_over), replay.seeds)
        out.rows.append(RowEvidence(
            key=row.key, kind=row.kind, label=row.label, required_pass_rate=_required(compiled, row),
            rules=rules.names if rules else (), runs=tuple(runs), trained=row.trained, starts=starts,
            completion=completion.rules if completion else np.zeros(0, dtype=bool),
            diversity_limits=_limits()))
    return out


def _run(replay: Replay, row, seed: int, tests: dict, rules, completion, out: Gathered):
    compiled = replay.compiled
    assessment = compiled.assessment(row.assessment)
    if row.trained:
        store = replay.store(row.key, seed)
        if not store.file("best_networks.npz").exists():
            return None
        held = replay.run(row.key, seed)
        out.episodes[(row.key, seed)] = episodes_npz(held)
        history = store.read_history()
        return run_evidence(seed, held, int(assessment.steps), compiled.world.delta_s, tests.get(row.assessment),
                            rules, completion, history, recorded(replay, row.key, seed, history))
    held = replay.summative(seed, (row.variant,))[row.variant]
    out.episodes[(row.key, seed)] = episodes_npz(held)
    # a hierarchy of one skill never switches: it has no hand-over to judge (the diagnosis would call that a fault)
    composes = row.kind == "hierarchy" and compiled.select_hierarchy and len(compiled.hierarchy_skills) > 1
    hand = hand_over(compiled, held) if composes else None
    return run_evidence(seed, held, int(assessment.steps), compiled.world.delta_s, tests.get(row.assessment),
                        None, None, hand=hand)


def _required(compiled, row) -> float:
    return float(compiled.assessment(row.assessment).pass_rate)


def _limits() -> tuple[float, float]:
    from curricdsl.learn.pde import PDESettings

    fields = PDESettings.model_fields
    return float(fields["mutation_min"].default), float(fields["crossover_max"].default)
