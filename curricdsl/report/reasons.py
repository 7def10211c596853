"""Why each revision was made: the quoted line of its `revise` header, from the stored curriculum."""

from __future__ import annotations


def reasons_of(source: str | None) -> dict[str, str]:
    """Revision name -> its reason, as the curriculum gives it; {} when there is none or the curriculum no
    longer parses (the report then shows the revisions without it)."""
    if source is None:
        return {}
    from curricdsl.syntax import CurricSyntaxError, parse

    try:
        revisions = parse(source, "curriculum.curric").revisions
    except CurricSyntaxError:
        return {}
    return {r.name: r.title for r in revisions if r.title}
