"""Figures of rows whose names are at the length limit (80 characters): the plots keep their width and every
title and legend stays on the figure; and the hand-over figure of a hierarchy that never hands over."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from curricdsl.report import diagnosis_figures as D
from curricdsl.report import figures as F

SKILL, INSTRUCTION = "s" * 79 + "k", "i" * 79 + "n"
LABELS = (f"{SKILL} ({INSTRUCTION})", f"{SKILL} (same, revises {INSTRUCTION})", f"{SKILL} (again, revises same)")


def rows() -> list[dict]:
    return [{"label": label, "kind": "formative", "success_rate": 0.5, "ci95": (0.1, 0.9),
             "fitness_values": [1.0, 2.0]} for label in LABELS]


def history() -> list[dict]:
    return [{"generation": g, "fitness_max": g + 1.0, "fitness_mean": g / 2, "fitness_min": 0.0, "best_train_pass_rate": 0.0}
            for g in range(3)]


def on_the_figure(fig, artist) -> bool:
    fig.canvas.draw()
    box, frame = artist.get_window_extent(), fig.bbox
    return box.x0 >= frame.x0 - 1 and box.x1 <= frame.x1 + 1


def test_a_long_name_is_elided_in_its_middle_and_labels_stay_apart():
    shown = [F.short(label) for label in LABELS]
    assert len(set(shown)) == len(LABELS)
    assert all(len(s) < 70 for s in shown)
    assert shown[2] == "ssssssssssss…ssssssssssk (again, revises same)"


def test_the_shipped_curriculums_labels_are_drawn_whole():
    summary = json.loads((Path(__file__).parent.parent / "docs" / "results" / "summary.json").read_text())
    for row in summary["rows"]:
        assert F.short(row["label"]) == row["label"]


def test_the_overview_keeps_its_plots_when_the_labels_are_long():
    fig = F.overview(rows())
    fig.canvas.draw()
    left, right = fig.axes
    assert left.get_position().width > 0.2 and right.get_position().width > 0.2
    assert all(on_the_figure(fig, tick) for tick in left.get_yticklabels())
    F.pyplot().close(fig)


def test_titles_and_legends_of_long_names_stay_on_the_figure():
    fig = F.fitness_curves(LABELS[0], [history()])
    assert on_the_figure(fig, fig.axes[0].title)
    F.pyplot().close(fig)
    fig = F.revision_curves(INSTRUCTION, [history()], "same", [history()])  # as sections.revisions calls it
    assert on_the_figure(fig, fig._suptitle) and all(on_the_figure(fig, ax.title) for ax in fig.axes)
    assert on_the_figure(fig, fig.axes[0].get_legend())
    F.pyplot().close(fig)


def hand_over_finding(relative, passed):
    return SimpleNamespace(row="summative/hierarchy", name="hand_over",
                           data={"relative": relative, "passed": passed, "skill": SKILL,
                                 "starts": [[27.0, 2.6], [33.0, 8.7], [40.5, 1.0]]})


def test_a_hierarchy_that_never_hands_over_shows_the_arrow_and_says_so():
    fig = D.figure("hand_over", [hand_over_finding([[], []], [[], []])], {"summative/hierarchy": LABELS[0]})
    ax = fig.axes[0]
    fig.canvas.draw()
    assert ax.get_xlim()[0] <= -25, "the arrow to the goal is outside the axes"
    assert "no episode handed over" in [t.get_text() for t in ax.texts]
    assert on_the_figure(fig, ax.get_legend()) and on_the_figure(fig, ax.title)
    F.pyplot().close(fig)


def test_a_hierarchy_that_hands_over_does_not_say_it_never_did():
    finding = hand_over_finding([np.array([[30.0, 1.0]]), np.array([[35.0, -2.0]])], [[True], [False]])
    fig = D.figure("hand_over", [finding], {"summative/hierarchy": "hierarchy (collecting, driving)"})
    assert "no episode handed over" not in [t.get_text() for t in fig.axes[0].texts]
    F.pyplot().close(fig)


@pytest.fixture(autouse=True)
def _agg():
    F.pyplot()
