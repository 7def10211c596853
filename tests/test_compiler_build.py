"""build(): the interface the learner uses, the build directory, safety of generated code, IEEE numerics."""

from __future__ import annotations

import ast
import math
import re
from pathlib import Path

import numpy as np
import pytest

from curricdsl.compiler import CompileError, api, build, emit, explain_nonfinite, generate
from curricdsl.errors import UsageError, WorkError
from sim.starts import Clustered, Scattered, ShepherdAt, ShepherdInBox, ShepherdInDisc
from sim.vocabulary import BY_NAME, FRAME_SIZE, S_FN, S_FURTHEST_DIST, S_L

ROOT = Path(__file__).resolve().parent.parent
SHEPHERDING = ROOT / "curricula" / "shepherding.curric"

# Hostile but valid: keyword and dunder names, a title with quotes, a tab, a line separator and a form feed (a
# carriage return ends the line, as in any text: it cannot be in a title), a literal that overflows to inf, and
# rules that go non-finite.
ODD = """curriculum odd "say \\"hi\\"\t__import__('os').system('x')\u2028import os\x0c#"

goal:
    world strombom(N = 6, n = 3)

analysis:
    skill import measure furthest_dist

entry:
    sense shepherd - gcm, furthest_dist, bias
    act heading in [0, 2 * pi], speed in [0, 1]

assessment __import__:
    start sheep clustered in box(80, 80, 120, 100); shepherd in box(0, 0, 10, 10)
    steps 50
    pass when furthest_dist < f_N or 1e300 < t

strategy:
    learner spann_r population 12 generations 3
    episodes 2

instruction class teaches import:
    let lambda = t - t
    award 1
    spike: award 1 / lambda when furthest_dist > 1000 or t == 7
    root: punish sqrt(furthest_dist - 1000) when furthest_dist > 999
    award prev(lambda) + change(shepherd_speed)

formative:
    train import with class on __import__
"""


@pytest.fixture(scope="module")
def odd(tmp_path_factory):
    root = tmp_path_factory.mktemp("odd")
    path = root / "odd.curric"
    path.write_bytes(ODD.encode("utf-8"))
    import os

    old = os.environ.get("CURRICC_BUILD_DIR")
    os.environ["CURRICC_BUILD_DIR"] = str(root / "build")
    try:
        yield build(path)
    finally:
        if old is None:
            os.environ.pop("CURRICC_BUILD_DIR", None)
        else:
            os.environ["CURRICC_BUILD_DIR"] = old


@pytest.fixture(scope="module")
def shepherding():
    return build(SHEPHERDING)


def frame(**values) -> np.ndarray:
    f = np.zeros(FRAME_SIZE)
    f[S_L] = 150.0
    f[S_FN] = 2.0 * 6 ** (2 / 3)
    for name, value in values.items():
        slots = BY_NAME[name].slots
        f[slots[0] : slots[-1] + 1] = value
    return f


# ---------------------------------------------------------------- safety


ALLOWED_NAMES = {"math", "njit", "types", "OBSERVE_SIG", "PASSES_SIG", "REWARD_SIG", "SELECT_SIG", "TWO_PI",
                 "abs", "float", "prev", "cur", "frame", "obs", "out", "k", "x", "total", "a", "b", "v", "s", "n",
                 "d", "dx", "dy", "lo", "hi", "y", "ax", "ay", "big", "small", "r", "q", "theta", "SOURCE_SHA256", "N_OBS",
                 "select_hierarchy", "last", "choice", "learner_turn", "learner_cos", "learner_sin"}


