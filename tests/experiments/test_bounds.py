"""Every number bounded, every type strict, one rule of precedence; nothing runs on bad input."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
from pydantic import ValidationError

from attentional.agent.config import AgentConfig
from attentional.cli import main
from attentional.engine import backends
from attentional.errors import QUOTE_LIMIT
from attentional.experiments.registry import EXPERIMENTS, experiment
from attentional.sessions.config import RunConfig
from tests.agent.conftest import LANE
from tests.experiments.runs import QUICK
from tests.hostile import refused


@pytest.fixture
def out(tmp_path: Path) -> Path:
    return tmp_path / "out"


RUNS = {"test_workers_are_bounded_and_never_more_than_the_sessions"}
"""The tests here that do run an experiment."""


@pytest.fixture(autouse=True)
def no_experiment_runs(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> None:
    """Bad input must be refused before any work: a run that starts fails the test at once."""
    if request.function.__name__ in RUNS:
        return

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the experiment ran")

    for name in ("fig3", "forward-models", "ablations"):
        monkeypatch.setitem(EXPERIMENTS, name, replace(experiment(name), run=refuse))


SETS = [
    ('agent.commitment="yes"', "agent.commitment: Input should be a valid boolean"),
    ("agent.commitment=yes", "agent.commitment: Input should be a valid boolean"),
    ("agent.commitment=1", "agent.commitment: Input should be a valid boolean"),
    ('experiment.simulations="2"', "experiment.simulations: Input should be a valid integer"),
    ("experiment.simulations=2.0", "experiment.simulations: Input should be a valid integer"),
    ("experiment.simulations=true", "experiment.simulations: Input should be a valid integer"),
    ("training.iterations=true", "training.iterations: Input should be a valid integer"),
    ("agent.attention_range=3.0", "agent.attention_range: Input should be a valid integer"),
    ("agent.decay=true", "agent.decay: Input should be a valid number"),
    ("training.snapshots=5", "training.snapshots: Input should be a valid array"),
    ("training.energy_depletion_reward=nan", "must be a finite number"),
    ("training.energy_depletion_reward=-inf", "must be a finite number"),
    ("agent.decay=nan", "must be a finite number"),
    ("agent.tie_tolerance=inf", "must be a finite number"),
    ("world.p_pause=nan", "must be a finite number"),
    ("experiment.experience_levels=[0, nan]", "experiment.experience_levels.1: must be a finite"),
    ("experiment.simulations=10001", "less than or equal to 10000"),
    ("experiment.seed=4294967296", "less than or equal to 4294967295"),
    ("experiment.seed=-1", "greater than or equal to 0"),
    ("experiment.moving=201", "less than or equal to 200"),
    ("experiment.moving=99999999999999999999", "less than or equal to 200"),
    ("experiment.experience_levels=[100001]", "less than or equal to 100000"),
    ("experiment.experience_levels=[]", "at least 1 item"),
    (f"experiment.experience_levels={list(range(21))}", "at most 20 items"),
    (f"experiment.fm_modes={['none'] * 8}".replace("'", '"'), "at most 7 items"),
    ('experiment.fm_modes=["far", "none", "far"]', "far listed more than once"),
    ("experiment.experience_steps=100001", "less than or equal to 100000"),
    ("experiment.trace_simulation=10000", "less than or equal to 9999"),
    ("experiment.bootstrap_resamples=100001", "less than or equal to 100000"),
    ("experiment.layout=''", "at least 1 character"),
    (f"experiment.layout={'x' * 5000}", "at most 4096 characters"),
    ("experiment.goals=\"a\\tb\"", "control characters"),
    ("agent.attention_range=11", "less than or equal to 10"),
    ("agent.attention_range=0", "greater than or equal to 1"),
    ("agent.tie_tolerance=2", "less than or equal to 1"),
    ("agent.collect_retry_steps=1000001", "less than or equal to 1000000"),
    ("agent.forward_model_pretrain_steps=1000001", "less than or equal to 1000000"),
    ("agent.forward_model_pretrain_steps=-1", "greater than or equal to 0"),
]


@pytest.mark.parametrize(("override", "what"), SETS, ids=[s for s, _ in SETS])
def test_a_bad_set_is_refused_not_converted(
    override: str, what: str, out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from attentional.experiments.registry import owner_of

    owner = owner_of(override.split("=", 1)[0])  # a setting of its own: that experiment's
    name = owner.name if owner is not None else "fig3"
    err = refused(["experiment", name, "--out", str(out), "--set", override], capsys)
    assert err.startswith(f"--set {override[:QUOTE_LIMIT - 3]}"), err
    assert what in err, err
    assert not out.exists()


FILES = [
    ('[experiment]\nsimulations = "2"\n', "2:15", "Input should be a valid integer"),
    ('[agent]\ncommitment = "yes"\n', "2:14", "Input should be a valid boolean"),
    ("[training]\niterations = true\n", "2:14", "Input should be a valid integer"),
    ("[agent]\ndecay = nan\n", "2:9", "agent.decay: must be a finite number"),
    ("[training]\nenergy_depletion_reward = inf\n", "2:27", "must be a finite number"),
    ("[experiment]\nseed = 4294967296\n", "2:8", "less than or equal to 4294967295"),
]


@pytest.mark.parametrize(("text", "where", "what"), FILES)
def test_a_bad_file_value_is_refused_with_its_position(
    text: str, where: str, what: str, tmp_path: Path, out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = tmp_path / "c.toml"
    config.write_text(text, encoding="utf-8")
    err = refused(["experiment", "fig3", "--out", str(out), "--config", str(config)], capsys)
    assert err.startswith(f"{config}:{where}: "), err
    assert what in err, err


PRECEDENCE = [
    (["--seed", "3", "--set", "experiment.seed=4"], "--set experiment.seed=4: experiment.seed is"
     " also given by --seed; give one of them"),
    (["--simulations", "3", "--set", "experiment.simulations=4"], "--set experiment.simulations"
     "=4: experiment.simulations is also given by --simulations; give one of them"),
    (["--iterations", "400", "--set", "training.iterations=500"], "--set training.iterations="
     "500: training.iterations is also given by --iterations; give one of them"),
    (["--iterations", "400", "--set", "training.snapshots=[100]"], "--set training.snapshots="
     "[100]: training.snapshots is also given by --iterations; give one of them"),
    (["--set", "world.max_steps=3", "--set", "world.max_steps=4"], "--set world.max_steps=4:"
     " world.max_steps is also given by --set world.max_steps=3"),
]


@pytest.mark.parametrize(("flags", "message"), PRECEDENCE)
def test_a_field_is_given_once_on_the_command_line(
    flags: list[str], message: str, out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert refused(["experiment", "fig3", "--out", str(out), *flags], capsys) == message


def test_a_flag_and_a_file_the_flag_wins(tmp_path: Path) -> None:
    from attentional.sessions.config import load_config

    config = tmp_path / "c.toml"
    config.write_text("[experiment]\nseed = 5\n", encoding="utf-8")
    flags = {"experiment.seed": ("--seed", 9)}
    loaded = load_config(config, ["experiment.simulations=2"], flags=flags)
    assert (loaded.experiment.seed, loaded.experiment.simulations) == (9, 2)


@pytest.mark.parametrize(
    "override",
    ["world.max_steps=3\nworld.p_pause=1", "world.max_steps=3\r", "agent.decay=0.5\x00"],
    ids=["newline", "return", "nul"],
)
def test_a_set_with_a_control_character_is_refused(
    override: str, out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from attentional.experiments.registry import owner_of

    owner = owner_of(override.split("=", 1)[0])  # a setting of its own: that experiment's
    name = owner.name if owner is not None else "fig3"
    err = refused(["experiment", name, "--out", str(out), "--set", override], capsys)
    assert err.endswith(": holds a newline or another control character (one field per --set)")
    assert "\n" not in err and "\x00" not in err


def test_a_cross_field_error_names_the_set_that_caused_it(
    out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["experiment", "fig3", "--out", str(out), "--set", "agent.decay=0.2"]
    argv += ["--set", "world.moving_count_min=20", "--set", "world.max_steps=9"]
    err = refused(argv, capsys)
    assert err == (
        "--set world.moving_count_min=20: world: moving_count_min (20) is above"
        " moving_count_max (15)"
    )
    err = refused(["experiment", "fig3", "--out", str(out), "--simulations", "10000"], capsys)
    assert err.startswith("--simulations: experiment: bootstrap_resamples x"), err


def test_a_cross_field_error_of_the_file_names_the_file(
    tmp_path: Path, out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = tmp_path / "c.toml"
    config.write_text("[world]\nmoving_count_min = 20\n", encoding="utf-8")
    argv = ["experiment", "fig3", "--out", str(out), "--config", str(config)]
    err = refused([*argv, "--set", "agent.decay=0.2"], capsys)
    assert err.startswith(f"{config}:1:1: world: moving_count_min (20)"), err


@pytest.mark.parametrize(
    "argv",
    [
        ["experiment", "fig3", "--set", "x" * 300 + ".a=1"],
        ["experiment", "fig3", "--set", "world.max_steps=" + "y" * 300],
        ["experiment", "fig3", "--seed", "9" * 300],
        ["experiment", "fig3", "--simulations", "z" * 300],
        ["experiment", "fig3", "--set", "experiment.layout=" + "w" * 5000],
        ["world", "show", "--seed", "q" * 300],
        ["simulate", "--value-maps", "m", "--out", "o", "--level", "v" * 300],
        ["simulate", "--value-maps", "m", "--out", "o", "--render", "r" * 300],
        ["train", "--out", "o", "--snapshots", "s" * 300],
        ["train", "--out", "o", "--value-maps", "g" * 300],
    ],
    ids=lambda argv: " ".join(a[:12] for a in argv[:3]),
)
def test_messages_quote_at_most_80_characters_of_a_bad_value(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = [a if a not in ("m", "o") else str(tmp_path / a) for a in argv]
    if argv[0] == "experiment":
        argv += ["--out", str(tmp_path / "out")]
    err = refused(argv, capsys)
    longest = max(len(run) for run in "".join(c if c in "xyz9wqvrsg" else " " for c in err).split())
    assert longest <= QUOTE_LIMIT, err


def test_workers_are_bounded_and_never_more_than_the_sessions(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    err = refused(["experiment", "fig3", "--out", str(tmp_path / "a"), "--workers", "100"], capsys)
    assert err.startswith("attentional experiment fig3: Invalid value for '--workers'"), err
    started: list[int] = []
    real = backends.worker_pool

    def counted(workers: int) -> object:
        started.append(workers)
        return real(workers)

    monkeypatch.setattr(backends, "worker_pool", counted)
    # One simulation: a session at each of 5 levels (100, 200, 300, 400 updates, exact).
    argv = ["experiment", "fig3", "--out", str(tmp_path / "b"), "--simulations", "1"]
    assert main([*argv, "--workers", "8", *QUICK]) == 0
    assert started == [5]


# --- simulate ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def lane_maps(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("lane")
    layout_file = folder / "lane.txt"
    layout_file.write_text(LANE, encoding="utf-8")
    value_maps = folder / "value_maps"
    assert main(["train", "--exact", "--layout", str(layout_file), "--out", str(value_maps)]) == 0
    return layout_file, value_maps


SIMULATE_BAD = [
    (["--set", "experiment.goals=x.toml"], "--set experiment.goals=x.toml: this command reads"
     " only [world], [agent] from --set (its flags set the rest)"),
    (["--set", "training.alpha=0.5"], "--set training.alpha=0.5: this command reads only"),
    (["--pretrain", "5", "--set", "agent.forward_model_pretrain_steps=3"], "--set agent."
     "forward_model_pretrain_steps=3: agent.forward_model_pretrain_steps is also given by"
     " --pretrain; give one of them"),
    (["--no-commitment", "--set", "agent.commitment=true"], "--set agent.commitment=true:"
     " agent.commitment is also given by --no-commitment; give one of them"),
    (["--delay", "inf"], "attentional simulate: Invalid value for '--delay'"),
    (["--delay", "nan"], "attentional simulate: Invalid value for '--delay'"),
    (["--delay", "11"], "attentional simulate: Invalid value for '--delay'"),
    (["--pretrain", "1000001"], "attentional simulate: Invalid value for '--pretrain'"),
    (["--moving", "99999999999999999999"], "attentional simulate: Invalid value for '--moving'"),
    (["--seed", "4294967296"], "attentional simulate: Invalid value for '--seed'"),
    (["--set", "agent.decay=nan"], "--set agent.decay=nan: agent.decay: must be a finite"),
    (["--set", "world.p_pause=2"], "--set world.p_pause=2: world.p_pause: "),
    (["--level", "7"], "holds no value maps at level 7"),
    (["--goals", "nowhere.toml"], "nowhere.toml: no such goals tree file"),
]


@pytest.mark.parametrize(("flags", "message"), SIMULATE_BAD)
def test_simulate_validates_everything_before_it_makes_out(
    flags: list[str],
    message: str,
    lane_maps: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    layout_file, value_maps = lane_maps
    out = tmp_path / "never"
    argv = ["simulate", "--value-maps", str(value_maps), "--layout", str(layout_file)]
    err = refused([*argv, "--out", str(out), *flags], capsys)
    assert message in err, err
    assert not out.exists()


def test_simulate_flags_still_reach_the_agent(
    lane_maps: tuple[Path, Path], tmp_path: Path
) -> None:
    import json

    layout_file, value_maps = lane_maps
    argv = ["simulate", "--value-maps", str(value_maps), "--layout", str(layout_file)]
    config = tmp_path / "c.toml"
    config.write_text("[agent]\nforward_model_pretrain_steps = 7\ncommitment = true\n", "utf-8")
    out = tmp_path / "run"
    flags = ["--config", str(config), "--pretrain", "0", "--no-commitment", "--moving", "0"]
    assert main([*argv, "--out", str(out), *flags]) == 0
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    assert (summary["pretrain_steps"], summary["commitment"]) == (0, False)


# --- the other commands' numbers -----------------------------------------------------------


@pytest.mark.parametrize(
    "argv",
    [
        ["world", "show", "--seed", "-1"],
        ["world", "show", "--seed", "4294967296"],
        ["world", "rollout", "--delay", "inf"],
        ["world", "rollout", "--delay", "nan"],
        ["world", "rollout", "--steps", "1000001"],
        ["world", "rollout", "--seed", "-1"],
        ["world", "rollout", "--moving", "201"],
        ["train", "--out", "{tmp}/t", "--iterations", "9223372036854775808"],
        ["train", "--out", "{tmp}/t", "--seed", "-1"],
        ["train", "--out", "{tmp}/t", "--snapshots", "9223372036854775808"],
    ],
    ids=lambda argv: " ".join(argv[:2] + argv[-2:]),
)
def test_other_commands_bound_their_numbers(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    refused([a.replace("{tmp}", str(tmp_path)) for a in argv], capsys)
    assert not (tmp_path / "t").exists()


@pytest.mark.parametrize(
    ("text", "what"),
    [
        ("iterations = true\n", "iterations: Input should be a valid integer"),
        ("alpha = nan\n", "alpha: must be a finite number"),
        ('[training]\nepsilon = "0.1"\n', "training.epsilon: Input should be a valid number"),
        ("[world]\nmax_energy = inf\n", "world.max_energy: must be a finite number"),
    ],
)
def test_train_reads_its_config_strictly(
    text: str, what: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = tmp_path / "c.toml"
    config.write_text(text, encoding="utf-8")
    out = tmp_path / "t"
    err = refused(["train", "--out", str(out), "--config", str(config)], capsys)
    assert err.startswith(f"{config}:"), err
    assert what in err, err
    assert not out.exists()


# --- the models themselves -----------------------------------------------------------------


@pytest.mark.parametrize(
    "fields",
    [
        {"commitment": "yes"},
        {"attention_range": "3"},
        {"decay": float("nan")},
        {"decay_floor": float("inf")},
        {"fm_min_rate": True},
        {"collect_retry_steps": 10**12},
    ],
)
def test_agent_config_is_strict_and_bounded(fields: dict[str, object]) -> None:
    with pytest.raises(ValidationError):
        AgentConfig.model_validate(fields)


@pytest.mark.parametrize(
    "fields",
    [
        {"simulations": "2"},
        {"seed": 2**32},
        {"moving": True},
        {"bootstrap_resamples": 100_000, "simulations": 101},
        {"layout": "a\x00b"},
    ],
)
def test_run_config_is_strict_and_bounded(fields: dict[str, object]) -> None:
    with pytest.raises(ValidationError):
        RunConfig.model_validate(fields)
