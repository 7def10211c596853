"""The checker's public surface: declared pass order, all problems collected, types for the compiler, load()."""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

from curricdsl.check import PASSES, analyse, check, load
from curricdsl.check.scope import BOOLEAN, SCALAR, VECTOR
from curricdsl.check.types import typeof
from curricdsl.check.scope import Scope
from curricdsl.syntax import parse
from curricdsl.syntax import ast as A

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = (ROOT / "curricula" / "tutorial.curric").read_text(encoding="utf-8")


def test_passes_are_functions_named_like_their_module_in_a_declared_order():
    names = [run.__name__ for run in PASSES]
    assert names[0] == "symbols" and names.index("names") < names.index("types") < names.index("usage")
    assert names.index("types") < names.index("inlining") and names.index("values") < names.index("strategy")
    for run in PASSES:
        assert run.__module__ == f"curricdsl.check.{run.__name__}"
        assert getattr(importlib.import_module(run.__module__), run.__name__) is run


@pytest.mark.parametrize("name", ["shepherding.curric", "tutorial.curric"])
def test_shipped_curricula_are_clean(name):
    curriculum, diagnostics = load(ROOT / "curricula" / name)
    assert curriculum is not None and diagnostics == []


def test_every_problem_is_collected_in_one_run_and_sorted():
    text = (TUTORIAL.replace("(gcm - goal) / L", "(gmc - goal) / L")
            .replace("population 20", "population 2")
            .replace("award approach\n", "award approach + gcm\n"))
    found = [(d.code, d.span.line) for d in check(parse(text, "t.curric"))]
    assert found == sorted(found, key=lambda x: x[1])
    assert {"E020", "E060", "E030"} <= {code for code, _ in found}


def test_types_of_every_checked_expression_are_recorded():
    ctx = analyse(parse(TUTORIAL))
    ins = ctx.curriculum.instructions[0]
    let, approach, deliver, done = ins.body
    assert ctx.types[id(let.value)] == SCALAR
    assert ctx.types[id(done.when)] == BOOLEAN
    senses = ctx.curriculum.entry.senses
    assert [ctx.types[id(s)] for s in senses] == [VECTOR, VECTOR, SCALAR]
    prev_shepherd = let.value.left.args[0]
    assert prev_shepherd.func == "prev" and ctx.types[id(prev_shepherd)] == VECTOR
    assert all(id(n) in ctx.types for n in A.Node.walk(deliver.amount))


def test_typeof_is_reusable_by_the_compiler():
    ctx = analyse(parse(TUTORIAL))
    expr = parse("curriculum x\nconst c = 1\ninstruction i teaches s:\n    award norm(gcm - goal) / 2\n") \
        .instructions[0].body[0].amount
    assert typeof(ctx, expr, Scope("a test")) == SCALAR
    assert typeof(ctx, expr.left.args[0], Scope("a test")) == VECTOR


def test_static_values_are_resolved_for_the_compiler():
    ctx = analyse(parse((ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8")))
    assert ctx.static["delta"] == pytest.approx(3 * 2.0)  # 3 * r_a with the default r_a
    assert ctx.static["dtheta"] == pytest.approx(3.141592653589793 / 8)
    assert ctx.world.N == 20 and ctx.world.n == 12


def test_revisions_get_their_derived_rules():
    ctx = analyse(parse((ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8")))
    drive = [r.label for r in ctx.bodies["drive"] if isinstance(r, A.Rule)]
    quiet = [r.label for r in ctx.bodies["drive_quiet"] if isinstance(r, A.Rule)]
    assert quiet == [label for label in drive if label != "disrupt"]
    literal = {r.label: r for r in ctx.bodies["collect_literal"] if isinstance(r, A.Rule)}
    assert literal["approach"].else_.amount.left.value == 2
    assert ctx.teaches["collect_literal"] == ("shepherding", "collecting")


def test_load_reports_syntax_errors_as_diagnostics(tmp_path):
    bad = tmp_path / "bad.curric"
    bad.write_text("curriculum x\ngoal\n", encoding="utf-8")
    curriculum, diagnostics = load(bad)
    assert curriculum is None and [d.code for d in diagnostics] == ["E002"]
    with pytest.raises(OSError):
        load(tmp_path / "missing.curric")
