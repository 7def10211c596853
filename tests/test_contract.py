"""The contract between the checker and what follows it: a curriculum `check` accepts compiles (and its module
is valid Python) and starts training through the path `curricc train` takes; a curriculum it refuses gets, for
every error, a code and a position. Curricula come from a hypothesis strategy (tests/contract.py) and from a
corpus of inputs that once broke the contract (tests/data/contract/, each naming the code it must get).

Budget: many curricula are checked and compiled to source (cheap); a few are built and trained (numba compiles
each new module in seconds)."""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings

from contract import curricula
from curricdsl.check import analyse
from curricdsl.check.inlining import MAX_NODES, instruction_sizes
from curricdsl.check.memory import once_slots
from curricdsl.compiler import ir
from curricdsl.compiler.api import generate
from curricdsl.span import source_lines
from curricdsl.syntax import CurricSyntaxError, parse

CORPUS = sorted((Path(__file__).parent / "data" / "contract").glob("*.curric"))
EXAMPLES = int(os.environ.get("CURRICDSL_CONTRACT_EXAMPLES", "150"))  # raise it for a longer fuzzing campaign
_EXPECT = re.compile(r"^# expect: (?P<codes>[EW]\d{3}(?: [EW]\d{3})*|accepted)$", re.M)


def outcome(text: str, path: str = "contract.curric"):
    """("accepted", generated module) or ("refused", errors): raising nothing else, whatever the text."""
    try:
        curriculum = parse(text, path)
    except CurricSyntaxError as exc:
        return "refused", _positioned(exc.diagnostics, text)
    ctx = analyse(curriculum)
    errors = [d for d in ctx.diagnostics if d.is_error]
    if errors:
        return "refused", _positioned(errors, text)
    g = generate(text.encode("utf-8"), path)  # must not raise: check said it compiles
    compile(g.code, "<generated>", "exec")
    _sizes_agree(ctx, g)
    return "accepted", g


def _positioned(errors, text: str):
    lines = len(source_lines(text))
    for d in errors:
        assert re.fullmatch(r"E0\d\d", d.code), d
        assert 1 <= d.span.line <= max(lines, 1) and d.span.column >= 1, d
        assert d.message and "internal error" not in d.message, d
    return errors


def _sizes_agree(ctx, g) -> None:
    """The lowerer's own count of the nodes it builds is the checker's (curricdsl.check.inlining)."""
    sizes, slots = instruction_sizes(ctx), once_slots(ctx)
    low = ir.Lowerer({name: ctx.static[name] for name in ctx.consts}, ctx.defs)
    for name, body in ctx.bodies.items():
        low.instruction(name, "instruction", body, lambda node: "",
                        {clause: slot for (owner, clause), slot in slots.items() if owner == name})
        assert MAX_NODES - low.budget == sizes[name], name


@settings(max_examples=EXAMPLES, derandomize=True, deadline=None, print_blob=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(curricula())
def test_what_check_accepts_compiles_and_what_it_refuses_is_placed(text):
    outcome(text)


@settings(max_examples=2, derandomize=True, deadline=None, print_blob=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                 HealthCheck.function_scoped_fixture, HealthCheck.filter_too_much])
@given(text=curricula(train_ready=True))
def test_what_check_accepts_starts_training(tmp_path, monkeypatch, text):
    """Built and trained for one generation by `curricc train` itself (in this process, so numba's compiled
    rollout is shared), with the curriculum's own strategy but for the number of generations."""
    kind, _ = outcome(text)
    assume(kind == "accepted")
    from curricdsl.cli import main

    here = tmp_path / hashlib.sha256(text.encode()).hexdigest()[:12]  # one directory per drawn curriculum
    here.mkdir()
    path = here / "drawn.curric"
    path.write_bytes(text.encode("utf-8"))
    monkeypatch.setenv("CURRICC_BUILD_DIR", str(here / "build"))
    monkeypatch.setenv("CURRICC_DEBUG", "1")  # an internal error raises here, with its traceback
    assert main(["train", str(path), "--skill", "driving", "--runs", "1", "--generations", "1", "--episodes", "1",
                 "--out", str(here / "runs")]) == 0


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_the_corpus_keeps_the_contract(path):
    text = path.read_bytes().decode("utf-8")  # not read_text: a lone CR reaches the parser, which ends the line
    kind, found = outcome(text, path.name)
    expected = _EXPECT.search(text)
    assert expected, f"{path.name} names no `# expect:` line"
    if expected["codes"] == "accepted":
        assert kind == "accepted", [f"{d.span}: {d.code} {d.message}" for d in found]
    else:
        assert kind == "refused" and set(expected["codes"].split()) <= {d.code for d in found}, found


def test_a_megabyte_expression_is_refused_at_its_place():
    """Refused as it is read, at the expression (not at the header after the checker's recursion failed);
    `curricc bench parse --scaling` measures how fast."""
    text = (Path(__file__).parents[1] / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
    big = text.replace("const bonus = 10", "const bonus = " + " + ".join(["1"] * 250_000))
    kind, errors = outcome(big)
    line = source_lines(big).index(next(x for x in source_lines(big) if x.startswith("const bonus"))) + 1
    assert kind == "refused" and [(d.code, d.span.line, d.span.column) for d in errors] == [("E012", line, 15)]
