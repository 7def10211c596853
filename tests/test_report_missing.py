"""What the report says of a piece it cannot show: true of the row it is shown for."""

from __future__ import annotations

import pytest

from curricdsl.report.document import Document, Missing
from curricdsl.report.load import Row
from curricdsl.report.sections import attribution


@pytest.mark.parametrize("label, said", [
    ("concurrent (collect + drive)", "the concurrent reward is a sum of instructions"),
    # a switched concurrent reward was called a sum too
    ("concurrent (collect when furthest_dist > f_N else drive)", "the concurrent reward is a switch of instructions"),
])
def test_a_concurrent_rows_missing_attribution_says_how_it_combines(label, said):
    doc = Document("t")
    attribution(doc, Row({"key": "summative/concurrent", "kind": "concurrent", "label": label}, []))
    (block,) = doc.blocks
    assert isinstance(block, Missing) and block.what == f"reward attribution: {said}"
