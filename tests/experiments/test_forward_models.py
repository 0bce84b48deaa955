"""The forward-model experiment of SPEC 4.3 (v2): experience as snapshots of one chain."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.agent.agent import AttentionalAgent
from attentional.agent.config import AgentConfig
from attentional.cli import main
from attentional.experiments.config import load_config
from attentional.experiments.forward_models import _chain_sessions
from attentional.experiments.provenance import describe
from attentional.experiments.session import ExperienceChain, run_session
from attentional.experiments.simulation import run_level, session_env
from attentional.learning.training import exact_value_maps
from attentional.world.layout import load_layout
from attentional.world.moving import MovingObject, patrol_path
from tests.agent.conftest import CROSSING, layout_of, value_maps_of

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _patrol_world() -> tuple[gym.Env, AttentionalAgent]:
    layout = layout_of(CROSSING, "crossing")
    patrol = MovingObject(1, patrol_path((1, 6), (5, 6)))  # across the lane at column 6
    env = gym.make(ENV_ID, layout=layout, moving=[patrol])
    return env, AttentionalAgent(layout, value_maps_of(layout), seed=3)


def test_a_chain_carries_its_models_from_one_level_to_the_next() -> None:
    env, robot = _patrol_world()
    chain = ExperienceChain(env, robot, seed=3)
    chain.advance(40)
    at_40 = chain.snapshot()
    learned_40 = at_40.forward_models.num_transitions
    chain.advance(120)
    at_120 = chain.snapshot()
    assert chain.steps == 120
    assert 0 < learned_40 < at_120.forward_models.num_transitions
    # A snapshot is independent: the chain going on does not change it.
    assert at_40.forward_models.num_transitions == learned_40


def test_a_chain_restarts_a_finished_session_in_the_same_world() -> None:
    env, robot = _patrol_world()
    chain = ExperienceChain(env, robot, seed=3)
    chain.advance(600)  # ten deliveries on this lane take about 300 steps
    assert chain.steps == 600


def test_experience_lowers_the_one_step_error_of_a_counted_session() -> None:
    env, robot = _patrol_world()
    chain = ExperienceChain(env, robot, seed=3)
    errors = []
    for steps in (0, 300):
        chain.advance(steps)
        summary = run_session(gym.make(ENV_ID, **env.spec.kwargs), chain.snapshot(), seed=3).summary
        errors.append(summary["prediction_error_sum"] / summary["predictions"])
    assert errors[1] < errors[0]


def test_the_experiment_writes_its_folder(tmp_path: Path) -> None:
    out = tmp_path / "fm"
    args = ["experiment", "forward-models", "--out", str(out), "--simulations", "2"]
    args += ["--iterations", "20000", "--set", "experiment.experience_levels=[0, 50]"]
    args += ["--set", 'experiment.fm_modes=["attention", "none"]']
    assert main([*args, "--workers", "2"]) == 0
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    assert summary["simulations"] == 2
    assert summary["value_maps_level"] == 20000
    for modes in summary["forward_models"].values():
        assert list(modes) == ["attention", "none"]
        for entries in modes.values():
            assert [e["experience"] for e in entries] == [0, 50]
            for e in entries:
                assert e["one_step_error"] >= 0.0 and e["collisions_per_1000_steps"] >= 0.0
                low, high = e["error_ci"]
                assert low is None or low <= e["one_step_error"] <= high
    assert load_config(out / "config.toml").experiment.experience_levels == (0, 50)
    assert (out / "forward_models.png").read_bytes()[:8] == PNG_MAGIC
    assert (out / "forward_models.md").read_text("utf-8").startswith("| world | learning")
    provenance = json.loads((out / "provenance.json").read_text("utf-8"))
    assert provenance["kind"] == "forward-models"
    assert provenance["overrides"] == args[-3::2]  # the two --set, as given
    assert sorted(provenance["value_maps"]) == ["seed0", "seed1"]
    lines = describe(out)
    assert lines[1] == "status: finished; simulation records: 2 of 2"
    assert lines[-1].startswith("rerun: attentional experiment forward-models --out")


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


@pytest.mark.parametrize("pretrain", [0, 30])
def test_the_session_after_no_experience_is_the_chains_first_steps(pretrain: int) -> None:
    # The experiment runs that session with the chain's own agent and takes the later
    # snapshots on the way; the rows must be those of a chain run on its own, levels past
    # the session's end (400 steps at most here) included, and with a watch before each
    # session (which sets the two apart: then the chain runs on its own).
    config = load_config(None).model_copy(deep=True)
    config = config.model_copy(
        update={
            "world": config.world.model_copy(update={"max_steps": 400}),
            "agent": config.agent.model_copy(update={"forward_model_pretrain_steps": pretrain}),
            "experiment": config.experiment.model_copy(
                update={"experience_levels": (0, 50, 400, 700), "route_changes": 2}
            ),
        }
    )
    layout = load_layout("fig2")
    value_maps = exact_value_maps(layout, config.training, config.world)

    def fresh() -> ExperienceChain:
        robot = AttentionalAgent(layout, value_maps, config=config.agent, seed=5)
        return ExperienceChain(session_env(config), robot, 5)

    plain, rows = fresh(), {}
    for experience in (0, 50, 400, 700):
        plain.advance(experience)
        rows[experience] = run_level(config, 5, value_maps, agent=plain.snapshot())[0]
    chain = fresh()
    assert dict(_chain_sessions(config, 5, value_maps, chain)) == rows
    assert chain.steps == plain.steps == 700
    assert rows[700] != rows[400] != rows[0]
    assert chain.agent.forward_models == plain.agent.forward_models
