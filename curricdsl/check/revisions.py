"""Revisions: a revision is checked as the whole instruction its edits make, and what its edits break in the
rules it keeps from its base is reported at the revision.

The compiler lowers a revision's effective body (curricdsl.check.symbols resolves it: the base's rules and
lets with the edits applied), so a `remove` or `replace` of a let another rule still reads, or an `add` of a
label the base already uses, breaks the revision without touching its own lines. Each pass checks every
body through `each_body`; a problem found in a kept item that the base does not have is the revision's, and
it is reported at the edit that caused it (else at the revision's name), with a note at the kept item.
"""

from __future__ import annotations

from typing import Callable

from curricdsl.check.context import Context
from curricdsl.check.scope import item_expressions, walk_expr
from curricdsl.diagnostics import Diagnostic
from curricdsl.syntax import ast as A


def each_body(ctx: Context, check: Callable[[str, tuple], None]) -> None:
    """Run check(name, body) on every instruction's body and every revision's effective body."""
    found: dict[str, list[Diagnostic]] = {}
    for ins in ctx.curriculum.instructions:
        declared = ctx.instructions.get(ins.name) is ins  # else a second instruction of its name (E024)
        with ctx.collecting() as problems:
            check(ins.name, ctx.bodies[ins.name] if declared else ins.body)
        if declared:
            found[ins.name] = problems
        for d in problems:
            ctx.report(d)
    for name in ctx.bodies:  # revisions after the bases they derive from (symbols resolved them in that order)
        rev = ctx.instructions.get(name)
        if isinstance(rev, A.Revision):
            with ctx.collecting(keep_types=False) as found[name]:
                check(name, ctx.bodies[name])
            for d in _the_revisions(rev, ctx.bodies[name], found[name], found.get(rev.base, [])):
                ctx.report(d)
    for rev in ctx.curriculum.revisions:  # a revision of an unknown base: its own items, alone
        if rev.name not in ctx.bodies and ctx.instructions.get(rev.name) is rev:
            with ctx.collecting(keep_types=False) as own:
                check(rev.name, tuple(e.item for e in rev.edits if not isinstance(e, A.Remove)))
            for d in own:
                ctx.report(d)


def _the_revisions(rev: A.Revision, body: tuple, found: list[Diagnostic], in_base: list[Diagnostic]):
    """The problems of a revision's body: those on its own lines as they are; those on a kept item that the
    base does not have, moved to the edit that caused them."""
    base_keys = {_key(d) for d in in_base}
    own = {id(e.item) for e in rev.edits if not isinstance(e, A.Remove)}
    for d in found:
        item = _item_at(body, d.span)
        if item is None or id(item) in own:
            yield d
        elif _key(d) not in base_keys:
            yield _moved(d, rev, item)


def _key(d: Diagnostic) -> tuple:
    return (d.code, d.span)  # not the message: it may name the instruction being checked


def _item_at(body: tuple, span: A.Span):
    """The body item whose text holds the span (None: not in the body)."""
    for item in body:
        s = item.span
        if (s.file == span.file and (s.line, s.column) <= (span.line, span.column)
                and (span.end_line, span.end_column) <= (s.end_line, s.end_column)):
            return item
    return None


def _moved(d: Diagnostic, rev: A.Revision, item) -> Diagnostic:
    edit = _cause(rev, item)
    where = edit.span if edit is not None else rev.name_span
    what = "the let" if isinstance(item, A.Let) else "the rule"
    message = (f"revision `{rev.name}` breaks {what} it keeps from `{rev.base}` (line {item.span.line}): "
               f"{d.message}")
    hints = d.hints + (("this edit removes or replaces what it needs",) if edit is not None else ())
    return d.model_copy(update={"message": message, "span": where, "hints": hints,
                                "related": ((f"{what} as `{rev.base}` writes it", item.span),) + d.related})


def _cause(rev: A.Revision, item) -> A.Node | None:
    """The edit that most likely broke a kept item: the last one touching a name the item reads or its label."""
    names = {n.id for expr in item_expressions(item) for n in walk_expr(expr) if isinstance(n, A.Name)}
    names |= {item.label} if isinstance(item, A.Rule) and item.label else set()
    for edit in reversed(rev.edits):
        touched = {edit.key} if not isinstance(edit, A.Add) else set()
        new = getattr(edit, "item", None)
        if new is not None:
            touched |= {new.name} if isinstance(new, A.Let) else ({new.label} if new.label else set())
        if touched & names:
            return edit
    return None
