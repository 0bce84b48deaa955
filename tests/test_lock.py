"""The lock: uv.lock matches pyproject.toml, and the files make installs are its exports."""

from __future__ import annotations

import re
import shlex
import subprocess
import tomllib
from pathlib import Path

import pytest

from attentional.engine.ray_auth import FIRST_RAY_WITH_TOKENS

ROOT = Path(__file__).resolve().parents[1]
EXPORTS = ["requirements/dev.txt", "requirements/baselines.txt"]


def _uv() -> str:
    uv = pytest.importorskip("uv", reason="uv comes with the lock (requirements/dev.txt)")
    return str(uv.find_uv_bin())


def test_uv_lock_matches_pyproject() -> None:
    run = subprocess.run(
        [_uv(), "lock", "--check", "--offline"], cwd=ROOT, capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr


@pytest.mark.parametrize("name", EXPORTS)
def test_each_requirements_file_is_the_export_its_header_names(name: str) -> None:
    lines = (ROOT / name).read_text("utf-8").splitlines(keepends=True)
    command = shlex.split(lines[1].lstrip("# "))
    assert command[:2] == ["uv", "export"] and command[-2:] == ["-o", name]
    assert "--frozen" in command and "--no-hashes" not in command
    run = subprocess.run(
        [_uv(), *command[1:-2], "--quiet"], cwd=ROOT, capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    exported = run.stdout.splitlines(keepends=True)
    assert exported[2:] == lines[2:]  # all but the header's command, which names no -o


@pytest.mark.parametrize("name", EXPORTS)
def test_every_package_is_pinned_with_hashes(name: str) -> None:
    text = (ROOT / name).read_text("utf-8")
    entries = re.split(r"\n(?=[a-z0-9])", text.split("\n", 2)[2].strip())
    assert len(entries) > 50
    for entry in entries:
        assert re.match(r"[a-z0-9][a-z0-9._-]*==\S+", entry), entry
        assert "--hash=sha256:" in entry, entry


def test_the_ray_range_begins_at_its_first_release_with_tokens() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))["project"]
    first = ".".join(map(str, FIRST_RAY_WITH_TOKENS))
    extras = project["optional-dependencies"]
    for extra in ("ray", "test"):
        assert f"ray>={first}" in extras[extra]
