"""The text of docs/vocabulary.md, generated from sim.vocabulary so the two never drift apart."""

from sim.settings import describe_fields
from sim.vocabulary import FRAME_SIZE, MEMORY_SLOTS, S_MEMORY, markdown_table

HEADER = """# The world's vocabulary

A curriculum talks about the shepherding world only through these names. After every step the world
writes a *feature frame*: a flat float64 vector of {size} slots holding each quantity below, then {memory}
slots of the episode's memory (from slot {first}: zero at the start, never written by the world, carried from
each frame to the next, so that a compiled rule can remember what happened earlier in the episode). The checker
validates a curriculum's names against this table, and the compiler turns each name into a read of its
slot(s), `cur[slot]` for the frame after the step and `prev[slot]` for the frame before it.

Types: a *vector* is a position (x, y) in field units; a *scalar* is a number; a *boolean* is stored as
0.0 / 1.0. Angles are radians. `heading(shepherd)` is the quantity `shepherd_heading`, the heading the
shepherd was commanded (its actual step carries noise of weight e).

Generated from `sim/vocabulary.py` (a test fails when this page is out of date; regenerate with
`CURRICDSL_REGEN=1 python -m pytest tests/test_docs_vocabulary.py`).

"""

SETTINGS = """

## World settings

The parameters of `strombom(...)` in a curriculum's goal section (`sim.settings.WorldSettings`), with their
defaults from Strömbom et al. 2014:

| name | default | meaning |
|---|---|---|
"""


def vocabulary_markdown() -> str:
    rows = "".join(f"| `{name}` | {default} | {desc} |\n" for name, default, desc in describe_fields())
    return HEADER.format(size=FRAME_SIZE, memory=MEMORY_SLOTS, first=S_MEMORY) + markdown_table() + SETTINGS + rows
