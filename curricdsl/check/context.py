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
    lines: dict[str, A.Train] = field(default_factory=dict)  # formative line name -> its `train` line
    bodies: dict[str, tuple] = field(default_factory=dict)  # instruction or revision name -> its rules and lets
    teaches: dict[str, tuple[str, ...] | None] = field(default_factory=dict)  # instruction -> skill path
    refs: dict[int, tuple[str, ...]] = field(default_factory=dict)  # id(SkillRef) -> resolved skill path
    types: dict[int, str] = field(default_factory=dict)  # id(expression) -> "scalar" | "vector" | "boolean"
    potentials: dict[int, A.Call] = field(default_factory=dict)  # every `potential(...)` call the types pass met
    used: set[str] = field(default_factory=set)  # const and def names referenced anywhere
    static: dict[str, float] = field(default_factory=dict)  # values known before a run: consts, world params
    world: object | None = None  # the validated sim WorldSettings, when the goal's world is valid
    _by_last: tuple | None = field(default=None, repr=False)  # resolve_skill's index of skills by their name

    def report(self, diagnostic: Diagnostic) -> None:
        self.diagnostics.append(diagnostic)

    @contextlib.contextmanager
    def collecting(self, keep_types: bool = True):
        """Within the block, report() collects into the list it yields instead of the curriculum's. Without
        keep_types, the types found are dropped afterwards (a revision types the rules it shares with its base
        afresh, in its own lets)."""
        saved, found = (self.diagnostics, self.types), []
        self.diagnostics = found
        if not keep_types:
            self.types = ChainMap({}, saved[1])
        try:
            yield found
        finally:
            self.diagnostics, self.types = saved

    def resolve_skill(self, ref: A.SkillRef) -> tuple[tuple[str, ...] | None, list[tuple[str, ...]]]:
        """(the one skill path a reference names, or None; every candidate path) - suffix match on dotted paths."""
        if self._by_last is None or self._by_last[0] != len(self.skills):  # skills indexed by their name
            index: dict[str, list[tuple[str, ...]]] = {}
            for path in self.skills:
                index.setdefault(path[-1], []).append(path)
            self._by_last = (len(self.skills), index)
        n = len(ref.path)
        found = [path for path in self._by_last[1].get(ref.path[-1], ()) if path[-n:] == ref.path]
        return (found[0] if len(found) == 1 else None), found
