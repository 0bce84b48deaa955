"""``attentional train``, run in-process on tiny layouts."""

from __future__ import annotations

import json

import numpy as np
import pytest

from attentional.cli import main
from attentional.learning.files import load_value_map
from attentional.learning.subproblems import goal_names
from tests.cli.conftest import contents, train
from tests.learning.conftest import TINY_5X5, layout_of


def test_train_writes_every_map_and_quality(layout_file, tmp_path, capsys):
    out = tmp_path / "maps"
    assert train(layout_file, out) == 0
    layout = layout_of(TINY_5X5)
    goals = goal_names(layout)
    for goal in goals:
        for level in ("1000", "2000", "3000"):
            loaded = load_value_map(out / f"{goal}-{level}.npz", layout=layout)
            assert loaded.iterations == int(level) and loaded.seed == 4
    quality = json.loads((out / "quality.json").read_text())
    assert sorted(quality) == ["avoid_mobj", "goto_A", "goto_B", "goto_C"]  # tiny has no Obj+
    for goal, levels in quality.items():
        assert sorted(levels) == ["1000", "2000", "3000"]
        for figures in levels.values():
            if goal == "avoid_mobj":
                assert sorted(figures) == ["collision_free", "collisions_per_episode"]
                assert 0.0 <= figures["collision_free"] <= 1.0
                assert figures["collisions_per_episode"] >= 1.0 - figures["collision_free"]
            else:
                assert sorted(figures) == ["greedy_success", "path_ratio"]
                assert 0.0 <= figures["greedy_success"] <= 1.0
    printed = capsys.readouterr().out
    assert "goto_B" in printed and "collisions / episode" in printed
    # Same seed, same bytes.
    again = tmp_path / "again"
    assert train(layout_file, again) == 0
    assert contents(out) == contents(again)


def test_exact_maps_merge_into_quality(layout_file, tmp_path):
    out = tmp_path / "maps"
    assert train(layout_file, out) == 0
    assert main(["train", "--exact", "--layout", str(layout_file), "--out", str(out)]) == 0
    quality = json.loads((out / "quality.json").read_text())
    assert sorted(quality["goto_B"]) == ["1000", "2000", "3000", "exact"]
    assert quality["goto_B"]["exact"] == {"greedy_success": 1.0, "path_ratio": 1.0}
    assert load_value_map(out / "energy-exact.npz").method == "value_iteration"
    assert load_value_map(out / "avoid_sobj-exact.npz").method == "immediate_reward"


def test_a_goal_alone_gets_the_same_map(layout_file, tmp_path):
    assert train(layout_file, tmp_path / "all") == 0
    assert train(layout_file, tmp_path / "one", "--value-maps", "goto_C,energy") == 0
    assert sorted(p.name for p in (tmp_path / "one").iterdir())[:4] == [
        ".attentional.json",
        ".attentional.lock",
        "energy-1000.json",
        "energy-1000.npz",
    ]
    for name in ("goto_C-3000.npz", "energy-2000.npz"):
        assert np.array_equal(
            load_value_map(tmp_path / "all" / name).q, load_value_map(tmp_path / "one" / name).q
        )
    assert not (tmp_path / "one" / "goto_B-3000.npz").exists()


