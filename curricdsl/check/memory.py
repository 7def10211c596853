"""Memory: the slots of the frame (sim.vocabulary: S_MEMORY on, MEMORY_SLOTS of them, zero at an episode's
start, carried from each frame to the next) that compiled kernels use to remember what happened earlier in an
episode. Each `once` clause of every instruction and revision has a slot of its own - the concurrent reward
runs several instructions' rules together, so no two clauses share one - numbered in the order the compiler
emits the kernels; the last slot holds the hierarchy's previous choice (for its holds)."""

from __future__ import annotations

from typing import Iterator

from curricdsl.check.context import Context
from curricdsl.diagnostics import error
from curricdsl.syntax import ast as A
from sim.vocabulary import MEMORY_SLOTS, S_MEMORY

ONCE_SLOTS = MEMORY_SLOTS - 1  # the last one is the selector's
SELECTED = S_MEMORY + MEMORY_SLOTS - 1  # the hierarchy's previous choice + 1 (0: none yet)


def memory(ctx: Context) -> None:
    for k, (name, item, clause) in enumerate(once_clauses(ctx)):
        if k == ONCE_SLOTS:
            owner = ctx.instructions.get(name)
            own = not isinstance(owner, A.Revision) or any(getattr(e, "item", None) is item for e in owner.edits)
            ctx.report(error("E078", f"more than {ONCE_SLOTS} `once` clauses: the frame remembers {ONCE_SLOTS} "
                                     f"(this one, in `{name}`, is one too many)",
                             clause.span if own else owner.name_span,
                             "every instruction and revision has its own slots (a revision keeps its base's `once` "
                             "rules): pay fewer rules once, or remove revisions that are not trained"))
            return


def once_clauses(ctx: Context) -> Iterator[tuple[str, A.Rule, A.Rule]]:
    """(instruction or revision, rule item, clause) of every `once` clause, in the order of the kernels:
    instructions, then revisions, each body's rules in order, each rule's clauses down its else-chain."""
    c = ctx.curriculum
    names = [i.name for i in c.instructions] + [r.name for r in c.revisions]
    for name in dict.fromkeys(names):
        for item in ctx.bodies.get(name, ()):
            clause = item if isinstance(item, A.Rule) else None
            while clause is not None:
                if clause.once:
                    yield name, item, clause
                clause = clause.else_ if clause.when is not None else None


def once_slots(ctx: Context) -> dict[tuple[str, int], int]:
    """(instruction or revision, id(clause)) -> its frame slot."""
    return {(name, id(clause)): S_MEMORY + k for k, (name, _, clause) in enumerate(once_clauses(ctx))}
