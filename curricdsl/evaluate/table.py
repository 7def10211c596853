"""The results table on the terminal: the paper's Table 1 layout, one line per row."""

from __future__ import annotations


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
    for col in ("row", "assessment", "runs", "min", "mean ± sd", "max", "success", "held-out pass rates"):
        table.add_column(col, justify="left" if col in ("row", "assessment") else "right")
    for row in summary["rows"]:
        rates = " ".join(f"{v:.2f}" for v in row["pass_rates"].values()) or "-"
        table.add_row(row["label"], row["assessment"], f"{row['evaluated_runs']}/{row['runs']}",
                      *fmt_fitness(row["fitness"]), fmt_rate(row), rates)
    Console(width=None if __import__("sys").stdout.isatty() else 160).print(table)
