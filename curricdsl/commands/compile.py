"""`curricc compile FILE [-o FILE] [--emit python|ir|ast|json]`: the generated kernels of a curriculum."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from curricdsl.commands.options import FILE, add_command, use_colour
from curricdsl.errors import EXIT_FAILURE, EXIT_OK, WorkError

HELP = "compile a curriculum to numba kernels and print (or write) the generated module"


def add_parser(sub) -> None:
    parser = add_command(
        sub, "compile", HELP,
        "Parse, check and compile a .curric file. Prints the generated Python module (or, with --emit, the "
        "typed IR, the AST as JSON, or a JSON summary of the kernels); exit 1 on curriculum errors (shown as "
        "`curricc check` shows them), 2 when the file cannot be read or the output cannot be written.")
    parser.add_argument("file", metavar=FILE, help="a .curric file")
    parser.add_argument("-o", "--output", metavar=FILE, default=None, help="write to this file instead of stdout (- is stdout)")
    parser.add_argument("--emit", choices=("python", "ir", "ast", "json"), default="python",
                        help="python: the generated module (default); ir: the typed IR of every kernel; "
                             "ast: the checked AST as JSON; json: a summary of kernels, rules and settings")
    parser.set_defaults(run=run)


def run(args) -> int:
    from curricdsl.commands.paths import output_file, read
    from curricdsl.compiler import api
    from curricdsl.diagnostics import render_all
    from curricdsl.files import write_atomic
    from curricdsl.syntax.decode import shown_text

    data = read(args.file)
    if args.output == "-":  # the usual spelling of stdout
        args.output = None
    if args.output is not None:
        output_file(args.output, inputs=(args.file,))
    try:
        g = api.generate(data, args.file)
    except WorkError as err:
        diagnostics = getattr(err, "diagnostics", None)
        if diagnostics is None:
            raise
        print(render_all(diagnostics, {args.file: shown_text(data)},
                         colour=use_colour(args, sys.stderr)),
              file=sys.stderr)
        count = len(diagnostics)
        print(f"{args.file}: {count} error{'s' * (count != 1)}; nothing compiled", file=sys.stderr)
        return EXIT_FAILURE
    text = {"python": lambda: g.code, "ir": lambda: _ir(g), "ast": lambda: _ast(g),
            "json": lambda: json.dumps(api.summary(g), indent=2, sort_keys=True) + "\n"}[args.emit]()
    if args.output is None:
        sys.stdout.write(text)
    else:
        write_atomic(Path(args.output), text)  # an OSError is a usage error (curricdsl.cli)
    return EXIT_OK


def _ir(g) -> str:
    from curricdsl.compiler import ir

    plan = g.plan
    lines = [f"; typed IR of {plan.name} (sha256 {plan.source_hash})", "observe"]
    lines += [f"  sense {ir.show(node)}    ; line {line}" for node, line, _ in plan.senses]
    if plan.frame is not None:
        lines.append(f"  frame {ir.show(plan.frame[0])}    ; line {plan.frame[1]}")
    for index, cond, skill in plan.hierarchy:
        lines.append(f"select {skill} = {index}" + (f" when {ir.show(cond)}" if cond is not None else ""))
    for ins in plan.instructions:
        lines += ir.show_instruction(ins)
    if plan.concurrent:
        lines.append("concurrent " + " + ".join(plan.concurrent))
    for name, test, line, _ in plan.assessments:
        lines.append(f"passes {name} = {ir.show(test)}    ; line {line}")
    return "\n".join(lines) + "\n"


def _ast(g) -> str:
    from curricdsl.syntax.ast import to_data

    return json.dumps(to_data(g.curriculum), indent=2) + "\n"
