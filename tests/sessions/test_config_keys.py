"""The list of config keys: generated from the models, committed as docs/config-keys.md."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import BaseModel, ConfigDict, Field

from attentional.cli import main
from attentional.sessions.config import ExperimentConfig, load_config
from attentional.sessions.config_keys import ConfigKey, config_keys, config_sections, render
from tests.hostile import refused

DOC = Path(__file__).resolve().parents[2] / "docs" / "config-keys.md"


def _by_key() -> dict[str, ConfigKey]:
    return {key.key: key for key in config_keys()}


def test_the_committed_list_is_the_generated_one() -> None:
    # Regenerate with: attentional config keys --format markdown > docs/config-keys.md
    assert DOC.read_text(encoding="utf-8") == render("markdown")


@pytest.mark.parametrize(
    ("key", "kind", "default", "allowed", "description"),
    [
        (
            "agent.decay",
            "float",
            "0.5",
            "0 <= x < 1",
            "S-AI and M-AI decay factor per step [ours].",
        ),
        ("world.max_energy", "integer", "1000", "1 .. 100000", "Battery capacity, energy units"),
        ("world.connectivity", "one of 4, 8", "8", "", "8: king moves, Chebyshev distance"),
        ("world.p_pause", "float", "0.05", "0 .. 1", "Per-step pause probability"),
        ("agent.commitment", "boolean", "true", "", "A switch to Power Monitor suspends"),
        ("agent.avoid_ties", 'one of "guided", "random"', '"guided"', "", "Ties in an avoid"),
        ("training.alpha", "float", "0.1", "0 < x <= 1", ""),
        ("training.gamma", "float", "0.9", "0 <= x < 1", "Discount factor"),
        ("training.energy_depletion_reward", "float", "-10.0", "-1000 .. 1000", ""),
        (
            "training.snapshots",
            "array of integer",
            "[250000, 500000, 750000]",
            "at most 100 items; each 1 .. 1000000000",
            "",
        ),
        ("experiment.moving", "integer", "unset", "0 .. 200", "Moving objects per world"),
        ("experiment.layout", "string", '"fig2"', "1-4096 characters", "A shipped layout"),
        ("experiment.seed", "integer", "0", "0 .. 4294967295", ""),
        ("compare.value_map_scale", "float", "10.0", "0 < x <= 1000000", ""),
        (
            "experiment.value_map_factors",
            "table of float",
            "{}",
            "at most 64 entries; each 0 < x <= 1000000",
            "Value maps multiplied by a factor before every session",
        ),
        ("compare.rules", "array of string", "[]", "each matches ^[A-Za-z_][A-Za-z0-9_]*$", ""),
        (
            "experiment.fm_modes",
            'array, each one of "attention", "random", "uniform", "far", "novelty",'
            ' "everything", "none"',
            '["attention", "random", "uniform", "far", "novelty", "everything", "none"]',
            "1-7 items",
            "",
        ),
    ],
)
def test_hand_checked_rows(
    key: str, kind: str, default: str, allowed: str, description: str
) -> None:
    row = _by_key()[key]
    assert (row.type, row.default, row.range) == (kind, default, allowed)
    assert row.description.startswith(description)


def test_every_field_of_every_section_is_listed_once_with_a_description() -> None:
    sections = config_sections()
    assert [section.name for section in sections] == list(ExperimentConfig.model_fields)
    for section in sections:
        model = ExperimentConfig.model_fields[section.name].annotation
        assert isinstance(model, type) and issubclass(model, BaseModel)
        # An array of tables lists its tables' keys after it, as KEY[].FIELD.
        assert [key.key for key in section.keys if "[]" not in key.key] == [
            f"{section.name}.{name}" for name in model.model_fields
        ]
        assert section.summary
    for key in config_keys():
        assert key.description, key.key


def test_every_default_set_back_is_accepted_as_it_is() -> None:
    """The listed key names and defaults are what --set takes: each one changes nothing."""
    defaults = ExperimentConfig()
    for key in config_keys():
        if key.default == "unset" or "[]" in key.key:  # a table's key is set with its table
            continue
        assert load_config(None, [f"{key.key}={key.default}"]) == defaults, key.key


def test_an_array_of_tables_lists_the_keys_of_its_tables() -> None:
    keys = _by_key()
    assert keys["world.needs"].type == "array of table"
    assert keys["world.needs"].default == "[]"
    assert keys["world.needs[].station"].default == "required"
    assert keys["world.needs[].station"].type == 'one of "W", "F", "H"'
    assert keys["world.needs[].capacity"].default == "600"
    assert keys["world.needs[].capacity"].range == "1 .. 100000"


class _Inner(BaseModel):
    """The inner table."""

    model_config = ConfigDict(extra="forbid")

    depth: int = Field(2, gt=0, lt=10, description="How deep, cells.")


class _Section(BaseModel):
    """A section with a table inside."""

    model_config = ConfigDict(extra="forbid")

    inner: _Inner = _Inner()
    name: str | None = Field(None, max_length=8, description="A name.")


class _Config(BaseModel):
    """A config of one section.

    Keys between sections: none.
    """

    model_config = ConfigDict(extra="forbid")

    outer: _Section = _Section()


def test_a_model_inside_a_section_is_walked_too() -> None:
    keys = config_keys(_Config)
    assert keys == [
        ConfigKey("outer.inner.depth", "integer", "2", "1 .. 9", "How deep, cells."),
        ConfigKey("outer.name", "string", "unset", "at most 8 characters", "A name."),
    ]
    text = render("text", _Config)
    assert "[outer]  A section with a table inside." in text
    assert "Keys between sections: none." in text
    assert "  outer.inner.depth = 2\n    integer; 1 .. 9. How deep, cells.\n" in text
    markdown = render("markdown", _Config)
    assert "| `outer.inner.depth` | integer | `2` | `1 .. 9` | How deep, cells. |" in markdown


def test_pipes_in_a_cell_do_not_break_the_table() -> None:
    markdown = render("markdown")
    for line in markdown.splitlines():
        if line.startswith("| `"):
            assert line.replace("\\|", "").count("|") == 6, line


def test_cli_prints_the_list(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["config", "keys"]) == 0
    out = capsys.readouterr().out
    assert out == render("text")
    assert "  world.max_energy = 1000\n    integer; 1 .. 100000. Battery capacity" in out
    assert main(["config", "keys", "--format", "markdown"]) == 0
    assert capsys.readouterr().out == DOC.read_text(encoding="utf-8")


def test_cli_refuses_an_unknown_format(capsys: pytest.CaptureFixture[str]) -> None:
    err = refused(["config", "keys", "--format", "html"], capsys)
    assert err == "--format: unknown format 'html' (known: text, markdown)"
