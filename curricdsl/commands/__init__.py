"""One module per `curricc` subcommand; each has `add_parser(subparsers)` and sets `run` on its parser."""
