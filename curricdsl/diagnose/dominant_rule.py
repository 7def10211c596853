"""One rule dominating the reward while the pass criterion stays false: the learner is paid for something the
assessment does not ask."""

from __future__ import annotations

import numpy as np

from curricdsl.diagnose.evidence import RowEvidence, positive_share
from curricdsl.diagnose.finding import Diagnosis, Finding

SHARE = 0.75  # of the reward earned in the episodes that did not pass (with two rules, one always has half)
FAILING = 0.5  # of the held-out episodes not passed, for the check to speak


def dominant_rule(row: RowEvidence) -> Finding | None:
    if not row.trained or not row.rules or not row.runs:
        return None
    failed = [r.rule_total[~r.passed.astype(bool)] for r in row.runs]
    failed_count = sum(len(f) for f in failed)
    episodes = sum(len(r.passed) for r in row.runs)
    share = positive_share(np.concatenate(failed)) if failed_count else np.zeros(len(row.rules))
    top = int(np.argmax(share)) if len(share) else 0
    value = float(share[top]) if len(share) else 0.0
    data = {"rules": row.rules, "share": share, "failed": failed_count, "episodes": episodes}
    order = np.argsort(-share)[:3]
    evidence = (("episodes not passed", f"{failed_count} of {episodes}"),) + tuple(
        (f"`{row.rules[k]}`", f"{share[k]:.0%} of the reward earned in them") for k in order if share[k] > 0)
    mostly_failing = failed_count >= FAILING * episodes
    if value < SHARE or not mostly_failing:
        why = "" if mostly_failing else ", and most episodes passed"
        return Finding("dominant_rule", row.key, value, SHARE, False, f"the largest share of the reward in "
                       f"episodes not passed is {value:.0%} (`{row.rules[top]}`){why}", evidence, data=data)
    text = (f"`{row.rules[top]}` earned {value:.0%} of the reward in the {failed_count} of {episodes} held-out "
            "episodes that did not pass: the reward pays mostly for something the criterion does not ask")
    revision = (f"weigh `{row.rules[top]}` down, or pay it only with progress towards the criterion; check that the "
                "reward's best policy passes the assessment")
    return Finding("dominant_rule", row.key, value, SHARE, True, text, evidence, revision, data)


DOMINANT_RULE = Diagnosis("dominant_rule", "One rule dominating the reward",
                          "the largest share one rule has of the reward earned (per episode, a rule's net positive "
                          "total) in the held-out episodes that did not pass",
                          f"at {SHARE:.0%} or more, when at least {FAILING:.0%} of the episodes did not pass",
                          dominant_rule)
