"""One train at a time in a folder of value maps: the folder's lock, as the results folders'."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from attentional.engine.lock import LOCK_FILE, FolderLock
from attentional.manifest import MANIFEST_FILE
from tests.cli.conftest import contents, train
from tests.experiments.runs import is_alive, kill_all, wait_for
from tests.hostile import refused


def test_a_held_folder_is_refused_naming_the_holder_and_left_alone(
    layout_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "maps"
    assert train(layout_file, out) == 0
    before = contents(out)
    argv = ["train", "--layout", str(layout_file), "--iterations", "10", "--out", str(out)]
    with FolderLock(out):
        err = refused(argv, capsys)
        assert contents(out) == {**before, LOCK_FILE: f"{os.getpid()}\n".encode()}
    assert err == (
        f"{out}: in use by another run (process {os.getpid()}); wait for it to end or use"
        " another --out"
    )
    # Once it is let go (the holder's id is wiped), the same command runs.
    assert train(layout_file, out) == 0
    assert (out / LOCK_FILE).read_bytes() == b""


def _train(out: Path, seed: str, iterations: str) -> subprocess.Popen[str]:
    argv = [sys.executable, "-c", "from attentional.cli import run; run()", "train"]
    argv += ["--value-maps", "goto_B", "--iterations", iterations, "--seed", seed]
    argv += ["--out", str(out)]
    return subprocess.Popen(
        argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True
    )


def _holder(out: Path) -> str:
    try:
        return (out / LOCK_FILE).read_text(encoding="ascii").strip()
    except OSError:
        return ""


def test_two_trains_into_one_folder_at_once_exactly_one_runs(tmp_path: Path) -> None:
    out = tmp_path / "maps"
    # The first is long enough (10^8 Q updates on fig2) to be still training when the second
    # has started, read its flags and reached the folder.
    first = _train(out, "1", "100000000")
    second = None
    try:
        wait_for(lambda: _holder(out) == str(first.pid), 120, "the first train to hold the folder")
        second = _train(out, "2", "1000")
        _, second_err = second.communicate(timeout=120)
        assert is_alive(first.pid), "the first train ended before the second was refused"
        _, first_err = first.communicate(timeout=600)
    finally:
        kill_all({first.pid} | ({second.pid} if second else set()))
    assert (first.returncode, second.returncode) == (0, 2), (first_err, second_err)
    assert second_err == (
        f"{out}: in use by another run (process {first.pid}); wait for it to end or use"
        " another --out\n"
    )
    # The folder is the first's alone: its maps and seed, and its quality entries only.
    names = sorted(p.name for p in out.iterdir())
    levels = ["100000000", "250000", "500000", "750000"]
    expected = [f"goto_B-{level}.{ext}" for level in levels for ext in ("json", "npz")]
    assert names == sorted([LOCK_FILE, MANIFEST_FILE, "quality.json", *expected])
    for level in levels:
        sidecar = json.loads((out / f"goto_B-{level}.json").read_text("utf-8"))
        assert sidecar["seed"] == 1
    quality = json.loads((out / "quality.json").read_text("utf-8"))
    assert sorted(quality) == ["goto_B"] and sorted(quality["goto_B"]) == sorted(levels)
