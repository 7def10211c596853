"""Parsing: the shipped curricula, every construct, operator precedence, and the spans of nodes."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from curricdsl.syntax import ast as A
from curricdsl.syntax import parse
from curricdsl.syntax.ast import to_data
from curricdsl.syntax.parser import grammar_text, parser

ROOT = Path(__file__).resolve().parents[1]
SHEPHERDING = (ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8")


def expr_of(text: str):
    """The AST of one expression (as the value of a const)."""
    return parse(f"curriculum x\nconst c = {text}\n").consts[0].value


def shape(node):
    """An expression as nested tuples, spans aside: ('+', 1, ('*', 2, 3))."""
    if isinstance(node, A.Number):
        return node.value
    if isinstance(node, A.Name):
        return node.id
    if isinstance(node, (A.Binary, A.Compare, A.Logic)):
        return (node.op, shape(node.left), shape(node.right))
    if isinstance(node, A.Unary):
        return ("neg", shape(node.operand))
    if isinstance(node, A.Not):
        return ("not", shape(node.operand))
    if isinstance(node, A.Call):
        return (node.func, *[shape(a) for a in node.args])
    if isinstance(node, A.Vector):
        return ("vec", shape(node.x), shape(node.y))
    raise AssertionError(node)


def assert_span(node, line, column, end_line=None, end_column=None):
    assert (node.span.line, node.span.column) == (line, column), node.span
    if end_line is not None:
        assert (node.span.end_line, node.span.end_column) == (end_line, end_column), node.span


def test_the_parser_is_built_once_from_the_packaged_grammar():
    assert parser() is parser()
    assert "LALR" in grammar_text() and "// ====" in grammar_text()


def test_shepherding_has_all_ten_steps():
    c = parse(SHEPHERDING, "shepherding.curric")
    assert c.name == "shepherding" and c.title.startswith("Collect")
    assert c.goal.world.name == "strombom" and {p.name for p in c.goal.world.params} == {"N", "n"}
    assert c.goal.expert.name == "strombom"
    root = c.analysis.skills[0]
    assert root.name == "shepherding" and [s.name for s in root.subskills] == ["collecting", "driving"]
    assert all(leaf.measure is not None for s in root.subskills for leaf in s.subskills)
    assert len(c.entry.senses) == 5 and len(c.entry.frames) == 1 and [a.name for a in c.entry.actions] == ["heading", "speed"]
    assert [(x.name, x.value.value) for x in c.entry.limits] == [("hidden", 20.0)]
    assert len(c.objectives) == 6
    assert [a.name for a in c.assessments] == ["collect_env", "drive_env", "collect_layouts", "drive_around_env",
                                                  "drive_handover_env", "shepherd_env", "shepherd_far_env",
                                                  "shepherd_side_env"]
    s = {x.name: x.value for x in c.strategy.settings}
    assert c.strategy.learner == "spann_r"
    assert [s[k].value for k in ("population", "generations", "parents", "runs")] == [50, 250, 8, 10]
    assert {i.name for i in c.instructions} == {"collect", "drive", "eq1"}
    assert len(c.formative.trains) == 7 and len(c.revisions) == 4
    assert c.summative.assessment == "shepherd_env" and c.summative.concurrent.instructions == ("collect_once", "drive_once")
    assert c.summative.baseline.instruction == "eq1" and c.summative.expert.name == "strombom"
    assert [n.kind for n in c.body][:3] == ["goal", "analysis", "entry"]


def test_precedence_and_associativity():
    assert shape(expr_of("1 + 2 * 3")) == ("+", 1, ("*", 2, 3))
    assert shape(expr_of("1 - 2 - 3")) == ("-", ("-", 1, 2), 3)
    assert shape(expr_of("2 ** 3 ** 2")) == ("**", 2, ("**", 3, 2))
    assert shape(expr_of("-x ** 2")) == ("neg", ("**", "x", 2))
    assert shape(expr_of("a < b and not c or d")) == ("or", ("and", ("<", "a", "b"), ("not", "c")), "d")
    assert shape(expr_of("(1 + 2) * 3")) == ("*", ("+", 1, 2), 3)
    assert shape(expr_of("+x")) == "x"
    assert shape(expr_of("(1, -2)")) == ("vec", 1, ("neg", 2))
    assert shape(expr_of("prev(dist(shepherd, collect_point))")) == ("prev", ("dist", "shepherd", "collect_point"))


def test_comparisons_do_not_chain():
    from curricdsl.syntax import CurricSyntaxError

    with pytest.raises(CurricSyntaxError):
        expr_of("a < b < c")


def test_expression_spans():
    e = expr_of("dist(shepherd, gcm) + 1")
    assert_span(e, 2, 11, 2, 34)
    assert_span(e.left, 2, 11, 2, 30)
    assert_span(e.left.args[1], 2, 26, 2, 29)
    assert (e.left.func_span.column, e.left.func_span.end_column) == (11, 15)


RULES = """curriculum x
instruction i teaches a:
    let p = 1
    one: award p when p > 0 else punish 2 * p
    award p
        when p > 0
        else punish 2 * p
    punish 1 when force
        else award 1 when t > 1 else punish 3
    award 1
        when force
