"""``attentional simulate`` with value maps of one attention range R or another, one horizon
of the avoid_mobj map or another."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.learning.files import load_value_map
from tests.agent.conftest import LANE


@pytest.fixture(scope="module")
def lane(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("lane")
    (folder / "lane.txt").write_text(LANE, encoding="utf-8")
    (folder / "r4.toml").write_text("[agent]\nattention_range = 4\n", encoding="utf-8")
    (folder / "k3.toml").write_text("[agent]\navoid_mobj_horizon = 3\n", encoding="utf-8")
    for name, extra in (
        ("r3", []),
        ("r4", ["--config", str(folder / "r4.toml")]),
        ("k3", ["--config", str(folder / "k3.toml")]),
    ):
        args = ["train", "--exact", "--layout", str(folder / "lane.txt")]
        assert main([*args, "--out", str(folder / name), *extra]) == 0
    return folder


def _simulate(lane: Path, maps: str, out: Path, *flags: str) -> int:
    args = ["simulate", "--value-maps", str(lane / maps), "--layout", str(lane / "lane.txt")]
    return main([*args, "--out", str(out), "--moving", "2", "--seed", "1", *flags])


def test_train_builds_the_avoid_maps_for_the_configured_r(lane):
    assert load_value_map(lane / "r4" / "avoid_mobj-exact.npz").q.shape == (442, 9)
    assert load_value_map(lane / "r4" / "avoid_minus-exact.npz").attention_range == 4
    assert load_value_map(lane / "r3" / "avoid_mobj-exact.npz").q.shape == (226, 9)


def test_an_agent_of_r_4_runs_with_maps_of_r_4(lane, tmp_path):
    out = tmp_path / "run"
    assert _simulate(lane, "r4", out, "--config", str(lane / "r4.toml")) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["deliveries"] == 10 and not summary["depleted"]


@pytest.mark.parametrize(
    ("maps", "flags", "built", "wanted"),
    [
        ("r3", ["--set", "agent.attention_range=4"], 3, 4),
        ("r4", [], 4, 3),
    ],
)
def test_maps_of_another_r_are_refused_in_one_line(
    lane, tmp_path, capsys, maps, flags, built, wanted
):
    capsys.readouterr()
    out = tmp_path / "refused"
    assert _simulate(lane, maps, out, *flags) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert f"avoid_mobj-exact.npz: built for attention range R = {built}" in err
    assert f"but the agent's R is {wanted} (agent.attention_range)" in err


def test_an_agent_of_horizon_3_runs_with_3_step_maps(lane, tmp_path):
    assert load_value_map(lane / "k3" / "avoid_mobj-exact.npz").avoid_mobj_horizon == 3
    out = tmp_path / "run"
    assert _simulate(lane, "k3", out, "--set", "agent.avoid_mobj_horizon=3") == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["deliveries"] == 10 and not summary["depleted"]


@pytest.mark.parametrize(
    ("maps", "flags", "built", "wanted"),
    [
        ("r3", ["--set", "agent.avoid_mobj_horizon=3"], "one-step", "3-step"),
        ("k3", [], "3-step", "one-step"),
    ],
)
def test_maps_of_another_horizon_are_refused_in_one_line(
    lane, tmp_path, capsys, maps, flags, built, wanted
):
    capsys.readouterr()
    out = tmp_path / "refused"
    assert _simulate(lane, maps, out, *flags) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert f"avoid_mobj-exact.npz: is a {built} avoid_mobj map" in err
    assert f"but the agent acts with {wanted} maps (agent.avoid_mobj_horizon" in err


def test_a_need_whose_station_the_layout_lacks_is_named_before_its_maps(
    lane: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    capsys.readouterr()
    water = 'world.needs=[{name = "water", station = "W"}]'
    assert _simulate(lane, "r3", out, "--set", water) == 2
    err = capsys.readouterr().err
    assert err.splitlines() == [
        f"{lane / 'lane.txt'}: world.needs[0] has its station at W, and the layout has no W"
    ]
    assert not out.exists()
