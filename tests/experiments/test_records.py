"""Records read back by a resumed run, and the files a run reads: every fault is one line."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import pytest

from tests.experiments.conftest import SMALL
from tests.hostile import refused

RECORD = "simulations/sim-00000-00001.json"
"""The record of simulation 1's session at the first level (5000 updates)."""


def _files(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name != ".attentional.lock"
    }


def _edited(record: dict[str, Any], change: str) -> Any:
    session = record["session"]
    if change == "no session":
        del record["session"]
    elif change == "a key missing":
        del session["steps"]
    elif change == "a string for a count":
        session["steps"] = "many"
    elif change == "a float for a count":
        session["deliveries"] = 2.5
    elif change == "a negative count":
        session["collisions_mobj"] = -1
    elif change == "an unknown outcome":
        session["outcome"] = "won"
    elif change == "a list for a session":
        record["session"] = [1, 2]
    elif change == "NaN":
        session["mean_recharge_cycle_length"] = float("nan")
    elif change == "another simulation":
        record["simulation"] = 2
    elif change == "another seed":
        record["seed"] = 99
    elif change == "a bool for the simulation":
        record["simulation"] = True
    elif change == "no value maps":
        del record["value_maps"]
    return record


EDITS = [
    "no session",
    "a key missing",
    "a string for a count",
    "a float for a count",
    "a negative count",
    "an unknown outcome",
    "a list for a session",
    "NaN",
    "another simulation",
    "another seed",
    "a bool for the simulation",
    "no value maps",
]