def _names_are_safe(code: str) -> None:
    tree = ast.parse(code)
    imports = [n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))]
    assert [ast.unparse(n) for n in imports] == [
        "import math", "from numba import njit, types",
        "from sim.kernel_types import OBSERVE_SIG, PASSES_SIG, REWARD_SIG"]
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            assert node.id in ALLOWED_NAMES or re.fullmatch(r"(S_|v\d*_|_|cur_|prev_|frame_)[A-Za-z0-9_]+|reward_\w+", node.id), node.id
        if isinstance(node, ast.Attribute):
            assert ast.unparse(node.value) in ("math", "types"), ast.unparse(node)
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            assert re.fullmatch(r"[ -~]*", node.value) and "\\" not in node.value and "'" not in node.value.replace(
                "entry's", "").replace("instructions'", "").replace("skill's", ""), node.value
        if isinstance(node, ast.FunctionDef):
            assert re.fullmatch(r"(_|reward_|rules_|passes_|observe|select_|hands_over_)\w*", node.name), node.name


def test_hostile_names_and_text_never_become_code(odd):
    code = odd.module_path.read_text()
    _names_are_safe(code)
    assert code.splitlines()[4].startswith("# curriculum odd: ")
    assert "\r" not in code and "\u2028" not in code and "\x0c" not in code
    assert "def reward_class(prev, cur):" in code and "def passes___import__(frame):" in code
    assert "v_lambda = " in code
    header = code.splitlines()[4]
    assert "\\u2028import os" in header and "\"hi\" __import__" in header  # escaped, inside the comment
    assert "1e+300 < frame_t" in code  # a float literal, as repr writes it


def test_shipped_module_names_are_safe():
    for path in sorted((ROOT / "curricula").glob("*.curric")):
        _names_are_safe(generate(path.read_bytes(), f"curricula/{path.name}").code)


def test_hostile_path_stays_in_its_comment():
    code = generate(SHEPHERDING.read_bytes(), "x\nimport os\r\u2028.curric").code
    assert code.splitlines()[2] == "# source: x import os \\u2028.curric"
    _names_are_safe(code)


@pytest.mark.parametrize("name", ["cоllect", "a b", "x;import os", "", "1x", "é", "a" * 200, "a\n"])
def test_ident_refuses_anything_but_plain_names(name):
    with pytest.raises(CompileError):
        emit.ident(name, "reward_")


def test_ident_prefixes_keywords_and_dunders():
    assert emit.ident("import", "reward_") == "reward_import"
    assert emit.ident("__import__", "v_") == "v___import__"


def test_unicode_lookalike_is_a_syntax_error(tmp_path):
    text = SHEPHERDING.read_text().replace("instruction collect teaches", "instruction cоllect teaches")
    with pytest.raises(WorkError) as err:
        generate(text.encode(), "look.curric")
    assert "error[E0" in err.value.message


def test_comment_text_is_one_printable_line():
    hostile = "a\nb\rc\u2028d\x85e\x0cf\x00g\u00e9\U0001f600" + "x" * 300
    out = emit.comment_text(hostile)
    assert re.fullmatch(r"[ -~]*", out) and len(out) <= 160
    assert out.startswith("a b c\\u2028d\\x85e\\x0cf\\x00g\\xe9\\U0001f600")


def test_numbers_are_plain_literals():
    for value, text in [(1.0, "1.0"), (-0.0, "-0.0"), (1e-300, "1e-300"), (math.inf, "math.inf"),
                        (-math.inf, "-math.inf"), (math.nan, "math.nan")]:
        assert emit.number(value) == text


# ---------------------------------------------------------------- numerics


def test_nonfinite_rewards_follow_ieee_and_are_explained(odd):
    reward, rules = odd.reward("class"), odd.reward_rules("class")
    prev, cur = frame(t=4, furthest_dist=1500.0), frame(t=5, furthest_dist=1500.0)
    assert reward(prev, cur) == math.inf  # 1 / (t - t), no ZeroDivisionError
    out = np.zeros(4)
    rules(prev, cur, out)
    assert out[1] == math.inf and out[0] == 1.0
    message = explain_nonfinite(odd, "class", prev, cur)
    assert "`class`" in message and "rule 2 `spike`" in message and "line 25" in message and "inf" in message
    cur = frame(t=5, furthest_dist=999.5)  # sqrt of a negative: nan
    assert math.isnan(reward(prev, cur))
    assert "rule 3 `root`" in explain_nonfinite(odd, "class", prev, cur)
    assert "finite" in explain_nonfinite(odd, "class", prev, frame(t=5, furthest_dist=1.0))


