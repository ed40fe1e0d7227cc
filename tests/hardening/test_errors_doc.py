"""docs/errors.md stays true: it holds every message grmtool prints today for the cases of
test_hostile_inputs.py and the loader rules, and the mechanism warnings
(regenerate with ``python tests/hardening/gen_errors_doc.py --write``)."""
from __future__ import annotations

import gen_errors_doc as gen
import pytest

REGENERATE = "run: python tests/hardening/gen_errors_doc.py --write"


@pytest.mark.slow
def test_errors_doc_holds_every_current_message():
    doc = gen.DOC.read_text(encoding="utf-8")
    entries = gen.collect()
    assert len(entries) >= 100
    missing = [f"{e.id}: {e.message}" for e in entries if e.message not in doc]
    assert not missing, f"docs/errors.md lacks {len(missing)} current messages ({REGENERATE}):\n" \
        + "\n".join(missing)
    for e in entries:
        assert e.cause and e.fix, e.id
    warned = gen.warnings()
    assert len(warned) >= 3
    for _, w in warned:
        assert f"warning: {w}" in doc, f"{w} ({REGENERATE})"
    for title in ("## Mechanism file", "## Trajectory file", "## Output folder", "## Command line"):
        assert title in doc
