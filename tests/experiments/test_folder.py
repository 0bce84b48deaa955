"""A results folder is held by one run at a time; a dead run's lock is taken over."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.engine.folder import LOCK_FILE, MANIFEST_FILE, ResultsFolder
from attentional.sessions.config import load_config
from tests.agent.conftest import LANE
from tests.experiments.conftest import SMALL
from tests.experiments.runs import QUICK, start
from tests.hostile import refused


def test_a_held_folder_is_refused_naming_the_folder_and_the_holder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    argv = ["experiment", "fig3", "--out", str(out), "--simulations", "1", *QUICK]
    with ResultsFolder(out):
        err = refused(argv, capsys)
    assert err == (
        f"{out}: in use by another run (process {os.getpid()}); wait for it to end or use"
        " another --out"
    )
    assert sorted(p.name for p in out.iterdir()) == [LOCK_FILE]  # nothing else written


def test_the_lock_of_a_dead_run_is_taken_over(tmp_path: Path) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / LOCK_FILE).write_text("999999999\n", encoding="ascii")  # no process holds it
    assert main(["experiment", "fig3", "--out", str(out), "--simulations", "1", *QUICK]) == 0
    assert (out / "summary.json").exists()
    assert (out / LOCK_FILE).read_text(encoding="ascii") == ""


def test_two_runs_into_one_folder_at_once_exactly_one_runs(tmp_path: Path) -> None:
    out = tmp_path / "run"
    runs = {seed: start(out, "--simulations", "2", "--seed", seed, *QUICK) for seed in ("0", "7")}
    errors = {seed: run.communicate(timeout=300)[1] for seed, run in runs.items()}
    status = {seed: run.returncode for seed, run in runs.items()}
    assert sorted(status.values()) == [0, 2], errors
    winner = next(seed for seed in runs if status[seed] == 0)
    loser = next(seed for seed in runs if status[seed] == 2)
    assert errors[loser] == (
        f"{out}: in use by another run (process {runs[winner].pid}); wait for it to end or"
        " use another --out\n"
    )
    # The folder is the winner's alone: its config, its summary, its records.
    config = load_config(out / "config.toml")
    assert config.experiment.seed == int(winner)
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    assert summary["simulations"] == 2
    records = sorted((out / "simulations").iterdir())  # a record per level and simulation
    levels = len(config.levels())
    assert [json.loads(p.read_text("utf-8"))["seed"] for p in records] == [
        int(winner),
        int(winner) + 1,
    ] * levels


# --- files the project did not write -----------------------------------------------------------


def test_a_hand_written_config_under_the_name_of_an_output_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "x"
    out.mkdir()
    mine = out / "config.toml"
    mine.write_text("# my settings\n[experiment]\nsimulations = 1\n", encoding="utf-8")
    argv = ["experiment", "fig3", "--config", str(mine), "--out", str(out), *QUICK]
    err = refused(argv, capsys)
    assert err == f"{mine}: was not written by attentional; move it away or use another --out"
    assert mine.read_text(encoding="utf-8") == "# my settings\n[experiment]\nsimulations = 1\n"
    assert sorted(p.name for p in out.iterdir()) == [LOCK_FILE, "config.toml"]


@pytest.mark.parametrize("name", ["summary.json", "trace.npz", "fig3.png", "simulations.csv"])
def test_any_output_name_held_by_a_foreign_file_is_refused(
    name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "x"
    out.mkdir()
    (out / name).write_bytes(b"mine")
    err = refused(["experiment", "fig3", "--out", str(out), "--simulations", "1", *QUICK], capsys)
    assert err.startswith(f"{out / name}: was not written by attentional"), err
    assert (out / name).read_bytes() == b"mine"


def test_a_foreign_simulations_folder_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "x"
    (out / "simulations").mkdir(parents=True)
    (out / "simulations" / "notes.txt").write_text("mine\n", encoding="utf-8")
    err = refused(["experiment", "fig3", "--out", str(out), "--simulations", "1", *QUICK], capsys)
    assert err.startswith(f"{out / 'simulations'}: was not written by attentional"), err


def test_an_output_edited_since_it_was_written_is_refused(
    fig3_one_worker: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "edited"
    shutil.copytree(fig3_one_worker, folder)
    config = folder / "config.toml"
    config.write_text(config.read_text("utf-8") + "# my note\n", encoding="utf-8")
    err = refused(["experiment", "fig3", "--out", str(folder), *SMALL, "--workers", "1"], capsys)
    assert err == (
        f"{config}: has changed since attentional wrote it; move it away or use another --out"
    )
    assert config.read_text("utf-8").endswith("# my note\n")


def test_other_files_are_left_alone(tmp_path: Path) -> None:
    out = tmp_path / "x"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n", encoding="utf-8")
    assert main(["experiment", "fig3", "--out", str(out), "--simulations", "1", *QUICK]) == 0
    assert (out / "notes.txt").read_text(encoding="utf-8") == "mine\n"
    # The run's own files are recognised when it runs again.
    assert main(["experiment", "fig3", "--out", str(out), "--simulations", "1", *QUICK]) == 0


def test_a_file_a_killed_run_was_writing_is_taken_for_its_own(tmp_path: Path) -> None:
    out = tmp_path / "x"
    assert main(["experiment", "fig3", "--out", str(out), "--simulations", "1", *QUICK]) == 0
    manifest = json.loads((out / MANIFEST_FILE).read_text("utf-8"))
    manifest["pending"] = ["fig3.png"]
    (out / MANIFEST_FILE).write_text(json.dumps(manifest), encoding="utf-8")
    (out / "fig3.png").write_bytes(b"\x89PNG half")  # killed mid-way through the picture
    assert main(["experiment", "fig3", "--out", str(out), "--simulations", "1", *QUICK]) == 0
    assert (out / "fig3.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((out / MANIFEST_FILE).read_text("utf-8"))["pending"] == []


@pytest.mark.parametrize(
    "text",
    ["not json", '{"format": 1}', "[" * 100_000, b"\xff\xfe".decode("latin-1")],
    ids=["text", "fields", "deep", "binary"],
)
def test_a_broken_manifest_is_one_line(
    text: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "x"
    out.mkdir()
    (out / MANIFEST_FILE).write_text(text, encoding="latin-1")
    err = refused(["experiment", "fig3", "--out", str(out), "--simulations", "1", *QUICK], capsys)
    assert err.startswith(f"{out / MANIFEST_FILE}: not a folder manifest"), err


@pytest.fixture(scope="module")
def lane_maps(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("lane")
    layout_file = folder / "lane.txt"
    layout_file.write_text(LANE, encoding="utf-8")
    value_maps = folder / "value_maps"
    assert main(["train", "--exact", "--layout", str(layout_file), "--out", str(value_maps)]) == 0
    return layout_file, value_maps


def test_simulate_into_an_experiment_folder_is_refused(
    fig3_one_worker: Path,
    lane_maps: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    folder = tmp_path / "experiment"
    shutil.copytree(fig3_one_worker, folder)
    before = (folder / "summary.json").read_bytes()
    layout_file, value_maps = lane_maps
    argv = ["simulate", "--value-maps", str(value_maps), "--layout", str(layout_file)]
    err = refused([*argv, "--out", str(folder)], capsys)
    assert err == f"{folder}: holds the results of `attentional experiment fig3`; use another --out"
    assert (folder / "summary.json").read_bytes() == before


def test_simulate_refuses_a_foreign_summary(
    lane_maps: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / "summary.json").write_text("{}\n", encoding="utf-8")
    layout_file, value_maps = lane_maps
    argv = ["simulate", "--value-maps", str(value_maps), "--layout", str(layout_file)]
    err = refused([*argv, "--out", str(out)], capsys)
    assert err.startswith(f"{out / 'summary.json'}: was not written by attentional"), err
    assert main([*argv, "--out", str(tmp_path / "fresh")]) == 0
    # Its own files: an earlier session, kept unless --force.
    assert main([*argv, "--out", str(tmp_path / "fresh"), "--force"]) == 0