"""


def test_rules_one_line_and_continued_are_the_same():
    body = parse(RULES, "r.curric").instructions[0].body
    let, one, two, three, four = body
    assert isinstance(let, A.Let) and let.name == "p"
    assert one.label == "one" and two.label is None
    assert to_data(one.model_copy(update={"label": None})) == to_data(two)
    assert isinstance(three, A.Punish) and isinstance(three.else_, A.Award)
    assert isinstance(three.else_.else_, A.Punish) and three.else_.else_.amount.value == 3
    assert four.when is not None and four.else_ is None
    assert_span(one, 4, 5, 4, 46)
    assert_span(two, 5, 5)
    assert (two.span.end_line, two.when.span.line, two.else_.span.line) == (7, 6, 7)
    assert type(one).sign == 1 and A.Punish.sign == -1


def test_assessment_placements():
    c = parse("""curriculum x
assessment e:
    start sheep scattered in box(0, 0, 10, 10); shepherd at (1, 2)
    start sheep clustered in disc(5, 5, 2); shepherd in box(0, 0, 1, 1)
    start sheep at [(1, 1), (2, 2)]
    steps 10
    pass when force
    episodes 3
    pass rate 0.5
""")
    a = c.assessments[0]
    assert [(p.entity, p.how) for p in a.start] == [("sheep", "scattered"), ("shepherd", "at")]
    assert isinstance(a.start[0].region, A.Box) and a.start[1].points[0].y.value == 2
    assert a.repeated == () and len(a.starts) == 3  # several start lines are the layouts
    assert [p.how for p in a.starts[1].placements] == ["clustered", "inside"] and a.starts[2].hand_over is None
    assert a.order == ("start_stmt", "start_stmt", "start_stmt", "steps", "pass_when", "episodes", "pass_rate")
    assert a.steps.value == 10 and a.pass_rate.value == 0.5 and a.passes.id == "force"


def test_revision_and_summative():
    c = parse("""curriculum x
revise a as b "why":
    add award 1
    replace 2 with let q = 3
    replace heading with heading: punish 1
    remove q
summative on e:
    hierarchy: s1 when force else s2.x when t > 1 else s3
    concurrent i + j + k on f
    baseline z on g
    expert
""")
    r = c.revisions[0]
    assert (r.base, r.name, r.title) == ("a", "b", "why")
    assert [type(e).__name__ for e in r.edits] == ["Add", "Replace", "Replace", "Remove"]
    assert [getattr(e, "key", None) for e in r.edits] == [None, 2, "heading", "q"]
    assert r.edits[2].item.label == "heading"
    s = c.summative
    sel = s.hierarchy
    assert sel.skill.path == ("s1",) and sel.else_.skill.path == ("s2", "x") and sel.else_.else_.when is None
    assert s.concurrent.instructions == ("i", "j", "k") and s.concurrent.assessment == "f"
    assert (s.baseline.instruction, s.baseline.assessment) == ("z", "g") and s.expert.name is None


def test_switched_concurrent():
    text = """curriculum x
