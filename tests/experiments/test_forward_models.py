"""The forward-model experiment of SPEC 4.3 (v2): world x learning mode x experience, a sweep."""

from __future__ import annotations

import copy
import io
import json
import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.agent.config import AgentConfig
from attentional.attentional_agent import AttentionalAgent
from attentional.engine.folder import MANIFEST_FILE, RECORDS
from attentional.engine.provenance import describe
from attentional.experiments.forward_models import OUTPUTS, world_fields
from attentional.learning.training import exact_value_maps
from attentional.sessions.config import ExperimentConfig, load_config
from attentional.sessions.session import ExperienceChain, run_session
from attentional.sessions.simulation import run_level, session_env, trained_value_maps
from attentional.world.layout import load_layout
from attentional.world.moving import MovingObject, patrol_path
from tests.agent.conftest import CROSSING, layout_of, value_maps_of
from tests.experiments.conftest import FM_OVERRIDES, FM_POINTS, FM_SMALL, fm_config
from tests.hostile import refused

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
LEVELS = [0, 40, 350]
"""The experience levels of ``FM_SMALL``, in increasing order."""

WORLDS = ["stationary", "route changes", "unseen route changes"]
"""The worlds of the experiment, in its order."""

RECORD_NAMES = [f"sim-{p:05d}-{i:05d}.json" for p in range(FM_POINTS) for i in range(2)]
"""A record per grid point and simulation."""


def _bytes(folder: Path) -> dict[str, bytes]:
    """Every file the run writes; ``provenance.json`` without its command (it names --out)."""
    files = {name: (folder / name).read_bytes() for name in OUTPUTS if name != RECORDS}
    provenance = json.loads(files["provenance.json"])
    assert provenance.pop("command")[-2:] == ["--iterations", "400"]
    files["provenance.json"] = json.dumps(provenance).encode("utf-8")
    for name in RECORD_NAMES:
        files[f"{RECORDS}/{name}"] = (folder / RECORDS / name).read_bytes()
    return files


def _argv(out: Path, *flags: str) -> list[str]:
    return ["experiment", "forward-models", "--out", str(out), *FM_SMALL, *flags]


def _patrol_world() -> tuple[gym.Env, AttentionalAgent]:
    layout = layout_of(CROSSING, "crossing")
    patrol = MovingObject(1, patrol_path((1, 6), (5, 6)))  # across the lane at column 6
    env = gym.make(ENV_ID, layout=layout, moving=[patrol])
    return env, AttentionalAgent(layout, value_maps_of(layout), seed=3)


# --- experience -------------------------------------------------------------------------


def test_experience_adds_up_along_a_chain() -> None:
    env, robot = _patrol_world()
    chain = ExperienceChain(env, robot, seed=3)
    chain.advance(40)
    learned_40 = robot.forward_models.num_transitions
    chain.advance(120)
    assert chain.steps == 120
    assert 0 < learned_40 < robot.forward_models.num_transitions
    # 120 steps at once leave the robot that 40 and then 80 more do.
    env, other = _patrol_world()
    ExperienceChain(env, other, seed=3).advance(120)
    assert other.forward_models == robot.forward_models
    assert other.rng.bit_generator.state == robot.rng.bit_generator.state


def test_a_chain_restarts_a_finished_session_in_the_same_world() -> None:
    env, robot = _patrol_world()
    chain = ExperienceChain(env, robot, seed=3)
    chain.advance(600)  # ten deliveries on this lane take about 300 steps
    assert chain.steps == 600


def test_experience_lowers_the_one_step_error_of_a_counted_session() -> None:
    errors = []
    for steps in (0, 300):
        env, robot = _patrol_world()
        ExperienceChain(env, robot, seed=3).advance(steps)
        summary = run_session(gym.make(ENV_ID, **env.spec.kwargs), robot, seed=3).summary
        errors.append(summary["prediction_error_sum"] / summary["predictions"])
    assert errors[1] < errors[0]


