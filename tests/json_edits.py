"""One edit of a valid JSON file of the project, drawn by hypothesis: a key's value changed,
a key removed, a key added, anywhere in the document."""

from __future__ import annotations

import copy
from typing import Any

from hypothesis import strategies as st

HOSTILE: tuple[Any, ...] = (
    None, True, -1, 0, 1, 2**63, 2**70, -(2**64), 0.5, -1e308, "", "5", "x" * 300,
    "../../etc/passwd", [], [1, "a"], {}, {"a": {"b": 1}},
)  # fmt: skip
"""What a value becomes: every JSON type, numbers beyond 64 bits, long and path-like text."""


def paths(document: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every key path of a document (object keys and list indices), the document's first."""
    found = [prefix] if prefix else []
    if isinstance(document, dict):
        for key, value in document.items():
            found += paths(value, (*prefix, key))
    elif isinstance(document, list):
        for index, value in enumerate(document[:3]):
            found += paths(value, (*prefix, index))
    return found


def edits(document: Any) -> st.SearchStrategy[tuple[str, tuple[Any, ...], Any]]:
    """``(change, path, value)``: change in set, drop, add (a new key beside ``path``)."""
    where = st.sampled_from(paths(document))
    return st.tuples(st.sampled_from(["set", "drop", "add"]), where, st.sampled_from(HOSTILE))


def edited(document: Any, edit: tuple[str, tuple[Any, ...], Any]) -> Any:
    """A copy of the document with ``edit`` made."""
    change, path, value = edit
    out = copy.deepcopy(document)
    parent = out
    for part in path[:-1]:
        parent = parent[part]
    last = path[-1]
    if change == "set":
        parent[last] = value
    elif change == "drop":
        del parent[last]
    elif isinstance(parent, dict):
        parent[f"{last}_extra"] = value
    else:
        parent.append(value)
    return out
