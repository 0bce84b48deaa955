"""provenance.json in every kind of results folder, and `attentional show` reading it back."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.engine.provenance import checksum
from attentional.engine.tasks import load_set
from tests.agent.conftest import LANE


def _shown(folder: Path, capsys: pytest.CaptureFixture[str]) -> list[str]:
    capsys.readouterr()
    assert main(["show", str(folder)]) == 0
    return capsys.readouterr().out.splitlines()


def _rerun(lines: list[str]) -> str:
    """The command of the ``rerun:`` line (the results' tables follow it)."""
    [rerun] = [line for line in lines if line.startswith("rerun: ")]
    return rerun.removeprefix("rerun: ")


def test_a_sweep_folder_says_what_it_is(straight: Path, capsys: pytest.CaptureFixture[str]) -> None:
    provenance = json.loads((straight / "provenance.json").read_text("utf-8"))
    assert provenance["kind"] == "sweep"
    assert provenance["sweep"] == {"agent.decay": [0.1, 0.9], "level": [400, "exact"]}
    assert provenance["config"]["world"]["max_steps"] == 300
    assert set(provenance["layouts"]) == {"fig2"} and set(provenance["goals"]) == {"shipped"}
    assert len(provenance["value_maps"]) == 3  # seeds 0 and 1, and the exact maps
    record = json.loads((straight / "simulations/sim-00001-00000.json").read_text("utf-8"))
    assert provenance["value_maps"][record["value_maps"]["set"]] == record["value_maps"]["sha256"]
    lines = _shown(straight, capsys)
    assert lines[0] == f"{straight}: sweep (attentional {provenance['version']})"
    assert lines[1] == "status: finished; simulation records: 8 of 8"
    assert lines[2] == 'grid (4 points): "agent.decay" = [0.1, 0.9]; "level" = [400, "exact"]'
    assert "  world.max_steps = 300" in lines
    assert "  agent.decay = 0.5" not in lines  # the default, not shown
    rerun = shlex.split(_rerun(lines))
    assert rerun[:2] == ["attentional", "sweep"] and "--workers" not in rerun
    assert rerun[rerun.index("--out") + 1] == str(straight)


def test_a_grid_of_one_point_says_point(straight: Path, tmp_path: Path) -> None:
    import shutil

    from attentional.engine.provenance import describe

    folder = tmp_path / "one"
    shutil.copytree(straight, folder)
    provenance = json.loads((folder / "provenance.json").read_text("utf-8"))
    provenance["sweep"] = {"agent.decay": [0.1]}
    (folder / "provenance.json").write_text(json.dumps(provenance), "utf-8")
    assert describe(folder)[2] == 'grid (1 point): "agent.decay" = [0.1]'


def test_an_unfinished_sweep_says_so(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from attentional.engine.backends import LocalBackend
    from attentional.engine.grid import load_sweep
    from attentional.engine.sweep import run_sweep
    from tests.engine.conftest import write_sweep

    sweep = load_sweep(write_sweep(tmp_path))
    run_sweep(sweep, tmp_path / "out", lambda: LocalBackend(1), show_progress=False, limit=2)
    lines = _shown(tmp_path / "out", capsys)
    assert lines[1] == (
        "status: unfinished (run the command again to resume); simulation records: 2 of 8"
    )


def test_fig3_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "fig3"
    argv = ["experiment", "fig3", "--out", str(out), "--simulations", "1", "--iterations", "400"]
    assert main([*argv, "--set", "world.max_steps=200", "--workers", "1"]) == 0
    provenance = json.loads((out / "provenance.json").read_text("utf-8"))
    assert provenance["kind"] == "fig3"
    assert provenance["overrides"] == ["world.max_steps=200"]
    assert sorted(name.split("-")[0] for name in provenance["value_maps"]) == ["exact", "seed0"]
    assert provenance["sweep"] == {"level": [100, 200, 300, 400, "exact"]}
    lines = _shown(out, capsys)
    assert lines[1] == "status: finished; simulation records: 5 of 5"  # a session per level
    assert lines[2] == 'grid (5 points): "level" = [100, 200, 300, 400, "exact"]'
    assert "  world.max_steps = 200" in lines
    assert _rerun(lines) == (
        f"attentional experiment fig3 --out {out} --set world.max_steps=200"
        " --simulations 1 --iterations 400"
    )
    assert "Fig. 3: 1 simulation on fig2" in lines[lines.index(f"rerun: {_rerun(lines)}") + 1]


def test_simulate_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    layout = tmp_path / "lane.txt"
    layout.write_text(LANE, encoding="utf-8")
    maps = tmp_path / "maps"
    assert main(["train", "--exact", "--layout", str(layout), "--out", str(maps)]) == 0
    out = tmp_path / "run"
    argv = ["simulate", "--value-maps", str(maps), "--layout", str(layout), "--out", str(out)]
    assert main([*argv, "--moving", "0", "--set", "agent.decay=0.3"]) == 0
    provenance = json.loads((out / "provenance.json").read_text("utf-8"))
    assert provenance["kind"] == "simulate"
    assert provenance["config"]["agent"]["decay"] == 0.3
    assert list(provenance["layouts"]) == ["lane"]
    from attentional.learning.levels import load_level
    from attentional.world.layout import load_layout

    loaded = load_level(maps, load_layout(layout), "exact")
    assert provenance["value_maps"] == {"value_maps": checksum(loaded)}
    lines = _shown(out, capsys)
    assert lines[0].startswith(f"{out}: simulate")
    assert lines[1] == "status: finished"  # a session has no records
    assert "  agent.decay = 0.3" in lines
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    cells = [line.split("│") for line in lines if "│" in line]
    measures = {cell[1].strip(): cell[2].strip() for cell in cells}
    assert measures["steps"] == str(summary["steps"]) and measures["rule"] == "attention"
    assert shlex.split(_rerun(lines)) == [
        "attentional", "simulate", "--value-maps", str(maps), "--out", str(out),
        "--layout", str(layout), "--moving", "0", "--set", "agent.decay=0.3",
    ]  # fmt: skip


def test_a_folder_that_is_not_a_results_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["show", str(tmp_path)]) == 2
    assert capsys.readouterr().err == f"{tmp_path}: not a results folder (no .attentional.json)\n"


def test_value_map_sets_read_back_hold_their_checksum(tmp_path: Path) -> None:
    import numpy as np

    from attentional.engine.tasks import save_set

    maps = {"400/goto_A": np.arange(6.0).reshape(2, 3), "exact/goto_A": np.zeros((2, 3))}
    save_set(maps, tmp_path / "s.npz")
    loaded, sha = load_set(tmp_path / "s.npz")
    assert sha == checksum(maps)
    assert not loaded["400/goto_A"].flags.writeable
    assert checksum({**maps, "400/goto_A": maps["400/goto_A"] + 1e-12}) != sha