def test_rollout_reports_the_nonfinite_step(odd):
    from sim.controllers import expert_params, observe_frame, strombom_policy
    from sim.rollout import rollout
    from sim.starts import draw_episodes

    spec = odd.assessment("__import__")
    batch = draw_episodes(odd.world, spec.sheep, spec.shepherd, [1], spec.steps)
    result = rollout(odd.world, batch, observe_frame, strombom_policy, expert_params(odd.world),
                     odd.reward("class"), odd.passes("__import__"), parallel=False, stop_on_pass=False,
                     record=True)
    assert result.nonfinite[0, 0] == 7 and result.steps[0, 0] == 7  # `spike` divides by zero at t == 7
    prev, cur = result.frames[0, 6], result.frames[0, 7]
    assert "rule 2 `spike` (line 25" in explain_nonfinite(odd, "class", prev, cur)


def test_prev_at_t0_is_the_current_value(odd):
    reward = odd.reward("class")
    cur = frame(t=0, shepherd_speed=0.7, furthest_dist=2.0)
    junk = frame(t=99, shepherd_speed=-5.0, furthest_dist=2.0)
    assert reward(junk, cur) == reward(cur, cur)
    later = frame(t=1, shepherd_speed=0.7, furthest_dist=2.0)
    assert reward(junk, later) != reward(later, later)


def test_prev_inside_prev_is_refused():
    text = SHEPHERDING.read_text().replace("let regroup = -change(furthest_dist)",
                                           "let regroup = -change(prev(furthest_dist))")
    # the checker refuses it first, with a code and the inner prev's position (the compiler's had no code)
    with pytest.raises(WorkError) as err:
        generate(text.encode(), "nested.curric")
    line = text.splitlines().index("    let regroup = -change(prev(furthest_dist))") + 1
    assert f"nested.curric:{line}:27: error[E036]" in err.value.message and "two steps back" in err.value.message


# ---------------------------------------------------------------- the interface


def test_interface_of_the_shipped_curriculum(shepherding):
    c = shepherding
    assert c.source_hash == __import__("hashlib").sha256(SHEPHERDING.read_bytes()).hexdigest()
    assert c.module.SOURCE_SHA256 == c.source_hash and c.module_path.exists()
    assert (c.world.N, c.world.n) == (20, 12) and c.n_obs == 9
    assert c.hierarchy_skills == ("collecting", "driving")
    assert c.formative[:2] == [("collecting", "collect", "collect_env"), ("driving", "drive", "drive_env")]
    assert c.summative.assessment == "shepherd_env" and c.summative.concurrent == ("collect_once", "drive_once")
    assert c.summative.baseline == "eq1" and c.summative.expert
    assert c.actions == {"heading": (0.0, 2 * math.pi), "speed": (0.0, 1.0)}
    s = c.strategy
    assert (s["population"], s["generations"], s["parents"], s["runs"], s["hidden"]) == (50, 250, 8, 10, 20)
    assert (s["episodes"], s["resample"], s["diversity"], s["seed"], s["nonfinite"]) == (8, "fixed", "both", 1,
                                                                                        "error")
    assert c.hidden_limit == 20
    a = c.assessment("collect_env")
    assert a.sheep == Scattered(box=(75, 75, 150, 150)) and a.shepherd == ShepherdAt(point=(0, 0))
    assert (a.steps, a.episodes, a.pass_rate) == (500, 20, 0.5)
    d = c.assessment("drive_env")
    assert d.sheep == Clustered(centre=(100, 100), radius=6) and d.shepherd == ShepherdInBox(box=(115, 115, 130, 130))
    assert [r.label for r in c.rules("collect")] == ["done", "heading", "approach", "disrupt", "arrive", "push",
                                                    "regroup", "pressure"]
    line = SHEPHERDING.read_text().splitlines()[c.rules("collect")[1].line - 1]
    assert "heading: award dtheta - aim" in line
    with pytest.raises(KeyError):
        c.reward("nope")


