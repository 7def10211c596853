"""The results table gives no spread for a row of one run: summary.json keeps sd 0 there, and "63.9 ± 0.0"
read as runs that agreed."""

from __future__ import annotations

from curricdsl.report.tables import results_cells


def _row(runs: int, sd: float) -> dict:
    return {"label": "driving (drive)", "assessment": "drive_env", "runs": runs, "evaluated_runs": runs,
            "fitness": {"min": 60.0, "mean": 63.9, "sd": sd, "max": 70.0}, "success_rate": 1.0,
            "successful_runs": runs, "ci95": (0.2, 1.0), "pass_rates": []}


def test_one_run_has_a_mean_and_no_spread():
    cells = results_cells(_row(1, 0.0))
    assert cells[4] == "63.9" and "±" not in cells[4]


def test_several_runs_keep_their_spread_even_when_it_is_zero():
    assert results_cells(_row(3, 2.5))[4] == "63.9 ± 2.5"
    assert results_cells(_row(2, 0.0))[4] == "63.9 ± 0.0"
