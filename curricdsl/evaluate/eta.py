"""How long the training of an evaluation has left, for its progress lines.

A training run's work is generations x population x episodes x steps (its steps at most: an episode that passes
stops early), known for every job before any starts, the later waves' too. The estimate is the wall time so far
per unit of work finished, times the work left; runs kept or reused from earlier cost nothing and leave the
work left. Rough at first (the first runs finish while others are half done, so it starts high) and closer as
runs finish.
"""

from __future__ import annotations

import time


def job_units(compiled, job) -> float:
    """The work of a training job (0 for a summative comparison, which trains nothing)."""
    from curricdsl.evaluate.runs import job_settings

    if job.kind != "train" or job.row is None:
        return 0.0
    s = job_settings(compiled, job)
    return float(s.generations) * s.population * s.episodes * int(compiled.assessment(job.row.assessment).steps)


class Remaining:
    """The training work left of an evaluation's jobs, and the time it will take at the pace so far."""

    def __init__(self, units: dict[str, float], clock=time.monotonic):
        self.left = dict(units)  # by job name
        self.clock, self.started, self.done = clock, clock(), 0.0

    @classmethod
    def of(cls, compiled, jobs) -> "Remaining":
        return cls({job.name: job_units(compiled, job) for job in jobs})

    def finished(self, outcome: dict) -> None:
        """A job ended: trained (its work counts toward the pace), or kept or reused (it took no time)."""
        units = self.left.pop(outcome["job"], 0.0)
        if outcome["status"] not in ("skipped", "reused"):
            self.done += units

    def text(self) -> str:
        """'about 12 min of training left', or '' before the first trained run or after the last."""
        left = sum(self.left.values())
        if not self.done or not left:
            return ""
        seconds = (self.clock() - self.started) / self.done * left
        if seconds < 60:
            return "under a minute of training left"
        if seconds < 5400:
            return f"about {round(seconds / 60)} min of training left"
        return f"about {seconds / 3600:.1f} h of training left"
