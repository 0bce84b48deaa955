"""``attentional simulate --rule NAME``: the rule reaches the agent; an unknown one is one line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.experiments.trace import load_trace
from tests.agent.conftest import LANE


@pytest.fixture(scope="module")
def lane_maps(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("rule")
    layout = folder / "lane.txt"
    layout.write_text(LANE, encoding="utf-8")
    maps = folder / "value_maps"
    assert main(["train", "--exact", "--layout", str(layout), "--out", str(maps)]) == 0
    return layout, maps


def _simulate(lane_maps: tuple[Path, Path], out: Path, *flags: str) -> int:
    layout, maps = lane_maps
    args = ["simulate", "--value-maps", str(maps), "--layout", str(layout), "--out", str(out)]
    return main([*args, "--moving", "1", *flags])


@pytest.mark.parametrize("rule", ["negotiated_w", "priority"])
def test_the_rule_runs_the_session_and_is_recorded(
    lane_maps: tuple[Path, Path], tmp_path: Path, rule: str
) -> None:
    assert _simulate(lane_maps, tmp_path, "--rule", rule) == 0
    summary = json.loads((tmp_path / "summary.json").read_text("utf-8"))
    assert summary["rule"] == rule
    assert summary["deliveries"] == 10
    assert str(load_trace(tmp_path / "trace.npz")["rule"]) == rule


def test_the_config_names_the_rule_when_the_flag_does_not(
    lane_maps: tuple[Path, Path], tmp_path: Path
) -> None:
    assert _simulate(lane_maps, tmp_path, "--set", "agent.rule=top_q") == 0
    assert json.loads((tmp_path / "summary.json").read_text("utf-8"))["rule"] == "top_q"


@pytest.mark.parametrize(
    ("flags", "where"),
    [(("--rule", "nope"), "--rule"), (("--set", "agent.rule=nope"), "agent.rule")],
)
def test_an_unknown_rule_is_one_line_listing_the_known_ones(
    lane_maps: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    flags: tuple[str, str],
    where: str,
) -> None:
    capsys.readouterr()
    assert _simulate(lane_maps, tmp_path / "out", *flags) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"{where}: unknown rule 'nope' (known: attention, greatest_mass, ")
    assert "negotiated_w, priority, top_q" in err
    assert not (tmp_path / "out" / "summary.json").exists()
