"""An experiment is one definition: a test's own runs through the command line, resumes, reports."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from attentional.cli import main
from attentional.engine.run import EngineRun
from attentional.errors import InputError
from attentional.experiments.registry import EXPERIMENTS, SHIPPED, experiment, registered
from attentional.sessions.config import load_config
from tests.experiments import toy_experiment

FLAGS = ["--simulations", "2", "--iterations", "400", "--seed", "3", "--max-steps", "150"]
"""Ten short sessions: 2 simulations at 100, 200, 300 and 400 updates and exact, 150 steps."""


def _files(out: Path) -> dict[str, bytes]:
    names = ["summary.json", "config.toml"]
    names += sorted(f"simulations/{p.name}" for p in (out / "simulations").iterdir())
    return {name: (out / name).read_bytes() for name in names}


def test_the_shipped_experiments_are_registered_once_each() -> None:
    names = list(registered())
    shipped = ["fig3", "forward-models", "ablations", "compare", "benchmark"]
    assert [name for name in names if name in shipped] == shipped
    assert len(SHIPPED) == len(shipped) and len(names) == len(set(names))
    assert experiment("compare").flags[0].name == "rules"
    guess = r"unknown experiment 'fig4' \(did you mean fig3\? known: fig3, "
    with pytest.raises(InputError, match=guess):
        experiment("fig4")


def test_a_test_s_own_experiment_runs_resumes_and_reports(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert EXPERIMENTS["toy"] is toy_experiment.TOY
    straight = tmp_path / "straight"
    assert main(["experiment", "toy", "--out", str(straight), *FLAGS, "--workers", "1"]) == 0
    printed = " ".join(capsys.readouterr().out.split())
    assert "Toy: 2 simulations" in printed and f"results in {straight}/" in printed
    summary = json.loads((straight / "summary.json").read_text("utf-8"))
    assert list(summary["levels"]) == ["100", "200", "300", "400", "exact"]
    for row in summary["levels"].values():
        assert 0 <= row["deliveries"] <= 10 and 0 < row["steps"] <= 150
    assert load_config(straight / "config.toml").world.max_steps == 150  # its own flag

    # Stopped after 3 of its 10 sessions, then resumed by the same command.
    resumed = tmp_path / "resumed"
    config = load_config(straight / "config.toml")
    assert toy_experiment.run_toy(config, resumed, EngineRun(limit=3, show_progress=False)) is None
    assert len(list((resumed / "simulations").iterdir())) == 3
    assert not (resumed / "summary.json").exists()
    assert main(["experiment", "toy", "--out", str(resumed), *FLAGS, "--workers", "2"]) == 0
    assert _files(resumed) == _files(straight)
    provenance = json.loads((resumed / "provenance.json").read_text("utf-8"))
    assert provenance["kind"] == "toy"

    # The folder is the toy's: another experiment into it is refused in one line.
    capsys.readouterr()
    assert main(["experiment", "fig3", "--out", str(resumed), *FLAGS[:4]]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_show_prints_a_finished_experiment_s_tables_from_its_summary(
    fig3_one_worker: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    assert main(["show", str(fig3_one_worker)]) == 0
    shown = capsys.readouterr().out
    summary = json.loads((fig3_one_worker / "summary.json").read_text("utf-8"))
    assert f"Fig. 3: {summary['simulations']} simulations on fig2" in shown
    assert re.search(r"│ +exact │", shown)

    # An edited summary is one line, after what the folder is.
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(fig3_one_worker, copy)
    summary["fig3"][0]["ratio"] = "high"
    (copy / "summary.json").write_text(json.dumps(summary), "utf-8")
    assert main(["show", str(copy)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{copy}/summary.json: ") and err.count("\n") == 1
    assert "fig3[0].ratio" in err


def test_an_experiment_refuses_a_set_of_another_experiments_settings(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from attentional.experiments.registry import owner_of
    from tests.hostile import refused

    assert owner_of("compare.rules").name == "compare"  # type: ignore[union-attr]
    assert owner_of("experiment.fm_modes").name == "forward-models"  # type: ignore[union-attr]
    assert owner_of("experiment.seed") is None
    out = tmp_path / "a"
    line = refused(
        ["experiment", "ablations", "--out", str(out), "--set", "experiment.fm_modes=['none']"],
        capsys,
    )
    assert line.endswith(
        "experiment.fm_modes is read only by `attentional experiment forward-models`;"
        " ablations would ignore it"
    )
    assert not out.exists()


def test_a_sweeps_baseline_given_to_an_experiment_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from attentional.experiments.registry import owner_of
    from tests.hostile import refused

    assert owner_of("compare.baseline") is None  # a sweep's, not the comparison's
    out = tmp_path / "c"
    argv = ["experiment", "compare", "--out", str(out)]
    line = refused([*argv, "--set", 'compare.baseline={"agent.rule" = "priority"}'], capsys)
    assert "compare.baseline is a sweep's setting (attentional sweep); compare would" in line
    assert not out.exists()
