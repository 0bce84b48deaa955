"""Small sweeps shared by the tests: value maps of 400 updates, sessions of at most 300 steps."""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest

from attentional.cli import main

BASE = """\
[experiment]
simulations = 2
moving = 3

[training]
iterations = 400
snapshots = [200]

[world]
max_steps = 300
"""
"""A second or so per simulation: the maps are poor, the sessions short."""

GRID = """
[sweep]
"agent.decay" = [0.1, 0.9]
level = [400, "exact"]
"""

TABLES = ("sweep.csv", "sweep.parquet", "points.csv", "sweep.png", "summary.json", "config.toml")
"""The files of a finished sweep that must not depend on how it ran."""


def write_sweep(folder: Path, grid: str = GRID, base: str = BASE, name: str = "sweep.toml") -> Path:
    path = folder / name
    path.write_text(base + grid, encoding="utf-8")
    return path


def table_bytes(out: Path) -> dict[str, bytes]:
    files = {name: (out / name).read_bytes() for name in TABLES}
    for record in sorted((out / "simulations").glob("sim-*.json")):
        files[f"simulations/{record.name}"] = record.read_bytes()
    return files


@pytest.fixture
def short_tmp() -> Iterator[Path]:
    """A new folder right under /tmp, for a run's TMPDIR (Ray's socket paths must stay short)."""
    folder = Path(tempfile.mkdtemp(prefix="at-", dir="/tmp"))
    try:
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)


@pytest.fixture(scope="session")
def straight(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shared sweep run straight through with 1 worker (in this process)."""
    folder = tmp_path_factory.mktemp("straight")
    path = write_sweep(folder)
    assert main(["sweep", str(path), "--out", str(folder / "out"), "--workers", "1"]) == 0
    return folder / "out"
