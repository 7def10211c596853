"""Rewards rule by rule over recorded episodes: the per-rule kernels of a row's reward (a concurrent reward's
parts, switched or summed), totals per episode, and which rules are completion rewards."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from curricdsl.evaluate.replay import HeldOut, per_rule



@dataclass(frozen=True)
class Rules:
    """The rules of a row's reward: their names, and each part's per-rule kernel (a concurrent reward has one
    part per instruction; a switched one pays a part only at the steps its condition picks it)."""

    names: tuple[str, ...]
    parts: tuple[tuple[object, int], ...]  # (rules kernel, rule count)
    switch: tuple = ()  # IR conditions: condition k picks part k, the last part otherwise

    def per_step(self, frames: np.ndarray, steps: int) -> np.ndarray:
        from curricdsl.compiler import interpret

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
