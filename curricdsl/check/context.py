"""The state the checks share: symbol tables, the types found, the diagnostics collected so far."""

from __future__ import annotations

import contextlib
from collections import ChainMap
from dataclasses import dataclass, field

from curricdsl.diagnostics import Diagnostic
from curricdsl.syntax import ast as A


@dataclass
class Context:
    """One curriculum under check. Passes read and fill it in the order curricdsl.check.PASSES declares."""

    curriculum: A.Curriculum
    diagnostics: list[Diagnostic] = field(default_factory=list)
    skills: dict[tuple[str, ...], A.Skill] = field(default_factory=dict)  # full path -> skill
    parents: dict[tuple[str, ...], tuple[str, ...] | None] = field(default_factory=dict)
    consts: dict[str, A.Const] = field(default_factory=dict)
    defs: dict[str, A.Def] = field(default_factory=dict)
    instructions: dict[str, A.Instruction | A.Revision] = field(default_factory=dict)
    assessments: dict[str, A.Assessment] = field(default_factory=dict)
    bodies: dict[str, tuple] = field(default_factory=dict)  # instruction or revision name -> its rules and lets
    teaches: dict[str, tuple[str, ...] | None] = field(default_factory=dict)  # instruction -> skill path
    refs: dict[int, tuple[str, ...]] = field(default_factory=dict)  # id(SkillRef) -> resolved skill path
    types: dict[int, str] = field(default_factory=dict)  # id(expression) -> "scalar" | "vector" | "boolean"
    used: set[str] = field(default_factory=set)  # const and def names referenced anywhere
    static: dict[str, float] = field(default_factory=dict)  # values known before a run: consts, world params
    world: object | None = None  # the validated sim WorldSettings, when the goal's world is valid

    def report(self, diagnostic: Diagnostic) -> None:
        self.diagnostics.append(diagnostic)

    @contextlib.contextmanager
    def collecting(self, keep_types: bool = True):
        """Within the block, report() collects into the list it yields instead of the curriculum's; types found
        are kept afterwards only with keep_types (a revision types the rules it shares with its base afresh)."""
        saved, found = (self.diagnostics, self.types), []
        overlay: dict[int, str] = {}
        self.diagnostics, self.types = found, ChainMap(overlay, saved[1])
        try:
            yield found
        finally:
            self.diagnostics, self.types = saved
            if keep_types:
                self.types.update(overlay)

    def resolve_skill(self, ref: A.SkillRef) -> tuple[tuple[str, ...] | None, list[tuple[str, ...]]]:
        """(the one skill path a reference names, or None; every candidate path) - suffix match on dotted paths."""
        n = len(ref.path)
        found = [path for path in self.skills if path[-n:] == ref.path]
        return (found[0] if len(found) == 1 else None), found