summative on e:
    concurrent i when furthest_dist > f_N else j when force else k on f
"""
    c = parse(text).summative.concurrent
    assert c.instructions == ("i", "j", "k") and c.assessment == "f"
    assert [type(cond).__name__ for cond in c.conditions] == ["Compare", "Name"]
    assert (c.span.line, c.span.column, c.span.end_column) == (3, 5, len(text.splitlines()[2]) + 1)
    assert [(n.column, n.end_column) for n in c.name_spans][-1] == (text.splitlines()[2].index(" k ") + 2,
                                                                   text.splitlines()[2].index(" k ") + 3)
    assert parse(text.replace("i when furthest_dist > f_N else j when force else k", "i + j")).summative \
        .concurrent.conditions == ()


def test_strategy_keeps_line_grouping():
    s = parse("curriculum x\nstrategy:\n    learner spann_r population 5\n    hidden 3 runs 2\n").strategy
    assert [x.name for x in s.settings] == ["population", "hidden", "runs"]
    assert s.lines == (-2, 2) and s.learner_span.line == 3


def test_nodes_are_frozen():
    c = parse(SHEPHERDING)
    with pytest.raises(ValidationError):
        c.name = "other"


def test_comments_blank_lines_crlf_and_no_final_newline():
    text = "curriculum x # c\r\n\r\n# a comment\r\nconst a = 1  # trailing\r\nconst b = 2"
    c = parse(text)
    assert [k.name for k in c.consts] == ["a", "b"]
    assert_span(c.consts[1], 5, 1)


def test_walk_visits_every_expression_node():
    c = parse(SHEPHERDING)
    names = {n.id for n in c.walk() if isinstance(n, A.Name)}
    assert {"shepherd", "collect_point", "furthest_dist", "goal_radius", "bias"} <= names


def _balanced(text: str) -> bool:
    depth = 0
    for ch in text:
        depth += ch in "(["
        depth -= ch in ")]"
        if depth < 0:
            return False
    return depth == 0


def test_expression_spans_cover_their_brackets():
    text = ("curriculum x\nconst a = (1 + 2) * (3)\nconst b = -(x) + (not (y)) ** ((2))\n"
            "const c = dist((1, 2), ((3), (4 + 5))) and (p or (q))\n"
            "assessment e:\n    start sheep in box(0, 0, (1), 2); shepherd at ((1), (2))\n")
    lines = text.splitlines()
    c = parse(text)
    nodes = [n for n in c.walk() if isinstance(n, tuple(A.EXPRESSIONS) + (A.Box, A.Point))]
    assert len(nodes) > 30
    for node in nodes:
        s = node.span
        assert s.line == s.end_line
        piece = lines[s.line - 1][s.column - 1:s.end_column - 1]
        assert _balanced(piece), (type(node).__name__, piece)
    assert lines[1][c.consts[0].value.span.column - 1:] == "(1 + 2) * (3)"


def test_spans_of_the_shipped_curriculum_are_balanced():
    lines = SHEPHERDING.splitlines()
    for node in parse(SHEPHERDING).walk():
        s = node.span
        if isinstance(node, A.EXPRESSIONS) and s.line == s.end_line:
            assert _balanced(lines[s.line - 1][s.column - 1:s.end_column - 1]), node


def test_statement_spans_cover_closing_brackets():
    text = "curriculum x\nconst k = (1 + 2)\ninstruction i teaches s:\n    award (k) when (force)  # c\n"
    c = parse(text)
    assert (c.consts[0].span.end_column, c.instructions[0].body[0].span.end_column) == (18, 27)
