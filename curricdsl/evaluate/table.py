"""The results table on the terminal, one line per row: fitness over runs, the success rate, each run's pass rate."""

from __future__ import annotations

from curricdsl.evaluate.summary import pass_rates


def fmt_fitness(f: dict | None) -> tuple[str, str, str]:
    if not f:
        return "-", "-", "-"
    return f"{f['min']:.4g}", f"{f['mean']:.4g} ± {f['sd']:.3g}", f"{f['max']:.4g}"


def fmt_rate(row: dict) -> str:
    if row["success_rate"] is None:
        return "-"
    lo, hi = row["ci95"]
    return f"{100 * row['success_rate']:.0f}% [{100 * lo:.0f}, {100 * hi:.0f}]"


def print_summary(summary: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"{summary['curriculum']['name']}: success rate = runs whose best network passes the "
                  "assessment on held-out episodes (95% Wilson interval)")
    for col in ("row", "assessment", "runs", "min", "mean ± sd", "max", "success", "held-out pass rate by seed"):
        table.add_column(col, justify="left" if col in ("row", "assessment") else "right")
    for row in summary["rows"]:
        rates = ", ".join(f"{r['seed']}: {r['pass_rate']:.2f}" for r in pass_rates(row)) or "-"
        table.add_row(row["label"], row["assessment"], f"{row['evaluated_runs']}/{row['runs']}",
                      *fmt_fitness(row["fitness"]), fmt_rate(row), rates)
    Console(width=None if __import__("sys").stdout.isatty() else 160).print(table)
