"""The files in examples/ stay valid as the code changes."""

from pathlib import Path

import pytest

from attentional.agent.tree import load_tree
from attentional.attentional_agent import AttentionalAgent
from attentional.cli import main
from attentional.learning.config import TrainingConfig
from attentional.learning.training import exact_value_maps
from attentional.sessions.config import load_config
from attentional.world.config import WorldConfig
from attentional.world.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_the_example_scenario_loads_with_its_three_objects():
    scenario = load_scenario(EXAMPLES / "crossings.toml")
    assert scenario.layout.name == "fig2"
    assert scenario.moving_objects is not None
    assert [obj.kind for obj in scenario.moving_objects] == ["patrol", "patrol", "loop"]
    assert [obj.erratic for obj in scenario.moving_objects] == [False, True, False]


def test_the_example_tree_adds_one_goal_the_agent_accepts():
    tree = load_tree(EXAMPLES / "two_avoid_mobj.toml")
    shipped = load_tree()
    assert [g.id for g in tree.goal] == [*(g.id for g in shipped.goal), "avoid_mobj_2"]
    assert tree.intrinsic_weights()["avoid_mobj_2"] == 10 / 62
    layout = load_scenario(EXAMPLES / "crossings.toml").layout
    value_maps = exact_value_maps(layout, TrainingConfig(), WorldConfig())
    agent = AttentionalAgent(layout, value_maps, tree=tree)
    assert agent.goal("avoid_mobj_2").parent is agent.goal("collision_avoidance")


def test_the_example_config_is_valid():
    config = load_config(EXAMPLES / "quick.toml")
    assert config.experiment.simulations == 10
    assert config.levels() == [500_000, 1_000_000, 2_000_000, "exact"]
    assert config.agent.commitment is False


def test_the_quick_example_prints_a_number_in_every_cell(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Some 15 s on 2 cores: at each level some simulations have a recharge cycle to compare.
    out = tmp_path / "quick"
    argv = ["experiment", "fig3", "--config", str(EXAMPLES / "quick.toml"), "--out", str(out)]
    capsys.readouterr()
    assert main([*argv, "--workers", "2"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith("│")]
    assert len(rows) == 4
    for row in rows:
        cells = [cell.strip() for cell in row.strip("│").split("│")]
        assert len(cells) == 11 and "-" not in cells, row  # the ratio in steps too
