"""Bad experiment input: one line on stderr naming the place, exit status 2, nothing written."""

from __future__ import annotations

from pathlib import Path

import pytest

from attentional.cli import main


def _fails(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    capsys.readouterr()
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 2, err
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert "Traceback" not in err
    return err.rstrip("\n")


@pytest.fixture
def out(tmp_path: Path) -> Path:
    return tmp_path / "out"


@pytest.mark.parametrize(
    ("text", "where", "what"),
    [
        ("[world]\nmax_step = 10\n", "2:12", "world.max_step: unknown field"),
        ("[wrld]\nmax_steps = 10\n", "1:1", "wrld: unknown field"),
        (
            '[world]\nmax_steps = "many"\n',
            "2:13",
            "world.max_steps: Input should be a valid integer",
        ),
        ("[agent]\ncommitment = 3\n", "2:14", "agent.commitment: Input should be a valid boolean"),
        ("[training]\nsnapshots = [0]\n", "2:13", "training.snapshots.0: Input should be greater"),
        ("[experiment]\nsimulations = 0\n", "2:15", "experiment.simulations: "),
        ('[experiment]\nmap = "fig2"\n', "2:7", "experiment.map: 'map' is now 'layout'"),
        ("[world\nmax_steps = 3\n", "1:7", "invalid TOML: Expected ']'"),
        ("[world]\nmax_steps = 1\nmax_steps = 2\n", "3:", "invalid TOML: Cannot overwrite"),
        ("[world]\nmax_steps = ", "2:13", "invalid TOML: "),
    ],
)
def test_a_bad_config_file_names_file_line_and_column(
    text: str,
    where: str,
    what: str,
    tmp_path: Path,
    out: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    config = tmp_path / "bad.toml"
    config.write_text(text, encoding="utf-8")
    for command in ("fig3", "forward-models"):
        err = _fails(["experiment", command, "--out", str(out), "--config", str(config)], capsys)
        assert err.startswith(f"{config}:{where}"), err
        assert what in err, err
    assert not out.exists()


def test_a_missing_config_file(
    tmp_path: Path, out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "missing.toml"
    err = _fails(["experiment", "fig3", "--out", str(out), "--config", str(missing)], capsys)
    assert err == f"{missing}: no such config file"


@pytest.mark.parametrize(
    ("override", "what"),
    [
        ("wrld.max_steps=3", "unknown section 'wrld'"),
        ("world.max_step=3", "world.max_step: unknown field"),
        ("world.max_steps=abc", "world.max_steps: Input should be a valid integer"),
        ("world.max_steps=-1", "world.max_steps: Input should be greater than 0"),
        ("agent.commitment=maybe", "agent.commitment: Input should be a valid boolean"),
        ("world.max_steps", "expected section.key=value"),
        ("max_steps=3", "expected section.key=value"),
        ("world.max.steps=3", "expected section.key=value"),
    ],
)
def test_a_bad_set_names_the_override(
    override: str, what: str, out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    err = _fails(["experiment", "fig3", "--out", str(out), "--set", override], capsys)
    assert err.startswith(f"--set {override}: "), err
    assert what in err, err
    assert not out.exists()


@pytest.mark.parametrize(
    ("override", "said"),
    [
        ("agent.decai=0.3", "agent.decai: unknown field (did you mean agent.decay?)"),
        ("world.max_step=3", "world.max_step: unknown field (did you mean world.max_steps?)"),
        ("agent.zzzzqq=1", "agent.zzzzqq: unknown field"),  # nothing close: no guess
    ],
)
def test_an_unknown_field_says_the_field_it_is_closest_to(
    override: str, said: str, out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    err = _fails(["experiment", "fig3", "--out", str(out), "--set", override], capsys)
    assert err == f"--set {override}: {said}"


def test_a_bad_set_among_good_ones_is_the_one_named(
    out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["experiment", "fig3", "--out", str(out), "--set", "world.max_steps=100"]
    argv += ["--set", "world.p_pause=2", "--set", "agent.commitment=false"]
    err = _fails(argv, capsys)
    assert err.startswith("--set world.p_pause=2: world.p_pause: "), err


def test_a_set_overrides_the_config_file(
    tmp_path: Path, out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # A good file with a bad override: the override is named, not the file.
    config = tmp_path / "good.toml"
    config.write_text("[world]\nmax_steps = 100\n", encoding="utf-8")
    argv = ["experiment", "fig3", "--out", str(out), "--config", str(config)]
    err = _fails([*argv, "--set", "world.max_steps=zero"], capsys)
    assert err.startswith("--set world.max_steps=zero: "), err


@pytest.mark.parametrize("workers", ["1", "2"])
def test_a_missing_layout_or_goals_file_is_one_line_before_any_work(
    workers: str, tmp_path: Path, out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    base = ["experiment", "fig3", "--out", str(out), "--simulations", "2", "--workers", workers]
    missing = tmp_path / "nosuch.txt"
    err = _fails([*base, "--set", f"experiment.layout={missing}"], capsys)
    assert str(missing) in err
    goals = tmp_path / "nosuch.toml"
    err = _fails([*base, "--set", f"experiment.goals={goals}"], capsys)
    assert err.startswith(f"{goals}: "), err
    assert not out.exists()


@pytest.mark.parametrize(
    "flags", [["--simulations", "0"], ["--iterations", "2"], ["--workers", "0"], ["--seed", "-1"]]
)
def test_bad_flags_are_usage_errors(
    flags: list[str], out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _fails(["experiment", "fig3", "--out", str(out), *flags], capsys)
    assert not out.exists()