def test_observe_and_hierarchy(shepherding):
    c = shepherding
    f = frame(shepherd=(30.0, 60.0), gcm=(90.0, 30.0), furthest=(100.0, 20.0), goal=(0.0, 0.0),
              furthest_dist=40.0)
    obs = np.zeros(c.n_obs + 1)  # the inputs and the slot past them: the learner's frame
    c.observe(f, obs)
    # the entry senses in the frame of bearing(goal, gcm): the world's vectors turned by minus that angle
    theta = math.atan2(30.0, 90.0)
    turn = np.array([[math.cos(theta), math.sin(theta)], [-math.sin(theta), math.cos(theta)]])
    world = np.array([[-0.4, 0.2], [-70 / 150, 40 / 150], [0.2, 0.4], [0.6, 0.2]])
    np.testing.assert_allclose(obs, [*(world @ turn.T).ravel(), 1.0, theta], rtol=1e-12, atol=1e-15)
    h = np.zeros(c.n_obs + 2)
    c.observe_hierarchy(f, h)
    assert h[0] == 0.0 and np.array_equal(h[1:], obs)  # scattered: collecting
    f[S_FURTHEST_DIST] = 1.0
    c.observe_hierarchy(f, h)
    assert h[0] == 1.0  # collected: driving
    assert c.select_hierarchy(f) == 1


def test_passes_kernels(shepherding):
    p = shepherding.passes("shepherd_env")
    f = frame(gcm=(3.0, 4.0), goal=(0.0, 0.0), goal_radius=10.0, furthest_dist=1.0)
    assert p(f)
    f[S_FURTHEST_DIST] = 100.0
    assert not p(f)


# ---------------------------------------------------------------- the build directory


def test_generation_is_deterministic():
    data = SHEPHERDING.read_bytes()
    first, second = generate(data, "curricula/shepherding.curric"), generate(data, "curricula/shepherding.curric")
    assert first.code == second.code
    assert f"# source sha256: {first.source_hash}" in first.code
    assert "20" not in first.code.splitlines()[0]  # no timestamps


def test_a_shepherd_may_start_in_a_disc_around_the_flock(tmp_path, monkeypatch):
    monkeypatch.setenv("CURRICC_BUILD_DIR", str(tmp_path / "build"))
    text = SHEPHERDING.read_text().replace("shepherd in box(115, 115, 130, 130)", "shepherd in disc(100, 100, 35)")
    assert "disc(100, 100, 35)" in text
    path = tmp_path / "around.curric"
    path.write_text(text)
    assert build(path).assessment("drive_env").shepherd == ShepherdInDisc(centre=(100, 100), radius=35)


def test_builds_are_keyed_by_content(tmp_path, monkeypatch):
    monkeypatch.setenv("CURRICC_BUILD_DIR", str(tmp_path / "build"))
    text = (ROOT / "curricula" / "tutorial.curric").read_text()
    path = tmp_path / "t.curric"
    path.write_text(text)
    one = build(path)
    assert one.module_path.parent == tmp_path / "build" and build(path).module is one.module
    if one.summative is None:  # no summative: no hierarchy, no concurrent reward
        assert one.observe_hierarchy is None and one.hierarchy_skills == () and one.concurrent_reward is None
    stamp = one.module_path.stat().st_mtime_ns
    path.write_text(text.replace("steps 400", "steps 399") if "steps 400" in text else text + "\n# changed\n")
    two = build(path)
    assert two.module_path != one.module_path and two.source_hash != one.source_hash
    assert one.module_path.stat().st_mtime_ns == stamp  # the old build is left alone, not rewritten


def test_a_corrupt_build_file_is_rewritten(tmp_path):
    from curricdsl.compiler.build import module_name, write

    code = "X = 1\n"
    name = module_name("c", code)
    (tmp_path / f"{name}.py").write_text("X = 2\n")
    assert write(code, name, tmp_path).read_text() == code


