"""MkDocs hook: the README is the site's home page, so the two cannot drift apart.

The README links into ``docs/`` as seen from the repository's root
(``docs/fig3.md``, ``docs/replay.png``); the home page sits inside ``docs/``,
so those links lose their ``docs/`` prefix. Any other relative link in the
README is left as it is, and ``mkdocs build --strict`` fails on it.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files

_INTO_DOCS = re.compile(r"\]\(docs/")


def home_page(readme: str) -> str:
    """The README's text with its links into ``docs/`` made relative to ``docs/``."""
    return _INTO_DOCS.sub("](", readme)


def on_files(files: Files, config: Any) -> Files:
    """Add the README as ``index.md``, the home page."""
    readme = Path(config.config_file_path).parent / "README.md"
    files.append(File.generated(config, "index.md", content=home_page(readme.read_text("utf-8"))))
    return files