@pytest.mark.parametrize("mode", ["attention", "none"])
def test_only_a_mode_that_learns_nothing_keeps_mispredicting_the_turns(mode: str) -> None:
    layout = layout_of(CROSSING, "crossing")
    patrol = MovingObject(1, patrol_path((1, 6), (5, 6)))
    agent = AttentionalAgent(
        layout, value_maps_of(layout), config=AgentConfig(fm_learning=mode), seed=3
    )
    summary = run_session(gym.make(ENV_ID, layout=layout, moving=[patrol]), agent, seed=3).summary
    error = summary["prediction_error_sum"] / summary["predictions"]
    # A patrol turns at both ends: without learning every turn is mispredicted (error >= 1
    # cell there); with learning only the first visit of each turn is.
    assert (error > 0.2) is (mode == "none")
    assert np.isfinite(error)


def _at(config: ExperimentConfig, **experiment: int | str) -> ExperimentConfig:
    return config.model_copy(update={"experiment": config.experiment.model_copy(update=experiment)})


@pytest.mark.parametrize("pretrain", [0, 30])
def test_each_level_is_the_robot_of_one_chain_carried_on(pretrain: int) -> None:
    # Each level's session is run by a new robot given that much experience. Its rows
    # must be those of one chain carried on from level to level, each session run by a
    # copy of the chain's robot: levels past a session's end (400 steps at most here)
    # included, and with a watch before each counted session (the chain never watches).
    config = load_config(None).model_copy(deep=True)
    config = config.model_copy(
        update={
            "world": config.world.model_copy(update={"max_steps": 400}),
            "agent": config.agent.model_copy(update={"forward_model_pretrain_steps": pretrain}),
        }
    )
    config = _at(config, route_changes=2)
    layout = load_layout("fig2")
    value_maps = exact_value_maps(layout, config.training, config.world)
    robot = AttentionalAgent(layout, value_maps, config=config.agent, world=config.world, seed=5)
    chain = ExperienceChain(session_env(config), robot, 5)
    rows = []
    for experience in (0, 50, 400, 700):
        chain.advance(experience)
        carried = run_level(config, 5, value_maps, agent=copy.deepcopy(robot))[0]
        assert run_level(_at(config, experience_steps=experience), 5, value_maps)[0] == carried
        rows.append(carried)
    assert rows[3] != rows[2] != rows[0]


# --- the results folder -----------------------------------------------------------------


def test_the_experiment_writes_its_folder(fm_one_worker: Path) -> None:
    out = fm_one_worker
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    assert summary["simulations"] == 2
    assert summary["value_maps_level"] == 400
    assert summary["worlds"] == {"stationary": 0, "route changes": 2, "unseen route changes": 2}
    assert sorted(summary["forward_models"]) == sorted(WORLDS)  # keys sorted
    for modes in summary["forward_models"].values():
        assert sorted(modes) == ["attention", "none"]
        for entries in modes.values():
            assert [e["experience"] for e in entries] == LEVELS
            for e in entries:
                assert e["one_step_error"] >= 0.0 and e["collisions_per_1000_steps"] >= 0.0
                low, high = e["error_ci"]
                assert low is None or low <= e["one_step_error"] <= high
    assert load_config(out / "config.toml") == fm_config()
    assert (out / "forward_models.png").read_bytes()[:8] == PNG_MAGIC
    table, budgets, title, paired = (out / "forward_models.md").read_text("utf-8").split("\n\n")
    table_lines, budget_lines = table.splitlines(), budgets.splitlines()
    assert table_lines[0].startswith("| world | learning | experience | one-step error |")
    assert len(table_lines) == len(budget_lines) == 2 + FM_POINTS
    assert table_lines[2].startswith("| stationary | attention | 0 |")
    assert table_lines[-1].startswith("| unseen route changes | none | 350 |")
    assert budget_lines[0] == (
        "| world | learning | experience | learned | in range seen | learned in range |"
    )
    assert budget_lines[-1].startswith("| unseen route changes | none | 350 | 0.0 |")
    assert title.startswith("Paired differences from attention in the same world")
    # every mode but attention against it, in each world and at each experience
    pairs = paired.splitlines()[2:]
    assert len(pairs) == FM_POINTS // 2
    assert pairs[-1].startswith(
        "| unseen route changes / none | 350 | unseen route changes / attention |"
    )
    records = sorted(p.name for p in (out / RECORDS).iterdir())
    assert records == RECORD_NAMES
    assert not (out / "value_maps").exists()  # each set removed after its last session
    provenance = json.loads((out / "provenance.json").read_text("utf-8"))
    assert provenance["kind"] == "forward-models"
    assert provenance["overrides"] == FM_OVERRIDES
    assert provenance["sweep"] == {
        "world": WORLDS,
        "agent.fm_learning": ["attention", "none"],
        "experiment.experience_steps": LEVELS,
    }
    assert sorted(name.split("-")[0] for name in provenance["value_maps"]) == ["seed0", "seed1"]
    for name in records:
        used = json.loads((out / RECORDS / name).read_text("utf-8"))["value_maps"]
        assert provenance["value_maps"][used["set"]] == used["sha256"]
    lines = describe(out)
    assert lines[1] == f"status: finished; simulation records: {2 * FM_POINTS} of {2 * FM_POINTS}"
    assert lines[2] == (
        f'grid ({FM_POINTS} points): "agent.fm_learning" = ["attention", "none"];'
        ' "experiment.experience_steps" = [0, 40, 350];'
        ' "world" = ["stationary", "route changes", "unseen route changes"]'
    )  # the keys as provenance.json holds them, sorted
    assert lines[-1].startswith("rerun: attentional experiment forward-models --out")
    assert "--workers" not in lines[-1]


