"""Replays: what a run's networks and seeds give again, bit for bit (held-out episodes, the recorded generations,
the reward attribution, the summative comparison). The evaluation writes them (runs.py); the report and
`curricc verify` recompute them from a run store that lacks them or must be checked."""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from curricdsl.errors import WorkError
from curricdsl.evaluate.plan import Row, hierarchy_rows, rows
from curricdsl.learn.loop import held_out_rollout, held_out_seeds
from curricdsl.learn.network import spann_policy
from curricdsl.learn.runstore import RunStore
from sim.rollout import rollout
from sim.vocabulary import S_FURTHEST, S_GCM

SUMMATIVE_ORDER = ("hierarchy", "concurrent", "baseline", "expert")


@dataclass(frozen=True)
class HeldOut:
    """One policy on held-out episodes: the report run.json keeps, and the recorded rollout with its starts."""

    report: dict
    result: object  # sim.rollout.RolloutResult, recorded
    batch: object  # sim.starts.EpisodeBatch


@dataclass(frozen=True)
class Variant:
    """A summative variant: the policy that acts and what it observes."""

    name: str
    observe: object
    policy: object
    params: np.ndarray
    n_obs: int


def problem(compiled, row: Row, out: Path | None = None, seed: int | None = None):
    """The training problem of a trained row (the concurrent row gets the summative's combined reward). A row on
    a hand-over assessment starts where run `seed` of the evaluation in `out` hands over (evaluate/hand_over.py),
    so it needs both."""
    from dataclasses import replace

    from curricdsl.evaluate.hand_over import HandOverStarts
    from curricdsl.learn.curriculum import problem as make_problem

    reward = compiled.concurrent_reward if row.kind == "concurrent" else None
    prob = make_problem(compiled, row.skill or row.kind, row.instruction, row.assessment, reward=reward)
    spec = compiled.assessment(row.assessment).hand_over
    if spec is None:
        return prob
    if out is None or seed is None:
        raise ValueError(f"{row.key} starts at hand-overs: its problem needs the evaluation and the run seed")
    starts = HandOverStarts(compiled, Path(out), seed, spec.skill, spec.source, prob.assessment.steps)
    return replace(prob, assessment=replace(prob.assessment, starts=starts))


def summative_problem(compiled, assessment: str):
    """The summative assessment as a Problem that only measures: no reward, the assessment's pass test."""
    from curricdsl.learn.curriculum import assessment_of
    from curricdsl.learn.problem import Problem
    from sim.criteria import zero_reward

    return Problem(skill="summative", instruction="", world=compiled.world, observe=compiled.observe,
                   n_obs=compiled.n_obs, reward=zero_reward, passes=compiled.passes(assessment),
                   assessment=assessment_of(compiled, assessment))


def held_out(prob, params: np.ndarray, seed: int, episodes: int | None, observe=None, policy=None,
             n_obs: int | None = None) -> HeldOut:
    """One policy on the held-out episodes of run `seed`, recorded."""
    report, res, batch = held_out_rollout(prob, params.reshape(1, -1), seed, episodes, observe=observe,
                                          policy=policy, n_obs=n_obs, record=True)
    return HeldOut(report, res, batch)


def episodes_npz(held: HeldOut) -> dict[str, np.ndarray]:
    """The compact arrays of episodes.npz (docs/runs.md)."""
    res = held.result
    return {
        "seeds": held.batch.seeds, "steps": res.steps[0], "passed": res.passed[0], "fitness": res.fitness[0],
        "shepherd": res.shepherd.astype(np.float32),
        "gcm": res.frames[:, :, S_GCM:S_GCM + 2].astype(np.float32),
        "furthest": res.frames[:, :, S_FURTHEST:S_FURTHEST + 2].astype(np.float32),
        "sheep_first": res.sheep[0].astype(np.float32),
        "frames_first": res.frames[0],
    }


def generations(prob, kept: dict[str, np.ndarray], seed: int) -> dict[str, np.ndarray]:
    """generations.npz: the best network of each recorded generation on held-out episode 0, with every sheep."""
    a = prob.assessment
    batch = a.draw(prob.world, held_out_seeds(seed, 1))
    names = sorted(k for k in kept if k.startswith("gen_"))
    params = np.vstack([kept[k] for k in names])
    res = rollout(prob.world, batch, prob.observe, spann_policy, params, prob.reward, prob.passes,
                  n_obs=prob.n_obs, stop_on_pass=True, record=True)
    return {"generations": np.array([int(k[4:]) for k in names]), "steps": res.steps[:, 0],
            "passed": res.passed[:, 0], "fitness": res.fitness[:, 0],
            "sheep": res.sheep.astype(np.float32), "shepherd": res.shepherd.astype(np.float32)}


