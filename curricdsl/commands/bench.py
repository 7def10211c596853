"""`curricc bench NAME`: run one benchmark and print its figures (or JSON with --json)."""

from __future__ import annotations

import importlib
import json

from curricdsl.commands.options import add_command, add_shared_flags

HELP = "measure speed: figures and ratios, one benchmark at a time"


def add_parser(sub) -> None:
    from curricdsl.bench import BENCHES

    parser = add_command(sub, "bench", HELP, "Run one benchmark and print its figures and ratios.", shared=False)
    benches = parser.add_subparsers(dest="bench", metavar="NAME", required=True, parser_class=type(parser))
    for name in BENCHES:
        module = importlib.import_module(f"curricdsl.bench.{name}")
        p = benches.add_parser(name, help=module.DESCRIPTION, description=module.DESCRIPTION)
        p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
        module.add_arguments(p)
        add_shared_flags(p)
        p.set_defaults(run=lambda args, m=module: _run(m, args))


def _run(module, args) -> int:
    figures = module.run(args)
    if args.json:
        print(json.dumps(figures, indent=2, sort_keys=True))
    return 0
