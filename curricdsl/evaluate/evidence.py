"""The diagnoses' evidence, gathered from an evaluation directory: every run's held-out episodes replayed with
their frames and reduced to the arrays of curricdsl.diagnose.evidence, and the compact episodes on the way
(the report draws them when the run store lacks its episodes.npz)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from curricdsl.diagnose.evidence import HandOver, Recorded, RowEvidence, RunEvidence, Starts
from curricdsl.evaluate.replay import HeldOut, Replay, episodes_npz, problem
from sim.vocabulary import S_FORCE, S_GCM, S_GOAL, S_SHEPHERD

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


# ---------------------------------------------------------------- rewards per rule


@dataclass(frozen=True)
class Rules:
    """The rules of a row's reward: their names, and each part's per-rule kernel (a concurrent reward has one
    part per instruction; a switched one pays a part only at the steps its condition picks it)."""

    names: tuple[str, ...]
    parts: tuple[tuple[object, int], ...]  # (rules kernel, rule count)
    switch: tuple = ()  # IR conditions: condition k picks part k, the last part otherwise

    def per_step(self, frames: np.ndarray, steps: int) -> np.ndarray:
        from curricdsl.compiler import interpret
        from curricdsl.evaluate.replay import per_rule

        blocks = [per_rule(kernel, count, frames, steps) for kernel, count in self.parts]
        if self.switch:
            chosen = np.array([next((k for k, c in enumerate(self.switch)
                                     if interpret.evaluate(c, frames[t - 1], frames[t])), len(self.switch))
                               for t in range(1, int(steps) + 1)], dtype=int)
            blocks = [b * (chosen == k)[:, None] for k, b in enumerate(blocks)]
        return np.hstack(blocks) if blocks else np.zeros((int(steps), 0))


def rules_of(compiled, plan, row) -> Rules | None:
    if row.kind == "concurrent":
        parts = [(name, compiled.rules(name)) for name in compiled.summative.concurrent]
        names = tuple(f"{name}.{r.label or f'rule {r.index}'}" for name, info in parts for r in info)
        return Rules(names, tuple((compiled.reward_rules(name), len(info)) for name, info in parts),
                     tuple(plan.concurrent_switch))
    if not row.instruction or row.kind in ("hierarchy", "expert"):
        return None
    info = compiled.rules(row.instruction)
    return Rules(tuple(r.label or f"rule {r.index}" for r in info), ((compiled.reward_rules(row.instruction),
                                                                       len(info)),))


class Completion:
    """Which rules are completion rewards: rules that paid, and only at steps where some assessment's pass test
    turned from false to true."""

    def __init__(self, passes: list, count: int):
        self.passes = passes
        self.paid = np.zeros(count, dtype=bool)
        self.elsewhere = np.zeros(count, dtype=bool)  # paid at a step where no criterion turned true

    def turned(self, frames: np.ndarray, t: int) -> bool:
        return any(p(frames[t]) and not p(frames[t - 1]) for p in self.passes)

    def see(self, per_step: np.ndarray, frames: np.ndarray) -> None:
        """Take in one episode: per_step (steps, R) rewards of steps 1.., frames (steps + 1, F)."""
        cache: dict[int, bool] = {}
        for k in range(per_step.shape[1]):
            at = np.flatnonzero(per_step[:, k] != 0) + 1  # step numbers
            if not len(at):
                continue
            self.paid[k] = True
            if self.elsewhere[k]:
                continue
            for t in at:  # a rule paying every step stops at its first step: cheap
                if t not in cache:
                    cache[t] = self.turned(frames, int(t))
                if not cache[t]:
                    self.elsewhere[k] = True
                    break

    @property
    def rules(self) -> np.ndarray:
        return self.paid & ~self.elsewhere


def rule_totals(rules: Rules | None, held: HeldOut, completion: Completion | None) -> tuple[np.ndarray, np.ndarray]:
    """(paid (E, R), total (E, R)) over every held-out episode; feeds `completion` the per-step rewards."""
    steps = held.result.steps[0]
    count = len(rules.names) if rules else 0
    paid, total = np.zeros((len(steps), count), dtype=int), np.zeros((len(steps), count))
    if rules is None:
        return paid, total
    for e, t in enumerate(steps):
        per_step = rules.per_step(held.result.frames[e], int(t))
        paid[e], total[e] = (per_step != 0).sum(axis=0), per_step.sum(axis=0)
        if completion is not None:
            completion.see(per_step, held.result.frames[e])
    return paid, total


# ---------------------------------------------------------------- hand-over


def flock_frame(shepherd: np.ndarray, gcm: np.ndarray, goal: np.ndarray) -> tuple[float, float, np.ndarray]:
    """(distance, degrees from straight behind the flock, (x, y) in the flock's frame: x away from the goal)."""
    away, behind = shepherd - gcm, gcm - goal
    distance, length = float(np.hypot(*away)), float(np.hypot(*behind))
    if distance == 0 or length == 0:
        return distance, 0.0, np.array([distance, 0.0])
    u = behind / length
    x, y = float(away @ u), float(away[0] * -u[1] + away[1] * u[0])
    return distance, math.degrees(math.acos(max(-1.0, min(1.0, x / distance)))), np.array([x, y])


def hand_over(compiled, held: HeldOut) -> HandOver:
    """Where each held-out episode of the hierarchy first switches skill, and to which skill (the commonest)."""
    select, skills = compiled.select_hierarchy, compiled.hierarchy_skills
    frames, steps = held.result.frames, held.result.steps[0]
    E = len(steps)
    handed, distance, angle = np.zeros(E, dtype=bool), np.full(E, np.nan), np.full(E, np.nan)
    relative, nexts = np.full((E, 2), np.nan), []
    for e, t in enumerate(steps):
        first = select(frames[e, 0])
        at = next((k for k in range(1, int(t) + 1) if select(frames[e, k]) != first), None)
        if at is None:
            continue
        f = frames[e, at]
        handed[e] = True
        nexts.append(int(select(f)))
        distance[e], angle[e], relative[e] = flock_frame(f[S_SHEPHERD:S_SHEPHERD + 2], f[S_GCM:S_GCM + 2],
                                                         f[S_GOAL:S_GOAL + 2])
    chosen = max(set(nexts), key=nexts.count) if nexts else (1 if len(skills) > 1 else 0)
    return HandOver(skills[chosen], handed, distance, angle, relative)


def training_starts(replay: Replay, skill: str, seeds: list[int]) -> Starts:
    """The first generation's training starts of every run of the formative row that trains `skill`."""
    from curricdsl.evaluate.plan import hierarchy_rows
    from curricdsl.learn.loop import training_seeds
    from curricdsl.learn.problem import TrainSettings
    from sim.starts import draw_episodes

    compiled = replay.compiled
    row = next(r for r in hierarchy_rows(compiled, list(replay.rows.values())) if r.skill == skill)
    a = problem(compiled, row).assessment
    goal = np.array([compiled.world.goal_x, compiled.world.goal_y])
    found = []
    for seed in seeds:
        store = replay.store(row.key, seed)
        if not store.file("settings.json").exists():
            continue
        settings = TrainSettings(**store.read_json("settings.json")["strategy"])
        batch = draw_episodes(compiled.world, a.sheep, a.shepherd, training_seeds(settings, 0), 1)
        found += [flock_frame(batch.shepherd0[k], batch.sheep0[k].mean(axis=0), goal) for k in range(len(batch.seeds))]
    return Starts(skill, np.array([f[0] for f in found]), np.array([f[1] for f in found]),
                  np.array([f[2] for f in found]).reshape(-1, 2))


# ---------------------------------------------------------------- per run and per row


def recorded(replay: Replay, key: str, seed: int, history: list[dict]) -> Recorded | None:
    """The recorded generations' best networks on the run's held-out episodes, and their travel on episode 0."""
    from curricdsl.learn.loop import held_out_seeds
    from curricdsl.learn.network import spann_policy
    from sim.rollout import rollout
    from sim.starts import draw_episodes

    kept = replay.store(key, seed).read_npz("best_networks.npz")
    names = sorted(k for k in kept if k.startswith("gen_"))
    if not names:
        return None
    prob = problem(replay.compiled, replay.rows[key])
    a = prob.assessment
    params = np.vstack([kept[k] for k in names])
    batch = draw_episodes(prob.world, a.sheep, a.shepherd, held_out_seeds(seed, replay.episodes or a.episodes),
                          a.steps)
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
            except (OSError, KeyError, ValueError, RuntimeError) as err:
                out.problems.append(f"{row.key} seed {seed}: {type(err).__name__}: {err}")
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
    held = replay.summative(seed, (row.kind,))[row.kind]
    out.episodes[(row.key, seed)] = episodes_npz(held)
    hand = hand_over(compiled, held) if row.kind == "hierarchy" and compiled.select_hierarchy else None
    return run_evidence(seed, held, int(assessment.steps), compiled.world.delta_s, tests.get(row.assessment),
                        None, None, hand=hand)


def _required(compiled, row) -> float:
    return float(compiled.assessment(row.assessment).pass_rate)


def _limits() -> tuple[float, float]:
    from curricdsl.learn.pde import PDESettings

    fields = PDESettings.model_fields
    return float(fields["mutation_min"].default), float(fields["crossover_max"].default)
