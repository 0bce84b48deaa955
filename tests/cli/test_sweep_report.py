"""The sweep's console report counts in words that agree with their numbers."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest

from attentional.cli.sweep import _print


def test_one_of_each_is_said_in_the_singular(capsys: pytest.CaptureFixture[str]) -> None:
    checked = SimpleNamespace(simulations=1, blocks=1, grid_keys=lambda: ["level"])
    summary = SimpleNamespace(points=1, point_summaries=[], paired=())
    result = SimpleNamespace(ran=1, reused=0, value_map_sets=1)
    _print(checked, summary, Path("runs/one"), 0.5, result)
    out = " ".join(capsys.readouterr().out.split())
    assert "Sweep: 1 grid point x 1 simulation" in out
    assert "1 simulation run, 0 already there, 1 set of value maps made;" in out
