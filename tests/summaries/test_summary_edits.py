"""Each experiment's ``summary.json`` edited by hand: read with the same meaning, or one line.

One edit anywhere in the summary of a small run (a value of another type,
beyond 64 bits or out of its range, a key removed, a key added):
:func:`read_summary` gives the summary the file says, or one
:class:`~attentional.errors.InputError`.
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from attentional.summaries.files import read_summary
from tests.hostile import verdict
from tests.json_edits import edited, edits
from tests.summaries.test_files import DATA, SHIPPED

DOCUMENTS = {name: json.loads((DATA / f"{name}.json").read_text("utf-8")) for name in SHIPPED}


def _same(a: Any, b: Any) -> bool:
    """Equal as JSON reads them (a NaN equals a NaN; 1 and 1.0 differ only in type)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b)


@settings(max_examples=60, deadline=None)
@given(data=st.data(), name=st.sampled_from(sorted(SHIPPED)))
def test_an_edited_summary_reads_as_written_or_is_refused_in_one_line(
    data: st.DataObject, name: str
) -> None:
    document = DOCUMENTS[name]
    edit = data.draw(edits(document))
    changed = edited(document, edit)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "summary.json"
        path.write_text(json.dumps(changed), "utf-8")
        summary = verdict("summary.json", lambda: read_summary(path, SHIPPED[name]))
        if summary is None:
            return
        read = json.loads(json.dumps(summary.document()))
        is_field = isinstance(edit[1][-1], str)
        if edit[0] == "drop" and is_field and _has(read, edit[1]):
            read = edited(read, edit)  # an optional field left out reads as its default
        assert _same(read, changed)  # strict: what was taken is what the file says


def _has(document: Any, path: tuple[Any, ...]) -> bool:
    for part in path:
        is_key = isinstance(document, dict) and part in document
        is_index = isinstance(document, list) and isinstance(part, int) and part < len(document)
        if not (is_key or is_index):
            return False
        document = document[part]
    return True
