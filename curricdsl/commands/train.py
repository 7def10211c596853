"""`curricc train`: evolve SPANN-R networks for one skill of a curriculum, run by run, resumably."""

from __future__ import annotations

import sys
from pathlib import Path

from curricdsl.commands.options import DIR, FILE, add_command
from curricdsl.errors import EXIT_INTERRUPTED, UsageError
from curricdsl.interrupts import interrupted, noting_interrupts

HELP = "train one skill of a curriculum with its instruction (SPANN-R)"


def add_parser(sub) -> None:
    p = add_command(
        sub, "train", HELP,
        "Evolve networks for one skill with its instruction on its assessment, as the formative "
        "plan says; strategy values come from the curriculum, flags override them. Each run keeps a run store "
        "(docs/runs.md) under --out and can be resumed after an interruption.",
    )
    p.add_argument("file", metavar=FILE, help="the .curric file")
    p.add_argument("--skill", help="the skill to train (as named in the formative plan)")
    p.add_argument("--instruction", help="the instruction (or revision) to train it with (default: the plan's first)")
    p.add_argument("--line", help="the formative line to train, by its name (`as NAME`, else its instruction's; "
                   "default: the plan's first line of the skill)")
    p.add_argument("--runs", type=int, help="independent runs, seeds seed, seed+1, ... (default: the strategy's)")
    p.add_argument("--seed", type=int, help="seed of the first run (default: the strategy's, else 0)")
    p.add_argument("--generations", type=int, help="generations per run")
    p.add_argument("--population", type=int, help="networks per generation")
    p.add_argument("--episodes", type=int, help="training episodes per network")
    p.add_argument("--out", default="curricc-runs", metavar=DIR, help="directory of the run stores (default ./curricc-runs)")
    p.add_argument("--resume", action="store_true", help="continue interrupted runs; finished runs are kept")
    p.set_defaults(run=run)


def run(args) -> int:
    from curricdsl.commands.options import check_runs
    from curricdsl.commands.paths import curriculum_file, output_directory

    source = curriculum_file(args.file)
    output_directory(args.out, hint="choose another --out")
    from curricdsl.compiler import build
    from curricdsl.learn.curriculum import formative_line, problem, strategy_settings

    compiled = build(source)
    line = _line(compiled, args, formative_line)
    skill, instruction, assessment = line.skill, line.instruction, line.assessment
    base = _settings(strategy_settings, compiled, args, dict(line.settings))
    runs = check_runs(args.runs) if args.runs is not None else int(compiled.strategy.get("runs", 1))
    _check_last_seed(base.seed, runs, args)  # --seed with the strategy's runs too: before run 1 trains
    from curricdsl.evaluate.inputs import check_inputs
    from curricdsl.evaluate.passed_at_start import check_not_passed_at_start

    check_inputs(compiled, [assessment], base.seed, source)
    for warning in check_not_passed_at_start(compiled, [assessment], base.seed, source):
        print(warning, file=sys.stderr)
    prob = problem(compiled, skill, instruction, assessment)
    out = Path(args.out) / compiled.curriculum.name / f"{skill}-{instruction}"
    with noting_interrupts():
        return _train_runs(prob, base, runs, out, args)


def _check_last_seed(seed: int, runs: int, args) -> None:
    """Runs whose last seed the learner cannot take, refused in the terms of the flags that asked for them (the
    strategy's own seed and runs are the checker's: E060)."""
    from curricdsl.schema import last_seed_beyond

    problem = last_seed_beyond(seed, runs)
    if problem:
        given = " ".join(f"--{flag} {getattr(args, flag)}" for flag in ("seed", "runs")
                         if getattr(args, flag) is not None)
        raise UsageError(f"{given or 'the strategy'}: {problem}",
                         hint="ask for fewer --runs, or a lower --seed (else the strategy's `seed`)")


