"""A pipe where the project reads a file is refused at once: opening it would wait for a writer."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from attentional.cli import main
from tests.experiments.runs import QUICK
from tests.hostile import refused


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished fig3 run of one simulation."""
    out = tmp_path_factory.mktemp("pipes") / "run"
    assert main(["experiment", "fig3", "--out", str(out), "--simulations", "1", *QUICK]) == 0
    return out


def _piped(path: Path) -> None:
    path.unlink()
    os.mkfifo(path)


@pytest.mark.parametrize(
    ("name", "message"),
    [
        (
            "simulations/sim-00000-00000.json",
            "not a simulation record (not a regular file); delete it to run that simulation again",
        ),
        (
            ".attentional.json",
            "not a folder manifest (not a regular file); use another --out",
        ),
    ],
)
def test_a_pipe_in_a_results_folder(
    name: str, message: str, finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    shutil.copytree(finished, out)
    _piped(out / name)
    argv = ["experiment", "fig3", "--out", str(out), "--simulations", "1", *QUICK]
    assert refused(argv, capsys) == f"{out / name}: {message}"


def test_a_pipe_in_a_folder_of_value_maps(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    maps = tmp_path / "maps"
    train = ["train", "--iterations", "400", "--value-maps", "goto_B", "--out", str(maps)]
    assert main(train) == 0
    _piped(maps / "quality.json")
    assert refused(train, capsys) == (
        f"{maps / 'quality.json'}: the quality file is not a regular file; move it away or"
        " choose another --out"
    )
    _piped(maps / "goto_B-400.json")
    shown = refused(["value-maps", "show", str(maps / "goto_B-400.npz")], capsys)
    assert shown == f"{maps / 'goto_B-400.json'}: the sidecar is not a regular file"
