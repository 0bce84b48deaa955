"""A folder of value maps: the levels it holds, the one to load, its quality.json."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from attentional.errors import InputError
from attentional.learning.levels import (
    QUALITY_FILE,
    QualityFile,
    available_levels,
    choose_level,
    default_level,
    parse_level,
    prepare_folder,
    read_quality,
)
from tests.learning.conftest import ROOMS_15X10, layout_of


def _folder(tmp_path: Path, *names: str) -> Path:
    folder = tmp_path / "maps"
    folder.mkdir()
    for name in names:
        (folder / name).write_bytes(b"")
    return folder


def test_levels_are_counts_ascending_then_exact(tmp_path):
    folder = _folder(
        tmp_path,
        "goto_B-500000.npz",
        "goto_B-exact.npz",
        "energy-250000.npz",
        "goto_B-500000.json",
        "quality.json",
        "notes.txt",
    )
    assert available_levels(folder) == [250_000, 500_000, "exact"]
    assert default_level(folder) == 500_000


def test_a_folder_of_exact_maps_only_defaults_to_exact(tmp_path):
    assert default_level(_folder(tmp_path, "goto_B-exact.npz")) == "exact"


@pytest.mark.parametrize(
    ("names", "wanted", "message"),
    [
        ((), None, "holds no value maps (run `attentional train` first)"),
        (("goto_B-exact.npz",), 1000, "holds no value maps at level 1000 (levels there: exact)"),
        (("goto_B-1000.npz",), "exact", "at level exact (levels there: 1000)"),
        (("goto_B-optimal.npz",), "exact", "named *-optimal.npz by an older version"),
        (("goto_B-optimal.npz",), None, "named *-optimal.npz by an older version"),
    ],
)
def test_a_level_the_folder_does_not_hold_is_one_line(tmp_path, names, wanted, message):
    folder = _folder(tmp_path, *names)
    with pytest.raises(InputError, match=re.escape(message)):
        choose_level(folder, wanted)


def test_no_folder_is_one_line(tmp_path):
    with pytest.raises(InputError, match="no such folder of value maps"):
        available_levels(tmp_path / "nowhere")


@pytest.mark.parametrize(("text", "level"), [("exact", "exact"), ("1", 1), ("250000", 250_000)])
def test_parse_level(text, level):
    assert parse_level(text) == level


@pytest.mark.parametrize("text", ["0", "-5", "optimal", "1e6", "²", "", "12a", "x" * 200])
def test_a_bad_level_is_refused_naming_the_flag(text):
    with pytest.raises(InputError) as caught:
        parse_level(text)
    assert caught.value.source == "--level"
    assert len(caught.value.one_line()) < 140


@pytest.mark.parametrize(("text", "guessed"), [("exat", True), ("Exact", True), ("optimal", False)])
def test_a_mistyped_exact_is_named(text, guessed):
    with pytest.raises(InputError) as caught:
        parse_level(text)
    assert caught.value.message.endswith(" (did you mean exact?)") == guessed


def test_quality_merges_into_what_is_there(tmp_path):
    folder = _folder(tmp_path)
    (folder / QUALITY_FILE).write_text(json.dumps({"goto_A": {"exact": {"path_ratio": 1.0}}}))
    quality = QualityFile(folder)
    quality.record("goto_B", "1000", {"greedy_success": 0.5, "path_ratio": None})
    quality.record("goto_A", "1000", {"greedy_success": 1.0, "path_ratio": 0.9})
    quality.save()
    assert read_quality(folder / QUALITY_FILE) == {
        "goto_A": {
            "exact": {"path_ratio": 1.0},
            "1000": {"greedy_success": 1.0, "path_ratio": 0.9},
        },
        "goto_B": {"1000": {"greedy_success": 0.5, "path_ratio": None}},
    }


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("{not json", ":1:2: not valid JSON"),
        ("[1, 2]", "not a quality file"),
        ('{"goto_B": 3}', "not a quality file"),
        ('{"goto_B": {"1000": 3}}', "not a quality file"),
    ],
)
def test_a_bad_quality_file_is_one_line(tmp_path, text, message):
    path = tmp_path / QUALITY_FILE
    path.write_text(text)
    with pytest.raises(InputError, match=message):
        read_quality(path)


def test_a_folder_of_another_layout_is_refused(tmp_path, tiny):
    folder = _folder(tmp_path)
    rooms = layout_of(ROOMS_15X10, "rooms")
    (folder / "goto_B-exact.json").write_text(
        json.dumps({"layout": "rooms", "layout_hash": rooms.content_hash()})
    )
    with pytest.raises(InputError, match="holds value maps of layout 'rooms'"):
        prepare_folder(folder, tiny)
    assert prepare_folder(folder, rooms).quality == {}


def test_a_file_is_not_a_folder(tmp_path, tiny):
    (tmp_path / "x").write_text("")
    with pytest.raises(InputError, match="--out is not a folder"):
        prepare_folder(tmp_path / "x", tiny)
