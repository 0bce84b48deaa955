"""The README's and docs/extending.md's recipes write under runs/, which git ignores."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
WRITES = re.compile(r"--(?:out|png|html|screenshot|gif|mp4) +([^\s\]`;)]+)")
"""A flag that names a file or folder the command writes, and its value."""

PLACEHOLDER = re.compile(r"^[A-Z][A-Z.]*$|^[A-Z]+\.[a-z]+$")
"""``DIR``, ``FILE``, ``OUT.html``: what the synopsis names, not a path to write."""


def _written(document: str) -> list[str]:
    text = (ROOT / document).read_text(encoding="utf-8").replace("\\\n", " ")
    return [path for path in WRITES.findall(text) if not PLACEHOLDER.match(path)]


@pytest.mark.parametrize("document", ["README.md", "docs/extending.md"])
def test_every_recipe_writes_under_runs(document: str) -> None:
    written = _written(document)
    assert len(written) >= 4
    assert [path for path in written if not path.startswith("runs/")] == []


def test_runs_is_ignored_by_git() -> None:
    assert "runs/" in (ROOT / ".gitignore").read_text(encoding="utf-8").splitlines()
