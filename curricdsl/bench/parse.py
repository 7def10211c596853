"""`curricc bench parse`: parse and check time for the shipped curriculum and a generated 5,000-line one; with
--scaling, how parse + check, compile to source and fmt grow with the input (n and 4n: a ratio near 4 is
linear, near 16 quadratic)."""

from __future__ import annotations

import time
from pathlib import Path

from curricdsl.commands.counts import count

DESCRIPTION = "parse and check time: the shipped shepherding curriculum and a generated 5,000-line one"
TARGET_LARGE_S = 0.5  # issue 3: parse + check of the large curriculum


def add_arguments(parser) -> None:
    parser.add_argument("--lines", type=count(), default=5000, help="size of the generated curriculum (default 5000)")
    parser.add_argument("--repeat", type=count(), default=5, help="timed repetitions; the best is reported")
    parser.add_argument("--scaling", action="store_true",
                        help="also time n and 4n: a generated curriculum, chained revisions, trailing comments")


def shipped_text() -> str:
    path = Path(__file__).resolve().parents[2] / "curricula" / "shepherding.curric"
    return path.read_text(encoding="utf-8")


def generated_curriculum(lines: int = 5000) -> str:
    """A valid curriculum of about `lines` lines: the shipped one's header and shared sections, then as many
    skills, objectives, assessments, instructions (copies of Algorithm 1) and formative lines as it takes."""
    out = ['curriculum generated "A generated curriculum for the parse benchmark."', "", "goal:",
           "    world strombom(N = 20, n = 12)", "    expert strombom", "", "entry:",
           "    sense (shepherd - gcm) / L, (shepherd - furthest) / L, (gcm - goal) / L, bias",
           "    act heading in [0, 2 * pi], speed in [0, 1]", "    network hidden <= 20", "", "strategy:",
           "    learner spann_r population 50 generations 250 parents 8 runs 10", "    hidden 20 episodes 8", "",
           "const dtheta = pi / 8", "const delta = 3 * r_a", "const bonus = 20", "def C(t) = bonus * (T - t)", ""]
    per_skill = 26
    count = max(1, (lines - len(out) - 8) // per_skill)
    analysis, formative, body = ["analysis:"], ["formative:"], []
    for k in range(count):
        analysis.append(f"    skill s{k} measure dist(shepherd, collect_point) + {k}")
        formative.append(f"    train s{k} with i{k} on e{k}")
        body += [f'objective s{k}: "Skill {k}: moves to the collecting point without disrupting the flock."', "",
                 f"assessment e{k}:", f"    start sheep scattered in box(75, 75, 150, 150); shepherd at ({k % 50}, 0)",
                 "    steps 500", "    pass when furthest_dist <= f_N", "    episodes 20", "    pass rate 0.5", "",
                 f'instruction i{k} teaches s{k} "A copy of Algorithm 1.":',
                 "    done: award C(t) when furthest_dist <= f_N and prev(furthest_dist) > f_N",
                 "    let aim = angle(heading(shepherd), prev(bearing(shepherd, collect_point)))",
                 "    heading: award dtheta - aim when aim <= dtheta else punish aim",
                 "    let approach = dist(prev(shepherd), collect_point) - dist(shepherd, collect_point)",
                 "    approach: award approach when approach > 0 else punish -approach",
                 "    disrupt: punish 0.1 when dist(shepherd, collect_point) > delta and force",
                 "    arrive: award delta - dist(shepherd, collect_point) when dist(shepherd, collect_point) <= delta",
                 "    let push_angle = angle(bearing(shepherd, furthest), bearing(furthest, gcm))",
                 "    push: award dtheta - push_angle when push_angle <= dtheta else punish push_angle",
                 "    let regroup = -change(furthest_dist)",
                 "    regroup: award 2 * regroup when regroup > 0 else punish 2 * -regroup",
                 f"    pressure: award 0.5 when dist(shepherd, furthest) <= r_s + {k % 7}", ""]
    return "\n".join(out + analysis + [""] + body + formative) + "\n"


def revision_chain(count: int) -> str:
    """The tutorial with `count` revisions, each revising the one before."""
    base = Path(__file__).resolve().parents[2] / "curricula" / "tutorial.curric"
    edits = "".join(f"\nrevise {'drive' if k == 0 else f'r{k - 1}'} as r{k}:\n"
                    f"    replace 1 with approach: award approach * {k}\n" for k in range(count))
    return base.read_text(encoding="utf-8") + edits


def many_lets(count: int) -> str:
    """The tutorial with an instruction of `count` lets, each read by the rule after it and under prev."""
    base = (Path(__file__).resolve().parents[2] / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
    items = "".join(f"    let w{k} = dist(shepherd, gcm) + {k}\n    award change(w{k}) when w{k} > {k}\n"
                    for k in range(count))
    return base.replace("    done: award bonus * (T - t) when dist(gcm, goal) <= goal_radius\n", items)


def trailing_comments(count: int) -> str:
    """The tutorial with an instruction of `count` rules, each with a trailing comment."""
    base = (Path(__file__).resolve().parents[2] / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
    rules = "".join(f"    r{k}: award {k}  # comment {k}\n" for k in range(count))
    return base.replace("    done: award bonus * (T - t) when dist(gcm, goal) <= goal_radius\n", rules)


def _scaling(repeat: int) -> dict:
    """Seconds (CPU) at n and 4n for each kind of growth, and their ratio."""
    from curricdsl.check import check
    from curricdsl.compiler.api import generate
    from curricdsl.syntax import parse
    from curricdsl.syntax.formatter import format_source

    cases = {
        "parse + check, lines": (1250, generated_curriculum, lambda t: check(parse(t, "s.curric"))),
        "compile to source, chained revisions": (500, revision_chain,
                                                 lambda t: generate(t.encode("utf-8"), "s.curric")),
        "compile to source, lets of one instruction": (250, many_lets,
                                                       lambda t: generate(t.encode("utf-8"), "s.curric")),
        "fmt, trailing comments": (5000, trailing_comments, lambda t: format_source(t, "s.curric")),
    }
    out = {}
    for name, (n, make, work) in cases.items():
        small, large = make(n), make(4 * n)
        t_small = _time(lambda: work(small), repeat)[1]
        t_large = _time(lambda: work(large), repeat)[1]
        out[name] = {"n": n, "n_s": t_small, "4n_s": t_large, "ratio": t_large / t_small}
    return out


def _time(fn, repeat: int) -> tuple[float, float]:
    """(best wall-clock seconds, best CPU seconds) of `repeat` calls: the best is the least disturbed by other
    work on a shared machine."""
    wall, cpu = [], []
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return min(wall), min(cpu)


def _measure(text: str, repeat: int) -> dict:
    from curricdsl.check import check
    from curricdsl.syntax import parse

    curriculum = parse(text, "bench.curric")
    diagnostics = check(curriculum)
    parse_s, parse_cpu = _time(lambda: parse(text, "bench.curric"), repeat)
    check_s, check_cpu = _time(lambda: check(curriculum), repeat)
    return {"lines": text.count("\n"), "parse_s": parse_s, "check_s": check_s, "total_s": parse_s + check_s,
            "total_cpu_s": parse_cpu + check_cpu, "errors": sum(d.is_error for d in diagnostics),
            "lines_per_s": text.count("\n") / (parse_s + check_s)}


def run(args) -> dict:
    from curricdsl.syntax.parser import parser

    start = time.perf_counter()
    parser()
    build_s = time.perf_counter() - start
    shipped = _measure(shipped_text(), args.repeat)
    large = _measure(generated_curriculum(args.lines), args.repeat)
    figures = {"parser_build_s": build_s, "shipped": shipped, "large": large, "large_target_s": TARGET_LARGE_S,
               "large_within_target": large["total_s"] <= TARGET_LARGE_S}
    if not args.json:
        print(f"parser build (once per process): {build_s * 1000:8.1f} ms")
        print(f"{'curriculum':<22}{'lines':>7}{'parse ms':>11}{'check ms':>11}{'total ms':>11}{'cpu ms':>9}"
              f"{'lines/s':>10}")
        for name, f in (("shepherding.curric", shipped), ("generated", large)):
            print(f"{name:<22}{f['lines']:>7}{f['parse_s'] * 1e3:>11.1f}{f['check_s'] * 1e3:>11.1f}"
                  f"{f['total_s'] * 1e3:>11.1f}{f['total_cpu_s'] * 1e3:>9.1f}{f['lines_per_s']:>10.0f}")
        verdict = "within" if figures["large_within_target"] else "over"
        print(f"large curriculum: {large['total_s']:.3f} s, {verdict} the {TARGET_LARGE_S} s target")
    if getattr(args, "scaling", False):
        figures["scaling"] = _scaling(max(1, min(args.repeat, 3)))
        if not args.json:
            print(f"\n{'growth (CPU seconds)':<40}{'n':>7}{'at n':>9}{'at 4n':>9}{'ratio':>7}  (4 linear, 16 quadratic)")
            for name, f in figures["scaling"].items():
                print(f"{name:<40}{f['n']:>7}{f['n_s']:>9.3f}{f['4n_s']:>9.3f}{f['ratio']:>7.1f}")
    return figures
