"""Flags and settings that contradict, lists that are sets given a value twice, sweep keys that
change nothing: one line, status 2, before anything runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from attentional.errors import InputError
from tests.agent.conftest import LANE
from tests.hostile import refused, verdict

KIND = "contradictions"
"""The tally's name of these tries."""


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    lane = tmp_path / "lane.txt"
    lane.write_text(LANE)
    scenario = tmp_path / "scenario.toml"
    scenario.write_text(
        f'layout = "{lane}"\n[[moving]]\nkind = "patrol"\nstart = [0, 3]\nend = [0, 6]\n'
    )
    return {"lane": lane, "scenario": scenario, "maps": tmp_path / "maps", "out": tmp_path / "o"}


def _simulate(files: dict[str, Path], *flags: str) -> list[str]:
    return ["simulate", "--value-maps", str(files["maps"]), "--out", str(files["out"]), *flags]


def test_a_scenario_with_a_layout(files: dict[str, Path], capsys) -> None:
    argv = _simulate(files, "--scenario", str(files["scenario"]), "--layout", "fig2")
    assert refused(argv, capsys, KIND) == (
        "--layout: a scenario brings its layout: give --scenario or --layout"
    )


def test_moving_objects_over_a_scenario_s_own_unless_asked(files: dict[str, Path], capsys) -> None:
    argv = _simulate(files, "--scenario", str(files["scenario"]), "--moving", "4")
    assert refused(argv, capsys, KIND) == (
        "--moving: the scenario says its moving objects; --moving would replace them"
        " (add --replace-moving to do so)"
    )
    # asked for: the command goes on (to the missing value maps, here)
    err = refused([*argv, "--replace-moving"], capsys, KIND)
    assert err.startswith(f"{files['maps']}: ") and "--moving" not in err


def test_replace_moving_without_a_scenario(files: dict[str, Path], capsys) -> None:
    argv = _simulate(files, "--replace-moving", "--moving", "2")
    assert refused(argv, capsys, KIND) == (
        "--replace-moving: replaces a scenario's objects: give --scenario"
    )


def _train(files: dict[str, Path], *flags: str) -> list[str]:
    return ["train", "--layout", str(files["lane"]), "--out", str(files["maps"]), *flags]


def test_a_value_map_named_twice(files: dict[str, Path], capsys) -> None:
    err = refused(_train(files, "--value-maps", "goto_A,goto_B,goto_A"), capsys, KIND)
    assert err == "--value-maps: goto_A is named twice (a list of distinct maps)"
    assert not files["maps"].exists()


def test_a_snapshot_given_twice(files: dict[str, Path], capsys) -> None:
    err = refused(_train(files, "--iterations", "3000", "--snapshots", "1000,1000"), capsys, KIND)
    assert err == "--snapshots: snapshots: 1000 is listed twice (each value once)"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[training]\niterations = 2000\nsnapshots = [1000, 5000]\n", "5000 above the 2000"),
        ("[training]\nsnapshots = [1000, 1000]\n", "1000 is listed twice"),
    ],
    ids=["snapshots-above-iterations", "snapshots-twice"],
)
def test_a_training_config_the_flags_would_refuse(
    text: str, message: str, files: dict[str, Path], tmp_path: Path, capsys
) -> None:
    config = tmp_path / "training.toml"
    config.write_text(text)
    err = refused(_train(files, "--config", str(config)), capsys, KIND)
    assert err.startswith(f"{config}:") and message in err, err


@pytest.mark.parametrize(
    ("setting", "message"),
    [
        ("experiment.experience_levels=[0, 50, 0]", "0 is listed twice"),
        ('experiment.fm_modes=["none", "none"]', "none listed more than once"),
    ],
)
def test_an_experiment_list_with_a_value_twice(
    setting: str, message: str, capsys, tmp_path
) -> None:
    argv = ["experiment", "forward-models", "--set", setting, "--out", str(tmp_path / "fm")]
    err = refused(argv, capsys, KIND)
    assert err.startswith(f"--set {setting}:") and message in err, err


def test_a_goals_tree_tie_order_with_a_goal_twice(tmp_path: Path) -> None:
    from importlib import resources

    from attentional.agent.tree import load_tree

    shipped = resources.files("attentional.data").joinpath("goals.toml").read_text("utf-8")
    tree = tmp_path / "goals.toml"
    lines = [line for line in shipped.splitlines() if not line.startswith("tie_order")]
    tree.write_text('tie_order = ["transport", "transport"]\n' + "\n".join(lines) + "\n")
    assert verdict(KIND, lambda: load_tree(tree)) is None
    with pytest.raises(InputError, match=r"tie_order\.1: 'transport' is listed twice"):
        load_tree(tree)


@pytest.mark.parametrize(
    ("key", "reader"),
    [
        ("compare.rules", "compare"),
        ("experiment.fm_modes", "forward-models"),
        ("experiment.experience_levels", "forward-models"),
    ],
)
def test_a_sweep_over_a_key_no_session_reads(key: str, reader: str, tmp_path: Path, capsys) -> None:
    grid = tmp_path / "grid.toml"
    value = '[["attention"], ["top_q"]]' if key == "compare.rules" else '[["none"], ["random"]]'
    if key == "experiment.experience_levels":
        value = "[[0], [50]]"
    grid.write_text(f'[sweep]\n"{key}" = {value}\n')
    err = refused(["sweep", str(grid), "--out", str(tmp_path / "s")], capsys, KIND)
    assert err == (
        f'{grid}: [sweep] "{key}": changes nothing in a sweep: only'
        f" `attentional experiment {reader}` reads it"
    )
    assert not (tmp_path / "s").exists()