def _train_runs(prob, base, runs: int, out: Path, args) -> int:
    """Train the runs one after another; the exit status (EXIT_INTERRUPTED at a Ctrl-C, with the checkpoint
    kept and how to resume said). Each run is trained holding its directory's lock (curricdsl/locks.py): two
    commands that resumed one run at once appended both to its history."""
    from curricdsl import locks

    for r in range(runs):
        # validated, not copied: seed + r must stay within the learner's seed range
        settings = type(base).model_validate(base.model_dump() | {"seed": base.seed + r})
        run_dir = out / f"seed-{settings.seed}"
        with locks.writing(run_dir, "curricc train", hint="wait for it to end (then --resume goes on from "
                           "where it stopped, or finds the run finished), or train into another --out"):
            stopped = _train_run(prob, settings, run_dir, args, r, runs)
        if stopped:
            return EXIT_INTERRUPTED
    return 0


def _train_run(prob, settings, run_dir: Path, args, r: int, runs: int) -> bool:
    """Train run r (or find it finished); whether a Ctrl-C stopped it."""
    from curricdsl.learn.loop import held_out, train
    from curricdsl.learn.runstore import RunStore

    store = RunStore(run_dir)
    changed = store.differences(prob.source_hash, settings.model_dump())
    if changed:
        raise UsageError(f"{run_dir} holds a run of another version: {', '.join(changed)} changed",
                         hint="choose another --out, or delete that directory to train afresh")
    if store.exists() and "held_out" in store.read_json("run.json"):
        print(f"run {r + 1}/{runs} (seed {settings.seed}) already finished in {run_dir}")
        return False
    if store.exists() and not args.resume:
        raise UsageError(f"{run_dir} holds an unfinished run", hint="pass --resume to continue it, or "
                         "choose another --out")
    store.committed()  # a run store that lost its checkpoint or run.json is refused, never overwritten
    try:  # the held-out evaluation too: a run is finished once its report is written
        result = _train_with_progress(train, prob, settings, run_dir, args, r, runs)
        report = held_out(prob, result.best, settings.seed)
        store.write_json("run.json", store.read_json("run.json") | {"held_out": report})
    except Exception as err:
        if not interrupted():
            from curricdsl.files import with_file

            raise with_file(err, run_dir)
        stopped = True  # a Ctrl-C that numba's dispatch turned into another error
    except KeyboardInterrupt:
        stopped = True
    else:
        stopped = False
    if stopped:
        done = store.read_json("run.json").get("generations_done", 0) if store.exists() else 0
        print(f"\ninterrupted: run {r + 1}/{runs} stopped after {done} generations; its checkpoint is in "
              f"{run_dir}; continue with the same command and --resume", file=sys.stderr)
        return True
    verdict = "passed" if report["success"] else "failed"
    print(f"run {r + 1}/{runs} (seed {settings.seed}): best fitness {result.best_fitness:.4g}, held-out "
          f"pass rate {report['pass_rate']:.2f} ({verdict}, needs {report['required_pass_rate']:.2f}) -> {run_dir}")
    return False


def _agrees(line, args) -> None:
    """--skill and --instruction beside --line must name that line's own: a flag silently ignored trains
    something else than the user asked for."""
    if args.skill is not None and line.skill != args.skill and not line.skill.endswith("." + args.skill):
        raise UsageError(f"--line {line.name} trains skill {line.skill!r}, not --skill {args.skill}",
                         hint="give --line alone, or --skill (with --instruction) alone")
    if args.instruction is not None and line.instruction != args.instruction:
        raise UsageError(f"--line {line.name} trains with instruction {line.instruction!r}, not --instruction "
                         f"{args.instruction}", hint="give --line alone, or --skill with --instruction")


