"""``attentional train``'s plan: --dry-run writes nothing; a joint table too large is refused."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.learning import plan
from tests.cli.test_train_signals import open_layout


def test_dry_run_prints_the_plan_and_writes_nothing(layout_file: Path, tmp_path: Path, capsys):
    out = tmp_path / "maps"
    assert main(["train", "--layout", str(layout_file), "--out", str(out), "--dry-run"]) == 0
    printed = capsys.readouterr().out
    assert "plan: 7 value maps of tiny, made one after another:" in printed
    # Q: 25 x 9 x 8 = 1800 B, held 5 times (4 checkpoints and the one learning); MDP: 225
    # entries of 33 B = 7425 B; peak 7425 + 5 x 1800 = 16425 B.
    assert (
        "  goto_B: 25 states x 9 actions x 1 outcomes; Q table 1.8 KB (x5), MDP 7.3 KB,"
        " peak 16.0 KB; 1,000,000 Q-learning updates"
    ) in printed
    assert printed.endswith("dry run: nothing written\n")
    assert not out.exists()


def test_joint_dry_run_writes_nothing_in_an_existing_folder(
    layout_file: Path, tmp_path: Path, capsys
):
    out = tmp_path / "maps"
    out.mkdir()
    argv = ["train", "--layout", str(layout_file), "--out", str(out), "--joint", "--exact"]
    assert main([*argv, "--dry-run"]) == 0
    assert "  joint: 1,040 states x 27 actions x 3 outcomes;" in capsys.readouterr().out
    assert list(out.iterdir()) == []  # not even the lock


@pytest.fixture
def layout_200(tmp_path: Path) -> Path:
    path = tmp_path / "open200.txt"
    path.write_text(open_layout(200))
    return path


def test_a_joint_table_beyond_the_memory_limit_is_refused_at_once(
    layout_200: Path, tmp_path: Path, capsys
):
    out = tmp_path / "maps"
    argv = ["train", "--layout", str(layout_200), "--out", str(out), "--joint", "--exact"]
    began = time.perf_counter()
    assert main([*argv, "--memory-limit", "4G"]) == 2
    assert time.perf_counter() - began < 5.0
    captured = capsys.readouterr()
    assert captured.err == (
        "--layout: the joint table of open200 needs about 12.7 GB (1,600,040 states x 27 actions"
        " x 3 outcomes), more than the 4.0 GB of memory allowed by --memory-limit: use a smaller"
        " layout, or set --memory-limit\n"
    )
    assert "does not fit in the 4.0 GB of memory allowed by --memory-limit" in captured.out
    assert not out.exists()


def test_the_default_limit_is_half_the_memory_available(
    layout_200: Path, tmp_path: Path, capsys, monkeypatch
):
    monkeypatch.setattr(plan, "available_memory", lambda: 3 << 30)
    out = tmp_path / "maps"
    argv = ["train", "--layout", str(layout_200), "--out", str(out), "--joint"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert (
        "more than the 1.5 GB of memory available to one run (half of the 3.0 GB free):"
        " use a smaller layout" in err
    )
    assert not out.exists()


def test_by_default_a_joint_exact_table_of_200_x_200_is_refused_on_a_machine_of_20_gb(
    layout_200: Path, tmp_path: Path, capsys, monkeypatch
):
    # 12.7 GB would fit in 20 GB free, but a run may take half of what is free (the
    # machine is shared): refused in one line, within seconds, nothing written.
    monkeypatch.setattr(plan, "available_memory", lambda: 20 << 30)
    out = tmp_path / "maps"
    argv = ["train", "--layout", str(layout_200), "--out", str(out), "--joint", "--exact"]
    began = time.perf_counter()
    assert main(argv) == 2
    assert time.perf_counter() - began < 5.0
    err = capsys.readouterr().err
    assert err == (
        "--layout: the joint table of open200 needs about 12.7 GB (1,600,040 states x 27 actions"
        " x 3 outcomes), more than the 10.0 GB of memory available to one run (half of the"
        " 20.0 GB free): use a smaller layout, or set --memory-limit\n"
    )
    assert not out.exists()


def test_a_bad_memory_limit_is_one_line(layout_file: Path, tmp_path: Path, capsys):
    argv = ["train", "--layout", str(layout_file), "--out", str(tmp_path / "m"), "--joint"]
    assert main([*argv, "--memory-limit", "8X"]) == 2
    assert capsys.readouterr().err == (
        "--memory-limit: '8X' is not a size such as 8G, 512M or 1000000\n"
    )
