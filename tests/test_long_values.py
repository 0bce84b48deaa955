"""A bad value is quoted in at most 80 characters, wherever it comes from."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tests.hostile import refused

LONG = "x" * 300


def _longest_run(text: str) -> int:
    return max((len(run) for run in re.findall(r"x+", text)), default=0)


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--value-maps", "{tmp}", "--rule", LONG, "--out", "{tmp}/o"],
        ["experiment", "compare", "--rules", f"attention,,{LONG}", "--out", "{tmp}/o"],
        ["experiment", "compare", "--rules", f"attention,{LONG}", "--out", "{tmp}/o"],
        ["replay", "{tmp}/t.npz", "--html", f"{{tmp}}/{LONG[:200]}.htm"],
    ],
    ids=["rule", "rules-empty", "rules-unknown", "replay-suffix"],
)
def test_a_long_bad_value_is_cut_to_80_characters(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    err = refused([a.replace("{tmp}", str(tmp_path)) for a in argv], capsys)
    assert 0 < _longest_run(err) <= 80, err
