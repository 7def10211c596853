"""`curricc lsp`: the language server for editors, over stdio (needs the `lsp` extra)."""

from __future__ import annotations

from curricdsl.commands.options import add_command
from curricdsl.errors import UsageError

HELP = "language server for editors (LSP over stdio): diagnostics, hover, definitions, completion, formatting"


def add_parser(sub) -> None:
    p = add_command(sub, "lsp", HELP,
                    "Serve the Language Server Protocol on stdin and stdout for an editor: the checker's "
                    "diagnostics while typing, hover, go to definition, find references, completion, formatting "
                    "and the outline of the ten steps. Editors start it themselves (docs/editors.md).")
    p.set_defaults(run=run)


def run(args) -> int:
    try:
        from curricdsl.lsp.server import serve
    except ImportError as err:
        raise UsageError(f"the language server needs pygls ({err.name or err} is missing)",
                         hint="pip install 'curricdsl[lsp]'") from None
    serve()
    return 0
