"""The progress rows of a run: its name, its stages, counts and time left; none off a terminal."""

from __future__ import annotations

import io
from pathlib import Path

import pytest
from rich.console import Console

from attentional.engine.backends import LocalBackend
from attentional.engine.folder import ResultsFolder
from attentional.engine.grid import load_sweep
from attentional.engine.progress import RunProgress, frames_progress, training_progress
from attentional.engine.records import KIND
from attentional.engine.sweep import OUTPUTS, run_records, run_sweep
from tests.engine.conftest import write_sweep


def _terminal() -> tuple[Console, io.StringIO]:
    text = io.StringIO()
    return Console(file=text, force_terminal=True, width=120), text


def test_a_tiny_run_shows_its_name_stages_and_counts(tmp_path: Path) -> None:
    console, text = _terminal()
    sweep = load_sweep(write_sweep(tmp_path))
    with ResultsFolder(tmp_path / "out", KIND, OUTPUTS) as folder:
        shown = RunProgress("fig3", True, console)
        folder.display = shown
        run_records(sweep, folder, lambda: LocalBackend(1), limit=2, kind="fig3")
        tasks = {task.description: task for task in shown.progress.tasks}
        assert tasks["value maps"].total == tasks["value maps"].completed == 2  # learned, exact
        assert (tasks["sessions"].total, tasks["sessions"].completed) == (8, 2)
        with shown.files():
            assert shown.progress.tasks[-1].description == "tables, pictures"
    drawn = text.getvalue()
    assert "fig3" in drawn and "value maps" in drawn and "sessions" in drawn
    assert "2/8" in drawn and "1/1" in drawn and "left" in drawn


def test_a_set_being_made_says_so() -> None:
    console, text = _terminal()
    shown = RunProgress("compare", True, console)
    shown.value_maps(2)
    shown.making("a")
    assert shown.progress.tasks[0].description == "making value maps"
    shown.made("a")
    shown.made("b")  # not told it was being made: not counted
    assert shown.progress.tasks[0].description == "value maps"
    assert shown.progress.tasks[0].completed == 1
    shown.close()
    assert "compare" in text.getvalue() and "1/2" in text.getvalue()


def test_nothing_is_drawn_off_a_terminal(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep = load_sweep(write_sweep(tmp_path))
    run_sweep(sweep, tmp_path / "out", lambda: LocalBackend(1), limit=1)
    quiet = io.StringIO()
    shown = RunProgress("fig3", True, Console(file=quiet))
    shown.sessions(4, 0)
    shown.close()
    assert quiet.getvalue() == ""
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_frames_are_counted() -> None:
    console, text = _terminal()
    with frames_progress("gif", True, console) as on_frame:
        for written in range(1, 4):
            on_frame(written, 3)
    assert "replay" in text.getvalue() and "frames (gif)" in text.getvalue()
    assert "3/3" in text.getvalue()


def test_training_shows_a_row_per_value_map_with_its_time_left() -> None:
    console, text = _terminal()
    with training_progress(True, True, console) as rows:
        rows("goto_A", 2, 4)
        rows("goto_B", 4, 4)
        rows("goto_A", 3, 4)
        tasks = rows.progress.tasks
        assert [(t.description, t.completed, t.total) for t in tasks] == [
            ("goto_A (exact)", 3, 4),
            ("goto_B (exact)", 4, 4),
        ]
        rows.progress.refresh()
        drawn = text.getvalue()
    assert "train" in drawn and "goto_A (exact)" in drawn and "3/4" in drawn and "4/4" in drawn
    assert "left" in drawn and "0:00:00" in drawn  # elapsed, and the finished row's time left


def test_training_draws_nothing_off_a_terminal() -> None:
    quiet = io.StringIO()
    with training_progress(False, True, Console(file=quiet)) as rows:
        rows("goto_A", 1, 2)
    assert quiet.getvalue() == ""
