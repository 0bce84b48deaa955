"""The documentation site: `make docs`'s strict build, and its pages in a real browser."""

from __future__ import annotations

import functools
import os
import re
import shlex
import shutil
import subprocess
import sys
import threading
from collections.abc import Iterator
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent

pytest.importorskip("mkdocs", reason="mkdocs comes with the lock (the docs extra)")
pytest.importorskip("material", reason="mkdocs-material comes with the lock (the docs extra)")


def _make_docs_command() -> list[str]:
    """The build command of the Makefile's ``docs`` target, as arguments after ``mkdocs``."""
    recipe = re.search(r"^docs: .*\n\t(.+)$", (ROOT / "Makefile").read_text("utf-8"), re.M)
    assert recipe is not None, "the Makefile has no docs target"
    argv = shlex.split(recipe[1])
    assert argv[0] == "$(BIN)/mkdocs", argv
    return argv[1:]


def _build(root: Path, site: Path) -> subprocess.CompletedProcess[str]:
    """``make docs``'s build of the project at ``root``, into ``site``."""
    argv = _make_docs_command()
    argv[argv.index("--site-dir") + 1] = str(site)
    # The theme's notice about its own future is not a warning of this build.
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    return subprocess.run(
        [sys.executable, "-m", "mkdocs", *argv], cwd=root, capture_output=True, text=True, env=env
    )


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("site")
    run = _build(ROOT, folder)
    assert run.returncode == 0, run.stderr
    return folder


def _pages() -> list[str]:
    """Every page of the navigation in mkdocs.yml, in order."""
    import yaml  # mkdocs's own reader of its config

    def walk(entries: list[Any]) -> Iterator[str]:
        for entry in entries:
            for value in entry.values():
                yield from walk(value) if isinstance(value, list) else [value]

    return list(walk(yaml.safe_load((ROOT / "mkdocs.yml").read_text("utf-8"))["nav"]))


def test_the_build_is_strict() -> None:
    assert "--strict" in _make_docs_command()


def test_every_page_of_docs_is_in_the_navigation_once() -> None:
    pages = _pages()
    assert len(pages) == len(set(pages))
    on_disk = sorted(path.name for path in (ROOT / "docs").glob("*.md"))
    assert sorted(page for page in pages if page != "index.md") == on_disk


def test_every_page_is_built(site: Path) -> None:
    for page in _pages():
        stem = page.removesuffix(".md")
        built = site / "index.html" if stem == "index" else site / stem / "index.html"
        assert built.is_file(), page
    home = (site / "index.html").read_text("utf-8")
    # The home page is the README, its links into docs/ made relative to the site.
    assert "Quickstart" in home and 'src="replay.png"' in home
    assert not re.search(r'(href|src)="docs/', home)
    keys = (site / "config-keys" / "index.html").read_text("utf-8")
    assert "<code>agent.decay</code>" in keys
    for figure in ("fig3.png", "replay.png", "switch.gif", "compare.png", "forward_models.png"):
        assert (site / figure).read_bytes() == (ROOT / "docs" / figure).read_bytes()
    assert not (site / "hooks").exists()


@pytest.mark.parametrize(
    ("change", "named"),
    [
        ("a broken link", "nowhere.md"),
        ("a page outside the navigation", "orphan.md"),
        ("a link to a missing heading", "#no-such-heading"),
    ],
)
def test_the_strict_build_fails_on(change: str, named: str, tmp_path: Path) -> None:
    project = tmp_path / "project"
    project.mkdir()
    shutil.copy(ROOT / "mkdocs.yml", project)
    shutil.copy(ROOT / "README.md", project)
    shutil.copytree(ROOT / "docs", project / "docs")
    claims = project / "docs" / "claims.md"
    if change == "a broken link":
        claims.write_text(claims.read_text("utf-8") + "\nSee [there](nowhere.md).\n", "utf-8")
    elif change == "a page outside the navigation":
        (project / "docs" / "orphan.md").write_text("# Orphan\n", "utf-8")
    else:
        claims.write_text(claims.read_text("utf-8") + "\nSee [it](fig3.md#no-such-heading).\n")
    run = _build(project, tmp_path / "site")
    assert run.returncode != 0
    assert named in run.stderr


# The browser: the built site served on the loopback, as `mkdocs serve` would.


class _Quiet(SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: Any) -> None:
        pass


@pytest.fixture(scope="module")
def served(site: Path) -> Iterator[str]:
    server = ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=site))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()
    server.server_close()


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    from tests.browser import launch  # skips this module's browser tests without Chromium

    yield from launch()


@pytest.fixture
def page(browser: Any, served: str) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1400, "height": 900})
    opened = context.new_page()
    opened.errors = []
    opened.requests = []
    opened.on("pageerror", lambda error: opened.errors.append(str(error)))
    opened.on("console", lambda m: m.type == "error" and opened.errors.append(m.text))
    opened.on("request", lambda request: opened.requests.append(request.url))
    yield opened
    context.close()


def _shown_figures(page: Any) -> list[str]:
    """The sources of the page's pictures that loaded and are drawn."""
    return page.eval_on_selector_all(
        "article img",
        "images => images.filter(i => i.complete && i.naturalWidth > 0"
        " && i.getBoundingClientRect().width > 0).map(i => i.getAttribute('src'))",
    )


def test_the_home_page_shows_the_navigation_and_its_picture(page: Any, served: str) -> None:
    page.goto(served)
    navigation = page.locator("nav.md-nav--primary")
    assert navigation.is_visible()
    for title in ("Installing", "Fig. 3", "Config keys", "The specification"):
        assert navigation.get_by_text(title, exact=True).first.is_visible(), title
    page.wait_for_function("[...document.images].every(i => i.complete)")
    assert _shown_figures(page) == ["replay.png"]
    assert page.errors == []
    assert all(url.startswith(served) for url in page.requests)  # nothing from elsewhere


def test_a_results_page_shows_its_figures_and_where_it_is(page: Any, served: str) -> None:
    page.goto(served)
    page.locator("nav.md-nav--primary").get_by_text("Fig. 3", exact=True).first.click()
    page.wait_for_url(f"{served}fig3/")
    assert page.locator("article h1").inner_text().startswith("Fig. 3")
    active = page.locator("nav.md-nav--primary a.md-nav__link--active")
    assert active.first.inner_text().strip() == "Fig. 3"
    page.wait_for_function("[...document.images].every(i => i.complete)")
    assert _shown_figures(page) == ["../fig3.png", "../trajectory.png", "../attention.png"]
    assert page.errors == []


def test_search_finds_a_page(page: Any, served: str) -> None:
    page.goto(served)
    page.locator("label.md-search__icon, .md-search__input").first.click()
    page.locator("input.md-search__input").fill("commitment")
    results = page.locator(".md-search-result__item")
    results.first.wait_for(timeout=30_000)  # the index is built in the page, on a busy machine too
    assert results.count() > 0
    assert page.errors == []