def test_errors(tmp_path):
    with pytest.raises(UsageError):
        build(tmp_path / "missing.curric")
    bad = tmp_path / "bad.curric"
    bad.write_text(SHEPHERDING.read_text().replace("train driving with drive on drive_env",
                                                   "train driving with drove on drive_env"))
    with pytest.raises(WorkError) as err:
        build(bad)
    assert "error[E0" in err.value.message and "drove" in err.value.message and str(bad) in err.value.message


def test_reserved_instruction_name():
    text = SHEPHERDING.read_text().replace("instruction eq1 ", "instruction concurrent ").replace(
        "baseline eq1", "baseline concurrent")
    # the checker refuses it first, with its position (the compiler's own refusal had none)
    with pytest.raises(WorkError) as err:
        generate(text.encode(), "reserved.curric")
    line = text.splitlines().index(next(l for l in text.splitlines() if l.startswith("instruction concurrent"))) + 1
    assert f"reserved.curric:{line}:13: error[E024]" in str(err.value)


def test_defaults_when_the_curriculum_names_none():
    text = ODD.replace("    episodes 2\n", "")
    g = generate(text.encode(), "odd.curric")
    strategy = api.resolve_strategy(g.ctx)
    assert strategy["episodes"] == api.STRATEGY_DEFAULTS["episodes"] and strategy["population"] == 12
    spec = api.assessment_spec(g.ctx, g.curriculum.assessments[0])
    assert spec.episodes == api.DEFAULT_EPISODES and spec.pass_rate == api.DEFAULT_PASS_RATE
    assert spec.sheep == Clustered(centre=(100, 90), radius=10)  # clustered in a box: the largest disc inside


def test_exponential_inlining_is_refused_quickly():
    """The checker refuses it, at the rule, before the compiler would build anything."""
    defs = "def d0(x) = x + 1\n" + "".join(f"def d{k}(x) = d{k - 1}(x) * d{k - 1}(x)\n" for k in range(1, 24))
    text = ODD.replace("instruction class teaches import:\n",
                       defs + "\ninstruction class teaches import:\n    award d23(t)\n")
    with pytest.raises(WorkError) as err:
        generate(text.encode(), "big.curric")
    line = text.split("\n").index("    award d23(t)") + 1  # the title holds a CR and a U+2028: not line ends
    assert f"big.curric:{line}:11: error[E012]" in err.value.message and "grows past 200000 nodes" in err.value.message


def test_long_expressions_compile_fast_and_share_repeats():
    import time

    body = " + ".join(["dist(shepherd, gcm) * t"] * 190)
    text = ODD.replace("    award 1\n", f"    award {body}\n    award {body}\n", 1)
    t0 = time.perf_counter()
    code = generate(text.encode(), "long.curric").code
    assert time.perf_counter() - t0 < 5.0
    assert "    total += _e" in code  # the second, identical amount reuses the first


def test_signed_zeros_are_not_shared():
    from curricdsl.compiler import ir

    assert ir.Const(0.0) != ir.Const(-0.0) and hash(ir.Const(0.0)) != hash(ir.Const(-0.0))
    assert ir.Const(math.nan) == ir.Const(math.nan)


def test_explain_the_concurrent_sum(shepherding):
    prev = frame(t=3, shepherd=(10.0, 10.0))
    cur = frame(t=4, shepherd=(math.nan, 10.0))
    assert math.isnan(shepherding.concurrent_reward(prev, cur))
    text = explain_nonfinite(shepherding, "concurrent", prev, cur)
    assert text.startswith("concurrent collect_once + drive_once: instruction `collect_once`, rule 3 `approach`")
    assert "instruction `drive_once`" in text


def test_one_module_however_the_path_is_spelt(shepherding, monkeypatch):
    monkeypatch.chdir(ROOT / "curricula")
    again = build("./shepherding.curric")
    assert again.module_path == shepherding.module_path and again.module is shepherding.module
