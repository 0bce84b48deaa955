"""``attentional simulate --out``: the results folder an experiment writes, for one session."""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.engine.folder import LOCK_FILE, MANIFEST_FILE
from attentional.engine.provenance import PROVENANCE
from attentional.engine.session_folder import SESSION_OUTPUTS
from attentional.sessions.trace import load_trace
from tests.agent.conftest import LANE
from tests.hostile import refused

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def lane(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The lane layout and its exact value maps."""
    folder = tmp_path_factory.mktemp("lane")
    layout_file = folder / "lane.txt"
    layout_file.write_text(LANE, encoding="utf-8")
    value_maps = folder / "value_maps"
    assert main(["train", "--exact", "--layout", str(layout_file), "--out", str(value_maps)]) == 0
    return layout_file, value_maps


@pytest.fixture(scope="module")
def run(lane: tuple[Path, Path], tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One session with every output, without commitment and with a slower decay."""
    out = tmp_path_factory.mktemp("simulate") / "run"
    flags = ("--no-commitment", "--set", "agent.decay=0.4", "--set", "world.max_steps=400")
    assert _simulate(lane, out, *flags) == 0
    return out


def _simulate(lane: tuple[Path, Path], out: Path, *flags: str) -> int:
    layout_file, value_maps = lane
    args = ["simulate", "--value-maps", str(value_maps), "--layout", str(layout_file)]
    return main([*args, "--out", str(out), "--moving", "2", "--seed", "1", *flags])


def _names(folder: Path) -> set[str]:
    return {path.name for path in folder.iterdir()}


def test_the_folder_holds_what_an_experiment_writes(run: Path) -> None:
    # no temporary left; provenance.json: what made the folder
    assert _names(run) == {*SESSION_OUTPUTS, PROVENANCE, LOCK_FILE, MANIFEST_FILE}
    assert set(SESSION_OUTPUTS) == {
        "config.toml",
        "summary.json",
        "trace.npz",
        "trajectory.png",
        "attention.png",
        "replay.html",
    }
    for name in ("trajectory.png", "attention.png"):
        assert (run / name).read_bytes().startswith(PNG), name
    summary = json.loads((run / "summary.json").read_text(encoding="utf-8"))
    assert summary["commitment"] is False and summary["layout"] == "lane"
    trace = load_trace(run / "trace.npz")
    assert len(trace["energy"]) == summary["steps"]
    manifest = json.loads((run / MANIFEST_FILE).read_text(encoding="utf-8"))
    assert manifest["kind"] == "simulate"
    assert set(manifest["files"]) == {*SESSION_OUTPUTS, PROVENANCE}
    assert manifest["pending"] == []


def test_config_toml_holds_the_world_and_agent_the_session_used(run: Path) -> None:
    config = tomllib.loads((run / "config.toml").read_text(encoding="utf-8"))
    assert set(config) == {"world", "agent"}
    assert config["agent"]["commitment"] is False  # from --no-commitment
    assert config["agent"]["decay"] == 0.4  # from --set
    assert config["world"]["max_steps"] == 400
    assert config["world"]["max_energy"] == 1000  # a default, written out
    assert config["agent"]["rule"] == "attention"


def test_config_toml_read_back_gives_the_same_session_byte_for_byte(
    run: Path, lane: tuple[Path, Path], tmp_path: Path
) -> None:
    again = tmp_path / "again"
    assert _simulate(lane, again, "--config", str(run / "config.toml")) == 0
    for name in SESSION_OUTPUTS:
        assert (again / name).read_bytes() == (run / name).read_bytes(), name


def test_the_replay_page_is_self_contained_and_shows_the_trace(run: Path) -> None:
    page = (run / "replay.html").read_text(encoding="utf-8")
    assert not re.search(r"https?://", page)
    assert not re.search(r"""<(script|link|img|iframe)[^>]+(src|href)=["'](?!data:)""", page)
    assert "default-src 'none'" in page  # the page may ask for nothing
    data = re.search(r'<script id="trace-data" type="application/json">(.*?)</script>', page, re.S)
    assert data is not None
    meta = json.loads(data.group(1))["meta"]
    trace = load_trace(run / "trace.npz")
    assert meta["steps"] == len(trace["energy"])
    assert meta["goal_ids"] == [str(goal) for goal in trace["goal_ids"]]


def test_the_page_is_the_one_replay_makes_of_the_trace(run: Path, tmp_path: Path) -> None:
    page = tmp_path / "page.html"
    assert main(["replay", str(run / "trace.npz"), "--html", str(page)]) == 0
    assert page.read_bytes() == (run / "replay.html").read_bytes()


def test_no_html_and_no_plots_leave_them_out(lane: tuple[Path, Path], tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert _simulate(lane, out, "--no-html") == 0
    assert "replay.html" not in _names(out)
    assert {"trajectory.png", "attention.png", "config.toml", "summary.json"} <= _names(out)
    assert _simulate(lane, out, "--no-plots", "--no-html", "--force") == 0
    kept = {"config.toml", "summary.json", "trace.npz", PROVENANCE}
    assert _names(out) == {*kept, LOCK_FILE, MANIFEST_FILE}
    manifest = json.loads((out / MANIFEST_FILE).read_text(encoding="utf-8"))
    assert set(manifest["files"]) == kept


def test_a_rerun_without_the_page_removes_the_earlier_one(
    lane: tuple[Path, Path], tmp_path: Path
) -> None:
    out = tmp_path / "run"
    assert _simulate(lane, out) == 0
    assert (out / "replay.html").is_file()
    assert _simulate(lane, out, "--no-html", "--force") == 0  # its earlier page: not this one's
    assert "replay.html" not in _names(out)
    assert "replay.html" not in json.loads((out / MANIFEST_FILE).read_text("utf-8"))["files"]


@pytest.mark.parametrize("name", ["replay.html", "config.toml", "attention.png", "trace.npz"])
def test_a_rerun_into_a_folder_with_a_foreign_file_is_refused(
    lane: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str
) -> None:
    layout_file, value_maps = lane
    out = tmp_path / "run"
    assert _simulate(lane, out) == 0
    (out / name).write_bytes(b"mine\n")  # a file of the user's under a name simulate writes
    before = {path.name: path.read_bytes() for path in out.iterdir() if path.name != LOCK_FILE}
    argv = ["simulate", "--value-maps", str(value_maps), "--layout", str(layout_file)]
    err = refused([*argv, "--out", str(out), "--moving", "2", "--seed", "1"], capsys)
    assert err == (
        f"{out / name}: has changed since attentional wrote it; move it away or use another --out"
    )
    after = {path.name: path.read_bytes() for path in out.iterdir() if path.name != LOCK_FILE}
    assert after == before  # nothing touched


def test_a_fresh_folder_with_a_hand_written_page_is_refused(
    lane: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    layout_file, value_maps = lane
    out = tmp_path / "run"
    out.mkdir()
    (out / "replay.html").write_text("<p>my notes</p>\n", encoding="utf-8")
    argv = ["simulate", "--value-maps", str(value_maps), "--layout", str(layout_file)]
    err = refused(
        [*argv, "--out", str(out), "--no-html"], capsys
    )  # even when it would not write it
    assert err.startswith(f"{out / 'replay.html'}: was not written by attentional"), err
    assert (out / "replay.html").read_text(encoding="utf-8") == "<p>my notes</p>\n"
    assert not (out / "summary.json").exists()
