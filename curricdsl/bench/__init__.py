"""Benchmarks behind `curricc bench NAME`: one module per benchmark, each printing figures and ratios.

Each module listed in BENCHES has `DESCRIPTION`, `add_arguments(parser)` and `run(args) -> dict`; `run`
returns the figures (printed as JSON with --json) and prints a readable table otherwise.
"""

BENCHES = ("sim", "pde", "train", "rollout", "parse", "reward", "compile", "gym", "report")
