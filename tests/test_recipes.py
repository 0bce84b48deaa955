"""The recipes of the README and of docs/ write under runs/, and make under folders git ignores."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
WRITES = re.compile(r"--(?:out|png|html|screenshot|gif|mp4) +([^\s\]`;)]+)")
"""A flag that names a file or folder the command writes, and its value."""

PLACEHOLDER = re.compile(r"^[A-Z][A-Z.]*$|^[A-Z]+\.[a-z]+$")
"""``DIR``, ``FILE``, ``OUT.html``: what the synopsis names, not a path to write."""

DOCUMENTS = ["README.md", *sorted(f"docs/{page.name}" for page in (ROOT / "docs").glob("*.md"))]


def _written(document: str) -> list[str]:
    text = (ROOT / document).read_text(encoding="utf-8").replace("\\\n", " ")
    return [path for path in WRITES.findall(text) if not PLACEHOLDER.match(path)]


def _ignored() -> list[str]:
    return (ROOT / ".gitignore").read_text(encoding="utf-8").splitlines()


@pytest.mark.parametrize("document", DOCUMENTS)
def test_every_recipe_writes_under_runs(document: str) -> None:
    assert [path for path in _written(document) if not path.startswith("runs/")] == []


@pytest.mark.parametrize("document", ["README.md", "docs/extending.md", "docs/cli.md"])
def test_the_recipes_are_found(document: str) -> None:
    assert len(_written(document)) >= 4


def test_runs_is_ignored_by_git() -> None:
    assert "runs/" in _ignored()


def test_what_make_writes_is_ignored_by_git() -> None:
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    written = re.findall(r"--(?:out|site-dir) +(\S+)", makefile)
    assert "site" in written  # make docs
    for path in written:
        assert f"{path.split('/')[0]}/" in _ignored(), path
