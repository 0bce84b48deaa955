"""Outputs that cannot be written are bad input too: one line, status 2, no traceback."""

from pathlib import Path

import pytest

from attentional.cli import main
from tests.hostile import refused
from tests.viz.conftest import make_trace


@pytest.mark.parametrize(
    "args",
    [
        ["experiment", "fig3", "--simulations", "1", "--iterations", "100", "--out", "{file}"],
        ["experiment", "forward-models", "--simulations", "1", "--iterations", "100",
         "--out", "{file}"],
        ["world", "show", "--png", "{file}/x.png"],
    ],
    ids=["fig3", "forward-models", "world-show"],
)
def test_an_output_path_under_a_file_is_one_line_and_status_2(
    args: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    blocker = tmp_path / "afile"
    blocker.write_text("keep me\n", encoding="utf-8")
    capsys.readouterr()
    status = main([arg.replace("{file}", str(blocker)) for arg in args])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and err.startswith(str(blocker))
    assert "Traceback" not in err
    assert blocker.read_text(encoding="utf-8") == "keep me\n"


# --- outputs are regular files in real folders: devices, FIFOs, links, empty paths refused ----


OUTPUTS = "outputs"
"""The tally's name of these tries (folders)."""


def _special(kind: str, path: Path) -> str:
    """Make ``path`` a FIFO, a symbolic link (to a folder, or to /dev/null), or name /dev/null."""
    import os

    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "link":
        target = path.with_name(path.name + ".target")
        target.mkdir()
        path.symlink_to(target)
    elif kind == "link-to-null":
        path.symlink_to("/dev/null")
    elif kind == "device":
        return "/dev/null"
    elif kind == "empty":
        return ""
    return str(path)


KINDS = ["device", "fifo", "link", "link-to-null", "empty"]
FOLDER_COMMANDS = {
    "train": ["train", "--layout", "fig2", "--iterations", "10", "--out", "{out}"],
    "fig3": ["experiment", "fig3", "--simulations", "1", "--iterations", "100", "--out", "{out}"],
    "simulate": ["simulate", "--value-maps", "{maps}", "--out", "{out}"],
    "sweep": ["sweep", "{grid}", "--out", "{out}"],
}


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("command", sorted(FOLDER_COMMANDS))
def test_an_output_folder_that_is_no_real_folder_is_refused(
    command: str, kind: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = _special(kind, tmp_path / "out")
    grid = tmp_path / "grid.toml"
    grid.write_text('[sweep]\n"agent.decay" = [0.1]\n')
    (tmp_path / "maps").mkdir()
    argv = [
        word.replace("{out}", out)
        .replace("{grid}", str(grid))
        .replace("{maps}", str(tmp_path / "maps"))
        for word in FOLDER_COMMANDS[command]
    ]
    err = refused(argv, capsys, OUTPUTS)
    expected = {
        "device": "/dev/null: is a device, not a folder",
        "fifo": f"{out}: is a FIFO (named pipe), not a folder",
        "link": f"{out}: is a symbolic link",
        "link-to-null": f"{out}: is a symbolic link",
        "empty": "--out: an empty path names no output",
    }[kind]
    assert err.startswith(expected), err
    assert Path("/dev/null").is_char_device()
    if kind in ("link", "link-to-null"):
        assert (tmp_path / "out").is_symlink()  # not replaced
        if kind == "link":
            assert list((tmp_path / "out.target").iterdir()) == []


@pytest.mark.parametrize("kind", ["fifo", "link", "link-to-null", "empty"])
@pytest.mark.parametrize("option", ["--html", "--gif"])
def test_a_replay_output_that_is_no_regular_file_is_refused(
    option: str, kind: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import numpy as np

    trace = tmp_path / "trace.npz"
    np.savez_compressed(trace, **make_trace())
    suffix = option.removeprefix("--")
    out = _special(kind, tmp_path / f"page.{suffix}")
    err = refused(["replay", str(trace), option, out], capsys, OUTPUTS)
    if kind == "empty":
        assert err == f"{option}: an empty path names no output; name a file or folder"
    else:
        assert err.startswith(f"{out}: is a "), err
    if kind.startswith("link"):
        assert (tmp_path / f"page.{suffix}").is_symlink()


def test_world_show_into_a_fifo_is_refused_without_waiting_for_a_reader(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = _special("fifo", tmp_path / "world.png")
    err = refused(["world", "show", "--png", out], capsys, OUTPUTS)
    assert err == (
        f"{out}: is a FIFO (named pipe), not a regular file: outputs are regular files in folders"
    )
