"""docs/vocabulary.md is the vocabulary and settings as the code defines them."""


from conftest import REGEN, ROOT
from sim.docs import vocabulary_markdown
from sim.vocabulary import VOCABULARY


def test_vocabulary_page_is_current():
    page = ROOT / "docs" / "vocabulary.md"
    text = vocabulary_markdown()
    if REGEN:
        page.write_text(text, encoding="utf-8")
    assert page.read_text(encoding="utf-8") == text, "docs/vocabulary.md is stale: regenerate it"


def test_every_quantity_has_a_meaning_and_disjoint_slots():
    seen = set()
    for q in VOCABULARY:
        assert q.meaning and q.kind in ("vector", "scalar", "boolean")
        assert len(q.slots) == (2 if q.kind == "vector" else 1)
        assert not seen & set(q.slots)
        seen |= set(q.slots)
