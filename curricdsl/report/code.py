"""The compiled reward code, regenerated as text from the stored curriculum (nothing imported, nothing run)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Compiled:
    code: str | None  # the generated module, or None
    error: str  # why there is no code
    rules: dict[str, list]  # instruction -> its RuleIR records (index, label, line, text)


def regenerate(source: str | None, path: str) -> Compiled:
    if source is None:
        return Compiled(None, "the evaluation directory has no curriculum.curric", {})
    from curricdsl.compiler.api import generate
    from curricdsl.errors import CurricError

    try:
        g = generate(source.encode("utf-8"), path)
    except CurricError as err:
        return Compiled(None, f"the stored curriculum no longer compiles: {err.message.splitlines()[0]}", {})
    except Exception as err:  # a compiler that changed since: the report still shows everything else
        return Compiled(None, f"the code could not be regenerated: {type(err).__name__}: {err}", {})
    return Compiled(g.code, "", {ins.name: list(ins.rules) for ins in g.plan.instructions})


def function(code: str | None, name: str) -> str | None:
    """The source of top-level function `name` with its decorators, or None."""
    if not code:
        return None
    lines = code.splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith(f"def {name}(")), None)
    if start is None:
        return None
    first = start
    while first > 0 and lines[first - 1].startswith("@"):
        first -= 1
    while first > 0 and lines[first - 1].startswith("#"):
        first -= 1
    end = start + 1
    while end < len(lines) and (not lines[end] or lines[end][0] in " \t)"):
        end += 1
    return "\n".join(lines[first:end]).rstrip() + "\n"


def reward_function(code: str | None, instruction: str) -> str | None:
    from curricdsl.compiler.emit import ident

    try:
        return function(code, ident(instruction, "reward_"))
    except Exception:  # an instruction name the emitter refuses: no code to show
        return None