def test_default_snapshots_above_the_run_are_dropped(layout_file, tmp_path, capsys):
    out = tmp_path / "maps"
    assert (
        main(
            [
                "train",
                "--layout",
                str(layout_file),
                "--iterations",
                "2000",
                "--value-maps",
                "goto_B",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert "default snapshots 250000, 500000, 750000 are above 2000 iterations; dropped" in (
        capsys.readouterr().out
    )
    assert sorted(p.name for p in out.iterdir()) == [
        ".attentional.json",
        ".attentional.lock",
        "goto_B-2000.json",
        "goto_B-2000.npz",
        "quality.json",
    ]


def test_a_training_config_file(layout_file, tmp_path):
    config = tmp_path / "training.toml"
    config.write_text('epsilon = 0.2\niteration_unit = "episode"\n')
    out = tmp_path / "maps"
    assert (
        main(
            [
                "train",
                "--layout",
                str(layout_file),
                "--iterations",
                "50",
                "--value-maps",
                "goto_B",
                "--config",
                str(config),
                "--out",
                str(out),
            ]
        )
        == 0
    )
    loaded = load_value_map(out / "goto_B-50.npz")
    assert loaded.epsilon == 0.2 and loaded.training["iteration_unit"] == "episode"


BAD = [
    (["--value-maps", "goto_B,goto_Z"], "--value-maps: unknown value map 'goto_Z'"),
    (["--value-maps", "goto_b"], "'goto_b' (did you mean goto_B? value maps of tiny: goto_A, "),
    (["--snapshots", "1000,9000"], "--snapshots: 9000 above the run's iteration count, 3000"),
    (["--snapshots", "10k"], "--snapshots: '10k' is not a whole number"),
    (["--snapshots", "0"], "--snapshots: 0 is not a positive iteration count"),
    (["--iterations", "0"], "Invalid value for '--iterations'"),
    (["--seed", "-1"], "Invalid value for '--seed'"),
    (["--exact"], "--exact: exact value maps take no --iterations or --snapshots"),
    (["--frobnicate"], "No such option"),
]


@pytest.mark.parametrize(("flags", "message"), BAD, ids=[m for _, m in BAD])
def test_bad_flags_are_one_line_and_write_nothing(flags, message, layout_file, tmp_path, capsys):
    out = tmp_path / "maps"
    assert train(layout_file, out) == 0
    before = contents(out)
    capsys.readouterr()
    args = ["train", "--layout", str(layout_file), "--iterations", "3000", "--out", str(out)]
    assert main([*args, *flags]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert contents(out) == before


BAD_FILES = {
    "ragged.txt": "A....\n..B\n.....\n.....\n....C\n",
    "bad.toml": "epsilon = 2.0\n",
    "unknown.toml": "epsilom = 0.2\n",
    "broken.toml": "epsilon = = 1\n",
    "events.toml": "energy_p_minus = 0.6\nenergy_p_plus = 0.6\n",
    "few.toml": "vi_max_sweeps = 2\n",
    "a-file": "",
}
"""Hostile inputs, written into the test's folder ({tmp} in the cases below)."""

BAD_INPUTS = [
    (["--layout", "{tmp}/nope.txt"], "{tmp}/nope.txt: no such layout file"),
    (["--layout", "{tmp}/ragged.txt"], "{tmp}/ragged.txt:2:4: ragged rows"),
    (["--config", "{tmp}/bad.toml"], "{tmp}/bad.toml:1:11: epsilon:"),
    (["--config", "{tmp}/unknown.toml"], "{tmp}/unknown.toml:1:11: epsilom: unknown field"),
    (["--config", "{tmp}/broken.toml"], "{tmp}/broken.toml:1:11: invalid TOML"),
    (["--config", "{tmp}/events.toml"], "energy_p_minus + energy_p_plus must not exceed 1"),
    (["--out", "{tmp}/a-file"], "{tmp}/a-file: --out is not a folder"),
    (["--out", "{tmp}/a-file/maps"], "{tmp}/a-file/maps: cannot write here: Not a directory"),
    (
        ["--exact", "--value-maps", "goto_B", "--config", "{tmp}/few.toml"],
        "did not converge in 2 sweeps",
    ),
]


@pytest.mark.parametrize(("flags", "message"), BAD_INPUTS, ids=[m for _, m in BAD_INPUTS])
def test_bad_inputs_are_one_line_and_write_nothing(flags, message, layout_file, tmp_path, capsys):
    for name, text in BAD_FILES.items():
        (tmp_path / name).write_text(text)
    out = tmp_path / "maps"
    assert train(layout_file, out) == 0
    before = contents(out)
    capsys.readouterr()
    flags = [flag.format(tmp=tmp_path) for flag in flags]
    if "--out" not in flags:
        flags = [*flags, "--out", str(out)]
    if "--exact" not in flags:
        flags = [*flags, "--iterations", "10"]
    assert main(["train", "--layout", str(layout_file), *flags]) == 2
    err = capsys.readouterr().err
    assert message.format(tmp=tmp_path) in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert contents(out) == before


def test_an_unreadable_quality_file_is_one_line_and_left_alone(layout_file, tmp_path, capsys):
    out = tmp_path / "maps"
    assert train(layout_file, out) == 0
    (out / "quality.json").write_text("{not json")
    before = contents(out)
    capsys.readouterr()
    args = ["train", "--layout", str(layout_file), "--out", str(out), "--iterations", "10"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "quality.json:1:2: not valid JSON" in err and err.count("\n") == 1
    assert contents(out) == before


def test_train_refuses_a_folder_holding_another_layouts_maps(tmp_path, capsys):
    other = tmp_path / "ok.txt"
    other.write_text("A...B\n.....\n.....\n.....\n....C\n", encoding="utf-8")
    out = tmp_path / "maps"
    assert main(["train", "--exact", "--value-maps", "goto_A", "--out", str(out)]) == 0
    before = sorted(p.name for p in out.iterdir())
    capsys.readouterr()
    assert main(["train", "--exact", "--layout", str(other), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds value maps of layout 'fig2'" in err
    assert sorted(p.name for p in out.iterdir()) == before


def test_train_reads_the_training_section_of_an_experiment_config(tmp_path, capsys):
    config = tmp_path / "experiment.toml"
    config.write_text("[training]\nepsilon = 2.0\n\n[agent]\ncommitment = false\n", "utf-8")
    args = ["train", "--config", str(config), "--iterations", "100", "--out", str(tmp_path / "o")]
    assert main(args) == 2
    assert capsys.readouterr().err == f"{config}:2:11: training.epsilon: " + (
        "Input should be less than or equal to 1\n"
    )
    config.write_text("[training]\nepsilon = 0.2\n", "utf-8")
    assert main([*args[:-1], str(tmp_path / "o"), "--value-maps", "goto_A"]) == 0


def test_train_takes_the_world_section_of_a_config(tmp_path):
    config = tmp_path / "four.toml"
    config.write_text("[world]\nconnectivity = 4\n", "utf-8")
    out = tmp_path / "maps"
    args = ["train", "--exact", "--value-maps", "goto_A,avoid_sobj", "--config", str(config)]
    assert main([*args, "--out", str(out)]) == 0
    assert load_value_map(out / "goto_A-exact.npz").q.shape == (1500, 5)
    assert load_value_map(out / "avoid_sobj-exact.npz").q.shape == (256, 5)


def test_the_summary_counts_in_words(layout_file, tmp_path, capsys):
    out = tmp_path / "maps"
    argv = ["train", "--layout", str(layout_file), "--out", str(out)]
    assert main([*argv, "--iterations", "1", "--value-maps", "goto_A"]) == 0
    assert "wrote 1 value map after up to 1 iteration of tiny to" in capsys.readouterr().out
    assert main([*argv, "--value-maps", "goto_A,goto_B", "--exact"]) == 0
    assert "wrote 2 exact value maps of tiny to" in capsys.readouterr().out