def test_the_summary_is_that_of_sessions_run_on_their_own(fm_one_worker: Path) -> None:
    # Every number of the summary from sessions run one by one, each by a new robot
    # given its experience (run_level with experiment.experience_steps).
    config = fm_config()
    summary = json.loads((fm_one_worker / "summary.json").read_text("utf-8"))
    layout = load_layout(config.experiment.layout)
    value_maps = {
        seed: trained_value_maps(layout, config.training, config.world, seed)[400]
        for seed in (0, 1)
    }
    for world, fields in world_fields(config).items():
        for mode in ("attention", "none"):
            entries = summary["forward_models"][world][mode]
            for experience, entry in zip(LEVELS, entries, strict=True):
                point = _at(
                    config,
                    route_changes=fields["experiment.route_changes"],
                    route_changes_in=fields["experiment.route_changes_in"],
                    experience_steps=experience,
                )
                point = point.model_copy(
                    update={"agent": point.agent.model_copy(update={"fm_learning": mode})}
                )
                rows = [run_level(point, seed, value_maps[seed])[0] for seed in (0, 1)]
                errors = sum(r["prediction_error_sum"] for r in rows)
                predictions = sum(r["predictions"] for r in rows)
                collisions = [r["collisions_mobj"] for r in rows]
                steps = sum(r["steps"] for r in rows)
                assert predictions > 0
                assert entry["experience"] == experience
                assert entry["predictions"] == predictions
                assert entry["one_step_error"] == pytest.approx(errors / predictions, rel=1e-12)
                assert entry["collisions_per_1000_steps"] == pytest.approx(
                    1000.0 * sum(collisions) / steps, rel=1e-12
                )
                assert entry["collision_probability"] == np.mean([c > 0 for c in collisions])
                assert entry["mean_deliveries"] == np.mean([r["deliveries"] for r in rows])
                assert entry["learned"] == np.mean([r["fm_learned"] for r in rows])
                assert entry["in_range"] == np.mean([r["fm_in_range"] for r in rows])
                assert entry["learned_in_range"] == np.mean(
                    [r["fm_learned_in_range"] for r in rows]
                )
                if mode == "attention":  # its count is its budget
                    assert entry["learned"] == entry["in_range"] == entry["learned_in_range"]
                else:
                    assert entry["learned"] == 0 < entry["in_range"]


def test_unseen_route_changes_differ_from_the_route_changes_only_by_the_experience(
    fm_one_worker: Path,
) -> None:
    # Without experience the counted sessions of both worlds are the same sessions; with it,
    # the robot of "unseen route changes" gained it in the stationary world.
    config = fm_config()
    summary = json.loads((fm_one_worker / "summary.json").read_text("utf-8"))
    for mode in ("attention", "none"):
        unseen = summary["forward_models"]["unseen route changes"][mode]
        changed = summary["forward_models"]["route changes"][mode]
        assert unseen[0] == changed[0]
    fields = world_fields(config)["unseen route changes"]
    assert fields == {
        "experiment.route_changes": 2,
        "experiment.route_changes_in": "counted_session",
    }