@pytest.mark.parametrize("change", EDITS)
def test_an_edited_record_is_one_line_and_nothing_is_written(
    change: str, fig3_one_worker: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "run"
    shutil.copytree(fig3_one_worker, folder)
    path = folder / RECORD
    path.write_text(json.dumps(_edited(json.loads(path.read_text("utf-8")), change)), "utf-8")
    before = _files(folder)
    err = refused(["experiment", "fig3", "--out", str(folder), *SMALL, "--workers", "1"], capsys)
    # NaN is not JSON: refused as the file is read, before its fields are looked at.
    what = "not a simulation record" if change == "NaN" else "not a record this run can use"
    assert err.startswith(f"{path}: {what} ("), err
    assert err.endswith("); delete it to run that simulation again"), err
    assert _files(folder) == before


RECORD_IDS = ["truncated", "empty", "binary", "deep-array", "deep-object", "array", "string"]
RECORD_IDS += ["beyond-64-bits", "nan"]


@pytest.mark.parametrize(
    ("content", "why"),
    [
        (b'{"fingerprint": "', "not valid JSON"),
        (b"", "not valid JSON"),
        (b"\xff\xfe\x00\x01 binary", "not UTF-8 text"),
        (b"[" * 100_000, "nested too deeply"),
        (b'{"a": ' * 50_000, "nested too deeply"),
        (b"[1, 2]", "not a JSON object"),
        (b'"text"', "not a JSON object"),
        (b'{"session": {"steps": 99999999999999999999}}', "the integer 99999999999999999999 does"),
        (b'{"session": {"steps": NaN}}', "NaN is not a number JSON allows"),
    ],
    ids=RECORD_IDS,
)
def test_a_record_that_is_not_one_is_one_line(
    content: bytes,
    why: str,
    fig3_one_worker: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    folder = tmp_path / "run"
    shutil.copytree(fig3_one_worker, folder)
    (folder / RECORD).write_bytes(content)
    before = _files(folder)
    err = refused(["experiment", "fig3", "--out", str(folder), *SMALL, "--workers", "1"], capsys)
    assert err.startswith(f"{folder / RECORD}: not a simulation record ({why}"), err
    assert _files(folder) == before


def test_a_folder_where_a_record_should_be_is_one_line(
    fig3_one_worker: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "run"
    shutil.copytree(fig3_one_worker, folder)
    (folder / RECORD).unlink()
    (folder / RECORD).mkdir()
    err = refused(["experiment", "fig3", "--out", str(folder), *SMALL, "--workers", "1"], capsys)
    assert err.startswith(f"{folder / RECORD}: cannot read it: Is a directory"), err


# --- the files and values a run reads ----------------------------------------------------------


@pytest.mark.parametrize(
    "value",
    ["[" * 5000, "{a = " * 5000, '"a\\u0000b"', "a\x00b", '"a\\nb"'],
    ids=["deep-array", "deep-table", "escaped-nul", "nul", "escaped-newline"],
)
def test_a_hostile_set_value_is_one_line(
    value: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    for field in ("experiment.layout", "experiment.goals"):
        argv = ["experiment", "fig3", "--out", str(out), "--set", f"{field}={value}"]
        err = refused(argv, capsys)
        assert err.startswith("--set "), err
    assert not out.exists()


@pytest.mark.parametrize("field", ["layout", "goals"])
def test_a_nul_in_a_path_of_a_config_file_is_one_line(
    field: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = tmp_path / "config.toml"
    config.write_text(f'[experiment]\n{field} = "maps/a\\u0000b.txt"\n', encoding="utf-8")
    out = tmp_path / "out"
    err = refused(["experiment", "fig3", "--out", str(out), "--config", str(config)], capsys)
    assert err.startswith(f"{config}:2:"), err
    assert "control characters" in err
    assert not out.exists()


def _config_file(tmp_path: Path, kind: str) -> Path:
    path = tmp_path / f"config-{kind}.toml"
    if kind == "folder":
        path.mkdir()
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "device":
        return Path("/dev/zero")
    elif kind == "huge":
        with path.open("wb") as handle:
            handle.truncate(9 * 1024 * 1024)
    elif kind == "loop":
        path.symlink_to(path)
    elif kind == "dangling":
        path.symlink_to(tmp_path / "nowhere.toml")
    return path


@pytest.mark.parametrize(
    ("kind", "why"),
    [
        ("folder", "not a regular file"),
        ("fifo", "not a regular file"),
        ("device", "not a regular file"),
        ("huge", "larger than 8388608 bytes"),
        ("loop", "a symbolic link loop"),
        ("dangling", "no such config file"),
    ],
)
def test_a_config_that_is_no_file_is_one_line_at_once(
    kind: str, why: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = _config_file(tmp_path, kind)
    out = tmp_path / "out"
    err = refused(["experiment", "fig3", "--out", str(out), "--config", str(config)], capsys)
    assert err.startswith(f"{config}: "), err
    assert why in err, err


def test_a_byte_order_mark_is_skipped(tmp_path: Path) -> None:
    from attentional.sessions.config import load_config

    config = tmp_path / "bom.toml"
    config.write_bytes(b"\xef\xbb\xbf[experiment]\nsimulations = 3\n")
    assert load_config(config).experiment.simulations == 3


def test_world_check_names_a_symbolic_link_loop(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    loop = tmp_path / "loop.txt"
    loop.symlink_to(loop)
    err = refused(["world", "check", str(loop)], capsys)
    assert err == f"{loop}: cannot read the layout: a symbolic link loop"


def test_a_session_row_holds_the_summary_then_the_row_measures_and_nothing_else() -> None:
    from attentional.sessions.config import load_config
    from attentional.sessions.session import SUMMARY_KEYS
    from attentional.sessions.simulation import ROW_MEASURES, level_value_maps, run_level

    config = load_config(
        None, ["training.iterations=200", "training.snapshots=[]", "world.max_steps=40"]
    )
    row, _ = run_level(config, 0, level_value_maps(config, 0)[200])
    assert set(row) == {"outcome", "moving_objects", *SUMMARY_KEYS, *ROW_MEASURES}


def test_a_folder_edited_between_two_resumes_loses_nothing_and_finishes_once_put_back(
    fig3_one_worker: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # A record edited to hold an integer above int64: the rerun read it, then failed in
    # pyarrow's table after removing the finished folder's summary.json.
    folder = tmp_path / "run"
    shutil.copytree(fig3_one_worker, folder)
    finished = _files(folder)
    assert "summary.json" in finished
    path = folder / RECORD
    original = path.read_bytes()
    record = json.loads(original)
    argv = ["experiment", "fig3", "--out", str(folder), *SMALL, "--workers", "1"]
    for edit in ("steps", "deliveries", "fingerprint"):
        edited = json.loads(json.dumps(record))
        if edit == "fingerprint":
            edited["fingerprint"] = "0" * 64
        else:
            edited["session"][edit] = 2**64
        path.write_text(json.dumps(edited), "utf-8")
        before = _files(folder)
        err = refused(argv, capsys, "results folder")
        assert err.startswith(f"{path}: "), err
        assert _files(folder) == before  # no summary, no record removed
    path.write_bytes(original)
    from attentional.cli import main

    assert main(argv) == 0
    after = _files(folder)
    assert after.keys() == finished.keys()
    # The same results; provenance.json says the command of this rerun (and the manifest its hash).
    changed = {name for name in finished if after[name] != finished[name]}
    assert changed <= {"provenance.json", ".attentional.json"}
    config = [json.loads(files["provenance.json"])["config"] for files in (after, finished)]
    assert config[0] == config[1]