def _line(compiled, args, formative_line):
    """The formative line to train: named by --line, else the first line of --skill (with --instruction). A
    stage of a chain or a line on hand-over starts needs other lines' runs first, which `curricc evaluate`
    trains in order; this command trains lines that start from random networks."""
    lines = compiled.formative_lines
    if args.line is None and args.skill is None and args.instruction is None:
        raise UsageError("say what to train: --skill SKILL (its first line) or --line NAME")
    if args.line is None and args.skill is None:  # --instruction alone: its first line, as curricdsl.gym.make
        args.skill = _skill_taught_with(compiled, lines, args.instruction, args.file)
    if args.line is not None:
        found = [x for x in lines if x.name == args.line]
        if not found:
            raise UsageError(f"the formative plan has no line named {args.line!r}",
                             hint=f"its lines: {', '.join(x.name for x in lines) or '(none)'}")
        line = found[0]
        _agrees(line, args)
    else:
        wanted = formative_line(compiled, args.skill, args.instruction)
        line = next(x for x in lines if (x.skill, x.instruction, x.assessment) == tuple(wanted))
    needs = compiled.needs.get(line.name, ())
    if needs:
        why = f"continues line {line.after!r}" if line.after else \
            f"starts where the hierarchy hands over (assessment {line.assessment!r})"
        raise UsageError(f"line {line.name!r} {why}, so it needs the runs of {', '.join(needs)} first",
                         hint=f"train the chain with `curricc evaluate {args.file}` (add --formative to "
                              "skip the summative), which trains each line after those it needs")
    return line


def _skill_taught_with(compiled, lines, instruction: str, file: str) -> str:
    """The skill of the first formative line that trains with `instruction` (--instruction without --skill)."""
    found = [x for x in lines if x.instruction == instruction]
    if found:
        return found[0].skill
    summative = compiled.summative
    if summative is not None and instruction in (summative.baseline, *(summative.concurrent or ())):
        raise UsageError(f"--instruction {instruction}: it is the summative's, which `curricc evaluate` trains",
                         hint=f"train it with `curricc evaluate {file} --summative`; `train` trains formative lines")
    raise UsageError(f"no formative line trains with instruction {instruction!r}",
                     hint=f"instructions of its lines: {', '.join(dict.fromkeys(x.instruction for x in lines))}")


def _settings(strategy_settings, compiled, args, line):
    from pydantic import ValidationError

    try:
        return strategy_settings(compiled, line, generations=args.generations, population=args.population,
                                 episodes=args.episodes, seed=args.seed)
    except ValidationError as err:
        raise _setting_error(err.errors()[0], args) from None


_FLAGS = ("generations", "population", "episodes", "seed")


def _setting_error(first: dict, args) -> UsageError:
    """A refused setting in the user's terms: the flag that gave it, the bound it breaks, what to change."""
    from curricdsl.commands.options import must_be

    field = ".".join(str(x) for x in first["loc"]) or "strategy"
    why = must_be(first)
    given = {f for f in _FLAGS if getattr(args, f, None) is not None}
    if "parents" in why and "population" in why:
        hint = ("the strategy keeps `parents` survivors a generation: give a --population above them, or lower "
                "`parents` in the curriculum's strategy")
        where = "--population" if "population" in given else "the strategy"
        return UsageError(f"{where}: {why}", hint=hint)
    if field in given:
        return UsageError(f"--{field} {getattr(args, field)}: {why}")
    return UsageError(f"invalid strategy setting {field}: {why}", hint="change it in the curriculum's strategy")


def _train_with_progress(train, prob, settings, run_dir, args, r, runs):
    label = f"{prob.skill} with {prob.instruction}, run {r + 1}/{runs}"
    resume = args.resume
    if args.quiet:
        return train(prob, settings, out=run_dir, resume=resume)
    if not sys.stdout.isatty():
        def line(row):
            print(f"{label} gen {row['generation'] + 1}/{settings.generations}: fitness min "
                  f"{row['fitness_min']:.4g} mean {row['fitness_mean']:.4g} max {row['fitness_max']:.4g}, "
                  f"front {row['front_size']}, hidden {row['best_hidden']}, {row['seconds']:.2f}s", flush=True)
        return train(prob, settings, out=run_dir, resume=resume, on_generation=line)
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[info]}"),
               TimeRemainingColumn())
    with Progress(*columns) as bar:
        task = bar.add_task(label, total=settings.generations, info="")

        def tick(row):
            bar.update(task, completed=row["generation"] + 1,
                       info=f"max {row['fitness_max']:.4g} mean {row['fitness_mean']:.4g}")
        return train(prob, settings, out=run_dir, resume=resume, on_generation=tick)
