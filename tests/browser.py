"""Debian's Chromium, driven headless by Playwright: the browser of the tests that open a page.

Importing this module skips the importing test module, with the reason, where
Playwright or Chromium is missing. Playwright's synchronous API runs one driver at
a time in a process, so a module holds one browser for all its tests
(:func:`launch`, as a module-scoped fixture).
"""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from typing import Any

import pytest

from attentional.viz.replay import CHROMIUM_ARGS

CHROMIUM = "/usr/bin/chromium"

sync_api = pytest.importorskip(
    "playwright.sync_api", reason="playwright is not installed (pip install -e '.[viewer]')"
)
if shutil.which(CHROMIUM) is None:
    pytest.skip(f"no Chromium at {CHROMIUM} (apt-get install -y chromium)", allow_module_level=True)


def launch() -> Iterator[Any]:
    """A headless Chromium, closed after the last test that uses it; a skip if it cannot start.

    Use it as ``yield from launch()`` in a module-scoped fixture.
    """
    with sync_api.sync_playwright() as playwright:
        try:
            launched = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        except sync_api.Error as error:  # pragma: no cover - depends on the machine
            pytest.skip(f"Chromium at {CHROMIUM} does not start: {error.message.splitlines()[0]}")
        yield launched
        launched.close()
