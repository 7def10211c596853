"""A hypothesis strategy of curricula for the contract test: every section a run needs, with consts, defs,
lets, rules, revisions, starts, strategies and world parameters drawn near and across the limits the checker
must enforce (nested prev through lets and defs, inlining that grows, literals beyond the float range, given
starts of the wrong count, parents equal to the population, seeds past the last run's, act ranges, ...).
Most draws are valid; the rest should be refused, each with a code and a position."""

from __future__ import annotations

from hypothesis import strategies as st

SCALARS = ["furthest_dist", "spread", "t", "T", "f_N", "r_a", "shepherd_speed", "nearest_sheep_dist", "L",
           "heading(shepherd)", "pi"]
VECTORS = ["shepherd", "gcm", "furthest", "collect_point", "drive_point", "goal"]
NUMBERS = ["0", "1", "2", "0.5", "3.25", "1e-3", "100", "1e300", "1e308", "1e309"]


def join(parts) -> str:
    return "\n".join(parts) + "\n"


class Expressions:
    """Draws expressions of one scope: the names (consts, lets, def parameters) and defs it may use."""

    def __init__(self, draw, scalars=(), defs=(), depth: int = 2):
        self.draw, self.scalars, self.defs, self.depth = draw, list(scalars), list(defs), depth

    def scalar(self, depth: int | None = None, in_prev: bool = False) -> str:
        d = self.depth if depth is None else depth
        draw = self.draw
        leaves = SCALARS + self.scalars + NUMBERS
        if d <= 0:
            return draw(st.sampled_from(leaves))
        kind = draw(st.sampled_from(["leaf", "leaf", "op", "op", "call", "vec", "prev", "def", "neg"]))
        if kind == "leaf":
            return draw(st.sampled_from(leaves))
        if kind == "op":
            op = draw(st.sampled_from(["+", "-", "*", "/", "**"]))
            return f"({self.scalar(d - 1, in_prev)} {op} {self.scalar(d - 1, in_prev)})"
        if kind == "neg":
            return f"-{self.scalar(d - 1, in_prev)}"
        if kind == "call":
            fn = draw(st.sampled_from(["abs", "sqrt", "exp", "log", "cos", "sin", "min", "max", "clip", "atan2",
                                       "angle"]))
            count = {"clip": 3, "atan2": 2, "angle": 2, "min": 2, "max": 3}.get(fn, 1)
            return f"{fn}({', '.join(self.scalar(d - 1, in_prev) for _ in range(count))})"
        if kind == "vec":
            fn = draw(st.sampled_from(["dist", "bearing", "norm"]))
            if fn == "norm":
                return f"norm({self.vector(d - 1, in_prev)})"
            return f"{fn}({self.vector(d - 1, in_prev)}, {self.vector(d - 1, in_prev)})"
        if kind == "prev":  # sometimes inside another prev: the checker must refuse that (E036)
            fn = draw(st.sampled_from(["prev", "change"]))
            return f"{fn}({self.scalar(d - 1, draw(st.booleans()) and in_prev)})"
        if self.defs:
            name, arity = draw(st.sampled_from(self.defs))
            return f"{name}({', '.join(self.scalar(d - 1, in_prev) for _ in range(arity))})"
        return draw(st.sampled_from(leaves))

    def vector(self, depth: int, in_prev: bool = False) -> str:
        draw = self.draw
        if depth <= 0:
            return draw(st.sampled_from(VECTORS))
        kind = draw(st.sampled_from(["leaf", "leaf", "pair", "sum", "scale", "unit", "prev"]))
        if kind == "pair":
            return f"({self.scalar(depth - 1, in_prev)}, {self.scalar(depth - 1, in_prev)})"
        if kind == "sum":
            return f"({self.vector(depth - 1, in_prev)} {draw(st.sampled_from(['+', '-']))} " \
                   f"{self.vector(depth - 1, in_prev)})"
        if kind == "scale":
            return f"({self.vector(depth - 1, in_prev)} * {self.scalar(depth - 1, in_prev)})"
        if kind == "unit":
            return f"unit({self.vector(depth - 1, in_prev)})"
        if kind == "prev":
            return f"prev({self.vector(depth - 1, in_prev)})"
        return draw(st.sampled_from(VECTORS))

    def boolean(self, depth: int = 1) -> str:
        draw = self.draw
        kind = draw(st.sampled_from(["cmp", "cmp", "force", "and", "not"]))
        if kind == "force" or depth <= 0:
            return draw(st.sampled_from(["force", "prev(force)"]))
        if kind == "and":
            return f"({self.boolean(depth - 1)} {draw(st.sampled_from(['and', 'or']))} {self.boolean(depth - 1)})"
        if kind == "not":
            return f"not {self.boolean(depth - 1)}"
        op = draw(st.sampled_from(["<", "<=", ">", ">=", "==", "!="]))
        return f"{self.scalar(1)} {op} {self.scalar(1)}"


