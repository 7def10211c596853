"""Farming: a completion reward paid more than once in an episode. A bonus meant for finishing, earned again
by undoing and redoing the finish, pays more than finishing does (REFERENCE §4: hovering beats finishing)."""

from __future__ import annotations

import numpy as np

from curricdsl.diagnose.evidence import RowEvidence, pooled, positive_share
from curricdsl.diagnose.finding import Diagnosis, Finding

SHARE = 0.25  # of the held-out episodes paying a completion reward twice or more


def repeats(rule_paid: np.ndarray, completion: np.ndarray) -> np.ndarray:
    """(E,): the most times one completion reward was paid in each episode (rule_paid (E, R), completion (R,))."""
    rule_paid = np.asarray(rule_paid)
    if not np.any(completion):
        return np.zeros(rule_paid.shape[0], dtype=int)
    return rule_paid[:, np.asarray(completion, dtype=bool)].max(axis=1)


def farming(row: RowEvidence) -> Finding | None:
    if not row.trained or not row.rules or not row.runs:
        return None
    paid, total = pooled(row, "rule_paid"), pooled(row, "rule_total")
    counts = repeats(paid, row.completion)
    value = float(np.mean(counts >= 2)) if len(counts) else 0.0
    data = {"seeds": [r.seed for r in row.runs], "repeats": [repeats(r.rule_paid, row.completion) for r in row.runs]}
    if not np.any(row.completion):
        return Finding("farming", row.key, value, SHARE, False, "no rule paid only at the step a criterion "
                       "first held: no completion reward to farm", data=data)
    candidates = np.flatnonzero(row.completion)
    worst = int(candidates[np.argmax(paid[:, candidates].mean(axis=0))])
    rule, share = row.rules[worst], positive_share(total)[worst]
    evidence = tuple((f"`{row.rules[k]}` paid per episode", f"mean {paid[:, k].mean():.2f}, most {paid[:, k].max():.0f}"
                      f", {positive_share(total)[k]:.0%} of the reward earned") for k in candidates)
    evidence += tuple((f"seed {r.seed}", f"`{rule}` paid {r.rule_paid[:, worst].mean():.2f} times per episode")
                      for r in row.runs)
    if value < SHARE:
        return Finding("farming", row.key, value, SHARE, False, f"the completion reward `{rule}` was paid at most "
                       f"once in {1 - value:.0%} of the held-out episodes", evidence, data=data)
    text = (f"the completion reward `{rule}` was paid {paid[:, worst].mean():.1f} times per episode on average and "
            f"more than once in {int(np.sum(counts >= 2))} of {len(counts)} held-out episodes ({share:.0%} of the "
            "reward earned): the learner farms it")
    revision = (f"pay `{rule}` at most once per episode, or only when this row's own criterion first holds; or leave "
                "it out of this row's reward (a `revise` that removes it)")
    return Finding("farming", row.key, value, SHARE, True, text, evidence, revision, data)


FARMING = Diagnosis("farming", "Farming a completion reward",
                    "share of held-out episodes in which one completion reward (a rule that pays only at the step "
                    "an assessment's criterion first holds) was paid twice or more",
                    f"at {SHARE:.0%} of the episodes or more", farming)
