"""The trace (SPEC 3.6) saved and loaded back, bad trace files, and ``attentional simulate``
run in-process on a tiny map with exact maps written by ``attentional train --exact``.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.attentional_agent import AttentionalAgent
from attentional.cli import main
from attentional.errors import InputError
from attentional.sessions.session import SUMMARY_KEYS, run_session
from attentional.sessions.trace import EVENT_KEYS, GOAL_FIELDS, load_trace, save_trace
from attentional.world.config import WorldConfig
from attentional.world.moving import MovingObject, patrol_path
from tests.agent.conftest import CROSSING, LANE, layout_of, value_maps_of

ISSUE_KEYS = (
    "deliveries",
    "depleted",
    "steps",
    "recharges",
    "switches_to_power",
    "avoidance_activations",
    "collisions_mobj",
    "bumps_sobj",
    "touches_minus",
    "collected_plus",
    "min_energy",
)
"""The keys issue 4 (item 7) asks of summary.json."""


@pytest.fixture(scope="module")
def session() -> tuple[dict, dict[str, np.ndarray]]:
    layout = layout_of(CROSSING, "crossing")
    world = WorldConfig(transport_commands=2)
    mobj = MovingObject(1, patrol_path((0, 7), (6, 7)), start=0)
    env = gym.make(ENV_ID, layout=layout, moving=[mobj], config=world)
    agent = AttentionalAgent(layout, value_maps_of(layout), world=world, seed=1)
    result = run_session(env, agent, seed=1)
    assert result.trace is not None
    return result.summary, result.trace.arrays()


def test_the_trace_holds_every_goal_and_every_step(session: tuple) -> None:
    summary, trace = session
    steps, goals = summary["steps"], len(trace["goal_ids"])
    assert goals == 14
    for name in GOAL_FIELDS:
        assert trace[name].shape == (steps, goals)
    for name in ("motor_goal", "motor_leaf", "gripper_leaf", "energy", *EVENT_KEYS, "open_moves"):
        assert trace[name].shape == (steps,)
    # The PICK at A (3, 0), a stay; the object far off: N, NE, E, SE and S are open.
    assert trace["action"][0, 0] == 0 and trace["open_moves"][0] == 5
    # Worked out on every stay (0 to 8 open), and on no other step (-1).
    stayed = trace["action"][:, 0] == 0
    assert set(trace["open_moves"][stayed].tolist()) <= set(range(9))
    assert set(trace["open_moves"][~stayed].tolist()) == {-1}
    assert trace["action"].shape == trace["position"].shape == (steps, 2)
    ids = list(trace["goal_ids"])
    assert tuple(trace["position"][0]) == (3, 0)  # A
    assert trace["energy"][0] == 1000
    assert trace["delivered"].sum() == summary["deliveries"] == 2
    assert trace["collisions_mobj"].sum() == summary["collisions_mobj"]
    assert {ids[i] for i in np.unique(trace["motor_goal"])} <= {
        "transport",
        "power_monitor",
        "collision_avoidance",
    }
    # The avoidance activations are the steps Collision-Avoidance takes the motor over.
    avoiding = trace["motor_goal"] == ids.index("collision_avoidance")
    starts = int(avoiding[0]) + int(np.sum(avoiding[1:] & ~avoiding[:-1]))
    assert starts == summary["avoidance_activations"] >= 1


def test_the_trace_saves_and_loads_back(session: tuple, tmp_path: Path) -> None:
    _, trace = session
    path = tmp_path / "trace.npz"
    save_trace(trace, path)
    loaded = load_trace(path)
    assert sorted(loaded) == sorted(trace)
    for key, array in trace.items():
        assert loaded[key].dtype == array.dtype, key
        assert loaded[key].dtype != object
        np.testing.assert_array_equal(loaded[key], array)
    with np.load(path, allow_pickle=False) as raw:  # plain arrays only
        assert "goal_ids" in raw.files


def test_bad_trace_files_are_input_errors(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="no such trace file"):
        load_trace(tmp_path / "missing.npz")
    text = tmp_path / "text.npz"
    text.write_text("not an archive\n", encoding="utf-8")
    with pytest.raises(InputError, match="not a readable trace"):
        load_trace(text)
    partial = tmp_path / "partial.npz"
    np.savez(partial, format=np.array(2), energy=np.arange(3))
    with pytest.raises(InputError, match="missing rule, layout_name, layout_cells and 22 more"):
        load_trace(partial)
    pickled = tmp_path / "pickled.npz"
    np.savez(pickled, goal_ids=np.array([{"a": 1}], dtype=object))
    with pytest.raises(InputError, match="not a readable trace"):
        load_trace(pickled)
    truncated = tmp_path / "truncated.npz"
    save_trace({"goal_ids": np.array(["a"]), "energy": np.arange(1000)}, truncated)
    truncated.write_bytes(truncated.read_bytes()[:40])
    with pytest.raises(InputError):
        load_trace(truncated)
    assert not zipfile.is_zipfile(text)


# --- attentional simulate ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def maps_dir(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("simulate")
    layout_file = folder / "lane.txt"
    layout_file.write_text(LANE, encoding="utf-8")
    value_maps = folder / "value_maps"
    assert main(["train", "--exact", "--layout", str(layout_file), "--out", str(value_maps)]) == 0
    return layout_file, value_maps


def _simulate(layout_file: Path, value_maps: Path, out: Path, *flags: str) -> int:
    args = ["simulate", "--value-maps", str(value_maps), "--layout", str(layout_file)]
    return main([*args, "--out", str(out), *flags])


def test_simulate_writes_the_summary_and_the_trace(
    maps_dir: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    layout_file, maps = maps_dir
    out = tmp_path / "run"
    assert _simulate(layout_file, maps, out, "--seed", "3", "--moving", "2") == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert set(ISSUE_KEYS) <= set(summary)
    assert set(SUMMARY_KEYS) <= set(summary)
    assert summary["deliveries"] == 10
    assert summary["depleted"] is False
    assert summary["level"] == "exact"  # the folder holds only exact maps
    assert summary["moving_objects"] == 2
    assert summary["seed"] == 3
    assert summary["commitment"] is True
    assert 0 < summary["min_energy"] <= 1000
    trace = load_trace(out / "trace.npz")
    assert len(trace["energy"]) == summary["steps"]
    assert trace["delivered"].sum() == 10
    assert "deliveries" in capsys.readouterr().out  # the printed summary
    # Same seed, same summary.
    again = tmp_path / "again"
    assert _simulate(layout_file, maps, again, "--seed", "3", "--moving", "2") == 0
    assert json.loads((again / "summary.json").read_text(encoding="utf-8")) == summary


def test_simulate_flags_reach_the_agent(maps_dir: tuple[Path, Path], tmp_path: Path) -> None:
    layout_file, maps = maps_dir
    out = tmp_path / "ablation"
    flags = ("--seed", "1", "--moving", "0", "--no-commitment", "--pretrain", "20")
    assert _simulate(layout_file, maps, out, *flags, "--level", "exact") == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["commitment"] is False
    assert summary["pretrain_steps"] == 20
    assert summary["moving_objects"] == 0
    assert summary["collisions_mobj"] == 0


def test_simulate_takes_a_scenario_and_world_settings(
    maps_dir: tuple[Path, Path], tmp_path: Path
) -> None:
    layout_file, maps = maps_dir
    scenario = tmp_path / "lane.toml"
    moving = '[[moving]]\nkind = "cells"\ncells = [[0, 5], [0, 6]]\n'
    scenario.write_text(f'layout = "{layout_file.name}"\n\n{moving}', "utf-8")
    (tmp_path / layout_file.name).write_text(layout_file.read_text("utf-8"), "utf-8")
    out = tmp_path / "scenario"
    args = ["simulate", "--value-maps", str(maps), "--scenario", str(scenario), "--out", str(out)]
    assert main([*args, "--set", "world.transport_commands=3"]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["deliveries"] == 3
    assert summary["moving_objects"] == 1


def test_simulate_renders_ansi_live(
    maps_dir: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    layout_file, maps = maps_dir
    flags = ("--moving", "1", "--render", "ansi", "--delay", "0")
    assert _simulate(layout_file, maps, tmp_path / "live", *flags) == 0
    shown = capsys.readouterr().out
    assert "Transport" in shown and "motor:" in shown
    assert "\x1b[" in shown


BAD_FLAGS = [
    (("--level", "many"), "--level"),
    (("--level", "250000"), "250000"),
    (("--render", "rgb"), "--render"),
    (("--seed", "-1"), "--seed"),
    (("--moving", "x"), "--moving"),
    (("--frobnicate",), "frobnicate"),
    (("--goals", "nowhere.toml"), "nowhere.toml"),
]


@pytest.mark.parametrize(("flags", "needle"), BAD_FLAGS, ids=[n for _, n in BAD_FLAGS])
def test_bad_flags_exit_2_with_one_line(
    flags: tuple[str, ...],
    needle: str,
    maps_dir: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    layout_file, maps = maps_dir
    out = tmp_path / "bad"
    capsys.readouterr()
    assert _simulate(layout_file, maps, out, *flags) == 2
    err = capsys.readouterr().err
    assert needle in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not (out / "summary.json").exists()


def test_bad_value_maps_or_layout_exit_2_with_one_line(
    maps_dir: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    layout_file, maps = maps_dir
    other = tmp_path / "other.txt"
    other.write_text(CROSSING, encoding="utf-8")
    cases = [
        (layout_file, tmp_path / "no-maps", "no such folder"),
        (tmp_path / "no-map.txt", maps, "no-map.txt"),
        (other, maps, "goto_A"),  # maps of another layout
    ]
    for layout_path, maps_path, needle in cases:
        capsys.readouterr()
        assert _simulate(layout_path, maps_path, tmp_path / "bad") == 2
        err = capsys.readouterr().err
        assert needle in err, err
        assert err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize("flags", [(), ("--level", "exact")])
def test_a_folder_of_old_optimal_files_gets_a_hint(
    flags: tuple[str, ...],
    maps_dir: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    layout_file, value_maps = maps_dir
    old = tmp_path / "old"
    old.mkdir()
    for path in value_maps.glob("*-exact.*"):
        (old / path.name.replace("-exact.", "-optimal.")).write_bytes(path.read_bytes())
    capsys.readouterr()
    assert _simulate(layout_file, old, tmp_path / "out", *flags) == 2
    assert capsys.readouterr().err == (
        f"{old}: holds exact value maps named *-optimal.npz by an older version"
        " (they are now *-exact.npz): run `attentional train --exact` again\n"
    )
