"""The README's quickstart runs as written, in a fresh folder, and writes only under runs/."""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.sessions.trace import load_trace

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"

_SECTION = re.compile(r"^## Quickstart\n(.*?)(?=^## )", re.M | re.S)
_BLOCK = re.compile(r"^```sh\n(.*?)^```$", re.M | re.S)


def _section() -> str:
    found = _SECTION.search(README.read_text("utf-8"))
    assert found is not None, "the README has no ## Quickstart section"
    return found[1]


def quickstart() -> list[list[str]]:
    """The commands of the quickstart's block, continuation lines joined, comments dropped."""
    blocks = _BLOCK.findall(_section())
    assert len(blocks) == 1, "the quickstart has one block of commands"
    lines = blocks[0].replace("\\\n", " ").splitlines()
    return [shlex.split(line, comments=True) for line in lines if line.strip()]


def test_the_quickstart_is_five_commands_one_of_each_kind() -> None:
    commands = quickstart()
    assert all(argv[0] == "attentional" for argv in commands)
    kinds = [argv[1] if argv[1] != "experiment" else f"experiment {argv[2]}" for argv in commands]
    assert kinds == ["train", "simulate", "replay", "experiment fig3", "experiment compare"]


@pytest.fixture(scope="module")
def ran(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder where the quickstart ran, command by command, with examples/ the repository's."""
    folder = tmp_path_factory.mktemp("quickstart")
    (folder / "examples").symlink_to(ROOT / "examples")
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(folder)
        for argv in quickstart():
            assert main(argv[1:]) == 0, shlex.join(argv)
    return folder


def test_the_quickstart_writes_only_under_runs(ran: Path) -> None:
    assert sorted(path.name for path in ran.iterdir()) == ["examples", "runs"]
    assert "runs/" in (ROOT / ".gitignore").read_text("utf-8").splitlines()


def test_every_file_and_folder_the_section_names_is_there(ran: Path) -> None:
    named = set(re.findall(r"`(runs/[^`\s]*)`", _section()))
    assert len(named) >= 5
    for path in named:
        assert (ran / path).is_dir() if path.endswith("/") else (ran / path).is_file(), path
    assert (ran / "runs" / "switch.gif").read_bytes().startswith(b"GIF89a")


def test_the_runs_hold_what_the_section_says(ran: Path) -> None:
    runs = ran / "runs"
    assert len(list((runs / "maps" / "fig2").glob("*-exact.npz"))) == 11
    assert (runs / "maps" / "fig2" / "quality.json").is_file()
    session = json.loads((runs / "session" / "summary.json").read_text("utf-8"))
    assert (session["moving_objects"], session["deliveries"]) == (15, 10)
    # The GIF's steps hold a switch to Power Monitor: it takes the motor from Transport.
    trace = load_trace(runs / "session" / "trace.npz")
    power = [str(goal) for goal in trace["goal_ids"]].index("power_monitor")
    held = trace["motor_goal"][425:475] == power
    assert not held[0] and held.any()
    for name in ("trace.npz", "trajectory.png", "attention.png", "replay.html"):
        assert (runs / "session" / name).is_file(), name
    assert (runs / "quick" / "summary.json").is_file()
    compare = (runs / "compare-small" / "compare.md").read_text("utf-8")
    assert "| attention |" in compare and "| top_q |" in compare