MISTAKES = ("world", "consts", "defs", "act", "steps", "start", "rate", "strategy", "words", "rules", "nested",
            "edits", "chain", "handover", "memory", "shaping", "hold")


@st.composite
def curricula(draw, train_ready: bool = False) -> str:
    """A curriculum's text. Most draws are valid; a few deliberate mistakes (MISTAKES) are drawn on top, and
    the expressions themselves may overflow or nest prev. train_ready: few sheep and few steps, to train."""
    bad = draw(st.sets(st.sampled_from(MISTAKES), max_size=2)) if draw(st.booleans()) else set()
    pick = (lambda good, wrong, kind: draw(st.sampled_from(wrong if kind in bad else good)))  # noqa: E731

    sheep = draw(st.integers(1, 12)) if train_ready else draw(st.sampled_from([1, 2, 5, 12, 40]))
    sheep = pick([sheep], [0, 1001], "world")
    neighbours = pick([draw(st.integers(0, max(sheep - 1, 0)))], [sheep, sheep + 3], "world")
    out = ['curriculum generated "A drawn curriculum."', "", "goal:",
           f"    world strombom(N = {sheep}, n = {neighbours})", "    expert strombom", "",
           "analysis:", "    skill driving measure dist(gcm, goal)", "    skill collecting measure furthest_dist", ""]

    # consts: a chain, each from the ones before (world parameters too)
    consts = []
    for k in range(draw(st.integers(0, 3))):
        base = draw(st.sampled_from(NUMBERS[:7] + ["r_a", "N", "pi"] + consts))
        rest = pick(["", " * 2", " + 1", " / 4", " ** 2"], [" * 1e308", " / 0", " + 1e309", " + t"], "consts")
        out.append(f"const c{k} = {base}{rest}")
        consts.append(f"c{k}")
    # defs: each may call the ones before, read its arguments under prev, or double the one before
    defs = []
    for k in range(draw(st.integers(0, 3))):
        arity = draw(st.integers(1, 2))
        params = ["x", "y"][:arity]
        body = Expressions(draw, params + consts, defs, depth=2).scalar()
        if draw(st.integers(0, 3)) == 0:
            body = f"{params[0]} - prev({params[0]})"
        if "defs" in bad and defs:  # doubling: inlining grows exponentially along the chain
            name, a = defs[-1]
            body = f"{name}({', '.join(['x'] * a)}) * {name}({', '.join(['x'] * a)})"
        out.append(f"def f{k}({', '.join(params)}) = {body}")
        defs.append((f"f{k}", arity))
    if "defs" in bad:
        out += ["def g0(x) = x * x + 1"] + [f"def g{k}(x) = g{k - 1}(x) * g{k - 1}(x)" for k in range(1, 20)]
        defs.append(("g19", 1))
    out.append("")

    act = pick(["act heading in [0, 2 * pi], speed in [0, 1]", ""],
               ["act heading in [0, 1], speed in [0, 0.1]", "act heading in [0, 2 * pi]",
                "act heading in [0, 2 * pi], speed in [0, 1], speed in [0, 1]"], "act")
    out += ["entry:", "    sense (shepherd - gcm) / L, (gcm - goal) / L, bias"] + ([f"    {act}"] if act else [])
    out += ["    network hidden <= 6", "", 'objective driving: "The flock reaches the goal."',
            'objective collecting: "The flock is gathered."', ""]

    steps = draw(st.integers(2, 20)) if train_ready else draw(st.sampled_from([1, 5, 400]))
    steps = pick([steps], [0, 2_000_000, 10.5], "steps")
    start = pick(["scattered", "clustered", "given"], ["given_wrong"], "start")
    if start == "scattered":
        sheep_start = "sheep scattered in box(75, 75, 150, 150)"
    elif start == "clustered":
        sheep_start = "sheep clustered in disc(100, 100, 5)"
    else:
        count = sheep if start == "given" else sheep + draw(st.sampled_from([-1, 1]))
        points = ", ".join(f"({100 + k}, {100 + k % 3})" for k in range(max(count, 1)))
        sheep_start = f"sheep at [{points}]"
    shepherd = draw(st.sampled_from(["shepherd at (115, 115)", "shepherd in box(110, 110, 120, 120)",
                                     "shepherd in disc(100, 100, 30)"]))
    rate = pick(["0.5", "1", "0.25"], ["0", "1.5", "-1"], "rate")
    layouts = [f"    start {sheep_start}; {shepherd}"]  # more start lines: the layouts
    layouts += [f"    start sheep scattered in box({10 * k}, 75, {10 * k + 50}, 150); shepherd at ({k}, 0)"
                for k in range(draw(st.integers(0, 2)))]
    out += ["assessment drive_env:", *layouts, f"    steps {steps}",
            "    pass when dist(gcm, goal) <= goal_radius", f"    episodes {draw(st.integers(1, 3))}",
            f"    pass rate {rate}", ""]
    # hand-over starts: where the hierarchy, run from drive_env, first picks driving (or a mistake)
    skill, source, beside, on, again, chosen = pick(
        [("driving", "drive_env", False, "drive_env", False, "both")],
        [("collecting", "drive_handover", False, "drive_env", False, "both"),  # a cycle of sources
         ("driving", "drive_env", False, "drive_env", True, "both"),  # a hand-over from a hand-over to driving
         ("shepherding", "drive_env", False, "drive_env", False, "both"), ("driving", "no_env", False, "drive_env",
                                                                           False, "both"),
         ("driving", "drive_env", True, "drive_env", False, "both"),  # beside a layout
         ("driving", "drive_env", False, "drive_env, drive_handover", False, "both"),  # judged by the summative
         ("collecting", "drive_env", False, "drive_env", False, "both"),  # its starts may need its own networks
         ("collecting", "drive_env", False, "drive_env", False, "driving")], "handover")  # not a hierarchy skill
    out += ["assessment drive_handover:", f"    start at hand-over to {skill} from {source}",
            *([f"    start {sheep_start}; {shepherd}"] if beside else []), f"    steps {steps}",
            "    pass when dist(gcm, goal) <= goal_radius", ""]
    if again:
        out += ["assessment handover_again:", "    start at hand-over to driving from drive_handover", "    steps 5",
                "    pass when force", ""]

    population = pick([8, 4, 12], [2, 100_001], "strategy")
    parents = pick([3, 4, max(population - 1, 3)], [population, 2], "strategy")
    runs = pick([1, 2], [0, 1001], "strategy")
    seed = pick([0, 7, 2**31 - runs + 1], [2**31, 3_000_000_000, -1], "strategy")
    words = pick(["resample fixed", "resample fresh", "diversity dedupe", "repair random", "nonfinite worst"],
                 ["resample sometimes", "repair 2", "population many"], "words")
    out += ["strategy:", "    learner spann_r",
            f"    population {population} generations 2 parents {parents} runs {runs} seed {seed}",
            f"    hidden {pick([3, 6], [7, 0], 'strategy')} episodes 2 {words}", ""]

    # the instruction: lets and labelled rules over the names so far
    items, lets, labels = [], [], []
    for k in range(draw(st.integers(1, 5))):
        ex = Expressions(draw, consts + lets, defs, depth=draw(st.integers(1, 3)))
        if draw(st.integers(0, 2)) == 0:
            items.append(f"let v{k} = {ex.scalar()}")
            lets.append(f"v{k}")
            continue
        label = f"r{k}"
        labels.append(label)
        amount = ex.scalar()
        if draw(st.booleans()):
            items.append(f"{label}: award {amount} when {ex.boolean()} else punish {ex.scalar(1)}")
        else:
            items.append(f"{label}: {draw(st.sampled_from(['award', 'punish']))} {amount}")
    if "rules" in bad:
        items.append(draw(st.sampled_from(["award 1e309", "award 1 / 0", "award log(0) + t", "award gcm",
                                           "award sqrt(-1) * t", "award unknown_name"])))
    for k in range(draw(st.integers(0, 2))):  # rules hard to game: paid once, shaped by a potential
        ex = Expressions(draw, consts + lets, defs, depth=1)
        once = f"o{k}: {draw(st.sampled_from(['award', 'punish']))} once {ex.scalar()} when {ex.boolean()}"
        gamma = draw(st.sampled_from(["", ", 0.9", ", 1"]))
        shaped = f"p{k}: award potential({ex.scalar(in_prev=True)}{gamma})"
        items.append(draw(st.sampled_from([once, shaped, f"{once} else award once 1"])))
    if "memory" in bad:  # more once clauses than the frame remembers
        items += [f"m{k}: award once 1 when t == {k}" for k in range(16)]
    if "shaping" in bad:
        items.append(draw(st.sampled_from(["award potential(spread) when force", "award 2 * potential(spread)",
                                           "award once potential(spread)", "award potential(spread, 2)",
                                           "award potential(spread, t)", "award 1 when potential(spread) > 0",
                                           "award potential(prev(spread))"])))
    if "nested" in bad:
        inner = draw(st.sampled_from(lets + ["spread"]))
        items.append(draw(st.sampled_from([f"award prev(prev({inner}))", f"award prev(change({inner}))",
                                           "award change(heading(prev(shepherd)))"])))
    if not labels:
        items.append("r9: award 1")
        labels.append("r9")
    out += ['instruction drive teaches driving "Drawn rules.":'] + [f"    {item}" for item in items] + [""]

    # revisions: edits that keep, break or rename what the rules use
    trained = ["drive"]
    for k in range(draw(st.integers(0, 2))):
        base = draw(st.sampled_from(trained))
        keys = labels + lets + (["1", "2", "missing"] if "edits" in bad else [])
        edits = []
        for _ in range(draw(st.integers(1, 3))):
            verb = draw(st.sampled_from(["add", "replace", "remove"]))
            ex = Expressions(draw, consts + lets, defs, depth=1)
            options = [f"award {ex.scalar()}", f"let v{draw(st.integers(0, 9))} = {ex.scalar()}"]
            if "edits" in bad:
                options += [f"let {draw(st.sampled_from(lets or ['w']))} = {ex.vector(1)}",
                            f"{draw(st.sampled_from(labels))}: award 1"]
            item = draw(st.sampled_from(options))
            if verb == "add":
                edits.append(f"add {item}")
            elif verb == "replace":
                edits.append(f"replace {draw(st.sampled_from(keys))} with {item}")
            else:
                edits.append(f"remove {draw(st.sampled_from(keys))}")
        out += [f"revise {base} as rev{k}:"] + [f"    {e}" for e in edits] + [""]
        trained.append(f"rev{k}")
    out += ['instruction gather teaches collecting:', "    done: award once 1 when furthest_dist <= f_N",
            "    shape: award potential(-furthest_dist)", ""]
    # formative lines: named stages that continue earlier ones (revisions continuing the first line), and a
    # stage on the hand-over starts; or a mistake in the chain
    lines = ["    train collecting with gather on drive_env", "    train driving with drive on drive_env"]
    lines += [f"    train driving with {name} on drive_env as stage{k} after {'drive' if k == 1 else f'stage{k - 1}'}"
              + draw(st.sampled_from(["", " until 0.5", " generations 1"])) for k, name in enumerate(trained[1:], 1)]
    lines.append("    train driving with drive on drive_handover as from_handover after drive")
    lines += pick([[]], [["    train driving with drive on drive_env as looped after looped"],
                         ["    train driving with drive on drive_env as far after nowhere"],
                         ["    train driving with drive on drive_env as narrower after drive hidden 3"],
                         ["    train collecting with gather on drive_env as crossed after drive"],
                         ["    train driving with drive on drive_env"]], "chain")
    out += ["formative:", *lines, ""]
    holds = pick([[], ["    hold driving while furthest_dist <= 2 * f_N"]],
                 [["    hold collecting while force", "    hold collecting while spread > 1"],
                  ["    hold shepherding while force"]], "hold")
    on = pick([on], ["drive_env, drive_env"], "hold")
    selector = "collecting when furthest_dist > f_N else driving" if chosen == "both" else chosen
    out += [f"summative on {on}:", f"    hierarchy: {selector}", *holds, "    concurrent gather + drive", "    expert"]
    return join(out)
