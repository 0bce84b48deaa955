"""``attentional simulate --rule NAME``: the rule reaches the agent; an unknown one is one line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.learning.levels import available_levels
from attentional.sessions.trace import load_trace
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


@pytest.fixture(scope="module")
def lane_maps_without_joint(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("nojoint")
    layout = folder / "lane.txt"
    layout.write_text(LANE, encoding="utf-8")
    maps = folder / "value_maps"
    assert main(["train", "--exact", "--layout", str(layout), "--out", str(maps)]) == 0
    return layout, maps


def test_joint_without_its_table_is_one_line_saying_how_to_make_it(
    lane_maps_without_joint: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _, maps = lane_maps_without_joint
    capsys.readouterr()
    assert _simulate(lane_maps_without_joint, tmp_path / "out", "--rule", "joint") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"{maps / 'joint-exact.npz'}: no joint table for level exact: ")
    assert f"`attentional train --joint --exact --out {maps}`" in err
    assert not (tmp_path / "out" / "summary.json").exists()


def test_train_joint_writes_its_tables_beside_the_maps_and_simulate_reads_them(
    tmp_path: Path,
) -> None:
    layout = tmp_path / "lane.txt"
    layout.write_text(LANE, encoding="utf-8")
    maps = tmp_path / "value_maps"
    common = ["--layout", str(layout), "--out", str(maps)]
    assert main(["train", *common, "--iterations", "2000", "--snapshots", "1000"]) == 0
    assert main(["train", "--joint", *common, "--iterations", "2000", "--snapshots", "1000"]) == 0
    # The lane has 7 value maps: the joint tables of levels 1000 and 2000 get 7x the updates.
    assert sorted(p.name for p in maps.glob("joint-*.npz")) == [
        "joint-14000.npz",
        "joint-7000.npz",
    ]
    assert available_levels(maps) == [1000, 2000]  # the joint's files are not levels
    assert main(["train", "--joint", "--exact", *common]) == 0
    assert (maps / "joint-exact.npz").exists() and not (maps / "goto_A-exact.npz").exists()
    lane = (layout, maps)
    assert _simulate(lane, tmp_path / "learned", "--rule", "joint") == 0  # level 2000
    summary = json.loads((tmp_path / "learned" / "summary.json").read_text("utf-8"))
    assert (summary["rule"], summary["level"]) == ("joint", 2000)
    # The exact joint table delivers on the lane even beside poor separate maps: they only
    # feed the goals' indices in the trace, the joint table acts.
    assert main(["train", "--exact", *common]) == 0
    assert _simulate(lane, tmp_path / "exact", "--rule", "joint", "--level", "exact") == 0
    summary = json.loads((tmp_path / "exact" / "summary.json").read_text("utf-8"))
    assert summary["deliveries"] == 10


def test_train_joint_takes_no_value_maps(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    argv = ["train", "--joint", "--value-maps", "goto_A", "--out", str(tmp_path / "m")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("--joint: takes no --value-maps")


def test_the_rule_flag_s_help_lists_every_registered_rule_in_order() -> None:
    import inspect

    from attentional.arbitration import RULES
    from attentional.cli.simulate import simulate

    annotation = inspect.signature(simulate, eval_str=True).parameters["rule"].annotation
    [option] = [extra for extra in annotation.__metadata__ if hasattr(extra, "help")]
    listed = option.help.split(": ", 1)[1].split(" (default")[0].split(", ")
    assert listed == list(RULES)