def test_the_console_prints_each_modes_budget(fm_one_worker: Path) -> None:
    from rich.console import Console

    from attentional.experiments.forward_models import print_budgets
    from attentional.summaries.files import read_summary
    from attentional.summaries.forward_models import ForwardModelsSummary

    summary = read_summary(fm_one_worker / "summary.json", ForwardModelsSummary)
    buffer = io.StringIO()
    print_budgets(summary, Console(file=buffer, width=100))
    lines = buffer.getvalue().splitlines()
    assert max(len(line) for line in lines) <= 100
    rows = [
        [cell.strip() for cell in line.split("│")[1:-1]] for line in lines if line.startswith("│")
    ]
    assert len(rows) == 2 * len(summary.forward_models)  # attention and none, per world
    for world, modes in summary.forward_models.items():
        assert any(f"Forward-model budget, {world}:" in line for line in lines)
        # Attention learns its own count, all of it in range; none learns nothing.
        cells = [f"{e.learned:.0f} (100%)" for e in modes["attention"]]
        assert ["attention", *cells] in rows
        assert ["none", *["0 (-)"] * len(cells)] in rows


def test_one_and_two_workers_give_the_same_bytes(
    fm_one_worker: Path, fm_two_workers: Path
) -> None:
    one, two = _bytes(fm_one_worker), _bytes(fm_two_workers)
    assert one["summary.json"] == two["summary.json"]
    assert one["forward_models.md"] == two["forward_models.md"]
    assert [name for name in one if one[name] != two[name]] == []


def test_a_stopped_then_resumed_run_equals_one_straight_through(
    fm_one_worker: Path, fm_resumed: Path
) -> None:
    straight, resumed = _bytes(fm_one_worker), _bytes(fm_resumed)
    assert straight["summary.json"] == resumed["summary.json"]
    assert straight["forward_models.md"] == resumed["forward_models.md"]
    assert [name for name in straight if straight[name] != resumed[name]] == []


def test_rerunning_a_finished_run_changes_nothing(fm_one_worker: Path, tmp_path: Path) -> None:
    from attentional.cli import main

    folder = tmp_path / "again"
    shutil.copytree(fm_one_worker, folder)
    before = _bytes(folder)
    assert main([*_argv(folder), "--workers", "2"]) == 0
    assert _bytes(folder) == before


def test_a_folder_of_the_loop_of_one_record_per_simulation_is_refused(
    fm_one_worker: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "old"
    shutil.copytree(fm_one_worker, folder)
    # That loop noted the config alone as its records' settings, one record per simulation.
    manifest = json.loads((folder / MANIFEST_FILE).read_text("utf-8"))
    manifest["settings"] = manifest["settings"]["config"]
    (folder / MANIFEST_FILE).write_text(json.dumps(manifest), "utf-8")
    (folder / RECORDS / "sim-00000.json").write_text('{"sessions": {}}', "utf-8")
    before = _bytes(folder)
    err = refused(_argv(folder), capsys)
    assert err == f"{folder}: holds records of an older version of this run; use another --out"
    assert _bytes(folder) == before


def test_resuming_with_other_levels_is_refused_naming_them(
    fm_one_worker: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "other"
    shutil.copytree(fm_one_worker, folder)
    before = _bytes(folder)
    argv = [a.replace("[350, 0, 40]", "[0, 40]") for a in _argv(folder)]
    err = refused(argv, capsys)
    assert err == (
        f"{folder}: holds the records of another configuration (experiment.experience_levels:"
        " [350, 0, 40] there, [0, 40] here); use another --out"
    )
    assert _bytes(folder) == before


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--backend", "spark"], "--backend: unknown backend 'spark' (known: local, ray)"),
        (["--address", "auto"], "--address: is for --backend ray"),
    ],
)
def test_a_bad_backend_is_one_line(
    flags: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert refused(_argv(tmp_path / "out", *flags), capsys) == message
    assert not (tmp_path / "out").exists()


def test_more_sessions_than_a_sweep_runs_are_refused_before_anything_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    argv = ["experiment", "forward-models", "--out", str(out), "--simulations", "2500"]
    err = refused([*argv, "--set", "experiment.bootstrap_resamples=1000"], capsys)
    assert err == (
        "experiment.simulations: 2500 simulations x 126 sessions each (worlds x fm_modes x"
        " experience_levels) is above 100000 sessions"
    )
    assert not out.exists()
