"""What an environment teaches: one skill's instruction (the reward) on an assessment (starts, steps, criterion)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from curricdsl.errors import UsageError


@dataclass(frozen=True)
class Task:
    """A compiled curriculum narrowed to one (skill, instruction, assessment) and its kernels.

    observe, reward, rules, passes: the generated kernels (sim.kernel_types signatures; rules writes each
    rule's contribution); spec: the assessment's starts, steps and pass rate; actions: the `act` ranges.
    """

    compiled: object
    skill: str
    instruction: str
    spec: object
    rule_names: tuple[str, ...]

    @property
    def observe(self):
        return self.compiled.observe

    @property
    def reward(self):
        return self.compiled.reward(self.instruction)

    @property
    def rules(self):
        return self.compiled.reward_rules(self.instruction)

    @property
    def passes(self):
        return self.compiled.passes(self.spec.name)

    @property
    def n_obs(self) -> int:
        return int(self.compiled.n_obs)

    @property
    def steps(self) -> int:
        return int(self.spec.steps)

    @property
    def world(self):
        return self.compiled.world

    def action_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) of [heading, speed], the entry's `act` ranges."""
        heading, speed = self.compiled.actions["heading"], self.compiled.actions["speed"]
        return np.array([heading[0], speed[0]]), np.array([heading[1], speed[1]])


def load_task(curriculum: str | Path, skill: str | None = None, instruction: str | None = None,
              assessment: str | None = None) -> Task:
    """Build the curriculum and pick its formative line: the first, the first that trains `skill` (with
    `instruction`), or the first that uses `instruction`; `assessment` overrides the line's."""
    from curricdsl.compiler import build
    from curricdsl.learn.curriculum import formative_line

    path = Path(curriculum)
    if not path.is_file():
        raise UsageError(f"{curriculum}: no such file" if not path.exists() else f"{curriculum}: is not a file")
    compiled = build(path)
    lines = [tuple(x) for x in compiled.formative]
    if skill is None and instruction is not None:
        named = [x for x in lines if x[1] == instruction]
        if not named:
            raise UsageError(f"the formative plan does not train with {instruction!r}",
                             hint=f"instructions it uses: {', '.join(sorted({x[1] for x in lines}))}")
        skill = named[0][0]
    if skill is None:
        if not lines:
            raise UsageError(f"{curriculum}: the formative plan trains nothing", hint="add a `train` line")
        skill = lines[0][0]
    skill, instruction, line_assessment = formative_line(compiled, skill, instruction)
    name = assessment or line_assessment
    if name not in compiled.assessments:
        raise UsageError(f"{curriculum} has no assessment {name!r}",
                         hint=f"assessments: {', '.join(compiled.assessments)}")
    names = tuple(r.label or f"rule {r.index}" for r in compiled.rules(instruction))
    return Task(compiled, skill, instruction, compiled.assessment(name), names)
