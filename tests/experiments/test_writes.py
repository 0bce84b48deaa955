"""Writes that fail (a full disk) are one line, and leave a folder whose files agree."""

from __future__ import annotations

import json
import multiprocessing
import os
import re
import resource
import signal
import sys
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.sessions.config import load_config
from tests.experiments.runs import QUICK

ONE = ["experiment", "fig3", "--simulations", "1", "--workers", "1", *QUICK]
TWO = ["experiment", "fig3", "--simulations", "2", "--workers", "1", *QUICK]


def _main_with_file_size_limit(argv: list[str], limit: int, err: Path) -> int:
    """``main(argv)`` in a forked process whose files cannot grow past ``limit`` bytes.

    The kernel refuses the write that would pass it (EFBIG, "File too large"), as a
    full disk refuses one (ENOSPC): a real failed write, wherever it happens.
    """

    def child() -> None:
        with err.open("w", encoding="utf-8") as handle, open(os.devnull, "w") as nowhere:
            os.dup2(handle.fileno(), 2)
            os.dup2(nowhere.fileno(), 1)
            sys.stderr = open(2, "w", closefd=False)  # noqa: SIM115
            sys.stdout = open(1, "w", closefd=False)  # noqa: SIM115
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
            status = main(argv)
            sys.stderr.flush()
            os._exit(status)

    process = multiprocessing.get_context("fork").Process(target=child)
    process.start()
    process.join(timeout=300)
    assert process.exitcode is not None
    return process.exitcode


def test_a_full_disk_is_one_line_and_the_folder_still_agrees(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert main([*ONE[:2], "--out", str(out), *ONE[2:]]) == 0
    err = tmp_path / "err.txt"
    # Twice the simulations: the new record fits, the pictures (30 KB and more) do not.
    status = _main_with_file_size_limit([*TWO[:2], "--out", str(out), *TWO[2:]], 20_000, err)
    message = err.read_text(encoding="utf-8")
    assert status == 2, message
    pattern = rf"{re.escape(str(out))}/[a-z_0-9]+\.png: cannot write it: File too large\n"
    assert re.fullmatch(pattern, message), message
    config = load_config(out / "config.toml")
    if (out / "summary.json").exists():
        summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
        assert summary["simulations"] == config.experiment.simulations
    assert sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == [
        ".attentional.json",
        ".attentional.lock",
    ]  # no temporary file left
    # With room again, the same command finishes the run as if nothing had happened.
    again = tmp_path / "straight"
    assert main([*TWO[:2], "--out", str(out), *TWO[2:]]) == 0
    assert main([*TWO[:2], "--out", str(again), *TWO[2:]]) == 0
    for name in ("config.toml", "summary.json", "simulations.csv", "trace.npz"):
        assert (out / name).read_bytes() == (again / name).read_bytes(), name


def test_config_toml_waits_for_the_records(tmp_path: Path) -> None:
    # A run with more simulations, stopped before its records are all there,
    # leaves the config of the finished run, which agrees with its summary.
    out = tmp_path / "run"
    assert main([*ONE[:2], "--out", str(out), *ONE[2:]]) == 0
    before = (out / "config.toml").read_bytes()
    err = tmp_path / "err.txt"
    status = _main_with_file_size_limit([*TWO[:2], "--out", str(out), *TWO[2:]], 600, err)
    assert status == 2, err.read_text(encoding="utf-8")
    assert err.read_text(encoding="utf-8").count("\n") == 1
    assert (out / "config.toml").read_bytes() == before
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["simulations"] == 1


def test_temporary_files_of_a_killed_run_are_removed_by_the_next(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert main([*ONE[:2], "--out", str(out), *ONE[2:]]) == 0
    leftovers = [
        ".collisions.png.k2j4h5g6.png",
        ".summary.json.abcdefgh.tmp",
        ".trace.npz.a_b_c_d_.npz",
        "..attentional.json.zzzzzzzz.tmp",
        "simulations/.sim-00001.json.q1w2e3r4.tmp",
    ]
    kept = [".collisions.png.backup", ".notes.txt.abcdefgh.tmp", "simulations/.mine.txt"]
    for name in [*leftovers, *kept]:
        (out / name).write_bytes(b"half")
    assert main([*ONE[:2], "--out", str(out), *ONE[2:]]) == 0
    assert [name for name in leftovers if (out / name).exists()] == []
    assert [name for name in kept if (out / name).exists()] == kept


@pytest.mark.parametrize("errno_name", ["ENOSPC", "EIO"])
def test_an_os_error_no_reader_caught_is_still_one_line(
    errno_name: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import errno

    from attentional.cli import experiment

    def broken(*args: object) -> None:
        code = getattr(errno, errno_name)
        raise OSError(code, os.strerror(code), "somewhere")

    monkeypatch.setattr(experiment, "_check_out", broken)
    capsys.readouterr()
    assert main(["experiment", "fig3", "--out", "x", *QUICK]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("attentional: [Errno"), err