def per_rule(rules_kernel, n_rules: int, frames: np.ndarray, steps: int) -> np.ndarray:
    """(steps, n_rules): each rule's reward at steps 1..steps of one recorded episode (frames (T+1, F))."""
    out = np.zeros((int(steps), n_rules))
    for t in range(1, int(steps) + 1):
        rules_kernel(np.ascontiguousarray(frames[t - 1]), np.ascontiguousarray(frames[t]), out[t - 1])
    return out


def rule_labels(compiled, instruction: str) -> dict[str, np.ndarray]:
    """The arrays of attribution.npz that name an instruction's rules: index, line, label and text."""
    info = compiled.rules(instruction)
    return {"index": np.array([r.index for r in info]), "line": np.array([r.line for r in info]),
            "label": np.array([r.label or f"rule {r.index}" for r in info]),
            "text": np.array([r.text for r in info])}


def attribution(compiled, instruction: str, episodes: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """attribution.npz: each rule's reward at every step of the first held-out episode."""
    info = compiled.rules(instruction)
    out = per_rule(compiled.reward_rules(instruction), len(info), episodes["frames_first"],
                   int(episodes["steps"][0]))
    return {"per_rule": out} | rule_labels(compiled, instruction)


class MissingNetwork(WorkError, RuntimeError):
    """A run a replay needs has no trained network: its training failed or was not run. A WorkError, worded for
    the user; a RuntimeError, as the readers that skip such a replay catch it."""


def final_network(out: Path, row: Row, seed: int) -> np.ndarray:
    store = RunStore(Path(out) / row.key / f"seed-{seed}")
    if not store.file("best_networks.npz").exists():
        raise MissingNetwork(f"{row.key} seed {seed} has no trained network (its training failed or is missing)")
    return store.read_npz("best_networks.npz")["final"]


def summative_variants(compiled, out: Path, seed: int, names: tuple[str, ...] = SUMMATIVE_ORDER,
                       missing: dict[str, str] | None = None) -> list[Variant]:
    """The summative's variants of run `seed` (those in `names`), in SUMMATIVE_ORDER: the policies and their
    inputs. With `missing`, a variant whose networks did not train is left out and said there (kind -> why),
    so the others are still judged; without it, MissingNetwork."""
    variants = []
    for kind in names:
        try:
            variant = _variant(compiled, out, seed, kind)
        except MissingNetwork as err:
            if missing is None:
                raise
            missing[kind] = err.message
            continue
        if variant is not None:
            variants.append(variant)
    return sorted(variants, key=lambda v: SUMMATIVE_ORDER.index(v.name))


def _variant(compiled, out: Path, seed: int, kind: str) -> Variant | None:
    """One summative variant of run `seed`, or None when the summative has no such variant."""
    from sim.controllers import expert_params, observe_frame, strombom_policy
    from sim.vocabulary import FRAME_SIZE

    from curricdsl.learn.hierarchy import hierarchy_policy, pack_hierarchy

    spec, all_rows = compiled.summative, rows(compiled)
    if kind == "hierarchy" and spec.hierarchy_skills:
        nets = [final_network(out, r, seed) for r in hierarchy_rows(compiled, all_rows)]
        return Variant("hierarchy", compiled.observe_hierarchy, hierarchy_policy, pack_hierarchy(nets),
                       compiled.n_obs + 1)
    if kind in ("concurrent", "baseline"):
        row = next((r for r in all_rows if r.kind == kind), None)
        return None if row is None else Variant(kind, compiled.observe, spann_policy, final_network(out, row, seed),
                                                compiled.n_obs)
    if kind == "expert" and spec.expert:
        return Variant("expert", observe_frame, strombom_policy, expert_params(compiled.world)[0], FRAME_SIZE)
    return None


def summative(compiled, out: Path, seed: int, episodes: int | None,
              names: tuple[str, ...] | None = None, missing: dict[str, str] | None = None) -> dict[str, HeldOut]:
    """The summative variants of run `seed` on each summative assessment's held-out episodes, by variant name:
    the kind on the first assessment (`hierarchy`), the kind at the assessment on the others
    (`hierarchy@far_env`), as the rows' keys end (plan.Row.variant); `names` picks some (default all). With
    `missing`, the variants whose networks did not train are said there by the same names, and the rest judged."""
    out_held = {}
    for k, a in enumerate(compiled.summative.assessments):
        suffix = "" if k == 0 else f"@{a}"
        kinds = tuple(n for n in SUMMATIVE_ORDER if names is None or n + suffix in names)
        if not kinds:
            continue
        prob = summative_problem(compiled, a)
        lacking = None if missing is None else {}
        for v in summative_variants(compiled, out, seed, kinds, lacking):
            out_held[v.name + suffix] = held_out(prob, v.params, seed, episodes, v.observe, v.policy, v.n_obs)
        if missing is not None:
            missing.update({kind + suffix: why for kind, why in lacking.items()})
    return out_held


def summative_file(name: str) -> str:
    """Where the summative writes a variant's episodes in its run directory: a trained variant's run store
    holds its own held-out episodes, scored with its reward, so the summative ones go beside them."""
    return "summative_episodes.npz" if name in ("concurrent", "baseline") else "episodes.npz"  # trained: no @


# ---------------------------------------------------------------- an evaluation directory


def curriculum_path(directory: Path) -> Path:
    """The curriculum to compile for replays: the file the evaluation was run on when it is still there with the
    same text (its kernels are then already compiled and cached), else the copy in the directory."""
    import hashlib

    directory = Path(directory)
    meta = _json(directory / "evaluation.json") or _json(directory / "summary.json") or {}
    cur = meta.get("curriculum") or {}
    original = Path(str(cur.get("path") or ""))
    if cur.get("path") and original.is_file() and \
            hashlib.sha256(original.read_bytes()).hexdigest() == cur.get("hash"):
        return original
    return directory / "curriculum.curric"


class Replay:
    """The replays of one evaluation directory, from its curriculum, evaluation.json and run stores."""

    def __init__(self, directory: Path, compiled=None, seeds: list[int] | None = None):
        self.directory = Path(directory)
        self._compiled = compiled
        summary = _json(self.directory / "summary.json") or {}
        self.plan = _json(self.directory / "evaluation.json") or summary  # both hold the preset
        if seeds is None:
            seeds = summary.get("seeds", [])
        self.seeds = [int(s) for s in seeds]

    @cached_property
    def compiled(self):
        if self._compiled is None:
            from curricdsl.evaluate.runs import compiled_for

            self._compiled = compiled_for(str(curriculum_path(self.directory)))
        return self._compiled

    @cached_property
    def rows(self) -> dict[str, Row]:
        return {r.key: r for r in rows(self.compiled)}

    @property
    def episodes(self) -> int | None:
        """Held-out episodes per run: the preset's, else (None) each assessment's own."""
        return (self.plan.get("preset") or {}).get("held_out")

    def store(self, key: str, seed: int) -> RunStore:
        return RunStore(self.directory / key / f"seed-{seed}")

    def recorded(self, seed: int) -> bool:
        """The first run of every row records its generations and attribution (evaluate/plan.py)."""
        return bool(self.seeds) and seed == self.seeds[0]

    def run(self, key: str, seed: int) -> HeldOut:
        """The final best network of a trained run on its held-out episodes."""
        row = self.rows[key]
        prob = problem(self.compiled, row, self.directory, seed)
        return held_out(prob, self.store(key, seed).read_npz("best_networks.npz")["final"], seed, self.episodes)

    def generations(self, key: str, seed: int) -> dict[str, np.ndarray] | None:
        kept = self.store(key, seed).read_npz("best_networks.npz")
        if not any(k.startswith("gen_") for k in kept):
            return None
        return generations(problem(self.compiled, self.rows[key], self.directory, seed), kept, seed)

    def attribution(self, key: str, seed: int, episodes: dict | None = None) -> dict[str, np.ndarray] | None:
        """attribution.npz of a run, from its episodes (episodes_npz; replayed when not given)."""
        row = self.rows[key]
        if row.kind == "concurrent":
            return None
        return attribution(self.compiled, row.instruction, episodes or episodes_npz(self.run(key, seed)))

    def summative(self, seed: int, names: tuple[str, ...] | None = None,
                  missing: dict[str, str] | None = None) -> dict[str, HeldOut]:
        return summative(self.compiled, self.directory, seed, self.episodes, names, missing)


def _json(path: Path):
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
