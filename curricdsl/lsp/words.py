"""The words an editor offers and explains: the world's quantities, the built-ins, and each section's keywords."""

from __future__ import annotations

from curricdsl.prelude import BIAS, CONSTANTS, FUNCTIONS

# The statements each section's block may hold, in the order the language reference gives them.
SECTION_STATEMENTS: dict[str, tuple[str, ...]] = {
    "goal": ("world", "expert"),
    "analysis": ("skill", "measure"),
    "entry": ("sense", "frame", "act", "network"),
    "assessment": ("start", "steps", "pass when", "episodes", "pass rate"),
    "strategy": ("learner",),
    "instruction": ("let", "award", "punish", "once", "when", "else"),
    "formative": ("train",),
    "revise": ("add", "replace", "remove"),
    "summative": ("hierarchy", "hold", "concurrent", "baseline", "expert"),
}
# Top-level statements, in the order of the ten Dick-and-Carey steps.
SECTIONS = ("curriculum", "goal", "analysis", "entry", "objective", "assessment", "strategy", "const", "def",
            "instruction", "formative", "revise", "summative")
STEP_OF = {"goal": 1, "analysis": 2, "entry": 3, "objective": 4, "assessment": 5, "strategy": 6, "const": 7,
           "def": 7, "instruction": 7, "formative": 8, "revision": 9, "summative": 10}


def _signature(name: str) -> str:
    fn = FUNCTIONS[name]
    if fn.variadic:
        return f"{name}(scalar, scalar, ...) -> scalar"
    result = "the argument's type" if fn.result in ("any", "number") else fn.result
    if name == "potential":  # its discount may be left out
        return f"{name}(scalar[, gamma]) -> {result}"
    return f"{name}({', '.join(fn.params)}) -> {result}"


def world_names() -> dict[str, tuple[str, str]]:
    """name -> (kind, markdown) for every name the language and the world provide."""
    from sim.vocabulary import VOCABULARY

    names = {q.name: ("quantity", f"**{q.kind}** `{q.name}` (the world's vocabulary)\n\n{q.meaning}")
             for q in VOCABULARY}
    for name in sorted(FUNCTIONS):
        names[name] = ("builtin", f"**built-in** `{_signature(name)}`: {FUNCTIONS[name].meaning}")
    for name, value in CONSTANTS.items():
        names[name] = ("builtin", f"**constant** `{name}` = {value!r}")
    names[BIAS] = ("builtin", f"**`{BIAS}`**: the constant input 1 of the network (in `sense` only)")
    return names


def strategy_settings() -> tuple[str, ...]:
    """The setting names a strategy line may use."""
    from curricdsl.compiler.settings import STRATEGY_DEFAULTS

    return tuple(name for name in STRATEGY_DEFAULTS if name != "learner")
